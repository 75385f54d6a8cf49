"""The ``pentapod-kin`` command line (also ``python -m pentapod_kin``).

Each subcommand takes ``--robot FILE.json`` (the :meth:`Robot.to_dict` format)
to work on a custom robot. Speeds are SI (m/s, rad/s); joint angles typed on
the command line are degrees, converted here and nowhere else. Bad input ends
with one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .robot import JOINT_NAMES, Robot
from .teleop import add_teleop_parser

__all__ = ["main"]

EXIT_USAGE = 2

#: Stability margin of a crawl on the legs left (the required margin with legs disabled), metres.
CRAWL_MARGIN = 0.005


class CliError(Exception):
    """A user error: reported as one line on stderr, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, not usage + error
        raise CliError(message)


def finite_float(text: str) -> float:
    """Parse a finite float (argparse type); NaN and inf are refused."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def load_robot(path: str | None) -> Robot:
    """Load the robot described by a JSON file, or the default robot."""
    if path is None:
        return Robot()
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except OSError as exc:
        raise CliError(f"cannot read robot file {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise CliError(f"robot file {path} is not valid JSON: {exc}") from None
    try:
        return Robot.from_dict(data)
    except (TypeError, ValueError) as exc:
        raise CliError(f"robot file {path}: {exc}") from None


def _deg(values) -> str:
    return ", ".join(f"{math.degrees(v):7.2f}" for v in np.ravel(values))


def cmd_robot(args: argparse.Namespace, robot: Robot) -> None:
    """Print the geometry, joint limits and servo model."""
    if args.json:
        print(json.dumps(robot.to_dict(), indent=2))
        return
    mm = 1000.0
    print(f"legs            {robot.n_legs}")
    print(f"body radius     {robot.body_radius * mm:.1f} mm")
    print(f"coxa A          {robot.coxa * mm:.1f} mm")
    print(f"femur B         {robot.femur * mm:.1f} mm")
    print(f"tibia C         {robot.tibia * mm:.1f} mm")
    print(f"mass            {robot.mass:.3g} kg")
    print(f"stand height    {robot.stand_height * mm:.1f} mm")
    print(f"servo speed     {robot.servo_speed:.3f} rad/s "
          f"({math.radians(60) / robot.servo_speed:.3f} s per 60 deg)")
    print("leg  mount(deg)  hip (mm)                  neutral foot (mm)          "
          "theta lim (deg)   phi lim (deg)     alpha lim (deg)")
    for i in range(robot.n_legs):
        hip = ", ".join(f"{v * mm:6.1f}" for v in robot.hip_positions[i])
        foot = ", ".join(f"{v * mm:6.1f}" for v in robot.neutral_feet[i])
        lims = "  ".join(f"[{_deg(robot.joint_limits[i, j])}]" for j in range(3))
        print(f"{i:3d}  {math.degrees(robot.mount_angles[i]):9.2f}  ({hip})  ({foot})  {lims}")
    from .servo import ServoMap

    servos = ServoMap(robot)
    low, high = (servos.pulses_us(robot.joint_limits[..., side]) for side in (0, 1))
    print(f"servos (default calibration): {servos.n_channels} channels, leg-major; pulse at 0 / "
          f"180 deg {servos.at_0_us.flat[0]:g} / {servos.at_180_us.flat[0]:g} us; "
          "joint limits map to:")
    for i in range(robot.n_legs):
        spans = "  ".join(f"{JOINT_NAMES[j]} {low[i, j]:6.1f}..{high[i, j]:6.1f} us"
                          for j in range(3))
        print(f"  leg {i}: {spans}")


def cmd_workspace(args: argparse.Namespace, robot: Robot) -> None:
    """Write the workspace plot of ``examples/plot_workspace.py``."""
    from .plotting import plot_workspace

    fig = plot_workspace(robot, resolution=args.resolution)
    _save(fig, args.out)
    print(f"wrote {args.out}")


def cmd_bench(args: argparse.Namespace, robot: Robot) -> None:
    """Print kinematics and control-cycle timings beside the baselines of the same run."""
    from .benchmark import report

    report(robot, quick=args.quick)


def cmd_design(args: argparse.Namespace, robot: Robot) -> None:
    """Sweep femur and tibia lengths; write the speed/torque trade-off plot and CSV."""
    from .design import design_metrics, pareto_front, save_csv, sweep
    from .plotting import plot_design_tradeoff

    if args.steps < 1 or args.workers < 0:
        raise CliError(f"--steps must be >= 1 and --workers >= 0, got {args.steps}, "
                       f"{args.workers}")
    axes = {"femur": np.linspace(*args.femur, args.steps),
            "tibia": np.linspace(*args.tibia, args.steps)}
    headings = np.radians(args.headings)
    try:
        default = design_metrics(robot, headings=headings, duration=args.seconds)
        if args.workers:
            from distributed import Client, LocalCluster

            with (LocalCluster(n_workers=args.workers, threads_per_worker=1,
                               dashboard_address=":0") as cluster,
                  Client(cluster) as client):
                results = sweep(robot, axes=axes, headings=headings, progress=True,
                                duration=args.seconds, client=client)
        else:
            results = sweep(robot, axes=axes, headings=headings, progress=True,
                            duration=args.seconds)
    except ImportError as exc:
        raise CliError(f"--workers needs Dask: pip install 'pentapod-kin[dask]' ({exc})") from None
    except ValueError as exc:
        raise CliError(str(exc)) from None
    if args.csv:
        try:
            save_csv(results, args.csv)
        except OSError as exc:
            raise CliError(f"cannot write {args.csv}: {exc.strerror}") from None
    _save(plot_design_tradeoff(results, default, label="this robot"), args.out)
    front = pareto_front(results["max_speed"], results["peak_torque"])
    print(f"wrote {args.out}" + (f" and {args.csv}" if args.csv else "")
          + f": {results.size} designs, {int(front.sum())} on the Pareto front")
    print(f"this robot: {default['max_speed']:.3f} m/s, peak torque theta/phi/alpha "
          f"{default['torque_theta']:.3f} / {default['torque_phi']:.3f} / "
          f"{default['torque_alpha']:.3f} N m")


def cmd_schedule(args: argparse.Namespace, robot: Robot) -> None:
    """Print the servo pulses and two-timer schedule of one pose."""
    from .kinematics import inverse
    from .servo import ServoMap, timer_tick_us, two_timer_schedule

    if (args.pose is None) == (not args.angles):
        raise CliError("give either the joint angles (degrees) or --pose neutral")
    if args.pose == "neutral":
        angles, ok = inverse(robot, robot.neutral_feet)
        if not ok.all():
            raise CliError("the robot's neutral feet are not reachable")
    else:
        expected = 3 * robot.n_legs
        if len(args.angles) != expected:
            raise CliError(f"expected {expected} joint angles (theta, phi, alpha per leg, "
                           f"leg-major, degrees), got {len(args.angles)}")
        angles = np.radians(np.reshape(args.angles, (robot.n_legs, 3)))
    servos = ServoMap(robot)
    try:
        pulses = servos.channel_pulses_us(angles)
        schedule = two_timer_schedule(pulses, tick_us=args.tick_us, min_gap_us=args.min_gap_us)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print("channel  leg  joint   angle (deg)  pulse (us)  falls at (us)")
    for ch in range(servos.n_channels):
        leg, joint = divmod(ch, 3)
        degrees = math.degrees(angles[leg, joint])
        print(f"{ch:7d}  {leg:3d}  {JOINT_NAMES[joint]:5s}  {degrees:11.2f}"
              f"  {pulses[ch]:10.2f}  {schedule.fall_us[ch]:13.1f}")
    print(f"\ntimer 1: every {schedule.frame_us / 1000:g} ms, all pins high")
    print("event  time (us)  timer-2 period (us)  channels lowered")
    for k, (t, period, pins) in enumerate(
        zip(schedule.times_us, schedule.periods_us, schedule.pins, strict=True)
    ):
        print(f"{k:5d}  {t:9.1f}  {period:19.1f}  {', '.join(map(str, pins))}")
    print(f"idle to frame end: {schedule.idle_us:.1f} us; worst timing error "
          f"{schedule.max_error_us:.2f} us; tick {schedule.tick_us:g} us "
          f"(16 MHz / 8 = {timer_tick_us():g} us)")


def parse_terrain(text: str):
    """Terrain from ``flat``, ``incline:GRADE[:HEADING_DEG]`` or ``rough[:MAX_HEIGHT_M]``."""
    from . import terrain

    name, _, rest = text.partition(":")
    try:
        values = [float(v) for v in rest.split(":")] if rest else []
        if name == "flat" and not values:
            return terrain.flat()
        if name == "incline" and len(values) in (1, 2):
            return terrain.incline(values[0], math.radians(values[1]) if len(values) > 1 else 0.0)
        if name == "rough" and len(values) <= 1:
            return terrain.random_blocks(max_height=values[0] if values else 0.02)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"bad terrain {text!r}: {exc}") from None
    raise argparse.ArgumentTypeError(
        f"unknown terrain {text!r}; use flat, incline:GRADE[:HEADING_DEG] or rough[:MAX_HEIGHT_M]"
    )


class _ProgressBar:
    """A one-line text progress bar on stderr (matplotlib's ``progress_callback``)."""

    def __init__(self, label: str, width: int = 30) -> None:
        self.label, self.width = label, width

    def __call__(self, done: int, total: int) -> None:
        filled = self.width * (done + 1) // max(total, 1)
        end = "\n" if done + 1 >= total else ""
        print(f"\r{self.label} [{'#' * filled}{'.' * (self.width - filled)}] {done + 1}/{total}",
              end=end, file=sys.stderr, flush=True)


def crawl_setup(robot: Robot, disabled_legs: Sequence[int]) -> tuple[Robot, dict[str, Any]]:
    """Return the robot and planner options for ``--disabled-legs``.

    With legs disabled, a robot with the default joint limits gets the wider
    coxa range beside the gap (:meth:`Robot.for_disabled_legs`; custom limits
    are kept), and the planner crawls at the required 5 mm margin.
    """
    disabled = tuple(disabled_legs)
    if not disabled:
        return robot, {}
    if robot.has_default_joint_limits:
        robot = robot.for_disabled_legs(disabled)
    return robot, {"disabled_legs": disabled, "min_margin": CRAWL_MARGIN}


def cmd_simulate(args: argparse.Namespace, robot: Robot) -> None:
    """Walk at a constant command, print the figures, write an animation or summary."""
    from .gait import simulate

    if args.seconds <= 0 or args.dt <= 0:
        raise CliError(f"--seconds and --dt must be positive, got {args.seconds} and {args.dt}")
    ticks = int(round(args.seconds / args.dt))
    commands = np.tile([args.vx, args.vy, args.wz], (ticks, 1))
    try:
        robot, options = crawl_setup(robot, args.disabled_legs)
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
    from . import plotting

    if args.out.lower().endswith(".gif"):
        anim = plotting.animate_walk(robot, traj, fps=args.fps, terrain=args.terrain)
        try:
            anim.save(args.out, writer="pillow", fps=args.fps,
                      progress_callback=_ProgressBar("rendering"))
        except (OSError, ValueError) as exc:
            raise CliError(f"cannot write {args.out}: {exc}") from None
    else:
        _save(plotting.plot_gait(robot, traj), args.out)
    print(f"wrote {args.out}")


def _save(fig, path: str) -> None:
    try:
        fig.savefig(path, dpi=110)
    except (OSError, ValueError) as exc:
        raise CliError(f"cannot write {path}: {exc}") from None


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--robot", metavar="FILE.json",
                        help="robot description (Robot.to_dict JSON); default: the report's robot")
    parser = _Parser(prog="pentapod-kin", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("robot", parents=[common], help="print the geometry, limits and servo model")
    p.add_argument("--json", action="store_true", help="print the Robot.to_dict JSON")
    p.set_defaults(run=cmd_robot)

    p = sub.add_parser("workspace", parents=[common], help="plot each leg's reachable region")
    p.add_argument("--out", default="workspace.png", metavar="FILE.png")
    p.add_argument("--resolution", type=finite_float, default=0.002, help="grid step, m")
    p.set_defaults(run=cmd_workspace)

    p = sub.add_parser("bench", parents=[common],
                       help="time the kernels and the control cycle beside their baselines")
    p.add_argument("--quick", action="store_true", help="small batches, under 30 s")
    p.set_defaults(run=cmd_bench)

    p = sub.add_parser("simulate", parents=[common],
                       help="walk at a constant command; animation (.gif) or summary (.png)")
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
    p.set_defaults(run=cmd_simulate)

    p = sub.add_parser("schedule", parents=[common],
                       help="print the two-timer servo schedule of one pose")
    p.add_argument("angles", nargs="*", type=finite_float, metavar="ANGLE",
                   help="theta, phi, alpha of every leg, leg-major, degrees")
    p.add_argument("--pose", choices=["neutral"], help="use a named pose instead of angles")
    p.add_argument("--tick-us", type=finite_float, default=0.5, help="timer tick, us")
    p.add_argument("--min-gap-us", type=finite_float, default=0.0,
                   help="shortest gap between timer-2 interrupts, us")
    p.set_defaults(run=cmd_schedule)

    p = sub.add_parser("design", parents=[common],
                       help="sweep leg lengths: max speed against peak servo torque")
    p.add_argument("--femur", type=finite_float, nargs=2, default=(0.055, 0.105),
                   metavar=("MIN", "MAX"), help="femur length range, m")
    p.add_argument("--tibia", type=finite_float, nargs=2, default=(0.10, 0.16),
                   metavar=("MIN", "MAX"), help="tibia length range, m")
    p.add_argument("--steps", type=int, default=6, help="values per range")
    p.add_argument("--headings", type=finite_float, nargs="+", default=(0.0, 18.0, 36.0),
                   metavar="DEG", help="directions of travel to walk in, degrees")
    p.add_argument("--seconds", type=finite_float, default=20.0,
                   help="simulated seconds of each walk that measures a design's speed")
    p.add_argument("--workers", type=int, default=0,
                   help="run the sweep on a local Dask cluster of this many workers")
    p.add_argument("--csv", metavar="FILE.csv", help="also write the sweep table")
    p.add_argument("--out", default="design_tradeoff.png", metavar="FILE.png")
    p.set_defaults(run=cmd_design)

    add_teleop_parser(sub, common)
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
