"""The planner tick of two checkouts in one process, in turn: a before/after spared by noise.

The development VM changes speed by 20-50% within a minute, so two benchmark
runs one after the other, even alternated, can disagree by more than a change
is worth. This script imports the other checkout's package under another name
(a copy in a temporary directory: the package imports itself relatively) and
times ``Planner.step`` of both, in turn, round after round, on the same
commands (standing, a constant 0.15 m/s walk and a phone's changing command,
as ``bench_control_cycle.py``), with the plain-Python per-leg IK of one pose
(``pentapod_kin.baselines.PythonKinematics.solve_pose``) between them. Each
round's after/before ratio is taken within seconds, so a slow spell of the
machine slows both sides of it alike; the median of the rounds is printed
beside the best of each side and each as a multiple of the IK.

Run from the repository root (``BEFORE`` is another checkout, e.g. made by
``git worktree add --detach /tmp/before <commit>``; the copy compiles its
kernels on the first run, a minute or two)::

    python bench/tick_ab.py /tmp/before [--rounds 20] [--servo-frame]

``--servo-frame`` times the whole tick on the kernel path (``Planner.step``
and ``ServoFrame.update`` of its angles, as ``bench_control_cycle.py``'s
"kernel path" line).
"""

from __future__ import annotations

import argparse
import importlib
import math
import pathlib
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any

import numpy as np

import pentapod_kin as pk
from pentapod_kin.baselines import PythonKinematics
from pentapod_kin.benchmark import machine

KINDS = ("standing", "constant", "changing")


def command_at(kind: str, tick: int) -> tuple[float, float, float]:
    """``(vx, vy, yaw_rate)`` of command ``kind`` at tick ``tick`` (as ``bench/conftest.py``)."""
    if kind == "standing":
        return (0.0, 0.0, 0.0)
    if kind == "constant":
        return (0.15, 0.0, 0.0)
    return (0.15 * math.cos(tick / 50), 0.1 * math.sin(tick / 70), 0.3 * math.sin(tick / 90))


def load_other(checkout: str, into: str) -> Any:
    """Import ``checkout``'s ``pentapod_kin`` as ``pentapod_kin_before`` from a copy in ``into``."""
    source = pathlib.Path(checkout) / "pentapod_kin"
    if not (source / "__init__.py").is_file():
        raise SystemExit(f"error: no pentapod_kin package in {checkout!r}")
    shutil.copytree(source, pathlib.Path(into) / "pentapod_kin_before",
                    ignore=shutil.ignore_patterns("__pycache__"))
    sys.path.insert(0, into)
    return importlib.import_module("pentapod_kin_before")


def tick_seconds(package: Any, kind: str, warm: int = 200, ticks: int = 400,
                 servo_frame: bool = False) -> float:
    """Mean seconds of ``Planner.step`` over ``ticks`` ticks after ``warm`` ticks into the gait.

    With ``servo_frame``, of the whole tick on the kernel path: ``Planner.step``
    and ``ServoFrame.update`` of its angles.
    """
    robot = package.Robot()
    planner = package.gait.Planner(robot, 0.01)
    frame = package.servo.ServoFrame(package.servo.ServoMap(robot)) if servo_frame else None
    commands = [np.array(command_at(kind, i)) for i in range(warm + ticks)]
    for i in range(warm):
        planner.step(commands[i])
    start = time.perf_counter()
    if frame is None:
        for i in range(warm, warm + ticks):
            planner.step(commands[i])
    else:
        for i in range(warm, warm + ticks):
            frame.update(planner.step(commands[i]).angles)
    return (time.perf_counter() - start) / ticks


def ik_seconds(calls: int = 2000) -> float:
    """Mean seconds of the plain-Python per-leg IK of the default robot's neutral pose."""
    robot = pk.Robot()
    python_ik, pose = PythonKinematics(robot), robot.neutral_feet.tolist()
    start = time.perf_counter()
    for _ in range(calls):
        python_ik.solve_pose(pose)
    return (time.perf_counter() - start) / calls


def ab_arguments(description: str, rounds: int, argv: list[str] | None,
                 extra: Callable[[argparse.ArgumentParser], None] | None = None,
                 ) -> argparse.Namespace:
    """Parse the A/B scripts' options (the other checkout, ``--rounds``) and name the machine.

    ``extra`` adds a script's own options to the parser. Bad options end with
    the parser's one-line error (status 2).
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("before", help="the other checkout (its root directory)")
    parser.add_argument("--rounds", type=int, default=rounds)
    if extra is not None:
        extra(parser)
    args = parser.parse_args(argv)
    if not 1 <= args.rounds <= 1000:
        parser.error(f"--rounds must be 1 to 1000, got {args.rounds}")
    print(f"machine: {machine()}")
    return args


def main(argv: list[str] | None = None) -> None:
    args = ab_arguments(__doc__.splitlines()[0], 20, argv, lambda parser: parser.add_argument(
        "--servo-frame", action="store_true",
        help="time the whole tick: planner.step and ServoFrame.update"))
    part = "planner.step + ServoFrame.update" if args.servo_frame else "planner.step"
    with tempfile.TemporaryDirectory() as into:
        before = load_other(args.before, into)
        for kind in KINDS:  # compile (or load) both sides first
            tick_seconds(before, kind, 20, 20)
            tick_seconds(pk, kind, 20, 20)
        for kind in KINDS:
            b, a, ik = [], [], []
            for _ in range(args.rounds):
                b.append(tick_seconds(before, kind, servo_frame=args.servo_frame))
                a.append(tick_seconds(pk, kind, servo_frame=args.servo_frame))
                ik.append(ik_seconds())
            b_, a_, ik_ = np.array(b), np.array(a), np.array(ik)
            print(f"{kind}: {part} before {b_.min() * 1e6:.1f} us "
                  f"({b_.min() / ik_.min():.2f}x the IK), after {a_.min() * 1e6:.1f} us "
                  f"({a_.min() / ik_.min():.2f}x); after/before, median of {args.rounds} rounds: "
                  f"{np.median(a_ / b_):.3f}; IK {ik_.min() * 1e6:.2f} us; x the IK of the "
                  f"same round, median: before {np.median(b_ / ik_):.2f}x, after "
                  f"{np.median(a_ / ik_):.2f}x")


if __name__ == "__main__":
    main()
