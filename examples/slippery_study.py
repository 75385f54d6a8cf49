"""Regenerate the slippery-ground study that examples/plot_slippery.py plots (about a minute).

Do five legs walk better than four or six on slippery ground? Three robots
with the same leg and the same total mass (1.5 kg), DS3218-class servos,
closed loop in MuJoCo (:mod:`pentapod_kin.physics`) with the qualification's
gait (:func:`~pentapod_kin.physics.qualification.physical_params`: the body's
acceleration limited to 1 m/s^2), walking forward at 0.1 m/s and turning at
0.5 rad/s for 4 s each, on sliding friction 0.2, 0.3, 0.5 and 0.9. One run's
largest stance slip moves by millimetres with any small change, so each cell
is three runs, at 0.98, 1 and 1.02 times its friction: the figures are the
medians of each over the three, ``passed`` counts the runs that pass every
qualification check and ``success`` is all three::

    MUJOCO_GL=osmesa python examples/slippery_study.py   # writes examples/data/slippery.csv
"""

import csv
import pathlib

import numpy as np

import pentapod_kin as pk
from pentapod_kin import physics
from pentapod_kin.gait import crawl_robot
from pentapod_kin.physics.qualification import physical_params

OUT = pathlib.Path(__file__).parent / "data" / "slippery.csv"
FRICTIONS = (0.2, 0.3, 0.5, 0.9)
SECONDS, DT = 4.0, 0.01
MANEUVERS = {"walk": (0.1, 0.0, 0.0), "turn": (0.0, 0.0, 0.5)}
ROBOTS = {
    "pentapod, leg 0 disabled": (crawl_robot(pk.Robot(), (0,)), (0,)),
    "pentapod": (pk.Robot(), ()),
    "hexapod": (pk.Robot(n_legs=6), ()),
}

#: The three runs of a cell, at these multiples of its friction.
SPREAD = (0.98, 1.0, 1.02)


def cell(robot, disabled, command, friction, maneuver):
    """One row: the median over the three runs of each figure, and how many passed."""
    key = "distance_m" if maneuver == "walk" else "turn_deg"
    figures, failures = [], []
    commands = np.tile(command, (round(SECONDS / DT), 1))
    for factor in SPREAD:
        run = physics.closed_loop(robot, commands, DT, friction=factor * friction,
                                  disabled_legs=disabled, params=physical_params(disabled))
        s = run.summary()
        planned, achieved = abs(s[f"planned_{key}"]), abs(s[f"achieved_{key}"])
        figures.append((planned, achieved, achieved / planned, s["slip_max_mm"],
                        s["slip_median_mm"], 1000 * s["min_margin_m"], s["max_roll_pitch_deg"],
                        s["fell"]))
        failures.append(run.failures())
    med = np.median(np.array(figures, dtype=float), axis=0)
    passed = sum(not f for f in failures)
    return {"success": passed == len(SPREAD), "passed": passed,
            "fell": any(f[-1] for f in figures), "planned": round(med[0], 4),
            "achieved": round(med[1], 4), "ratio": round(med[2], 4),
            "slip_max_mm": round(med[3], 2), "slip_median_mm": round(med[4], 2),
            "min_margin_mm": round(med[5], 1), "max_roll_pitch_deg": round(med[6], 2),
            "failures": " | ".join("; ".join(f) for f in failures if f)}


rows = []
for name, (robot, disabled) in ROBOTS.items():
    for maneuver, command in MANEUVERS.items():
        for friction in FRICTIONS:
            rows.append({"robot": name, "maneuver": maneuver, "friction": friction,
                         **cell(robot, disabled, command, friction, maneuver)})
            print(rows[-1], flush=True)
OUT.parent.mkdir(exist_ok=True)
with OUT.open("w", newline="", encoding="utf-8") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print(f"wrote {OUT}")
