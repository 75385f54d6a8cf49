"""``pentapod-kin workspace``: plot each leg's reachable region."""

from __future__ import annotations

import argparse

from ..robot import Robot
from ._common import add_subcommand, finite_float, save_figure

__all__ = ["add_parser", "cmd_workspace"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``workspace`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "workspace", cmd_workspace,
                       "plot each leg's reachable region")
    p.add_argument("--out", default="workspace.png", metavar="FILE.png")
    p.add_argument("--resolution", type=finite_float, default=0.002, help="grid step, m")
    return p


def cmd_workspace(args: argparse.Namespace, robot: Robot) -> None:
    """Write the workspace plot of ``examples/plot_workspace.py``."""
    from ..plotting import plot_workspace

    fig = plot_workspace(robot, resolution=args.resolution)
    save_figure(fig, args.out)
    print(f"wrote {args.out}")
