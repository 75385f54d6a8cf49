"""``pentapod-kin physics``: walk at a constant command in MuJoCo, closed loop; figures or JSON.

The gait is the qualification's (:func:`~pentapod_kin.physics.qualification.physical_params`:
the body's acceleration limited).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..robot import Robot
from ._common import CliError, ProgressBar, add_subcommand, finite_float, parse_terrain

__all__ = ["add_parser", "cmd_physics"]


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``physics`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "physics", cmd_physics,
                       "walk in MuJoCo with servo models, closed loop (needs the physics extra)")
    p.add_argument("--vx", type=finite_float, default=0.1, help="forward speed, m/s")
    p.add_argument("--vy", type=finite_float, default=0.0, help="leftward speed, m/s")
    p.add_argument("--wz", type=finite_float, default=0.0,
                   help="turning rate, rad/s, counter-clockwise positive")
    p.add_argument("--seconds", type=finite_float, default=3.0)
    p.add_argument("--servo", help="catalogue servo at every joint (default: the robot's, "
                                   "DS3218 for the default robot)")
    p.add_argument("--terrain", type=parse_terrain, default="flat",
                   help="flat, incline:GRADE[:HEADING_DEG] or rough[:MAX_HEIGHT_M]")
    p.add_argument("--friction", type=finite_float, default=0.9,
                   help="sliding friction coefficient of feet and ground")
    p.add_argument("--disabled-legs", type=int, nargs="+", default=(), metavar="LEG",
                   help="legs out of use: the others crawl")
    p.add_argument("--out", metavar="FILE.gif|FILE.mp4",
                   help="write an offscreen animation: GIF or MP4 (H.264), by the suffix")
    p.add_argument("--view", action="store_true",
                   help="replay the run in MuJoCo's interactive viewer (needs a display)")
    p.add_argument("--json", action="store_true",
                   help="print only one JSON object of the run's figures")
    return p


def _view(run: Any, robot: Robot, terrain: Any) -> None:  # pragma: no cover - needs a display
    import time

    import mujoco
    import mujoco.viewer

    from ..physics import build_scene

    scene = build_scene(robot, terrain=terrain)
    with mujoco.viewer.launch_passive(scene.model, scene.data) as viewer:
        for qpos in run.qpos:
            scene.data.qpos[:] = qpos
            mujoco.mj_forward(scene.model, scene.data)
            viewer.sync()
            time.sleep(run.dt)


def cmd_physics(args: argparse.Namespace, robot: Robot) -> None:
    """Walk closed loop in the simulator; print the figures (or JSON), render or view."""
    from .. import physics
    from ..gait import crawl_robot
    from ..physics.qualification import physical_params

    if args.seconds <= 0:
        raise CliError(f"--seconds must be positive, got {args.seconds}")
    if args.out is not None and Path(args.out).suffix.lower() not in physics.ANIMATION_SUFFIXES:
        raise CliError(f"--out must name a {' or '.join(physics.ANIMATION_SUFFIXES)} file, "
                       f"got {args.out!r}")
    ticks = int(round(args.seconds / 0.01))
    try:
        robot = crawl_robot(robot, args.disabled_legs)
        run = physics.closed_loop(robot, np.tile([args.vx, args.vy, args.wz], (ticks, 1)),
                                  servo=args.servo, terrain=args.terrain,
                                  friction=args.friction,
                                  disabled_legs=tuple(args.disabled_legs),
                                  params=physical_params(tuple(args.disabled_legs)))
    except (ValueError, TypeError) as exc:
        raise CliError(str(exc)) from None
    except ImportError as exc:  # pragma: no cover - the extra is installed in CI
        raise CliError(f"the physics extra is needed: pip install 'pentapod-kin[physics]' "
                       f"({exc})") from None
    summary = run.summary()
    summary["failures"] = run.failures()
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"planned {summary['planned_distance_m']:.3f} m, achieved "
              f"{summary['achieved_distance_m']:.3f} m; turned {summary['achieved_turn_deg']:.1f}"
              f" of {summary['planned_turn_deg']:.1f} deg; roll/pitch "
              f"{summary['max_roll_pitch_deg']:.2f} deg; slip max {summary['slip_max_mm']:.1f}"
              f" mm, median {summary['slip_median_mm']:.1f} mm; stance tracking "
              f"{summary['stance_tracking_error_deg']:.2f} deg; stall in stance "
              f"{summary['stall_time_stance_s']:.3f} s; {'FELL' if summary['fell'] else 'no fall'}"
              f"; checks: {'pass' if not summary['failures'] else ', '.join(summary['failures'])}")
    if args.out is not None:
        try:
            frames = physics.render_animation(run, robot, args.out, terrain=args.terrain,
                                              progress=ProgressBar("rendering"))
        except OSError as exc:
            raise CliError(f"cannot write {args.out}: {exc}") from None
        if not args.json:
            print(f"wrote {args.out} ({frames} frames, {math.ceil(args.seconds)} s)")
    if args.view:
        _view(run, robot, args.terrain)
