"""``pentapod-kin workspace``: plot each leg's reachable region."""

from __future__ import annotations

import argparse

from ..robot import Robot
from ._common import CliError, add_subcommand, float_in, save_figure

__all__ = ["add_parser", "cmd_workspace"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``workspace`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "workspace", cmd_workspace,
                       "plot each leg's reachable region")
    p.add_argument("--out", default="workspace.png", metavar="FILE.png")
    p.add_argument("--resolution", type=float_in(0.0, low_open=True), default=0.002,
                   help="grid step, m (grids of at most limits.MAX_GRID_POINTS points)")
    return p


def cmd_workspace(args: argparse.Namespace, robot: Robot) -> None:
    """Write the workspace plot of ``examples/plot_workspace.py``."""
    from ..plotting import plot_workspace

    try:
        fig = plot_workspace(robot, resolution=args.resolution)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print(f"wrote {save_figure(fig, args.out)}")
