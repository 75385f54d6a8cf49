"""``boundary_distance``'s rays side by side (``_core._exit_lanes``) against one ray at a time.

The lanes take the crossings, the first two of them and the two tests of every leg of a
pose together; each distance must be ``_core._exit.exit_distance``'s bit for bit (the
gait's foothold search calls that one, and the walk is pinned to the bit), for robots of
one group of lanes and of several, for rays that do not fit, and for legs whose limits
signs cannot read, where every test falls back to the full solve.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin._core._exit import MAX_EVENTS, exit_distance
from pentapod_kin._core._exit_lanes import (
    CONSTANT_ROWS,
    LANES_SCRATCH,
    RAY_LANES,
    exit_distance_pose_kernel,
    pack_lane_table,
)
from pentapod_kin._core._params import BOUNDARY_QUICK
from pentapod_kin.workspace import TOLERANCE, boundary_distance


def _limits_robot(limits, n_legs=5):
    """A robot with joint limits ``limits`` (3, 2), standing at its mid-range angles."""
    middle = np.tile(np.mean(limits, axis=1), (n_legs, 1))
    base = pk.Robot(n_legs=n_legs)
    return pk.Robot(n_legs=n_legs, joint_limits=limits, neutral_feet=pk.forward(base, middle),
                    stand_height=0.1)


ROBOTS = {
    "default": pk.Robot(),
    "three legs": pk.Robot(n_legs=3),
    "eight legs": pk.Robot(n_legs=8),
    "nine legs (two groups)": pk.Robot(n_legs=9),
    # theta's high limit past pi: no test is read off signs, every one is solved
    "limits past pi": _limits_robot([[2.0, 3.5], [0.5, 2.5], [0.3, 2.8]]),
}


def _rays(robot, rng, m):
    """Feet all over the reach and out of it, random directions, and rays that do not fit."""
    n = robot.n_legs
    feet = robot.neutral_feet + rng.uniform(-0.09, 0.09, (m, n, 3)) * [1.0, 1.0, 0.8]
    dirs = rng.normal(size=(m, n, 2))
    dirs[0, 0] = 0.0
    dirs[1, n - 1] = [np.nan, 1.0]
    dirs[2, 0] = [np.inf, 0.0]
    feet[3, n - 1, 2] = np.nan
    feet[4, 0, 0] = -np.inf
    return feet, dirs


def _one_ray_at_a_time(robot, feet, dirs):
    events = np.empty(MAX_EVENTS)
    out = np.empty(feet.shape[:2])
    for k in range(feet.shape[0]):
        for leg in range(robot.n_legs):
            out[k, leg] = exit_distance(*feet[k, leg], *dirs[k, leg], robot._params,
                                        robot._boundary_params, leg, TOLERANCE, events)
    return out


@pytest.mark.parametrize("name", list(ROBOTS))
@settings(max_examples=10, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1))
def test_lanes_are_one_ray_at_a_time_bit_for_bit(name, seed):
    robot = ROBOTS[name]
    feet, dirs = _rays(robot, np.random.default_rng(seed), 40)
    expected = _one_ray_at_a_time(robot, feet, dirs)
    np.testing.assert_array_equal(boundary_distance(robot, feet, dirs), expected)
    one_pose = [boundary_distance(robot, feet[k], dirs[k]) for k in range(len(feet))]
    np.testing.assert_array_equal(np.array(one_pose), expected)
    assert np.isnan(expected[:5]).sum() == 5 and (expected > 0).mean() > 0.2


def test_limits_past_pi_robot_is_solved_not_signed():
    assert not ROBOTS["limits past pi"]._boundary_params[:, BOUNDARY_QUICK].any()


@pytest.mark.parametrize("n_legs", [3, 5, 8, 9, 17])
def test_lane_table_holds_each_leg_and_pads_with_the_group_first(n_legs):
    robot = pk.Robot(n_legs=n_legs)
    table = robot._lane_table
    groups = -(-n_legs // RAY_LANES)
    assert table.shape == (groups * CONSTANT_ROWS, RAY_LANES) and not table.flags.writeable
    np.testing.assert_array_equal(table, pack_lane_table(robot._params, robot._boundary_params))
    for g in range(groups):
        for j in range(RAY_LANES):
            leg = g * RAY_LANES + j
            source = leg if leg < n_legs else g * RAY_LANES  # past the last leg: the group's first
            column = table[g * CONSTANT_ROWS:(g + 1) * CONSTANT_ROWS, j]
            np.testing.assert_array_equal(column[:3], robot._params[source, :3])  # the hip first


def test_pose_kernel_refuses_short_scratch_and_wrong_shapes():
    robot = pk.Robot()
    feet = np.ascontiguousarray(robot.neutral_feet)
    dirs = np.tile([1.0, 0.3], (5, 1))
    out = np.full(5, -1.0)
    tables = (robot._params, robot._boundary_params, robot._lane_table)
    assert not exit_distance_pose_kernel(feet, dirs, *tables, out, TOLERANCE,
                                         np.empty(LANES_SCRATCH - 1))
    assert not exit_distance_pose_kernel(feet[:4], dirs[:4], *tables, out[:4], TOLERANCE,
                                         np.empty(LANES_SCRATCH))
    assert (out == -1.0).all()  # nothing written
    assert exit_distance_pose_kernel(feet, dirs, *tables, out, TOLERANCE,
                                     np.empty(LANES_SCRATCH))
    np.testing.assert_array_equal(out, boundary_distance(robot, feet, dirs))
