"""The remote controller: commands from the link to the planner, stop, sit and stand."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.gait import Planner
from pentapod_kin.remote import Command, Controller, Decoder, Mode, Posture, encode

ROBOT = pk.Robot()
#: Control period of the controller tests, seconds.
DT = 0.02
#: Slack on joint angles (rad), the servo speed per tick and times (s): rounding only.
ANGLE_TOL = 1e-9
#: Slack on positions, metres: rounding only.
POSITION_TOL = 1e-9
#: Longest a sit-down or stand-up may take, ticks.
MAX_SEQUENCE_TICKS = 2000


# ------------------------------------------------------------------ controller


class RecordingPlanner(Planner):
    """The gait planner, recording what each step got (None: no fresh command)."""

    def __init__(self, robot=ROBOT, dt=DT, **options):
        super().__init__(robot, dt, **options)
        self.steps = []

    def step(self, command, contacts=None):
        self.steps.append(None if command is None else np.array(command))
        return super().step(command, contacts)


def walk(seq, v):
    return Command(Mode.WALK, seq, *v)


def test_controller_clips_to_the_robot():
    planner = RecordingPlanner()
    controller = Controller(planner, max_speed=0.2, max_turn_rate=1.0)
    controller.submit(walk(0, (0.3, 0.4, -1.5)))
    controller.tick()
    np.testing.assert_allclose(planner.steps[-1], [0.12, 0.16, -1.0], rtol=0, atol=1e-15)
    controller.submit(walk(1, (0.05, 0.0, 0.5)))
    controller.tick()
    np.testing.assert_array_equal(planner.steps[-1], [0.05, 0.0, 0.5])


def test_no_fresh_command_goes_to_the_planner_watchdog():
    planner = RecordingPlanner(command_timeout=0.25)
    controller = Controller(planner)
    assert controller.command_timeout == 0.25
    controller.submit(walk(0, (0.1, 0.0, 0.0)))
    states = [controller.tick() for _ in range(40)]
    assert planner.steps[0][0] == 0.1 and planner.steps[1:] == [None] * 39
    # the fresh tick plus 12 ticks (0.24 s) of going on, then the body stops
    moving = [bool(s.velocity.any()) for s in states]
    assert moving == [True] * 13 + [False] * 27
    assert controller.timed_out
    assert states[-1].contact.all()
    controller.submit(walk(1, (0.1, 0.0, 0.0)))
    controller.tick()
    assert planner.steps[-1][0] == 0.1 and not controller.timed_out


def test_stop_latches_until_stand():
    planner = RecordingPlanner()
    controller = Controller(planner)
    sequence = [walk(0, (0.1, 0, 0)), Command(Mode.STOP, 1, 0, 0, 0), walk(2, (0.1, 0, 0)),
                Command(Mode.STAND, 3, 0, 0, 0), walk(4, (0.1, 0, 0))]
    for command in sequence:
        controller.submit(command)
        controller.tick()
    assert [s[0] for s in planner.steps] == [0.1, 0, 0, 0, 0.1]
    controller.submit(Command(Mode.STOP, 5, 0, 0, 0))
    controller.tick()
    assert controller.latched and controller.mode == Mode.STOP
    assert controller.ignored_walks == 0 and controller.posture == Posture.STANDING


@pytest.mark.parametrize("name", ["max_speed", "max_turn_rate"])
def test_controller_options_are_checked(name):
    with pytest.raises(ValueError, match=f"{name} must be a positive finite number, got -1"):
        Controller(Planner(ROBOT, DT), **{name: -1})


@pytest.mark.parametrize("name", ["max_speed", "max_turn_rate"])
def test_controller_refuses_a_bool_limit(name):
    with pytest.raises(ValueError, match=f"^{name} must be a real number, not a bool, got True$"):
        Controller(Planner(ROBOT, DT), **{name: True})


def test_controller_drives_the_real_planner():
    controller = Controller(Planner(ROBOT, DT))
    decoder = Decoder()
    for k in range(50):  # 1 s of forward commands at 50 Hz
        for command in decoder.feed(encode(k, (0.08, 0.0, 0.0)), now=DT * k):
            controller.submit(command)
        state = controller.tick()
    assert state.body[0] > 0.02
    for _ in range(50):  # the phone goes quiet: stopped after the timeout
        state = controller.tick()
    x = state.body[0]
    for _ in range(10):
        state = controller.tick()
    assert state.body[0] == x and not state.velocity.any()


# ------------------------------------------------------------------ sit and stand


class Cycle:
    """Drives a controller and keeps every state it returned."""

    def __init__(self, controller):
        self.controller = controller
        self.seq = 0
        self.states = [controller.state]

    def send(self, mode, velocity=(0.0, 0.0, 0.0)):
        self.controller.submit(Command(Mode(mode), self.seq, *velocity))
        self.seq += 1
        return self.tick()

    def tick(self):
        self.states.append(self.controller.tick())
        return self.states[-1]

    def until(self, posture, walk_every=None):
        """Tick until ``posture``, sending a walk frame every ``walk_every`` ticks."""
        for k in range(1, MAX_SEQUENCE_TICKS):
            if self.controller.posture == posture:
                return k
            if walk_every and k % walk_every == 0:
                self.send(Mode.WALK, (0.1, 0.0, 0.0))
            else:
                self.tick()
        raise AssertionError(f"no {posture.name} after {MAX_SEQUENCE_TICKS} ticks")


def assert_servos_can_follow(states, robot=ROBOT, dt=DT):
    """Every state inside the joint limits, no joint faster than servo_speed."""
    angles = np.array([s.angles for s in states])
    limits = robot.joint_limits
    assert (angles >= limits[..., 0] - ANGLE_TOL).all()
    assert (angles <= limits[..., 1] + ANGLE_TOL).all()
    assert np.abs(np.diff(angles, axis=0)).max() <= robot.servo_speed * dt + ANGLE_TOL
    times = np.diff([s.t for s in states])
    np.testing.assert_allclose(times, dt, rtol=0, atol=ANGLE_TOL)


def assert_feet_follow_the_angles(states, robot=ROBOT):
    """The reported world feet are where the joint angles put them."""
    for s in states:
        x, y, z, _, _, yaw = s.body
        c, n = np.cos(yaw), np.sin(yaw)
        local = pk.forward(robot, s.angles)
        world = np.stack([x + c * local[:, 0] - n * local[:, 1],
                          y + n * local[:, 0] + c * local[:, 1], z + local[:, 2]], axis=1)
        np.testing.assert_allclose(s.feet, world, rtol=0, atol=POSITION_TOL)


@given(st.floats(-0.15, 0.15), st.floats(-0.15, 0.15), st.floats(-0.8, 0.8),
       st.integers(1, 150))
@settings(max_examples=15, deadline=None)
def test_sit_then_stand_then_walk_on(vx, vy, wz, walk_ticks):
    planner = Planner(ROBOT, DT)
    cycle = Cycle(Controller(planner))
    for _ in range(walk_ticks):
        cycle.send(Mode.WALK, (vx, vy, wz))
    stopped_at = len(cycle.states)
    cycle.send(Mode.SIT)
    cycle.until(Posture.SITTING, walk_every=5)  # walk frames while sitting down: ignored
    controller = cycle.controller
    assert controller.ignored_walks > 0 and controller.sit_refusals == 0
    sat = cycle.states[-1]
    assert sat.body[2] == 0.0 and not sat.contact.any()
    np.testing.assert_allclose(sat.body[3:5], 0.0, rtol=0, atol=ANGLE_TOL)
    going_down = cycle.states[stopped_at:]
    # the walk stops on the sit frame; from there the body only goes down
    place = going_down[0].body
    assert not going_down[0].velocity.any()
    for s in going_down:
        np.testing.assert_allclose(s.body[[0, 1, 5]], place[[0, 1, 5]], rtol=0,
                                   atol=POSITION_TOL)
    raised = [s for s in going_down if s.body[2] >= ROBOT.stand_height - POSITION_TOL]
    assert min(s.margin for s in raised) >= planner.min_margin - POSITION_TOL

    for _ in range(10):  # sitting: walk frames and silence change nothing
        cycle.send(Mode.WALK, (0.1, 0.0, 0.0))
        cycle.tick()
    assert controller.posture == Posture.SITTING and cycle.states[-1].body[2] == 0.0
    cycle.send(Mode.STAND)
    cycle.until(Posture.STANDING)
    stood = cycle.states[-1]
    assert stood.body[2] == pytest.approx(ROBOT.stand_height, abs=POSITION_TOL)
    np.testing.assert_allclose(stood.body[[0, 1, 5]], place[[0, 1, 5]], rtol=0,
                               atol=POSITION_TOL)
    assert stood.contact.all() and controller.planner is not planner

    walking_from = len(cycle.states) - 1
    for _ in range(60):
        cycle.send(Mode.WALK, (0.1, 0.0, 0.0))
    walked = cycle.states[walking_from:]
    steps = np.diff([s.body[:2] for s in walked], axis=0)
    assert np.hypot(*steps.T).max() <= 0.1 * DT + POSITION_TOL  # no jump
    heading = np.array([np.cos(place[5]), np.sin(place[5])])
    travel = walked[-1].body[:2] - place[:2]
    assert travel @ heading > 0.05  # forward in the sat heading, not the world's x
    assert_servos_can_follow(cycle.states)
    assert_feet_follow_the_angles(cycle.states)


def test_stand_while_sitting_down_sits_then_stands():
    cycle = Cycle(Controller(Planner(ROBOT, DT)))
    cycle.send(Mode.SIT)
    cycle.tick()
    assert cycle.controller.posture == Posture.SITTING_DOWN
    cycle.send(Mode.STAND)
    cycle.until(Posture.STANDING_UP)
    assert min(s.body[2] for s in cycle.states) == 0.0  # it sat first
    cycle.until(Posture.STANDING)
    assert not cycle.controller.latched
    assert_servos_can_follow(cycle.states)


def test_the_link_dropping_while_sitting_keeps_it_sat():
    cycle = Cycle(Controller(Planner(ROBOT, DT)))
    cycle.send(Mode.SIT)
    cycle.until(Posture.SITTING)
    sat = cycle.states[-1]
    for _ in range(50):
        cycle.tick()
    assert cycle.controller.timed_out and cycle.controller.posture == Posture.SITTING
    np.testing.assert_array_equal(cycle.states[-1].angles, sat.angles)
    assert cycle.states[-1].body[2] == 0.0


@pytest.mark.parametrize("options", [{"disabled_legs": (0,)},
                                     {"terrain": pk.terrain.incline(0.05)}],
                         ids=["disabled leg", "incline"])
def test_sit_only_stops_where_it_cannot_sit(options):
    cycle = Cycle(Controller(Planner(ROBOT, DT, **options)))
    assert not cycle.controller.can_sit
    cycle.send(Mode.WALK, (0.05, 0.0, 0.0))
    cycle.send(Mode.SIT)
    for _ in range(30):
        cycle.tick()
    controller = cycle.controller
    assert controller.sit_refusals == 1 and controller.latched
    assert controller.posture == Posture.STANDING and not cycle.states[-1].velocity.any()
    cycle.send(Mode.WALK, (0.05, 0.0, 0.0))
    assert controller.target.tolist() == [0.0, 0.0, 0.0]
