import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

import pentapod_kin as pk
from pentapod_kin._core._boundary import boundary_distance_leg
from pentapod_kin._core._exit import MAX_EVENTS, exit_distance, exit_distances_both_ways
from pentapod_kin.workspace import boundary_distance

from .reference import DENSE_STEP, boundary_distance_dense, boundary_distance_exact

#: The contract: the distance lands within this of the boundary.
BOUNDARY_TOLERANCE = 1e-6

ROBOT = pk.Robot()


def random_feet(rng, m, spread=0.05):
    feet = np.repeat(ROBOT.neutral_feet[None], m, axis=0)
    feet[..., :2] += rng.uniform(-spread, spread, size=(m, ROBOT.n_legs, 2))
    feet[..., 2] += rng.uniform(-0.02, 0.04, size=(m, ROBOT.n_legs))
    return feet


def test_distance_lands_on_the_boundary():
    rng = np.random.default_rng(1)
    feet = random_feet(rng, 200)
    dirs = rng.normal(size=(200, ROBOT.n_legs, 2))
    d = boundary_distance(ROBOT, feet, dirs)
    ok = pk.in_workspace(ROBOT, feet)
    assert np.all(d[~ok] == 0.0)
    u = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
    step = np.concatenate([u, np.zeros((*u.shape[:-1], 1))], axis=-1)
    inside = pk.in_workspace(ROBOT, feet + d[..., None] * step)
    beyond = pk.in_workspace(ROBOT, feet + (d[..., None] + BOUNDARY_TOLERANCE) * step)
    assert inside[ok].all()
    assert not beyond[ok].any()


def test_matches_dense_scan():
    rng = np.random.default_rng(2)
    feet = random_feet(rng, 12)
    dirs = rng.normal(size=(12, ROBOT.n_legs, 2))
    d = boundary_distance(ROBOT, feet, dirs)
    for k in range(12):
        for leg in range(ROBOT.n_legs):
            ref = boundary_distance_dense(ROBOT, feet[k, leg], dirs[k, leg], leg)
            assert abs(d[k, leg] - ref) <= DENSE_STEP + BOUNDARY_TOLERANCE


def wide_feet(rng, m):
    """Feet all over the reach, heights included: every kind of limit is met."""
    feet = random_feet(rng, m, spread=0.09)
    feet[..., 2] += rng.uniform(-0.08, 0.06, size=(m, ROBOT.n_legs))
    return feet


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_matches_the_closed_form_reference(seed):
    rng = np.random.default_rng(seed)
    feet, dirs = wide_feet(rng, 4), rng.normal(size=(4, ROBOT.n_legs, 2))
    d = boundary_distance(ROBOT, feet, dirs)
    for k in range(4):
        for leg in range(ROBOT.n_legs):
            ref = boundary_distance_exact(ROBOT, feet[k, leg], dirs[k, leg], leg)
            assert abs(d[k, leg] - ref) <= BOUNDARY_TOLERANCE, (k, leg, d[k, leg], ref)


@njit
def march(feet, dirs, p, step, tol, out):
    """The former boundary_distance: the gait's march per leg over a batch."""
    for k in range(feet.shape[0]):
        for leg in range(feet.shape[1]):
            out[k, leg] = boundary_distance_leg(feet[k, leg, 0], feet[k, leg, 1],
                                                feet[k, leg, 2], dirs[k, leg, 0],
                                                dirs[k, leg, 1], p, leg, step, tol)


def test_agrees_with_the_march_it_replaced():
    """The 2 mm march and bisection (the gait's look-ahead kernel) finds the same exits.

    Both land within 1e-8 m inside the same boundary, on feet where no part
    of the workspace along the ray is thinner than the march's step; the
    closed form is never further than the march.
    """
    rng = np.random.default_rng(5)
    feet, dirs = wide_feet(rng, 2000), rng.normal(size=(2000, ROBOT.n_legs, 2))
    d = boundary_distance(ROBOT, feet, dirs)
    marched = np.empty_like(d)
    march(feet, dirs, ROBOT._params, 0.002, 1e-8, marched)
    assert np.abs(d - marched).max() <= 2e-8
    assert (d > 0).mean() > 0.5  # most feet start inside


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_both_ways_is_two_single_rays_bit_for_bit(seed):
    """The reverse ray searched on the forward ray's crossings negated gives its own answer.

    Feet all over the reach and out of it, every kind of limit met; a zero,
    a NaN and an inf direction and a NaN foot among them.
    """
    rng = np.random.default_rng(seed)
    feet = wide_feet(rng, 8).reshape(-1, 3)
    dirs = rng.normal(size=(feet.shape[0], 2))
    dirs[:4] = [[0.0, 0.0], [np.nan, 1.0], [np.inf, 0.0], [1.0, 0.0]]
    feet[3, 1] = np.nan
    p, q = ROBOT._params, ROBOT._boundary_params
    events, reverse = np.empty(MAX_EVENTS), np.empty(MAX_EVENTS)
    both, single = [], []
    for k, ((x, y, z), (dx, dy)) in enumerate(zip(feet.tolist(), dirs.tolist(), strict=True)):
        leg = k % ROBOT.n_legs
        both.append(exit_distances_both_ways(x, y, z, dx, dy, p, q, leg, 1e-5, events, reverse))
        single.append((exit_distance(x, y, z, dx, dy, p, q, leg, 1e-5, events),
                       exit_distance(x, y, z, -dx, -dy, p, q, leg, 1e-5, events)))
    np.testing.assert_array_equal(np.array(both), np.array(single))
    assert np.isnan(both[:4]).all() and (np.array(both[4:]) > 0).mean() > 0.3


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 4))
def test_batch_equals_single(seed, m):
    rng = np.random.default_rng(seed)
    feet = random_feet(rng, m).reshape(m, 1, ROBOT.n_legs, 3)
    dirs = rng.normal(size=(m, 1, ROBOT.n_legs, 2))
    batch = boundary_distance(ROBOT, feet, dirs)
    assert batch.shape == (m, 1, ROBOT.n_legs)
    for k in range(m):
        np.testing.assert_array_equal(batch[k, 0], boundary_distance(ROBOT, feet[k, 0], dirs[k, 0]))


