"""Control-cycle benchmark: what one tick of the control loop costs, and the servo
update rate that bounds.

One tick for the default robot = ``pentapod_kin.inverse`` (one pose, ``out=``
reused) + ``ServoMap.channel_pulses_us`` + ``two_timer_schedule``. The servo
frame is 20 ms; the target is under 250 us per tick, i.e. at least 80 ticks
inside one frame (the report's section 3.4: small, frequent setpoint updates).
With the gait planner (``pentapod_kin.gait``) the tick is ``Planner.step``
(which solves the joint angles itself) + the same servo steps.

The baseline in the same run is the seed's way: a plain-Python loop over the
legs with the ``math`` module, the pulse formula per joint and ``sorted`` for
the schedule. Compare ratios, not absolute times, across machines.

``test_tick_parts`` times the planner's tick at dt = 0.01 (6,000 ticks in
60 s: 170 us a tick) standing, at a constant 0.15 m/s and under a phone
joystick's changing command (:func:`conftest.command_at`): ``planner.step``,
``channel_pulses_us`` and ``two_timer_schedule`` each (mean over 1,000 ticks,
best of 3 runs), the whole tick, and the tick as a multiple of the plain-Python
per-leg IK of one pose (``pentapod_kin.baselines.PythonKinematics.solve_pose``,
best of 5 rounds), all in the same run; then the same tick on the kernel path,
``planner.step`` + ``ServoFrame.update`` (pulses and events in one compiled call,
the same numbers).

Run from the repository root::

    python -m pytest bench/bench_control_cycle.py -p no:cacheprovider -s
"""

import math
import time
from itertools import groupby

import numpy as np
import pytest
from conftest import COMMAND_KINDS, command_at

import pentapod_kin as pk
from pentapod_kin.baselines import PythonKinematics
from pentapod_kin.benchmark import best_time
from pentapod_kin.servo import (
    ServoFrame,
    ServoMap,
    slew_limit,
    slew_max_step,
    two_timer_schedule,
)

try:
    from pentapod_kin.gait import Planner
except ImportError:  # the gait module is optional for this benchmark
    Planner = None

FRAME_US = 20000.0
TARGET_US = 250.0
N_POSES = 64
#: Walking command for the planner tick: 0.1 m/s forward, 0.2 rad/s turning.
COMMAND = (0.1, 0.0, 0.2)
#: Planner period: one servo frame.
PLANNER_DT = 0.02

ROBOT = pk.Robot()
SERVOS = ServoMap(ROBOT)

#: Median per-tick time of each variant measured in this run, microseconds.
_MEDIANS_US = {}


