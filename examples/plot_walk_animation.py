"""Walking animation
===================

The default robot walks forward, sidesteps while turning, then turns on the
spot, drawn in 3-D like the report's Figures 14-19: the round body, each leg as
its three segments, the neutral foot positions in orange, the footprints and
the support polygon. Writes ``walk.gif`` in the working folder.
"""

# %%
import matplotlib

matplotlib.use("Agg")

import numpy as np

import pentapod_kin as pk
from pentapod_kin.gait import simulate
from pentapod_kin.plotting import animate_walk

# %%
DT = 0.01
SEGMENTS = [(2.0, (0.15, 0.0, 0.0)), (2.0, (0.0, 0.1, 0.3)), (2.0, (0.0, 0.0, 0.8))]
robot = pk.Robot()
commands = np.concatenate([np.tile(c, (int(round(s / DT)), 1)) for s, c in SEGMENTS])
traj = simulate(robot, commands, dt=DT)

# %%
anim = animate_walk(robot, traj, fps=12)
anim.save("walk.gif", writer="pillow", fps=12)
print(f"wrote walk.gif ({traj.t[-1]:.0f} s walk, minimum margin {traj.margin.min() * 1e3:.0f} mm)")

# sphinx_gallery_thumbnail_path = "images/walk.gif"
# %%
# The animation this writes (every third frame, shrunk by ``docs/make_gallery.py``;
# the site does not run this example, which takes about 20 s):
#
# .. image:: /images/walk.gif
#    :alt: the walk in 3-D
