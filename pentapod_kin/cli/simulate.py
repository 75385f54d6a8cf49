"""``pentapod-kin simulate``: walk at a constant command; figures, animation or summary."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..limits import (
    LONG_RUN_TICKS,
    MAX_ANIMATION_FRAMES,
    MAX_FPS,
    MAX_LEGS,
    MAX_SIM_DT,
    MIN_FPS,
    MIN_SIM_DT,
)
from ..remote import MAX_WIRE_SPEED, MAX_WIRE_TURN_RATE
from ..robot import Robot
from ._common import (
    CliError,
    ProgressBar,
    add_subcommand,
    float_in,
    int_in,
    parse_terrain,
    save_figure,
)

if TYPE_CHECKING:
    from ..gait import Trajectory

__all__ = ["add_parser", "cmd_simulate", "parse_pose"]


_finite = float_in()


def parse_pose(text: str) -> np.ndarray:
    """Parse ``DZ,ROLL,PITCH`` (metres, degrees) into a body pose offset (argparse type)."""
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"give DZ,ROLL,PITCH (metres, degrees), got {text!r}")
    dz, roll, pitch = (_finite(part) for part in parts)
    return np.array([0.0, 0.0, dz, math.radians(roll), math.radians(pitch), 0.0])

#: A command is "beyond the robot" when the second half of the walk reaches less
#: than this fraction of it (the start-up transient left out).
_KEPT_UP = 0.9


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``simulate`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "simulate", cmd_simulate,
                       "walk at a constant command; animation (.gif) or summary (.png)")
    speed = float_in(-MAX_WIRE_SPEED, MAX_WIRE_SPEED)
    p.add_argument("--vx", type=speed, default=0.1,
                   help=f"forward speed, m/s, within +-{MAX_WIRE_SPEED:g} (the command frame's "
                        "limit; beyond the robot's own, it walks as fast as it can)")
    p.add_argument("--vy", type=speed, default=0.0, help="leftward speed, m/s, as --vx")
    p.add_argument("--wz", type=float_in(-MAX_WIRE_TURN_RATE, MAX_WIRE_TURN_RATE), default=0.0,
                   help="turning rate, rad/s, counter-clockwise positive, within +-2 pi")
    p.add_argument("--seconds", type=float_in(0.0, low_open=True), default=5.0,
                   help="simulated time, s: at least one --dt, at most "
                        "gait.simulate.max_ticks ticks (2.8 h at the default --dt)")
    p.add_argument("--dt", type=float_in(MIN_SIM_DT, MAX_SIM_DT), default=0.01,
                   help=f"control tick, s, in [{MIN_SIM_DT:g}, {MAX_SIM_DT:g}]")
    p.add_argument("--terrain", type=parse_terrain, default="flat",
                   help="flat, incline:GRADE[:HEADING_DEG] or rough[:MAX_HEIGHT_M]")
    p.add_argument("--disabled-legs", type=int_in(0, MAX_LEGS - 1), nargs="+", default=(),
                   metavar="LEG",
                   help="legs out of use: the others crawl, margin 5 mm (default limits "
                        "are widened beside the gap, see Robot.for_disabled_legs)")
    p.add_argument("--pose", type=parse_pose, metavar="DZ,ROLL,PITCH",
                   help="pose the body over the gait: height change (m), roll and pitch "
                        "(degrees); write it --pose=DZ,ROLL,PITCH, a value may start with -")
    p.add_argument("--out", metavar="FILE.gif|FILE.png",
                   help="write an animation (.gif) or a summary figure (other extensions)")
    p.add_argument("--fps", type=float_in(MIN_FPS, MAX_FPS), default=15.0,
                   help=f"animation frame rate, in [{MIN_FPS:g}, {MAX_FPS:g}]; at most "
                        f"{MAX_ANIMATION_FRAMES} frames")
    return p


def _ticks(args: argparse.Namespace, robot: Robot) -> int:
    """Count the walk's ticks; refuse none, or more than the limits, up front."""
    from ..gait.simulate import max_ticks

    ratio, limit = args.seconds / args.dt, max_ticks(robot.n_legs)
    if not 0.5 <= ratio < limit + 0.5:  # compared as floats first: the ratio may be inf
        raise CliError(f"--seconds {args.seconds} at --dt {args.dt} is {ratio:.6g} ticks; "
                       f"accepted: 1 to {limit} ticks ({limit * args.dt:g} s at this --dt)")
    ticks = round(ratio)
    if args.out is not None and args.out.lower().endswith(".gif"):
        frames = math.ceil(args.seconds * args.fps)
        if frames > MAX_ANIMATION_FRAMES:
            raise CliError(f"--seconds {args.seconds:g} at --fps {args.fps:g} is {frames} "
                           f"animation frames; at most {MAX_ANIMATION_FRAMES} are written")
    return ticks


