"""``pentapod-kin workspace``: plot each leg's reachable region, or the body-pose envelope."""

from __future__ import annotations

import argparse

from ..robot import Robot
from ._common import CliError, add_subcommand, float_in, save_figure

__all__ = ["add_parser", "cmd_workspace"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``workspace`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "workspace", cmd_workspace,
                       "plot each leg's reachable region (or the body-pose envelope)")
    p.add_argument("--out", metavar="FILE.png",
                   help="default workspace.png, or pose_workspace.png with --pose-envelope")
    p.add_argument("--resolution", type=float_in(0.0, low_open=True), default=0.002,
                   help="grid step, m (grids of at most limits.MAX_GRID_POINTS points)")
    p.add_argument("--pose-envelope", action="store_true",
                   help="plot how far the body can tilt and shift over its planted feet")
    return p


def cmd_workspace(args: argparse.Namespace, robot: Robot) -> None:
    """Write the plot of ``examples/plot_workspace.py`` or ``examples/plot_pose_workspace.py``."""
    from ..plotting import plot_pose_envelope, plot_workspace

    try:
        if args.pose_envelope:
            out = args.out or "pose_workspace.png"
            fig = plot_pose_envelope(robot)
        else:
            out = args.out or "workspace.png"
            fig = plot_workspace(robot, resolution=args.resolution)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print(f"wrote {save_figure(fig, out)}")
