"""Where one planner tick's time goes: a timer around each part of ``Planner.advance``.

``bench_control_cycle.py`` times ``Planner.step`` whole; this script wraps the
parts of one tick (the command watchdog, the posing plan, the foothold
re-plan and its compiled search, starting the swings, the twist and the
level-ground compiled call) in timers and runs the planner on a command
(``--command standing|constant|changing``, :func:`tick_ab.command_at`) for
``--ticks`` ticks after a warm-up. It reaches into the planner's private
parts, so it is a measuring tool that follows the code, not an API. Each timer
adds about 0.1 us to the tick it is in; the total is printed with them.

Run from the repository root::

    python bench/tick_parts.py [--command changing] [--ticks 3000]
"""

from __future__ import annotations

import argparse
import time
import types
from typing import Any

from tick_ab import KINDS, command_at  # bench/ is on the path of a script run from it

import pentapod_kin as pk
from pentapod_kin.benchmark import machine
from pentapod_kin.gait import Planner


def timed(obj: Any, name: str, label: str, spent: dict[str, int]) -> None:
    """Replace ``obj.name`` by a wrapper adding its nanoseconds to ``spent[label]``."""
    inner = getattr(obj, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter_ns()
        try:
            return inner(*args, **kwargs)
        finally:
            spent[label] = spent.get(label, 0) + time.perf_counter_ns() - start

    setattr(obj, name, wrapper)


def main() -> None:
    """Time the parts of the tick and print them, us per tick."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--command", choices=KINDS, default="changing")
    parser.add_argument("--ticks", type=int, default=3000)
    args = parser.parse_args()
    if args.ticks < 1:
        parser.error(f"--ticks must be at least 1, got {args.ticks}")
    planner = Planner(pk.Robot(), 0.01)
    for i in range(600):  # compile, and get the walk going
        planner.step(command_at(args.command, i))
    spent: dict[str, int] = {}
    footholds, stepping = planner._footholds, planner._stepping
    # the watchdog's slots take no wrapper: time its method through a plain namespace
    planner._watchdog = types.SimpleNamespace(follow=planner._watchdog.follow)
    for obj, name, label in ((planner._watchdog, "follow", "watchdog"),
                             (planner._posing, "plan", "posing plan"),
                             (footholds, "replan", "foothold re-plan"),
                             (footholds._replan_kernel, "call", "  its compiled search"),
                             (stepping, "plan_lifts", "starting the swings"),
                             (stepping, "twist", "twist"),
                             (planner._level_tick, "call", "level-ground call")):
        spent[label] = 0  # printed in this order
        timed(obj, name, label, spent)
    start = time.perf_counter_ns()
    for i in range(600, 600 + args.ticks):
        planner.step(command_at(args.command, i))
    total = (time.perf_counter_ns() - start) / args.ticks / 1000
    print(f"machine: {machine()}")
    print(f"{args.command}: planner.step {total:.2f} us a tick (timers included), "
          f"mean of {args.ticks} ticks")
    for label, ns in spent.items():
        print(f"  {label:22s} {ns / args.ticks / 1000:6.2f} us")


if __name__ == "__main__":
    main()