def _beyond_the_robot(args: argparse.Namespace, traj: Trajectory) -> str | None:
    """Say so when the robot walked clearly slower than commanded, else None."""
    half = traj.t.size // 2
    elapsed = traj.t[-1] - traj.t[half]
    if elapsed <= 0:
        return None
    speed = np.linalg.norm(np.diff(traj.body[half:, :2], axis=0), axis=1).sum() / elapsed
    turn = abs(traj.body[-1, 5] - traj.body[half, 5]) / elapsed
    asked, asked_turn = math.hypot(args.vx, args.vy), abs(args.wz)
    if speed >= _KEPT_UP * asked and turn >= _KEPT_UP * asked_turn:
        return None
    return (f"note: the command ({asked:.3f} m/s, {asked_turn:.3f} rad/s) is beyond what this "
            f"robot does here; it walked as fast as it can: {speed:.3f} m/s, {turn:.3f} rad/s "
            "over the second half")


def _progress(ticks: int, seconds: float) -> Callable[[int, int], None] | None:
    """For a long walk, say so and return a progress bar for ``simulate``; else None."""
    if ticks < LONG_RUN_TICKS:
        return None
    print(f"simulating {ticks} ticks ({seconds:g} s of walk): this takes a while", flush=True)
    bar = ProgressBar("simulating", unit="tick")

    def progress(done: int, total: int) -> None:
        bar(done - 1, total)

    return progress


def cmd_simulate(args: argparse.Namespace, robot: Robot) -> None:
    """Walk at a constant command, print the figures, write an animation or summary."""
    from ..gait import crawl_robot, simulate

    ticks = _ticks(args, robot)
    commands = np.tile([args.vx, args.vy, args.wz], (ticks, 1))
    progress = _progress(ticks, args.seconds)
    try:
        robot = crawl_robot(robot, args.disabled_legs)
        options: dict[str, Any] = {"disabled_legs": tuple(args.disabled_legs)}
        if args.pose is not None:
            options["poses"] = np.tile(args.pose, (ticks, 1))
        traj = simulate(robot, commands, dt=args.dt, terrain=args.terrain, progress=progress,
                        **options)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    path = np.linalg.norm(np.diff(traj.body[:, :2], axis=0), axis=1).sum()
    turned = float(traj.body[-1, 5] - traj.body[0, 5])
    print(f"distance {path:.3f} m in {traj.t[-1]:.2f} s, "
          f"mean speed {path / traj.t[-1]:.3f} m/s, turned {math.degrees(turned):.1f} deg, "
          f"minimum margin {traj.margin.min() * 1000:.1f} mm")
    if args.pose is not None:
        _, _, dz, roll, pitch, _ = traj.pose_offset[-1]
        print(f"pose reached: dz {dz * 1000:.1f} mm, roll {math.degrees(roll):.1f} deg, "
              f"pitch {math.degrees(pitch):.1f} deg")
    note = _beyond_the_robot(args, traj)
    if note is not None:
        print(note)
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
        written = args.out
    else:
        written = save_figure(plotting.plot_gait(robot, traj), args.out)
    print(f"wrote {written}")
