"""A crawl on four legs: leg 0 disabled, an 8 s walk and a 4 s turn
===================================================================

Leg 0 (pointing along x) is disabled: it is held tucked up and the other four
crawl, one foot in the air at a time, their neutral feet spread evenly round
the body (the coxas beside the gap may turn into it: ``for_disabled_legs``).
The robot walks 8 s at 0.1 m/s towards the gap, then turns 4 s at 0.5 rad/s,
at the crawl preset's 5 mm stability margin (``GaitParams.crawl``, which the
planner takes when legs are disabled). Top: the footfall diagram (leg 0 never stands).
Bottom: the body path, footprints and body outline every second. Writes
``plot_crawl.png`` in the working folder.
"""

# %%
import matplotlib

matplotlib.use("Agg")

import math

import numpy as np

import pentapod_kin as pk
from pentapod_kin.gait import simulate
from pentapod_kin.plotting import plot_gait

DT = 0.01
DISABLED = (0,)
SEGMENTS = [  # (seconds, (vx, vy, wz))
    (8.0, (0.1, 0.0, 0.0)),
    (4.0, (0.0, 0.0, 0.5)),
]

# %%
robot = pk.Robot().for_disabled_legs(DISABLED)
commands = np.concatenate([np.tile(c, (int(round(s / DT)), 1)) for s, c in SEGMENTS])
traj = simulate(robot, commands, dt=DT, disabled_legs=DISABLED)
walk_end = int(round(SEGMENTS[0][0] / DT))
print(f"walked {np.hypot(*traj.body[walk_end, :2]):.3f} m in 8 s, turned "
      f"{math.degrees(traj.body[-1, 5] - traj.body[walk_end, 5]):.1f} deg in 4 s, "
      f"minimum margin {traj.margin.min() * 1e3:.1f} mm")

# %%
fig = plot_gait(robot, traj, segments=np.cumsum([s for s, _ in SEGMENTS])[:-1])
fig.savefig("plot_crawl.png", dpi=110)
print("wrote plot_crawl.png")
