"""``pentapod-kin export``: write the robot as a URDF or MJCF model file."""

from __future__ import annotations

import argparse

from ..robot import Robot
from ._common import CliError, add_subcommand

__all__ = ["add_parser", "cmd_export"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``export`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "export", cmd_export,
                       "write the robot as a URDF or MJCF model")
    p.add_argument("--format", required=True, choices=("urdf", "mjcf"),
                   help="urdf (ROS, Pinocchio, URDF viewers) or mjcf (MuJoCo)")
    p.add_argument("--out", required=True, metavar="FILE", help="file to write")
    p.add_argument("--servo", metavar="NAME",
                   help="catalogue servo at every joint (effort limits, mass model)")
    return p


def cmd_export(args: argparse.Namespace, robot: Robot) -> None:
    """Write :func:`pentapod_kin.models.to_urdf` or ``to_mjcf`` of ``robot`` to ``args.out``."""
    from ..models import to_mjcf, to_urdf

    write = to_urdf if args.format == "urdf" else to_mjcf
    try:
        text = write(robot, servo=args.servo)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    try:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise CliError(f"cannot write {args.out}: {exc.strerror}") from None
    print(f"wrote {args.out} ({args.format.upper()}, {robot.n_legs} legs, "
          f"{3 * robot.n_legs} joints)")
