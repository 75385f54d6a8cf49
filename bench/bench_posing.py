"""Posed IK benchmark: ``inverse_posed`` beside ``inverse`` and beside NumPy + ``inverse``.

Not a test: a script. For each batch size, in the same run and on the same
data (random body poses around standing, the feet of random in-limit joint
angles put down from them):

- ``inverse_posed``: world feet and body poses in, one fused kernel;
- ``inverse``: the same feet already in the body frame (the leg solve alone,
  what posing costs on top of);
- ``numpy + inverse``: :func:`pentapod_kin.frames.world_to_body` (NumPy) then
  :func:`pentapod_kin.inverse`, what a user would write without the kernel.

Each timing is the best of several repeats (``time.perf_counter``); the table
gives ns per pose and the ratios, then the CPU (model name, family and model numbers, vector
extension: :func:`pentapod_kin.benchmark.machine`) and the
load average (other work on the machine slows every column). Run from the
repository root::

    python bench/bench_posing.py
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import numpy as np

import pentapod_kin as pk
from pentapod_kin.benchmark import benchmark_angles, machine
from pentapod_kin.frames import world_to_body

SIZES = (1, 100, 10_000, 200_000)
#: Seconds of calls per repeat, and repeats per timing (the best is kept).
BUDGET_S, REPEATS = 0.2, 5


def best_ns_per_pose(fn: Callable[[], object], poses: int) -> float:
    """Best time of one call over the repeats, nanoseconds per pose."""
    fn()  # compile and warm
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-7)
    calls = max(1, int(BUDGET_S / once))
    best = np.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best * 1e9 / poses


def main() -> None:
    """Time the three ways at each batch size and print the table."""
    robot = pk.Robot()
    rng = np.random.default_rng(0)
    n = max(SIZES)
    poses = rng.uniform([-0.05, -0.05, robot.stand_height - 0.03, -0.2, -0.2, -np.pi],
                        [0.05, 0.05, robot.stand_height + 0.03, 0.2, 0.2, np.pi], (n, 6))
    body = pk.forward(robot, benchmark_angles(robot, n))
    world = pk.forward_posed(robot, poses, pk.inverse(robot, body)[0])
    print(f"{'poses':>8} {'inverse_posed':>14} {'inverse':>10} {'numpy+inverse':>14} "
          f"{'posed/inverse':>14} {'(numpy+inv)/posed':>18}   ns per pose")
    for size in SIZES:
        # one pose as a control cycle has it: (6,) and (n_legs, 3)
        p, w, b = (poses[0], world[0], body[0]) if size == 1 else (
            poses[:size], world[:size], body[:size])
        np.testing.assert_array_equal(pk.inverse_posed(robot, p, w)[1],
                                      pk.inverse(robot, world_to_body(p, w))[1])
        posed = best_ns_per_pose(lambda p=p, w=w: pk.inverse_posed(robot, p, w), size)
        plain = best_ns_per_pose(lambda b=b: pk.inverse(robot, b), size)
        numpy = best_ns_per_pose(lambda p=p, w=w: pk.inverse(robot, world_to_body(p, w)), size)
        print(f"{size:>8} {posed:>14.1f} {plain:>10.1f} {numpy:>14.1f} {posed / plain:>14.2f} "
              f"{numpy / posed:>18.2f}")
    print(f"CPU: {machine()}; load average {os.getloadavg()[0]:.1f} (1 min)")


if __name__ == "__main__":
    main()