def walking_poses(robot, n=N_POSES):
    """Feet of a walking-like motion, body frame: the body sways on a 20 mm
    circle and one leg at a time is lifted 25 mm."""
    k = np.arange(n)
    sway = 0.02 * np.stack([np.cos(2 * np.pi * k / n), np.sin(2 * np.pi * k / n)], axis=1)
    feet = np.repeat(robot.neutral_feet[None], n, axis=0)
    feet[:, :, :2] -= sway[:, None, :]
    feet[k, (k * robot.n_legs) // n, 2] += 0.025
    _, ok = pk.inverse(robot, feet)
    assert ok.all()
    return np.ascontiguousarray(feet)


class ControlCycle:
    """One tick of the control loop: feet -> angles -> channel pulses -> schedule."""

    def __init__(self, robot, servos, poses):
        self.robot, self.servos, self.poses = robot, servos, poses
        self.out = (np.empty((robot.n_legs, 3)), np.empty(robot.n_legs, dtype=bool))
        self.k = 0

    def angles(self):
        feet = self.poses[self.k % len(self.poses)]
        self.k += 1
        return pk.inverse(self.robot, feet, out=self.out)[0]

    def __call__(self):
        return two_timer_schedule(self.servos.channel_pulses_us(self.angles()))


class PlannerCycle(ControlCycle):
    """The tick with the gait planner in front: its step gives the joint angles."""

    def __init__(self, robot, servos, command, dt):
        super().__init__(robot, servos, None)
        self.planner = Planner(robot, dt)
        self.command = command

    def angles(self):
        return self.planner.step(self.command).angles


def python_cycle(robot, pulse_gain, pulse_bias, feet):
    """The baseline: the seed's per-leg loop, the pulse formula and ``sorted``."""
    pulses = []
    for leg in range(robot.n_legs):
        hx, hy, hz = robot.hip_positions[leg].tolist()
        gamma = float(robot.mount_angles[leg])
        px, py, pz = feet[leg].tolist()
        x = (px - hx) * math.cos(gamma) + (py - hy) * math.sin(gamma)
        y = -(px - hx) * math.sin(gamma) + (py - hy) * math.cos(gamma)
        a, b, c = robot.coxa, robot.femur, robot.tibia
        theta = math.atan2(x, y)
        e_x = math.hypot(x, y) - a
        e_y = hz - pz
        d2 = e_x * e_x + e_y * e_y
        alpha = math.acos((b * b + c * c - d2) / (2 * b * c))
        phi = 1.5 * math.pi - math.acos((b * b + d2 - c * c) / (2 * b * math.sqrt(d2)))
        phi -= math.atan2(e_x, e_y)
        for joint, q in enumerate((theta, phi, alpha)):
            lo, hi = robot.joint_limits[leg, joint].tolist()
            if not lo <= q <= hi:
                raise ValueError(f"leg {leg} joint {joint} out of limits")
            pulses.append(pulse_gain[leg][joint] * q + pulse_bias[leg][joint])
    ticks = sorted((round(p / 0.5), channel) for channel, p in enumerate(pulses))
    events = [(t, [ch for _, ch in group]) for t, group in groupby(ticks, key=lambda e: e[0])]
    times = [t * 0.5 for t, _ in events]
    periods = [times[0]] + [t1 - t0 for t0, t1 in zip(times, times[1:], strict=False)]
    return times, [pins for _, pins in events], periods


def _record(benchmark, name, capsys):
    if benchmark.stats is None:  # --benchmark-disable
        return
    median_us = benchmark.stats.stats.median * 1e6
    _MEDIANS_US[name] = median_us
    benchmark.extra_info["median_us"] = median_us
    line = f"{name}: {median_us:.1f} us per cycle (median)"
    if name.startswith("control cycle"):
        line += (
            f"; servo update-rate ceiling {1e6 / median_us:,.0f} Hz, "
            f"{FRAME_US / median_us:.0f} cycles per 20 ms frame "
            f"(target < {TARGET_US:.0f} us, >= {FRAME_US / TARGET_US:.0f} cycles)"
        )
    baseline = _MEDIANS_US.get("plain-Python cycle")
    if baseline is not None and name.startswith("control cycle"):
        line += f"; {median_us / baseline:.2f}x the plain-Python cycle's time"
    cycle = _MEDIANS_US.get("control cycle (inverse + pulses + schedule)")
    if cycle is not None and name.startswith("part"):
        line += f"; {median_us / cycle:.0%} of the control cycle"
    with capsys.disabled():
        print(f"\n{line}")


def test_plain_python_cycle(benchmark, capsys):
    poses = walking_poses(ROBOT)
    scale = (SERVOS.at_180_us - SERVOS.at_0_us) / math.pi  # us per rad of servo angle
    gain = (SERVOS.directions * scale).tolist()
    bias = (SERVOS.at_0_us + scale * SERVOS.offsets + SERVOS.trim_us).tolist()
    state = {"k": 0}

    def tick():
        state["k"] += 1
        return python_cycle(ROBOT, gain, bias, poses[state["k"] % len(poses)])

    times, pins, periods = benchmark(tick)
    reference = two_timer_schedule(SERVOS.channel_pulses_us(pk.inverse(ROBOT, poses[0])[0]))
    again = python_cycle(ROBOT, gain, bias, poses[0])
    assert again[0] == reference.times_us.tolist()
    assert [tuple(p) for p in again[1]] == list(reference.pins)
    _record(benchmark, "plain-Python cycle", capsys)
    assert len(times) == len(pins) == len(periods)


def test_control_cycle(benchmark, capsys):
    cycle = ControlCycle(ROBOT, SERVOS, walking_poses(ROBOT))
    schedule = benchmark(cycle)
    assert sorted(c for event in schedule.pins for c in event) == list(range(15))
    _record(benchmark, "control cycle (inverse + pulses + schedule)", capsys)


@pytest.mark.skipif(Planner is None, reason="pentapod_kin.gait is not available")
def test_control_cycle_with_planner(benchmark, capsys):
    cycle = PlannerCycle(ROBOT, SERVOS, COMMAND, PLANNER_DT)
    for _ in range(50):  # walk into a steady gait first
        cycle()
    schedule = benchmark(cycle)
    assert schedule.n_events >= 1
    _record(benchmark, "control cycle with planner (step + pulses + schedule)", capsys)


@pytest.mark.parametrize("part", ["inverse", "channel_pulses_us", "two_timer_schedule",
                                  "two_timer_schedule min_gap 5 us", "slew_limit"])
def test_cycle_parts(benchmark, capsys, part):
    cycle = ControlCycle(ROBOT, SERVOS, walking_poses(ROBOT))
    angles = cycle.angles()
    pulses = SERVOS.channel_pulses_us(angles)
    step = slew_max_step(SERVOS, 0.001).us
    calls = {
        "inverse": cycle.angles,
        "channel_pulses_us": lambda: SERVOS.channel_pulses_us(angles),
        "two_timer_schedule": lambda: two_timer_schedule(pulses),
        "two_timer_schedule min_gap 5 us": lambda: two_timer_schedule(pulses, min_gap_us=5.0),
        "slew_limit": lambda: slew_limit(pulses, pulses[::-1], step),
    }
    benchmark(calls[part])
    _record(benchmark, f"part {part}", capsys)


@pytest.mark.skipif(Planner is None, reason="pentapod_kin.gait is not available")
def test_planner_step_alone(benchmark, capsys):
    planner = Planner(ROBOT, PLANNER_DT)
    for _ in range(50):
        planner.step(COMMAND)
    benchmark(planner.step, COMMAND)
    _record(benchmark, "part planner.step", capsys)


#: Ticks of each timed run of ``test_tick_parts``, and its planner period.
PART_TICKS = 1000
PART_DT = 0.01


def _tick_parts(planner, frame, kind, first):
    """Mean seconds of step, pulses, schedule and ``frame.update`` over :data:`PART_TICKS` ticks."""
    spent = [0.0, 0.0, 0.0, 0.0]
    clock = time.perf_counter
    for i in range(first, first + PART_TICKS):
        command = command_at(kind, i)
        t0 = clock()
        angles = planner.step(command).angles
        t1 = clock()
        pulses = SERVOS.channel_pulses_us(angles)
        t2 = clock()
        two_timer_schedule(pulses)
        t3 = clock()
        frame.update(angles)
        t4 = clock()
        spent[0] += t1 - t0
        spent[1] += t2 - t1
        spent[2] += t3 - t2
        spent[3] += t4 - t3
    return [s / PART_TICKS for s in spent]


@pytest.mark.skipif(Planner is None, reason="pentapod_kin.gait is not available")
@pytest.mark.parametrize("kind", COMMAND_KINDS)
def test_tick_parts(capsys, kind):
    python_ik = PythonKinematics(ROBOT)
    pose = ROBOT.neutral_feet.tolist()
    ik_s = best_time(lambda: python_ik.solve_pose(pose), 0.05, rounds=5)
    planner = Planner(ROBOT, PART_DT)
    for i in range(200):  # into a steady gait
        planner.step(command_at(kind, i))
    frame = ServoFrame(SERVOS)
    runs = [_tick_parts(planner, frame, kind, 200 + r * PART_TICKS) for r in range(3)]
    step, pulses, schedule, update = (min(r[k] for r in runs) for k in range(4))
    tick = min(sum(r[:3]) for r in runs)
    fused = min(r[0] + r[3] for r in runs)
    with capsys.disabled():
        print(f"\ntick, {kind}: planner.step {step * 1e6:.1f} us, channel_pulses_us "
              f"{pulses * 1e6:.1f} us, two_timer_schedule {schedule * 1e6:.1f} us; tick "
              f"{tick * 1e6:.1f} us = {tick / ik_s:.1f}x the plain-Python per-leg IK of one pose "
              f"({ik_s * 1e6:.2f} us); 6,000 ticks {6000 * tick:.2f} s")
        print(f"tick, {kind}, kernel path: planner.step + ServoFrame.update "
              f"{update * 1e6:.1f} us; tick {fused * 1e6:.1f} us = {fused / ik_s:.1f}x")
