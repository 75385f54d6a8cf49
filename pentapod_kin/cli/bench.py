"""``pentapod-kin bench``: time the kernels and the control cycle beside their baselines."""

from __future__ import annotations

import argparse

from ..robot import Robot
from ._common import add_subcommand

__all__ = ["add_parser", "cmd_bench"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``bench`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "bench", cmd_bench,
                       "time the kernels and the control cycle beside their baselines")
    p.add_argument("--quick", action="store_true", help="small batches, under 30 s")
    return p


def cmd_bench(args: argparse.Namespace, robot: Robot) -> None:
    """Print kinematics and control-cycle timings beside the baselines of the same run."""
    from ..benchmark import report

    report(robot, quick=args.quick)
