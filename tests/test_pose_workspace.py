"""The body-pose workspace: pose_limits against a brute-force search on a grid."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.gait import support_margin
from pentapod_kin.workspace import pose_limits

ROBOT = pk.Robot()
H = ROBOT.stand_height
STAND = np.array([0.0, 0.0, H, 0.0, 0.0, 0.0])
FEET = ROBOT.neutral_feet + [0.0, 0.0, H]

#: The contract: within this of the boundary, on its inside.
TOLERANCE = 1e-6

#: Grid of the brute-force search along a direction, metres and radians.
GRID = 1e-4


def feasible(poses, feet, min_margin=None):
    """Mask over poses (K, 6) of every planted foot reachable (and the margin kept)."""
    ok = pk.inverse_posed(ROBOT, poses, feet)[1].all(axis=-1)
    if min_margin is not None:
        down = np.ones((len(poses), ROBOT.n_legs), dtype=bool)
        planted = np.broadcast_to(feet, (len(poses), ROBOT.n_legs, 3))
        ok &= support_margin(planted, down, poses[:, :2]) >= min_margin
    return ok


def first_exit(pose, feet, direction, min_margin=None, length=1.0):
    """First grid point along the unit direction where the pose is infeasible."""
    s = np.arange(0.0, length, GRID)
    u = direction / np.linalg.norm(direction)
    ok = feasible(pose + s[:, None] * u, feet, min_margin)
    return s[np.argmin(ok)] if not ok.all() else np.inf


def random_case(rng):
    pose = STAND + rng.uniform([-0.02, -0.02, -0.03, -0.15, -0.15, -0.3],
                               [0.02, 0.02, 0.02, 0.15, 0.15, 0.3])
    direction = rng.normal(size=6) * [1.0, 1.0, 1.0, 3.0, 3.0, 3.0]
    return pose, direction


@pytest.mark.parametrize("min_margin", [None, 0.01, 0.15])
def test_agrees_with_a_brute_force_search_on_a_grid(min_margin):
    rng = np.random.default_rng(21)
    cases = [random_case(rng) for _ in range(24)]
    poses = np.array([c[0] for c in cases])
    dirs = np.array([c[1] for c in cases])
    t = pose_limits(ROBOT, poses, FEET, dirs, min_margin=min_margin)
    start = feasible(poses, FEET, min_margin)
    assert start.mean() > 0.6
    for k in range(len(cases)):
        if not start[k]:
            assert t[k] == 0.0
            continue
        exit_ = first_exit(poses[k], FEET, dirs[k], min_margin)
        assert exit_ - GRID - TOLERANCE <= t[k] <= exit_


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_lands_on_the_inside_within_the_tolerance(seed):
    rng = np.random.default_rng(seed)
    pose, direction = random_case(rng)
    t = float(pose_limits(ROBOT, pose, FEET, direction, min_margin=0.005))
    u = direction / np.linalg.norm(direction)
    if not feasible(pose[None], FEET, 0.005)[0]:
        assert t == 0.0
        return
    on = feasible(np.stack([pose + t * u, pose + (t + TOLERANCE) * u]), FEET, 0.005)
    assert on[0] and not on[1]


def test_shapes_broadcast_and_one_case_is_0d():
    one = pose_limits(ROBOT, STAND, FEET, [0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    assert isinstance(one, np.ndarray) and one.shape == ()
    assert 0.0 < one < H
    t = pose_limits(ROBOT, np.broadcast_to(STAND, (3, 1, 6)), FEET, np.eye(6))
    assert t.shape == (3, 6)
    np.testing.assert_array_equal(t[0], t[2])
    per_axis = [pose_limits(ROBOT, STAND, FEET, d) for d in np.eye(6)]
    np.testing.assert_array_equal(t[1], per_axis)
    # the length of a direction does not matter
    assert pose_limits(ROBOT, STAND, FEET, 7.0 * np.eye(6)[4]) == per_axis[4]


def test_zero_direction_is_nan_and_infeasible_start_is_zero():
    assert np.isnan(pose_limits(ROBOT, STAND, FEET, np.zeros(6)))
    assert np.isnan(pose_limits(ROBOT, STAND, FEET, [np.nan, 0, 0, 0, 0, 0]))
    high = STAND + [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]
    assert pose_limits(ROBOT, high, FEET, np.eye(6)[0]) == 0.0
    assert pose_limits(ROBOT, STAND, FEET, np.eye(6)[0], min_margin=1.0) == 0.0


def test_the_margin_limits_a_shift_sooner():
    shift = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert (pose_limits(ROBOT, STAND, FEET, shift, min_margin=0.15)
            < pose_limits(ROBOT, STAND, FEET, shift))


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    (dict(directions=np.zeros(5)), ValueError, r"directions must have shape \(\.\.\., 6\)"),
    (dict(directions=np.zeros((4, 6)), body_pose=np.zeros((3, 6))), ValueError,
     "do not broadcast"),
    (dict(min_margin=-0.01), ValueError, "min_margin"),
    (dict(min_margin="wide"), ValueError, "min_margin"),
    (dict(feet_world=np.zeros((4, 3))), ValueError, "feet_world"),
])
def test_bad_input_is_refused_by_name(kwargs, error, match):
    args = dict(body_pose=STAND, feet_world=FEET, directions=np.eye(6)[0]) | kwargs
    margin = args.pop("min_margin", None)
    with pytest.raises(error, match=match):
        pose_limits(ROBOT, **args, min_margin=margin)
