"""The gait package's own contract: GaitParams, start_pose, read-only options,
state equality, the posture machine, and the swing and body kernels against
their plain-Python references."""

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin import frames
from pentapod_kin.gait import (
    GaitParams,
    Planner,
    Posture,
    PostureMachine,
    convex_hull,
    simulate,
    sit_down,
    stand_up,
)
from pentapod_kin.gait.body_motion import acceleration_scale, body_kernel, body_scratch
from pentapod_kin.gait.params import RELATIVE
from pentapod_kin.gait.swing import swing_point, swing_time

from . import reference
from .test_gait import check_trajectory

DT = 0.01
ROBOT = pk.Robot()

#: The planner's constants before they became GaitParams (metres, m/s): the
#: defaults must reproduce them exactly on the default robot.
FORMER_CONSTANTS = {
    "min_margin": 0.01, "lift_height": 0.03, "foothold_margin": 0.005,
    "touchdown_speed": 0.1, "lookahead_step": 0.005, "lookahead_tolerance": 1e-5,
    "chord_span": 0.04, "support_reach": 0.08, "support_step": 0.01,
    "lift_margin_buffer": 0.003, "settle_speed": 0.05, "swing_band": 0.02, "edge_ring": 0.01,
    "edge_tolerance": 0.002, "sway_speed": 0.125, "sway_margin": 0.003,
    "crawl_half_stride": 0.06, "crawl_turning": 0.3, "gap_room": 0.04, "escape_reach": 0.06,
    "escape_step": 0.004,
}


def test_defaults_reproduce_the_former_constants_exactly():
    params = GaitParams().for_robot(ROBOT)
    # posing's speed came after the constants became fields; the crawl's sway went from
    # 0.1 to 0.125 m/s when the default servo speed fell to 90% of a DS3218's rated speed
    assert set(FORMER_CONSTANTS) == set(RELATIVE) - {"pose_speed"}
    for name, value in FORMER_CONSTANTS.items():
        assert getattr(params, name) == value, name
    assert GaitParams.crawl().for_robot(ROBOT).min_margin == 0.005


def test_lengths_scale_with_the_leg():
    big = ROBOT.replace(coxa=2 * ROBOT.coxa, femur=2 * ROBOT.femur, tibia=2 * ROBOT.tibia)
    small, large = GaitParams().for_robot(ROBOT), GaitParams().for_robot(big)
    for name in RELATIVE:
        assert getattr(large, name) == pytest.approx(2 * getattr(small, name)), name
    assert large.lookahead == small.lookahead and large.rise_fraction == small.rise_fraction
    # a length given in metres is kept
    assert GaitParams(lift_height=0.05).for_robot(big).lift_height == 0.05


@pytest.mark.parametrize(("changes", "message"), [
    ({"lift_height": True}, "lift_height must be a real number, not a bool"),
    ({"min_margin": -0.001}, "min_margin must be a non-negative finite number, got -0.001"),
    ({"lookahead": math.nan}, "lookahead must be a non-negative finite number, got nan"),
    ({"rise_fraction": 0.5}, r"rise_fraction must be a finite number in \(0, 0.5\)"),
    ({"chord_count": 8}, "chord_count must be odd"),
    ({"swing_samples": 3.0}, "swing_samples must be an integer, got 3.0"),
    ({"attitude": "tilted"}, "attitude must be one of"),
    ({"fractions": {"nope": 1.0}}, "fractions must map scaled field names"),
    ({"fractions": {"min_margin": 0.0}}, r"fractions\['min_margin'\] must be a positive"),
    ({"max_acceleration": 0.0}, "max_acceleration must be a positive finite number, got 0.0"),
])
def test_params_refuse_bad_values_naming_them(changes, message):
    with pytest.raises(ValueError, match=message):
        GaitParams(**changes)


def test_params_are_frozen_hashable_and_pickle():
    params = GaitParams.crawl(lift_height=0.04)
    with pytest.raises(AttributeError):
        params.lift_height = 0.05
    again = pickle.loads(pickle.dumps(params))
    assert again == params and hash(again) == hash(params)
    assert params.replace(lookahead=0.5).lookahead == 0.5


def test_planner_options_override_params_and_the_crawl_preset_is_chosen():
    crawl_robot = ROBOT.for_disabled_legs((0,))
    assert Planner(crawl_robot, DT, disabled_legs=(0,)).params.min_margin == 0.005
    explicit = Planner(crawl_robot, DT, disabled_legs=(0,), min_margin=0.008)
    assert explicit.params.min_margin == 0.008
    given_params = Planner(ROBOT, DT, params=GaitParams(lift_height=0.04), lift_height=0.035)
    assert given_params.lift_height == 0.035 and given_params.min_margin == 0.01
    with pytest.raises(TypeError, match="params must be a GaitParams, got dict"):
        Planner(ROBOT, DT, params={"lift_height": 0.04})


