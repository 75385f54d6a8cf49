"""``pentapod-kin schedule``: the servo pulses and two-timer schedule of one pose."""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..robot import JOINT_NAMES, Robot
from ._common import CliError, add_subcommand, finite_float, float_in

__all__ = ["add_parser", "cmd_schedule"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``schedule`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "schedule", cmd_schedule,
                       "print the two-timer servo schedule of one pose")
    p.add_argument("angles", nargs="*", type=finite_float, metavar="ANGLE",
                   help="theta, phi, alpha of every leg, leg-major, degrees")
    p.add_argument("--pose", choices=["neutral"], help="use a named pose instead of angles")
    p.add_argument("--tick-us", type=float_in(0.0, low_open=True), default=0.5,
                   help="timer tick, us")
    p.add_argument("--min-gap-us", type=float_in(0.0), default=0.0,
                   help="shortest gap between timer-2 interrupts, us")
    return p


def cmd_schedule(args: argparse.Namespace, robot: Robot) -> None:
    """Print the servo pulses and two-timer schedule of one pose."""
    from ..kinematics import inverse
    from ..servo import ServoMap, timer_tick_us, two_timer_schedule

    if (args.pose is None) == (not args.angles):
        raise CliError("give either the joint angles (degrees) or --pose neutral")
    if args.pose == "neutral":
        angles, ok = inverse(robot, robot.neutral_feet)
        if not ok.all():
            raise CliError("the robot's neutral feet are not reachable")
    else:
        expected = 3 * robot.n_legs
        if len(args.angles) != expected:
            raise CliError(f"expected {expected} joint angles (theta, phi, alpha per leg, "
                           f"leg-major, degrees), got {len(args.angles)}")
        angles = np.radians(np.reshape(args.angles, (robot.n_legs, 3)))
    servos = ServoMap(robot)
    try:
        pulses = servos.channel_pulses_us(angles)
        schedule = two_timer_schedule(pulses, tick_us=args.tick_us, min_gap_us=args.min_gap_us)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print("channel  leg  joint   angle (deg)  pulse (us)  falls at (us)")
    for ch in range(servos.n_channels):
        leg, joint = divmod(ch, 3)
        degrees = math.degrees(angles[leg, joint])
        print(f"{ch:7d}  {leg:3d}  {JOINT_NAMES[joint]:5s}  {degrees:11.2f}"
              f"  {pulses[ch]:10.2f}  {schedule.fall_us[ch]:13.1f}")
    print(f"\ntimer 1: every {schedule.frame_us / 1000:g} ms, all pins high")
    print("event  time (us)  timer-2 period (us)  channels lowered")
    for k, (t, period, pins) in enumerate(
        zip(schedule.times_us, schedule.periods_us, schedule.pins, strict=True)
    ):
        print(f"{k:5d}  {t:9.1f}  {period:19.1f}  {', '.join(map(str, pins))}")
    print(f"idle to frame end: {schedule.idle_us:.1f} us; worst timing error "
          f"{schedule.max_error_us:.2f} us; tick {schedule.tick_us:g} us "
          f"(16 MHz / 8 = {timer_tick_us():g} us)")
