"""Posing in the planner: the body posed over the gait, every gait invariant kept."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.gait import GaitParams, Planner, simulate
from pentapod_kin.gait.posing import compose

from .reference import rotation
from .test_gait import check_trajectory

ROBOT = pk.Robot()
DT = 0.01
PARAMS = GaitParams().for_robot(ROBOT)


def walk_posed(commands, poses, **options):
    traj = simulate(ROBOT, np.asarray(commands, float), dt=DT, poses=poses, **options)
    check_trajectory(ROBOT, traj)
    return traj


def check_offsets(traj, asked):
    """The offset moves towards the one asked, within the posing speeds, and the body is it."""
    step = np.abs(np.diff(traj.pose_offset, axis=0))
    assert (step[:, :3] <= PARAMS.pose_speed * DT + 1e-12).all()
    assert (step[:, 3:] <= PARAMS.pose_rate * DT + 1e-12).all()
    gait = traj.body.copy()
    for k in range(traj.t.shape[0]):
        # body = gait G offset: R = R_G R_O with the gait level on flat ground
        level = np.array([*gait[k, :3], 0.0, 0.0, gait[k, 5] - traj.pose_offset[k, 5]])
        level[:3] -= rotation(level) @ traj.pose_offset[k, :3]
        np.testing.assert_allclose(compose(level, traj.pose_offset[k]), traj.body[k], atol=1e-12)
    # never past what was asked
    for j in range(6):
        lo, hi = sorted((0.0, asked[j]))
        assert (traj.pose_offset[:, j] >= lo - 1e-12).all()
        assert (traj.pose_offset[:, j] <= hi + 1e-12).all()


@pytest.mark.parametrize("pitch_deg", [10.0, -10.0])
def test_lowered_and_pitched_walk_keeps_its_speed_and_every_invariant(pitch_deg):
    ticks = 500
    offset = np.array([0.0, 0.0, -0.03, 0.0, math.radians(pitch_deg), 0.0])
    level = simulate(ROBOT, np.tile([0.1, 0.0, 0.0], (ticks, 1)), dt=DT)
    posed = walk_posed(np.tile([0.1, 0.0, 0.0], (ticks, 1)), np.tile(offset, (ticks, 1)))
    check_offsets(posed, offset)
    # the offset is reached in full (not clipped), within a second
    np.testing.assert_allclose(posed.pose_offset[-1], offset, atol=1e-12)
    reached = int(np.argmax(np.abs(posed.pose_offset - offset).max(axis=1) < 1e-12))
    assert reached * DT < 1.0
    np.testing.assert_allclose(posed.body[reached:, 2], ROBOT.stand_height - 0.03, atol=1e-12)
    np.testing.assert_allclose(posed.body[reached:, 4], offset[4], atol=1e-12)
    distance = posed.body[-1, 0] - posed.body[0, 0]
    assert distance >= 0.3
    assert distance >= 0.95 * (level.body[-1, 0] - level.body[0, 0])
    # once posed, the command's speed nearly every tick
    assert np.mean(np.abs(posed.velocity[reached + 1:, 0] - 0.1) < 1e-12) >= 0.95


def test_posing_while_standing_moves_no_foot():
    ticks = 120
    tilt = np.array([0.01, -0.01, 0.02, 0.1, -0.1, 0.15])
    traj = walk_posed(np.zeros((ticks, 3)), np.tile(tilt, (ticks, 1)))
    check_offsets(traj, tilt)
    np.testing.assert_allclose(traj.pose_offset[-1], tilt, atol=1e-12)
    assert traj.contact.all()
    np.testing.assert_array_equal(traj.feet, np.broadcast_to(traj.feet[0], traj.feet.shape))


def test_an_offset_out_of_reach_is_clipped_where_the_workspace_ends():
    ticks = 300
    too_low = np.array([0.0, 0.0, -0.09, 0.0, 0.0, 0.0])
    traj = walk_posed(np.zeros((ticks, 3)), np.tile(too_low, (ticks, 1)))
    check_offsets(traj, too_low)
    lowest = traj.pose_offset[-1, 2]
    assert -0.09 < lowest < -0.03
    # it stopped at the workspace's edge (the stance feet still liftable)
    assert abs(traj.pose_offset[-20, 2] - lowest) < 1e-9


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
@example(seed=199)
def test_posing_while_walking_keeps_every_gait_invariant(seed):
    rng = np.random.default_rng(seed)
    segments, length = 4, 100
    commands = np.repeat(rng.uniform([-0.1, -0.1, -0.4], [0.1, 0.1, 0.4], (segments, 3)),
                         length, axis=0)
    offsets = rng.uniform([-0.02, -0.02, -0.03, -0.12, -0.12, -0.2],
                          [0.02, 0.02, 0.02, 0.12, 0.12, 0.2], (segments, 6))
    # seed 199 once landed a foot along a slope of 1.26: the posing had moved
    # the point above its target out of reach, so the swing came down at it
    # sideways (the body kernel now keeps that way down as it keeps the rest)
    traj = walk_posed(commands, np.repeat(offsets, length, axis=0))
    step = np.abs(np.diff(traj.pose_offset, axis=0))
    assert (step[:, :3] <= PARAMS.pose_speed * DT + 1e-12).all()
    assert (step[:, 3:] <= PARAMS.pose_rate * DT + 1e-12).all()


def test_step_pose_none_keeps_the_last_and_the_state_reports_it():
    planner = Planner(ROBOT, DT)
    assert not planner.state.pose_offset.any()
    planner.step((0.0, 0.0, 0.0), pose=(0.0, 0.0, 0.01, 0.0, 0.0, 0.0))
    for _ in range(60):
        state = planner.step((0.0, 0.0, 0.0))
    np.testing.assert_allclose(state.pose_offset, [0, 0, 0.01, 0, 0, 0], atol=1e-12)
    assert state.body[2] == pytest.approx(ROBOT.stand_height + 0.01, abs=1e-12)


def test_unposed_walks_report_zero_offsets():
    traj = simulate(ROBOT, np.tile([0.1, 0.0, 0.0], (50, 1)), dt=DT)
    assert traj.pose_offset.shape == (51, 6) and not traj.pose_offset.any()
    assert not traj.row(10).pose_offset.any()


@pytest.mark.parametrize(("pose", "match"), [
    ((0.0, 0.0, 0.0), "6 finite numbers"),
    ((0.0, 0.0, 0.0, 0.0, math.nan, 0.0), "6 finite numbers"),
    ("high", "real numbers"),
    ((0.0, 0.0, 0.0, 2.0, 0.0, 0.0), "pi/2"),
    ((0.0, 0.0, 0.0, 0.0, 0.0, 4.0), "pi"),
])
def test_bad_poses_are_refused_and_change_nothing(pose, match):
    planner = Planner(ROBOT, DT)
    before = planner.state
    with pytest.raises(ValueError, match=match):
        planner.step((0.1, 0.0, 0.0), pose=pose)
    assert planner.state.t == before.t


def test_simulate_checks_its_poses_and_a_crawl_refuses_them():
    with pytest.raises(ValueError, match=r"poses must have shape \(10, 6\)"):
        simulate(ROBOT, np.zeros((10, 3)), poses=np.zeros((9, 6)))
    with pytest.raises(ValueError, match=r"poses\[3\]"):
        simulate(ROBOT, np.zeros((10, 3)), poses=np.eye(10, 6) * 9.0)
    crawler = ROBOT.for_disabled_legs([0])
    with pytest.raises(ValueError, match="disabled"):
        simulate(crawler, np.zeros((10, 3)), poses=np.zeros((10, 6)), disabled_legs=[0])
