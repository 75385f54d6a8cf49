"""The gait planner and kinematic simulation: the report's qualification tests
(Part 3, Table 1) in simulation, with every invariant checked on every row."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.gait import GaitState, Planner, Trajectory, simulate, support_margin

from .reference import rotation
from .reference import support_margin as reference_margin

#: Tolerances, named once.
CONSISTENT_M = 1e-9  # feet == body pose applied to forward(angles)
SLIP_M = 1e-12  # a stance foot between two rows
#: A foot lifting off or touching down moves at most this much sideways per
#: unit up or down: straight up and down, or along the ground's normal with the
#: body tilted to a 10% incline (attitude="ground"; 0.1 is inside any friction cone).
TOUCHDOWN_SLOPE = 0.1 + 1e-9
LIMIT_RAD = 1e-12  # joint limits (inclusive)
SPEED_RAD = 1e-9  # joint change per tick against servo_speed * dt
GROUND_M = 1e-12
MIN_MARGIN = 0.01  # required static stability margin on flat ground, metres (docs/design.md)

#: Commanded top speed for the qualification walk (m/s); the speed table
#: (examples/speed_table.py) measures what the planner sustains.
TOP_SPEED = 0.18
DT = 0.01
ROBOT = pk.Robot()


def check_trajectory(robot, traj, dt=DT, min_margin=MIN_MARGIN, ground=None,
                     ground_tol=GROUND_M, com_body=(0.0, 0.0, 0.0)):
    """Every invariant of a walk, on every row (reused by the terrain tests).

    ``ground(x, y)`` is the ground height (flat z = 0 by default); stance feet
    are within ``ground_tol`` of it (touchdowns measured by foot sensors stop
    within a tick's travel), and no foot is below it by more than ``GROUND_M``.
    The margin is taken about ``com_body`` (body frame; the crawl's is off the
    body origin).
    """
    rows = traj.t.shape[0]
    n = robot.n_legs
    assert traj.body.shape == (rows, 6)
    assert traj.feet.shape == traj.angles.shape == (rows, n, 3)
    assert traj.contact.shape == (rows, n) and traj.contact.dtype == bool
    assert traj.margin.shape == (rows,)
    np.testing.assert_allclose(np.diff(traj.t), dt, atol=1e-9)
    assert np.isfinite(traj.angles).all() and np.isfinite(traj.feet).all()
    # rows consistent: feet = body pose applied to forward(angles)
    r = rotation(traj.body)
    world = traj.body[:, None, :3] + np.einsum("tij,tlj->tli", r, pk.forward(robot, traj.angles))
    np.testing.assert_allclose(world, traj.feet, atol=CONSISTENT_M)
    # joints inside their limits and no faster than the servos
    lim = robot.joint_limits
    assert (traj.angles >= lim[..., 0] - LIMIT_RAD).all()
    assert (traj.angles <= lim[..., 1] + LIMIT_RAD).all()
    step = np.abs(np.diff(traj.angles, axis=0)).max(initial=0.0)
    assert step <= robot.servo_speed * dt + SPEED_RAD
    # stance feet never slip, and feet leave and meet the ground (nearly)
    # straight up and down: no scuff across the tick of a lift-off or touchdown
    held = traj.contact[1:] & traj.contact[:-1]
    slip = np.linalg.norm(traj.feet[1:] - traj.feet[:-1], axis=-1)[held]
    assert slip.max(initial=0.0) <= SLIP_M
    changed = traj.contact[1:] != traj.contact[:-1]
    move = (traj.feet[1:] - traj.feet[:-1])[changed]
    sideways = np.hypot(move[:, 0], move[:, 1])
    assert (sideways <= TOUCHDOWN_SLOPE * np.abs(move[:, 2]) + SLIP_M).all()
    # stance feet on the ground, swing feet above it
    floor = 0.0 if ground is None else ground(traj.feet[..., 0], traj.feet[..., 1])
    height = traj.feet[..., 2] - floor
    assert np.abs(height[traj.contact]).max(initial=0.0) <= ground_tol
    assert (height >= -GROUND_M).all()
    # the margin is the signed distance to the stance hull, and it holds
    assert traj.margin.min() >= min_margin - 1e-12
    for i in np.linspace(0, rows - 1, 7).astype(int):
        com = traj.body[i, :3] + rotation(traj.body[i]) @ np.asarray(com_body)
        ref = reference_margin(traj.feet[i, traj.contact[i], :2], com[:2])
        assert traj.margin[i] == pytest.approx(ref, abs=1e-12)


def walk(commands, **options):
    traj = simulate(ROBOT, np.asarray(commands, float), dt=DT, **options)
    check_trajectory(ROBOT, traj)
    return traj


def test_initial_row_is_the_standing_pose():
    traj = walk(np.zeros((1, 3)))
    np.testing.assert_array_equal(traj.body[0], [0, 0, ROBOT.stand_height, 0, 0, 0])
    np.testing.assert_allclose(traj.feet[0, :, :2], ROBOT.neutral_feet[:, :2], atol=1e-15)
    assert traj.contact[0].all() and traj.t[0] == 0.0


@pytest.mark.parametrize("heading_deg", range(0, 360, 30))
def test_one_metre_within_ten_seconds_in_each_direction(heading_deg):
    heading = math.radians(heading_deg)
    command = [TOP_SPEED * math.cos(heading), TOP_SPEED * math.sin(heading), 0.0]
    traj = walk(np.tile(command, (1000, 1)))
    travelled = np.hypot(traj.body[:, 0], traj.body[:, 1])
    assert travelled[-1] >= 1.0
    moved = traj.body[1:, :2] - traj.body[0, :2]
    far = np.linalg.norm(moved, axis=1) > 0.05
    direction = np.arctan2(moved[far, 1], moved[far, 0])
    assert np.abs(np.angle(np.exp(1j * (direction - heading)))).max() <= math.radians(2.0)
    assert np.abs(traj.body[:, 5]).max() <= math.radians(1.0)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_ninety_degree_turn_on_the_spot(sign):
    traj = walk(np.tile([0.0, 0.0, sign * 0.8], (500, 1)))
    turned = np.flatnonzero(sign * traj.body[:, 5] >= math.pi / 2)
    assert turned.size, "never turned 90 degrees"
    upto = turned[0] + 1
    drift = np.hypot(*(traj.body[:upto, :2] - traj.body[0, :2]).T).max()
    assert drift < 0.05 * 2 * ROBOT.body_radius


def test_translate_while_rotating():
    command = np.array([0.08, -0.03, 0.35])
    traj = walk(np.tile(command, (800, 1)))
    # the achieved twist is the command scaled by what the limits allow
    scale = traj.velocity[1:] @ command / (command @ command)
    np.testing.assert_allclose(traj.velocity[1:], scale[:, None] * command, atol=1e-12)
    assert ((scale >= 0) & (scale <= 1)).all()
    assert scale.mean() > 0.6
    assert traj.body[-1, 5] == pytest.approx(scale.sum() * command[2] * DT, rel=1e-9)


def test_standing_still_on_zero_command():
    traj = walk(np.zeros((300, 3)))
    assert traj.contact.all()
    np.testing.assert_array_equal(traj.feet, np.broadcast_to(traj.feet[0], traj.feet.shape))
    np.testing.assert_array_equal(traj.body, np.broadcast_to(traj.body[0], traj.body.shape))


def test_stops_with_every_foot_down():
    commands = np.zeros((400, 3))
    commands[:150] = [0.12, 0.05, 0.2]
    traj = walk(commands)
    assert (~traj.contact[:150]).any()
    assert traj.contact[-1].all()
    np.testing.assert_array_equal(traj.velocity[151:], 0.0)


def test_command_changing_every_tick():
    rng = np.random.default_rng(4)
    commands = rng.uniform([-0.15, -0.15, -0.8], [0.15, 0.15, 0.8], size=(600, 3))
    commands[::7] = 0.0
    walk(commands)


def test_command_asking_too_much_slows_the_body():
    traj = walk(np.tile([1.0, 0.0, 0.0], (300, 1)))
    assert 0.0 < traj.velocity[1:, 0].max() <= 1.0
    assert traj.velocity[1:, 0].mean() < 0.5


def test_streaming_planner_matches_simulate():
    rng = np.random.default_rng(5)
    commands = np.repeat(rng.uniform(-0.1, 0.1, size=(6, 3)), 40, axis=0)
    traj = simulate(ROBOT, commands)
    planner = Planner(ROBOT, DT)
    for i, command in enumerate(commands):
        state = planner.step(command)
        assert isinstance(state, GaitState)
        np.testing.assert_array_equal(state.body, traj.body[i + 1])
        np.testing.assert_array_equal(state.feet, traj.feet[i + 1])
        np.testing.assert_array_equal(state.contact, traj.contact[i + 1])
        np.testing.assert_array_equal(state.angles, traj.angles[i + 1])
        assert state.margin == traj.margin[i + 1]


@pytest.mark.parametrize("bad", [
    [np.nan, 0.0, 0.0], [0.0, np.inf, 0.0], [0.1, 0.0], [[0.1, 0.0, 0.0]], "fast",
])
def test_bad_command_raises_and_nothing_moves(bad):
    planner = Planner(ROBOT, DT)
    planner.step([0.1, 0.0, 0.0])
    before = planner.state
    with pytest.raises(ValueError, match="command must"):
        planner.step(bad)
    after = planner.state
    for field in ("body", "feet", "contact", "angles"):
        np.testing.assert_array_equal(getattr(before, field), getattr(after, field))
    assert after.t == before.t


def test_simulate_rejects_bad_commands_and_options():
    with pytest.raises(ValueError, match=r"commands must have shape \(T, 3\)"):
        simulate(ROBOT, np.zeros((5, 2)))
    with pytest.raises(ValueError, match="row 3"):
        commands = np.zeros((5, 3))
        commands[3, 1] = np.nan
        simulate(ROBOT, commands)
    with pytest.raises(ValueError, match="min_margin must be"):
        simulate(ROBOT, np.zeros((5, 3)), min_margin=-1.0)
    with pytest.raises(TypeError, match="unexpected keyword"):
        simulate(ROBOT, np.zeros((5, 3)), lift=0.02)
    with pytest.raises(TypeError, match="robot must be"):
        Planner("robot", DT)


def test_trajectory_fields():
    traj = walk(np.tile([0.1, 0.0, 0.0], (50, 1)))
    assert isinstance(traj, Trajectory)
    assert traj.t.shape == (51,) and traj.velocity.shape == (51, 3)
    assert traj.phase.shape == (51, ROBOT.n_legs)
    assert ((traj.phase >= 0) & (traj.phase < 1)).all()
    assert (traj.phase[traj.contact] == 0).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 5))
def test_support_margin_matches_reference(seed, n_down):
    rng = np.random.default_rng(seed)
    feet = rng.uniform(-0.3, 0.3, size=(5, 3))
    contact = np.zeros(5, dtype=bool)
    contact[rng.permutation(5)[:n_down]] = True
    com = rng.uniform(-0.2, 0.2, size=2)
    got = support_margin(feet, contact, com)
    assert got.shape == ()
    assert float(got) == pytest.approx(reference_margin(feet[contact, :2], com), abs=1e-12)


def test_support_margin_batches_and_errors():
    feet = np.repeat(ROBOT.neutral_feet[None], 3, axis=0)
    contact = np.ones((3, 5), dtype=bool)
    out = support_margin(feet, contact, np.zeros((3, 2)))
    assert out.shape == (3,)
    np.testing.assert_allclose(out, reference_margin(feet[0, :, :2], [0, 0]), atol=1e-12)
    with pytest.raises(ValueError, match="contact must be bool"):
        support_margin(feet, contact.astype(int), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="com must have shape"):
        support_margin(feet, contact, np.zeros(2))


@pytest.mark.parametrize("dt", [0.005, 0.02])
def test_other_control_periods(dt):
    robot = ROBOT
    traj = simulate(robot, np.tile([0.1, 0.05, 0.2], (int(4 / dt), 1)), dt=dt)
    check_trajectory(robot, traj, dt=dt)
    assert np.hypot(*traj.body[-1, :2]) > 0.3


@pytest.mark.parametrize("n_legs", [4, 6])
def test_other_leg_counts_keep_every_invariant(n_legs):
    robot = pk.Robot(n_legs=n_legs)
    traj = simulate(robot, np.tile([0.08, 0.0, 0.2], (400, 1)))
    check_trajectory(robot, traj)
    assert traj.body[-1, 0] > 0.05


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.25, 0.25), st.floats(-0.25, 0.25), st.floats(-1.5, 1.5),
                          st.integers(1, 60)), min_size=1, max_size=6))
def test_any_piecewise_command_keeps_every_invariant(pieces):
    commands = np.concatenate([np.tile(c[:3], (c[3], 1)) for c in pieces])
    walk(commands)