def test_crawl_defaults_reproduce_the_tuned_crawl():
    robot = ROBOT.for_disabled_legs((0,))
    commands = np.tile([0.1, 0.0, 0.0], (150, 1))
    by_default = simulate(robot, commands, disabled_legs=(0,))
    tuned = simulate(robot, commands, disabled_legs=(0,), min_margin=0.005)
    np.testing.assert_array_equal(by_default.body, tuned.body)
    np.testing.assert_array_equal(by_default.angles, tuned.angles)


@pytest.mark.parametrize("dt", [True, 0, -0.01, math.inf, math.nan, "0.01"])
def test_dt_is_checked(dt):
    with pytest.raises(ValueError, match="dt must be"):
        Planner(ROBOT, dt)


def test_options_are_read_only_after_construction():
    planner = Planner(ROBOT, DT)
    for name in ("dt", "robot", "params", "terrain", "disabled_legs", "min_margin"):
        with pytest.raises(AttributeError):
            setattr(planner, name, getattr(planner, name))


def test_states_compare_by_identity():
    planner = Planner(ROBOT, DT)
    a, b = planner.state, planner.state
    assert a == a and a != b  # no ambiguous array truth value
    traj = simulate(ROBOT, np.zeros((2, 3)))
    assert traj == traj


def test_start_pose_at_the_standing_pose_changes_nothing():
    commands = np.tile([0.12, 0.03, 0.2], (120, 1))
    default = simulate(ROBOT, commands)
    placed = simulate(ROBOT, commands, start_pose=(0, 0, ROBOT.stand_height, 0, 0, 0))
    for field in ("body", "feet", "angles", "contact", "phase"):
        np.testing.assert_array_equal(getattr(default, field), getattr(placed, field))


def test_start_pose_anywhere_walks_the_same_walk_moved():
    commands = np.tile([0.12, 0.03, 0.2], (150, 1))
    default = simulate(ROBOT, commands)
    x, y, yaw = 0.4, -0.25, 2.0
    moved = simulate(ROBOT, commands, start_pose=(x, y, ROBOT.stand_height, 0, 0, yaw))
    c, s = math.cos(yaw), math.sin(yaw)
    expect = default.feet.copy()
    expect[..., 0] = x + c * default.feet[..., 0] - s * default.feet[..., 1]
    expect[..., 1] = y + s * default.feet[..., 0] + c * default.feet[..., 1]
    np.testing.assert_allclose(moved.feet, expect, atol=1e-9)
    np.testing.assert_allclose(moved.body[:, 5], default.body[:, 5] + yaw, atol=1e-12)
    np.testing.assert_array_equal(moved.contact, default.contact)


@pytest.mark.parametrize("offset", [(-0.02, 0.0, 0.0), (0.015, 0.05, -0.04)])
def test_start_pose_off_the_standing_pose_settles_within_the_limits(offset):
    dz, roll, pitch = offset
    start = (0.1, 0.2, ROBOT.stand_height + dz, roll, pitch, 0.5)
    traj = simulate(ROBOT, np.tile([0.05, 0.0, 0.0], (200, 1)), start_pose=start)
    check_trajectory(ROBOT, traj)
    np.testing.assert_allclose(traj.body[-1, 2:5], [ROBOT.stand_height, 0.0, 0.0], atol=1e-9)
    assert np.hypot(*(traj.body[-1, :2] - start[:2])) > 0.05  # and then it walked


def test_start_feet_out_of_reach_is_refused():
    feet = Planner(ROBOT, DT).state.feet
    feet[2, 0] += 0.5
    with pytest.raises(ValueError, match="foot of leg 2 .* outside its workspace"):
        Planner(ROBOT, DT, start_pose=(0, 0, ROBOT.stand_height, 0, 0, 0), start_feet=feet)
    with pytest.raises(ValueError, match="start_pose must be 6 finite numbers"):
        Planner(ROBOT, DT, start_pose=(0, 0, math.nan, 0, 0, 0))


def test_stand_up_and_sit_down_report_phase_and_twist():
    up = stand_up(ROBOT, sit_down(ROBOT).angles[-1])
    air = ~up.contact
    assert ((up.phase > 0) & (up.phase < 1))[air].all() and (up.phase[~air] == 0).all()
    np.testing.assert_array_equal(up.velocity, 0.0)  # the body only rises: no twist
    down = sit_down(ROBOT)
    assert (down.phase[~down.contact] > 0).all()
    moving = np.flatnonzero(np.diff(down.phase[:, 0]) != 0)
    assert (np.diff(down.phase[:, 0])[moving[:-1]] > 0).any()


