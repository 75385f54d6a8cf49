"""``workspace.boundary_distance`` of two checkouts in one process, in turn.

As ``tick_ab.py`` does for the planner tick: the other checkout's package is
imported under another name, and both are timed round after round, so a slow
spell of the VM slows both sides of a round alike. Each round times one pose
(the five legs of the default robot's neutral feet, one direction each:
``timeit`` best of 5 repeats of 5,000 calls) and a batch of 20,000 seeded
poses (100,000 rays, best of 3 calls). Prints the best of each side and the
median of the rounds' after/before ratios.

Run from the repository root (``BEFORE`` another checkout, e.g. made by
``git worktree add --detach /tmp/before <commit>``)::

    python bench/workspace_ab.py /tmp/before [--rounds 10]
"""

from __future__ import annotations

import tempfile
import time
import timeit
from typing import Any

import numpy as np
from tick_ab import ab_arguments, load_other  # bench/ is on the path of a script run from it

import pentapod_kin as pk


def one_pose_seconds(package: Any) -> float:
    """Best seconds of one ``boundary_distance`` call on one pose."""
    robot = package.Robot()
    feet = np.ascontiguousarray(robot.neutral_feet)
    directions = np.tile([1.0, 0.3], (robot.n_legs, 1))
    call = package.workspace.boundary_distance
    return min(timeit.repeat(lambda: call(robot, feet, directions), number=5000, repeat=5)) / 5000


def batch_seconds(package: Any) -> tuple[float, float]:
    """Best seconds a ray of a seeded batch, and the sum of its distances (same on both sides)."""
    robot = package.Robot()
    rng = np.random.default_rng(20261225)
    feet = robot.neutral_feet + rng.uniform(-0.05, 0.05, (20_000, robot.n_legs, 3))
    directions = rng.normal(size=(20_000, robot.n_legs, 2))
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        out = package.workspace.boundary_distance(robot, feet, directions)
        best = min(best, time.perf_counter() - start)
    return best / out.size, float(np.nansum(out))


def main(argv: list[str] | None = None) -> None:
    args = ab_arguments(__doc__.splitlines()[0], 10, argv)
    with tempfile.TemporaryDirectory() as into:
        before = load_other(args.before, into)
        sides = (before, pk)
        sums = [batch_seconds(side)[1] for side in sides]  # compiles both
        if sums[0] != sums[1]:
            print(f"the distances differ: sums {sums[0]!r} and {sums[1]!r}")
        pose: list[list[float]] = [[], []]
        ray: list[list[float]] = [[], []]
        for _ in range(args.rounds):
            for i, side in enumerate(sides):
                pose[i].append(one_pose_seconds(side))
                ray[i].append(batch_seconds(side)[0])
        for name, got, unit in (("one pose", pose, "us"), ("batch, a ray", ray, "ns")):
            b, a = np.array(got[0]), np.array(got[1])
            scale = 1e6 if unit == "us" else 1e9
            print(f"{name}: before {b.min() * scale:.2f} {unit}, after {a.min() * scale:.2f} "
                  f"{unit}; after/before, median of {args.rounds} rounds: "
                  f"{np.median(a / b):.3f}")


if __name__ == "__main__":
    main()
