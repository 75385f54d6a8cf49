"""How close to its limits a physics figure sits: the incline and the blocks, perturbed.

A single run's largest stance slip moves by a few millimetres with any small
change (a friction of 0.88 instead of 0.9, the maneuver 2% longer), so a
case that passes at 9 mm may fail at 11 mm beside it. For each body
acceleration limit asked (``none``: the planner's default, no limit) this runs
the full 10% incline maneuver at friction 0.88, 0.9 and 0.92 and 0.98, 1 and
1.02 of its length, the blocks maneuver squeezed into 2.8-3.2 s (the test's
3 s) and the full 22 s blocks maneuver at 0.98, 1 and 1.02 of its length, at
the same frictions, and prints how many runs keep the largest stance slip
within 10 mm, their median, and how many fell (anything but a foot touched
the ground). ``--compliance`` feeds the servos' static deflection forward
(``closed_loop(..., compliance=True)``); ``--touchdown-height H`` lowers the
swings fast to ``H`` metres over their footholds instead of the closed loop's
``TOUCHDOWN_HEIGHT`` (1 is the whole lowering, as before it: a swing never
starts a metre up)::

    python bench/physics_spread.py [none 1 2 ...] [--compliance] [--touchdown-height H]
"""

import sys

import numpy as np

import pentapod_kin as pk
from pentapod_kin.gait import GaitParams
from pentapod_kin.physics import LIMITS, closed_loop
from pentapod_kin.physics.qualification import CASES

FRICTIONS = (0.88, 0.9, 0.92)
BLOCKS = CASES["blocks-20mm"].seconds
#: Label: (case, the maneuver's durations, seconds).
VARIANTS = {
    "incline-10pct": ("incline-10pct",
                      tuple(CASES["incline-10pct"].seconds * f for f in (0.98, 1.0, 1.02))),
    "blocks-20mm": ("blocks-20mm", (2.8, 2.9, 3.0, 3.1, 3.2)),
    "blocks-20mm, 22 s": ("blocks-20mm", tuple(BLOCKS * f for f in (0.98, 1.0, 1.02))),
}


def spread(label, params, compliance=False):
    """Largest stance slip (mm) and whether it fell, for every variant of ``label``."""
    name, durations = VARIANTS[label]
    case = CASES[name]
    runs = [closed_loop(pk.Robot(), case.commands(seconds), terrain=case.terrain,
                        friction=friction, params=params, compliance=compliance).summary()
            for seconds in durations for friction in FRICTIONS]
    return np.array([r["slip_max_mm"] for r in runs]), sum(r["fell"] for r in runs)


def main(limits, compliance=False, touchdown_height=None):
    for limit in limits:
        accel = None if limit == "none" else float(limit)
        params = GaitParams(max_acceleration=accel, touchdown_height=touchdown_height)
        for label in VARIANTS:
            s, fell = spread(label, params, compliance)
            ok = int((s <= LIMITS["slip_max_mm"]).sum())
            print(f"max_acceleration {limit}: {label}: {ok} of {s.size} within "
                  f"{LIMITS['slip_max_mm']:g} mm, median {np.median(s):.1f} mm "
                  f"(range {s.min():.1f}-{s.max():.1f}), {fell} fell", flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    height = None
    if "--touchdown-height" in args:
        at = args.index("--touchdown-height")
        height = float(args[at + 1])
        del args[at:at + 2]
    limits = [a for a in args if a != "--compliance"]
    main(limits or ["none", "1", "2"], "--compliance" in args, height)
