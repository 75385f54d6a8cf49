"""``pentapod-kin simulate``: walk at a constant command; figures, animation or summary."""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..robot import Robot
from ._common import CliError, ProgressBar, add_subcommand, finite_float, parse_terrain, save_figure

__all__ = ["add_parser", "cmd_simulate"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``simulate`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "simulate", cmd_simulate,
                       "walk at a constant command; animation (.gif) or summary (.png)")
    p.add_argument("--vx", type=finite_float, default=0.1, help="forward speed, m/s")
    p.add_argument("--vy", type=finite_float, default=0.0, help="leftward speed, m/s")
    p.add_argument("--wz", type=finite_float, default=0.0,
                   help="turning rate, rad/s, counter-clockwise positive")
    p.add_argument("--seconds", type=finite_float, default=5.0)
    p.add_argument("--dt", type=finite_float, default=0.01, help="control tick, s")
    p.add_argument("--terrain", type=parse_terrain, default="flat",
                   help="flat, incline:GRADE[:HEADING_DEG] or rough[:MAX_HEIGHT_M]")
    p.add_argument("--disabled-legs", type=int, nargs="+", default=(), metavar="LEG",
                   help="legs out of use: the others crawl, margin 5 mm (default limits "
                        "are widened beside the gap, see Robot.for_disabled_legs)")
    p.add_argument("--out", metavar="FILE.gif|FILE.png",
                   help="write an animation (.gif) or a summary figure (other extensions)")
    p.add_argument("--fps", type=finite_float, default=15.0, help="animation frame rate")
    return p


def cmd_simulate(args: argparse.Namespace, robot: Robot) -> None:
    """Walk at a constant command, print the figures, write an animation or summary."""
    from ..gait import crawl_robot, simulate

    if args.seconds <= 0 or args.dt <= 0:
        raise CliError(f"--seconds and --dt must be positive, got {args.seconds} and {args.dt}")
    ticks = int(round(args.seconds / args.dt))
    commands = np.tile([args.vx, args.vy, args.wz], (ticks, 1))
    try:
        robot = crawl_robot(robot, args.disabled_legs)
        options = {"disabled_legs": tuple(args.disabled_legs)}
        traj = simulate(robot, commands, dt=args.dt, terrain=args.terrain, **options)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    path = np.linalg.norm(np.diff(traj.body[:, :2], axis=0), axis=1).sum()
    turned = float(traj.body[-1, 5] - traj.body[0, 5])
    print(f"distance {path:.3f} m in {traj.t[-1]:.2f} s, "
          f"mean speed {path / traj.t[-1]:.3f} m/s, turned {math.degrees(turned):.1f} deg, "
          f"minimum margin {traj.margin.min() * 1000:.1f} mm")
    if args.out is None:
        return
    from .. import plotting

    if args.out.lower().endswith(".gif"):
        anim = plotting.animate_walk(robot, traj, fps=args.fps, terrain=args.terrain)
        try:
            anim.save(args.out, writer="pillow", fps=args.fps,
                      progress_callback=ProgressBar("rendering"))
        except (OSError, ValueError) as exc:
            raise CliError(f"cannot write {args.out}: {exc}") from None
    else:
        save_figure(plotting.plot_gait(robot, traj), args.out)
    print(f"wrote {args.out}")
