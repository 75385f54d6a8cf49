"""Every public one-pose call of two checkouts in one process, in turn.

As ``tick_ab.py`` and ``workspace_ab.py`` do: the other checkout's package is
imported under another name, and both are timed round after round, so a slow
spell of the VM slows both sides of a round alike (separate runs of the
one-pose bench on the 2-vCPU VM differ by a third from one run to the next).
Each round times, on the default robot's neutral pose, ``inverse``,
``forward``, ``in_workspace`` (each with and without ``out=``), ``leg_points``
and ``workspace.boundary_distance`` (one direction per leg): ``timeit`` best of
5 repeats of 5,000 calls. Prints each call's best time on each side and the
median of the rounds' after/before ratios.

Run from the repository root (``BEFORE`` another checkout, e.g. made by
``git worktree add --detach /tmp/before <commit>``)::

    python bench/one_pose_ab.py /tmp/before [--rounds 10]
"""

from __future__ import annotations

import argparse
import tempfile
import timeit
from collections.abc import Callable
from typing import Any

import numpy as np
from tick_ab import load_other  # bench/ is on the path of a script run from it

import pentapod_kin as pk
from pentapod_kin.benchmark import machine


def one_pose_calls(package: Any) -> dict[str, Callable[[], object]]:
    """The one-pose calls of ``package`` on the default robot's neutral pose, by name."""
    robot = package.Robot()
    feet = np.ascontiguousarray(robot.neutral_feet)
    angles = np.ascontiguousarray(package.inverse(robot, feet)[0])
    directions = np.tile([1.0, 0.3], (robot.n_legs, 1))
    out_angles, out_ok = np.empty_like(angles), np.empty(robot.n_legs, dtype=bool)
    out_feet, out_mask = np.empty_like(feet), np.empty(robot.n_legs, dtype=bool)
    distance = package.workspace.boundary_distance
    return {
        "inverse": lambda: package.inverse(robot, feet),
        "inverse out=": lambda: package.inverse(robot, feet, out=(out_angles, out_ok)),
        "forward": lambda: package.forward(robot, angles),
        "forward out=": lambda: package.forward(robot, angles, out=out_feet),
        "in_workspace": lambda: package.in_workspace(robot, feet),
        "in_workspace out=": lambda: package.in_workspace(robot, feet, out=out_mask),
        "leg_points": lambda: package.leg_points(robot, angles),
        "boundary_distance": lambda: distance(robot, feet, directions),
    }


def best_seconds(call: Callable[[], object]) -> float:
    """Best seconds of one call: 5 repeats of 5,000."""
    return min(timeit.repeat(call, number=5000, repeat=5)) / 5000


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", help="the other checkout (its root directory)")
    parser.add_argument("--rounds", type=int, default=10)
    args = parser.parse_args(argv)
    if not 1 <= args.rounds <= 1000:
        parser.error(f"--rounds must be 1 to 1000, got {args.rounds}")
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory() as into:
        before = load_other(args.before, into)
        sides = (one_pose_calls(before), one_pose_calls(pk))
        for calls in sides:  # compile (or load) and warm both
            for call in calls.values():
                call()
        times: dict[str, list[list[float]]] = {name: [[], []] for name in sides[1]}
        for _ in range(args.rounds):
            for name in times:
                for i, calls in enumerate(sides):
                    times[name][i].append(best_seconds(calls[name]))
        for name, (b_, a_) in times.items():
            b, a = np.array(b_), np.array(a_)
            print(f"{name}: before {b.min() * 1e6:.2f} us, after {a.min() * 1e6:.2f} us; "
                  f"after/before, median of {args.rounds} rounds: {np.median(a / b):.3f}")


if __name__ == "__main__":
    main()
