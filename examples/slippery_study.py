"""Regenerate the slippery-ground study that examples/plot_slippery.py plots (a few minutes).

Do five legs walk better than four or six on slippery ground? Three robots
with the same leg and the same total mass (1.5 kg), DS3218-class servos,
closed loop in MuJoCo (:mod:`pentapod_kin.physics`) with the qualification's
gait (:func:`~pentapod_kin.physics.qualification.physical_params`: the body's
acceleration limited to 1 m/s^2), walking forward at 0.1 m/s and turning at
0.5 rad/s for 4 s each, on sliding friction 0.2, 0.3, 0.5 and 0.9::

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

rows = []
for name, (robot, disabled) in ROBOTS.items():
    for maneuver, command in MANEUVERS.items():
        commands = np.tile(command, (round(SECONDS / DT), 1))
        for friction in FRICTIONS:
            run = physics.closed_loop(robot, commands, DT, friction=friction,
                                      disabled_legs=disabled, params=physical_params(disabled))
            s = run.summary()
            key = "distance_m" if maneuver == "walk" else "turn_deg"
            planned, achieved = abs(s[f"planned_{key}"]), abs(s[f"achieved_{key}"])
            rows.append({"robot": name, "maneuver": maneuver, "friction": friction,
                         "success": not run.failures(), "fell": s["fell"],
                         "planned": round(planned, 4), "achieved": round(achieved, 4),
                         "ratio": round(achieved / planned, 4),
                         "slip_max_mm": round(s["slip_max_mm"], 2),
                         "slip_median_mm": round(s["slip_median_mm"], 2),
                         "min_margin_mm": round(1000 * s["min_margin_m"], 1),
                         "max_roll_pitch_deg": round(s["max_roll_pitch_deg"], 2),
                         "failures": "; ".join(run.failures())})
            print(rows[-1], flush=True)
OUT.parent.mkdir(exist_ok=True)
with OUT.open("w", newline="", encoding="utf-8") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print(f"wrote {OUT}")
