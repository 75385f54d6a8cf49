"""``pentapod-kin robot``: the geometry, joint limits and servo model of a robot."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from ..robot import JOINT_NAMES, Robot
from ._common import add_subcommand

__all__ = ["add_parser", "cmd_robot"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``robot`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "robot", cmd_robot,
                       "print the geometry, limits and servo model")
    p.add_argument("--json", action="store_true", help="print the Robot.to_dict JSON")
    return p


def _deg(values: np.ndarray) -> str:
    return ", ".join(f"{math.degrees(v):7.2f}" for v in np.ravel(values))


def cmd_robot(args: argparse.Namespace, robot: Robot) -> None:
    """Print the geometry, joint limits and servo model."""
    if args.json:
        print(json.dumps(robot.to_dict(), indent=2))
        return
    mm = 1000.0
    print(f"legs            {robot.n_legs}")
    print(f"body radius     {robot.body_radius * mm:.1f} mm")
    print(f"coxa A          {robot.coxa * mm:.1f} mm")
    print(f"femur B         {robot.femur * mm:.1f} mm")
    print(f"tibia C         {robot.tibia * mm:.1f} mm")
    print(f"mass            {robot.mass:.3g} kg")
    print(f"stand height    {robot.stand_height * mm:.1f} mm")
    from ..servo import get_servo

    servo = get_servo(robot.servo)
    print(f"servo           {servo.name} ({servo.stall_torque:.2f} N m stall, "
          f"rated {servo.s_per_60deg:.3g} s per 60 deg unloaded at {servo.voltage:g} V)")
    print(f"servo speed     {robot.servo_speed:.3f} rad/s "
          f"({math.radians(60) / robot.servo_speed:.3f} s per 60 deg), what the gait plans with")
    print("leg  mount(deg)  hip (mm)                  neutral foot (mm)          "
          "theta lim (deg)   phi lim (deg)     alpha lim (deg)")
    for i in range(robot.n_legs):
        hip = ", ".join(f"{v * mm:6.1f}" for v in robot.hip_positions[i])
        foot = ", ".join(f"{v * mm:6.1f}" for v in robot.neutral_feet[i])
        lims = "  ".join(f"[{_deg(robot.joint_limits[i, j])}]" for j in range(3))
        print(f"{i:3d}  {math.degrees(robot.mount_angles[i]):9.2f}  ({hip})  ({foot})  {lims}")
    from ..servo import ServoMap

    servos = ServoMap(robot)
    low, high = (servos.pulses_us(robot.joint_limits[..., side]) for side in (0, 1))
    print(f"servos (default calibration): {servos.n_channels} channels, leg-major; pulse at 0 / "
          f"180 deg {servos.at_0_us.flat[0]:g} / {servos.at_180_us.flat[0]:g} us; "
          "joint limits map to:")
    for i in range(robot.n_legs):
        spans = "  ".join(f"{JOINT_NAMES[j]} {low[i, j]:6.1f}..{high[i, j]:6.1f} us"
                          for j in range(3))
        print(f"  leg {i}: {spans}")
