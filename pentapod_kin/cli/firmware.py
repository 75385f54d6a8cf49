"""``pentapod-kin firmware``: write the servo firmware's C project for the robot."""

from __future__ import annotations

import argparse

from .._jsonfile import read_json
from ..robot import Robot
from ._common import CliError, add_subcommand

__all__ = ["add_parser", "cmd_firmware"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``firmware`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "firmware", cmd_firmware,
                       "write the ATmega2560 servo firmware (C, make -C DIR builds it)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder to create and write")
    p.add_argument("--servo-map", metavar="FILE.json",
                   help="servo calibration (ServoMap.to_dict JSON, robot included); "
                        "default: ServoMap(robot)")
    return p


def cmd_firmware(args: argparse.Namespace, robot: Robot) -> None:
    """Write :func:`pentapod_kin.firmware.write_project` of the robot into ``args.out``."""
    from ..firmware import write_project
    from ..servo import ServoMap

    if args.servo_map is None:
        servo_map = ServoMap(robot)
    else:
        try:
            data = read_json(args.servo_map)
        except OSError as exc:
            raise CliError(f"cannot read servo map file {args.servo_map}: "
                           f"{exc.strerror}") from None
        except ValueError as exc:
            raise CliError(f"servo map file {args.servo_map} is refused: {exc}") from None
        try:
            servo_map = ServoMap.from_dict(data)
        except (TypeError, ValueError) as exc:
            raise CliError(f"servo map file {args.servo_map}: {exc}") from None
        if args.robot is not None and servo_map.robot != robot:
            raise CliError(f"servo map file {args.servo_map} is for another robot than "
                           f"{args.robot}")
        robot = servo_map.robot
    try:
        out = write_project(robot, servo_map, args.out)
    except (TypeError, ValueError) as exc:
        raise CliError(str(exc)) from None
    except OSError as exc:
        raise CliError(f"cannot write {args.out}: {exc.strerror}") from None
    print(f"wrote {out}/ ({robot.n_legs} legs, {servo_map.n_channels} channels); "
          f"build it with: make -C {out}")