def test_posture_machine_sits_and_stands_where_the_robot_is_without_jumps():
    machine = PostureMachine(Planner(ROBOT, DT))
    rows = [machine.tick(np.array([0.12, 0.0, 0.4]), 0.0) for _ in range(120)]
    assert machine.sit()
    postures = []
    for _ in range(700):
        rows.append(machine.tick(np.zeros(3), 0.0))
        postures.append(machine.posture)
    assert machine.posture is Posture.SITTING and rows[-1].body[2] == 0.0
    machine.stand()
    for _ in range(400):
        rows.append(machine.tick(np.zeros(3), 0.0))
    assert machine.posture is Posture.STANDING
    for _ in range(100):
        rows.append(machine.tick(np.array([0.1, 0.0, 0.0]), 0.0))
    body = np.array([r.body for r in rows])
    angles = np.array([r.angles for r in rows])
    assert np.abs(np.diff(angles, axis=0)).max() <= ROBOT.servo_speed * DT + 1e-9
    assert np.abs(np.diff(body[:, :2], axis=0)).max() < 0.01  # never jumps
    assert Posture.SITTING_DOWN in postures
    start = machine.planner.state  # the new planner started where the robot stood up
    assert np.hypot(*(start.body[:2] - body[120, :2])) > 0.05
    with pytest.raises(TypeError, match="planner must be a pentapod_kin.gait.Planner"):
        PostureMachine(object())


def test_posture_machine_refuses_to_sit_with_disabled_legs():
    machine = PostureMachine(Planner(ROBOT.for_disabled_legs((1,)), DT, disabled_legs=(1,)))
    assert not machine.can_sit and not machine.sit() and machine.sit_refusals == 1


def test_convex_hull():
    rng = np.random.default_rng(3)
    points = rng.normal(size=(40, 2))
    hull = convex_hull(points)
    # every point inside (or on) every edge, counter-clockwise
    edges = np.roll(hull, -1, axis=0) - hull
    cross = edges[:, None, 0] * (points[None, :, 1] - hull[:, None, 1]) - edges[:, None, 1] * (
        points[None, :, 0] - hull[:, None, 0])
    assert (cross >= -1e-12).all()
    with pytest.raises(ValueError, match=r"points must have shape \(K, 2\)"):
        convex_hull(np.zeros((3, 4)))


# --------------------------------------------------------------- kernels vs references

@settings(max_examples=60, deadline=None)
@given(u0=st.floats(0.0, 0.95), du=st.floats(0.0, 1.0), seed=st.integers(0, 10_000))
def test_swing_point_matches_reference(u0, du, seed):
    rng = np.random.default_rng(seed)
    x, y, z, tx, ty, tz = rng.uniform(-0.1, 0.1, 6)
    z0, lift, rise = rng.uniform(-0.1, 0.0), rng.uniform(0.0, 0.05), rng.uniform(0.05, 0.45)
    u1 = u0 + du * (1.0 - u0)
    got = swing_point(u0, u1, x, y, z, tx, ty, tz, z0, lift, rise)
    want = reference.swing_point(u0, u1, (x, y, z), (tx, ty, tz), z0, lift, rise)
    # the kernel's Horner form and the reference's powers round differently, and the
    # remaining-distance fraction divides by (1 - progress): 1e-10 m (0.1 nm) slack
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)


