"""``pentapod-kin design``: sweep leg lengths, max speed against peak servo torque."""

from __future__ import annotations

import argparse
import math
import os

import numpy as np

from ..limits import MAX_DESIGN_DURATION, MAX_SWEEP_DESIGNS, MIN_DESIGN_DURATION
from ..robot import Robot
from ._common import CliError, add_subcommand, finite_float, float_in, int_in, save_figure

__all__ = ["add_parser", "cmd_design"]

#: Design-headings that make a sweep long enough (a minute or more) to say so
#: beside its progress bar.
_LONG_SWEEP = 200


def add_parser(subparsers: argparse._SubParsersAction,
               common: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``design`` subcommand to ``subparsers``, with the ``common`` options."""
    p = add_subcommand(subparsers, common, "design", cmd_design,
                       "sweep leg lengths: max speed against peak servo torque")
    length = float_in(0.0, low_open=True)
    p.add_argument("--femur", type=length, nargs=2, default=(0.055, 0.105),
                   metavar=("MIN", "MAX"), help="femur length range, m")
    p.add_argument("--tibia", type=length, nargs=2, default=(0.10, 0.16),
                   metavar=("MIN", "MAX"), help="tibia length range, m")
    p.add_argument("--steps", type=int_in(1, math.isqrt(MAX_SWEEP_DESIGNS)), default=6,
                   help=f"values per range (the sweep holds --steps squared designs, at most "
                        f"{MAX_SWEEP_DESIGNS})")
    p.add_argument("--headings", type=finite_float, nargs="+", default=(0.0, 18.0, 36.0),
                   metavar="DEG", help="directions of travel to walk in, degrees")
    p.add_argument("--seconds", type=float_in(MIN_DESIGN_DURATION, MAX_DESIGN_DURATION),
                   default=20.0, help="simulated seconds of each walk that measures a design's "
                   f"speed, in [{MIN_DESIGN_DURATION:g}, {MAX_DESIGN_DURATION:g}]")
    p.add_argument("--workers", type=int_in(0, os.cpu_count() or 1), default=0,
                   help="run the sweep on a local Dask cluster of this many workers "
                        "(at most the machine's CPUs)")
    p.add_argument("--csv", metavar="FILE.csv", help="also write the sweep table")
    p.add_argument("--out", default="design_tradeoff.png", metavar="FILE.png")
    return p


def cmd_design(args: argparse.Namespace, robot: Robot) -> None:
    """Sweep femur and tibia lengths; write the speed/torque trade-off plot and CSV."""
    from ..design import design_metrics, pareto_front, save_csv, sweep
    from ..plotting import plot_design_tradeoff

    if args.steps ** 2 * len(args.headings) >= _LONG_SWEEP:
        print(f"sweeping {args.steps ** 2} designs over {len(args.headings)} headings: this "
              "takes a while", flush=True)
    (femur_low, femur_high), (tibia_low, tibia_high) = args.femur, args.tibia
    axes = {"femur": np.linspace(femur_low, femur_high, args.steps),
            "tibia": np.linspace(tibia_low, tibia_high, args.steps)}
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
    written = save_figure(plot_design_tradeoff(results, default, label="this robot"), args.out)
    front = pareto_front(results["max_speed"], results["peak_torque"])
    print(f"wrote {written}" + (f" and {args.csv}" if args.csv else "")
          + f": {results.size} designs, {int(front.sum())} on the Pareto front")
    print(f"this robot: {default['max_speed']:.3f} m/s, peak torque theta/phi/alpha "
          f"{default['torque_theta']:.3f} / {default['torque_phi']:.3f} / "
          f"{default['torque_alpha']:.3f} N m")
