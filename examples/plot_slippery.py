"""Slippery ground: four, five or six legs in physics
======================================================

The report asks: "Do five legs provide more stability when walking on slippery
surfaces? Can the robot still work without some of its legs?" Three robots
with the same leg and the same total mass (1.5 kg) and DS3218-class servos,
closed loop in MuJoCo (:mod:`pentapod_kin.physics`), walk forward at 0.1 m/s
and turn at 0.5 rad/s for 4 s each on sliding friction 0.2, 0.3, 0.5 and 0.9:
the default pentapod, the pentapod with leg 0 disabled (four legs crawling)
and a round hexapod. Panels: the largest slip of any stance phase (the 10 mm
limit dashed), the median slip (3 mm limit), achieved over planned distance
or turn, and the planner's smallest static margin. Filled markers: the run
passes every qualification check; no robot fell in any run. Each point is the
median of three runs, at 0.98, 1 and 1.02 times the friction.

The study is cached in ``examples/data/slippery.csv`` (about a minute to
rerun: ``MUJOCO_GL=osmesa python examples/slippery_study.py``). Writes
``plot_slippery.png`` in the working folder.
"""

# %%
import matplotlib

matplotlib.use("Agg")

import csv
import pathlib

import matplotlib.pyplot as plt

DATA = pathlib.Path(__file__).parent / "data" / "slippery.csv"
with DATA.open(encoding="utf-8") as f:
    rows = list(csv.DictReader(f))
robots = list(dict.fromkeys(r["robot"] for r in rows))
panels = [("slip_max_mm", "largest stance slip, mm", 10.0),
          ("slip_median_mm", "median stance slip, mm", 3.0),
          ("ratio", "achieved / planned", None),
          ("min_margin_mm", "smallest static margin, mm", None)]
fig, axes = plt.subplots(2, 4, figsize=(15, 6.5), sharex=True)
for row, maneuver in enumerate(("walk", "turn")):
    for col, (key, label, limit) in enumerate(panels):
        ax = axes[row, col]
        for k, robot in enumerate(robots):
            runs = [r for r in rows if r["robot"] == robot and r["maneuver"] == maneuver]
            mu = [float(r["friction"]) for r in runs]
            ax.plot(mu, [float(r[key]) for r in runs], "-", color=f"C{k}",
                    label=robot if row == col == 0 else None)
            for r in runs:
                ax.plot(float(r["friction"]), float(r[key]), "o", color=f"C{k}",
                        mfc=f"C{k}" if r["success"] == "True" else "white")
        if limit is not None:
            ax.axhline(limit, color="k", ls="--", lw=0.8)
        ax.set_title(f"{maneuver}: {label}", fontsize=10)
        ax.grid(alpha=0.3)
        if row == 1:
            ax.set_xlabel("sliding friction")
axes[0, 0].legend(fontsize=8)
fig.suptitle("Walking (0.1 m/s) and turning (0.5 rad/s) on slippery ground, DS3218 servos, "
             "closed loop in MuJoCo (filled: passes every check)")
fig.tight_layout()
fig.savefig("plot_slippery.png", dpi=100)
print("wrote plot_slippery.png")