@pytest.mark.parametrize("seed", range(4))
def test_swing_time_matches_reference(seed):
    rng = np.random.default_rng(seed)
    for leg in range(ROBOT.n_legs):
        foot = ROBOT.neutral_feet[leg] + rng.uniform(-0.03, 0.03, 3) * [1, 1, 0]
        target = ROBOT.neutral_feet[leg] + rng.uniform(-0.05, 0.05, 3) * [1, 1, 0]
        got = swing_time(ROBOT._params, leg, foot, target, 0.03, ROBOT.servo_speed, 0.1, 36,
                         0.15)
        want = reference.swing_time(ROBOT, leg, foot, target, 0.03, ROBOT.servo_speed, 0.1,
                                    36, 0.15)
        assert got == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_body_kernel_matches_reference(seed):
    # a mid-walk state: every foot down or one up, a random twist
    rng = np.random.default_rng(seed)
    traj = simulate(ROBOT, np.tile([0.1, 0.05, 0.2], (40 + 7 * seed, 1)))
    pose, feet, contact = traj.body[-1].copy(), traj.feet[-1].copy(), traj.contact[-1].copy()
    angles = traj.angles[-1].copy()
    # odd seeds ask far more than the servos allow: the bisection decides
    twist = rng.uniform([-0.3, -0.3, -1.0], [0.3, 0.3, 1.0]) * (1 + 29 * (seed % 2))
    target = frames.world_to_body(pose, feet)
    n = ROBOT.n_legs
    none = np.zeros(n, dtype=bool)
    max_step = ROBOT.servo_speed * DT
    new_pose, new_angles, velocity = np.empty(6), np.empty((n, 3)), np.empty(3)
    # mid-swing phases: no swing foot is held over a point in the world
    phase = np.full(n, 0.5)
    # not posed: zero offset and step; the kernel wants writable parameters
    scale = body_kernel(ROBOT._params.copy(), pose, twist, np.zeros(3), np.zeros(6),
                        np.zeros(6), DT, feet, contact, angles, max_step, 0.01, 0.013, 0.03,
                        target, target.copy(), none, phase, 0.15, feet.copy(),
                        np.ones(n, dtype=bool), np.zeros(3), 0.0, 12, new_pose, new_angles,
                        velocity, *body_scratch(n))
    want = reference.body_scale(ROBOT, pose, twist, DT, feet, contact, angles, max_step, 0.01,
                                0.03, 12)
    assert scale == want
    assert np.array_equal(velocity, scale * twist)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.integers(-3000, 3000).map(lambda i: i * 1e-4), min_size=6, max_size=6),
       st.floats(0.001, 0.05))
def test_acceleration_scale_matches_reference(values, limit):
    twist, velocity = np.array(values[:3]), np.array(values[3:])
    got = acceleration_scale(twist, velocity, limit, 10 * limit)
    want = reference.acceleration_scale(twist, velocity, limit, 10 * limit)
    assert got == pytest.approx(want, abs=1e-4)  # the reference samples s every 5e-5
    # it never asks more than the twist, nor a negative one
    assert 0.0 <= got <= 1.0


def test_max_acceleration_spreads_a_start_and_is_off_by_default():
    """From a stand the body reaches 0.1 m/s in 0.05 s at 2 m/s^2, not in one tick."""
    command = np.tile([0.1, 0.0, 0.0], (60, 1))
    free = simulate(ROBOT, command)
    limited = simulate(ROBOT, command, params=GaitParams(max_acceleration=2.0))
    speed = np.hypot(*np.diff(limited.body[:, :2], axis=0).T) / DT
    assert np.diff(speed).max() <= 2.0 * DT + 1e-9
    assert speed[0] == pytest.approx(0.02) and speed[4] == pytest.approx(0.1)
    assert np.hypot(*np.diff(free.body[:2, :2], axis=0).T)[0] / DT == pytest.approx(0.1)
    # the default is no limit: the planner as it always was
    unset = simulate(ROBOT, command, params=GaitParams(max_acceleration=None))
    np.testing.assert_array_equal(unset.body, free.body)


def test_a_measured_tilt_places_the_feet_that_touch_down():
    """Level as planned, the tilt changes nothing; tilted, each landing foot is eased to
    the height the measured attitude puts it at (``gait.tilt``)."""
    plain, level, tilted = (Planner(ROBOT, DT) for _ in range(3))
    roll = 0.05
    landed, stance = None, True
    for tick in range(150):
        a = plain.step((0.1, 0.0, 0.0))
        b = level.step((0.1, 0.0, 0.0), tilt=(0.0, 0.0))
        before = tilted.state
        c = tilted.step((0.1, 0.0, 0.0), tilt=(roll, 0.0))
        assert (a.feet == b.feet).all() and (a.angles == b.angles).all()
        down = np.flatnonzero(c.contact & ~before.contact)
        if landed is None and down.size:
            leg = int(down[0])
            # the foot's place from the planned (level) body, seen from the tilted one
            arm = frames.pose_to_body(c.body, c.feet[leg])
            tilted_body = c.body.copy()
            tilted_body[3] = roll
            want = frames.pose_to_world(tilted_body, arm)[2]
            landed, start, z = leg, tick, c.feet[leg, 2]
        elif landed is not None and stance:
            stance = bool(c.contact[landed])  # until it lifts again
            if stance:
                step = tilted.params.settle_speed * DT
                assert abs(c.feet[landed, 2] - z) <= step + 1e-12  # eased, no jump
                z = c.feet[landed, 2]
                ticks = tick - start
    assert landed is not None and ticks > 10
    assert z == pytest.approx(want, abs=1e-9) and abs(want) > 1e-3
    for bad, message in (((0.1,), "2 finite numbers"), ((2.0, 0.0), "below pi/2"),
                         ("ab", "real numbers")):
        with pytest.raises(ValueError, match=f"tilt must .*{message}"):
            plain.step((0.1, 0.0, 0.0), tilt=bad)
