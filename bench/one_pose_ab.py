"""Every public one-pose call of two checkouts in one process, in turn.

As ``tick_ab.py`` and ``workspace_ab.py`` do: the other checkout's package is
imported under another name, and both are timed round after round, so a slow
spell of the VM slows both sides of a round alike (separate runs of the
one-pose bench on the 2-vCPU VM differ by a third from one run to the next).
Each round times, on the default robot's neutral pose, ``inverse``,
``forward``, ``in_workspace`` and ``workspace.boundary_distance`` (one
direction per leg), each with and without ``out=``, and ``leg_points``:
``timeit`` best of 5 repeats of 5,000 calls (a call the other checkout does
not have is named and left out). Prints each call's best time on each side and the
median of the rounds' after/before ratios.

Run from the repository root (``BEFORE`` another checkout, e.g. made by
``git worktree add --detach /tmp/before <commit>``)::

    python bench/one_pose_ab.py /tmp/before [--rounds 10]
"""

from __future__ import annotations

import tempfile
import timeit
from collections.abc import Callable
from typing import Any

import numpy as np
from tick_ab import ab_arguments, load_other  # bench/ is on the path of a script run from it

import pentapod_kin as pk


def one_pose_calls(package: Any, robot: Any, feet: np.ndarray, angles: np.ndarray,
                   directions: np.ndarray) -> dict[str, Callable[[], object]]:
    """Every public one-pose call of ``package``, with ``out=`` where it has one, by name.

    ``feet`` and ``angles`` are one C-contiguous float64 pose, ``directions``
    ``(n_legs, 2)`` those of ``boundary_distance``. ``bench_kinematics.py``
    times the same calls.
    """
    out_angles, out_ok = np.empty_like(feet), np.empty(robot.n_legs, dtype=bool)
    out_feet, out_mask = np.empty_like(angles), np.empty(robot.n_legs, dtype=bool)
    out_distances = np.empty(robot.n_legs)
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
        "boundary_distance out=": lambda: distance(robot, feet, directions, out=out_distances),
    }


def neutral_calls(package: Any) -> dict[str, Callable[[], object]]:
    """:func:`one_pose_calls` of ``package`` on the default robot's neutral pose."""
    robot = package.Robot()
    feet = np.ascontiguousarray(robot.neutral_feet)
    angles = np.ascontiguousarray(package.inverse(robot, feet)[0])
    return one_pose_calls(package, robot, feet, angles, np.tile([1.0, 0.3], (robot.n_legs, 1)))


def best_seconds(call: Callable[[], object]) -> float:
    """Best seconds of one call: 5 repeats of 5,000."""
    return min(timeit.repeat(call, number=5000, repeat=5)) / 5000


def main(argv: list[str] | None = None) -> None:
    args = ab_arguments(__doc__.splitlines()[0], 10, argv)
    with tempfile.TemporaryDirectory() as into:
        before = load_other(args.before, into)
        sides = (neutral_calls(before), neutral_calls(pk))
        for calls in sides:  # compile (or load) and warm both
            for name, call in list(calls.items()):
                try:
                    call()
                except TypeError:  # a keyword the other checkout does not have yet
                    print(f"{name}: not in {args.before}")
                    del sides[0][name]
        times: dict[str, list[list[float]]] = {name: [[], []] for name in sides[0]}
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