def test_direction_length_does_not_matter_and_broadcasts():
    rng = np.random.default_rng(3)
    feet = random_feet(rng, 6)
    dirs = rng.normal(size=(ROBOT.n_legs, 2))
    a = boundary_distance(ROBOT, feet, dirs)
    b = boundary_distance(ROBOT, feet, 7.5 * dirs)
    np.testing.assert_allclose(a, b, atol=BOUNDARY_TOLERANCE)
    assert a.shape == (6, ROBOT.n_legs)


def test_outside_zero_and_bad_direction_nan():
    feet = ROBOT.neutral_feet.copy()
    feet[0] = [1.0, 0.0, -0.1]
    dirs = np.ones((ROBOT.n_legs, 2))
    dirs[1] = 0.0
    dirs[2] = [np.nan, 1.0]
    dirs[3] = [np.inf, 0.0]
    d = boundary_distance(ROBOT, feet, dirs)
    assert d[0] == 0.0
    assert np.isnan(d[1:4]).all()
    assert d[4] > 0


def test_input_is_not_modified():
    feet = ROBOT.neutral_feet.copy()
    dirs = np.ones((ROBOT.n_legs, 2))
    boundary_distance(ROBOT, feet, dirs)
    np.testing.assert_array_equal(feet, ROBOT.neutral_feet)
    np.testing.assert_array_equal(dirs, 1.0)


def test_errors_name_what_was_received():
    with pytest.raises(ValueError, match=r"directions must have shape \(\.\.\., 5, 2\)"):
        boundary_distance(ROBOT, ROBOT.neutral_feet, np.ones((5, 3)))
    with pytest.raises(ValueError, match=r"feet must have shape"):
        boundary_distance(ROBOT, np.ones((4, 3)), np.ones((5, 2)))
    with pytest.raises(ValueError, match="do not broadcast"):
        boundary_distance(ROBOT, np.ones((2, 5, 3)), np.ones((3, 5, 2)))
    with pytest.raises(TypeError, match="robot must be"):
        boundary_distance(None, ROBOT.neutral_feet, np.ones((5, 2)))


def test_out_is_written_and_returned_one_pose_and_batch():
    rng = np.random.default_rng(11)
    feet, dirs = random_feet(rng, 3), rng.normal(size=(3, ROBOT.n_legs, 2))
    expected = boundary_distance(ROBOT, feet, dirs)
    out = np.full((3, ROBOT.n_legs), -1.0)
    assert boundary_distance(ROBOT, feet, dirs, out=out) is out
    np.testing.assert_array_equal(out, expected)
    one = np.full(ROBOT.n_legs, -1.0)
    pose, pose_dirs = np.ascontiguousarray(feet[1]), np.ascontiguousarray(dirs[1])
    assert boundary_distance(ROBOT, pose, pose_dirs, out=one) is one
    np.testing.assert_array_equal(one, expected[1])
    # a strided out of the right shape is refused, as on the checked path, not misread
    wide = np.full((ROBOT.n_legs, 2), -1.0)
    with pytest.raises(ValueError, match="out must be C-contiguous and writeable"):
        boundary_distance(ROBOT, pose, pose_dirs, out=wide[:, 0])
    assert (wide == -1.0).all()


@pytest.mark.parametrize(("out", "error", "message"), [
    (np.empty(4), ValueError, r"out must have shape \(5,\) and dtype float64, got shape \(4,\)"),
    (np.empty(5, np.float32), ValueError, "got shape \\(5,\\) and dtype float32"),
    (np.empty((1, 5)), ValueError, r"out must have shape \(5,\)"),
    ([0.0] * 5, TypeError, "out must be a numpy array, got list"),
])
def test_bad_out_is_refused_with_what_was_received(out, error, message):
    with pytest.raises(error, match=message):
        boundary_distance(ROBOT, np.ascontiguousarray(ROBOT.neutral_feet), np.ones((5, 2)),
                          out=out)


def test_read_only_out_is_refused():
    out = np.empty(ROBOT.n_legs)
    out.flags.writeable = False
    with pytest.raises(ValueError, match="out must be C-contiguous and writeable"):
        boundary_distance(ROBOT, np.ascontiguousarray(ROBOT.neutral_feet), np.ones((5, 2)),
                          out=out)
