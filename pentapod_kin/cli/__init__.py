"""The ``pentapod-kin`` command line (also ``python -m pentapod_kin``).

Each subcommand takes ``--robot FILE.json`` (the :meth:`Robot.to_dict` format)
to work on a custom robot. Speeds are SI (m/s, rad/s); joint angles typed on
the command line are degrees, converted here and nowhere else. Bad input ends
with one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from ..robot import Robot
from . import bench, design, export, firmware, robot, schedule, simulate, teleop, workspace
from ._common import EXIT_USAGE as EXIT_USAGE
from ._common import CliError as CliError
from ._common import OneLineErrorParser, load_robot
from ._common import finite_float as finite_float
from ._common import parse_terrain as parse_terrain
from .bench import cmd_bench as cmd_bench
from .design import cmd_design as cmd_design
from .robot import cmd_robot as cmd_robot
from .schedule import cmd_schedule as cmd_schedule
from .simulate import cmd_simulate as cmd_simulate
from .workspace import cmd_workspace as cmd_workspace

__all__ = ["main"]

#: The subcommands, in the order ``--help`` lists them: each module's
#: ``add_parser(subparsers, common)`` adds one, its ``run`` default the command.
_SUBCOMMANDS = (robot, workspace, bench, simulate, schedule, design, teleop, export, firmware)


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--robot", metavar="FILE.json",
                        help="robot description (Robot.to_dict JSON); default: the report's robot")
    parser = OneLineErrorParser(prog="pentapod-kin", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineErrorParser)
    for subcommand in _SUBCOMMANDS:
        subcommand.add_parser(sub, common)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        robot = load_robot(args.robot)
        run: Callable[[argparse.Namespace, Robot], None] = args.run
        run(args, robot)
    except CliError as exc:
        print(f"pentapod-kin: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    return 0
