"""Body-pose workspace of the default pentapod
============================================

How far the body can tilt and shift with every foot planted at its neutral
point: the roll-pitch envelope at three body heights, and the reachable x-y
shift at the standing height (by reach alone, and keeping the gait's
stability margin). Writes ``pose_workspace.png`` in the working folder.
"""

# %%
import matplotlib

matplotlib.use("Agg")

import numpy as np

import pentapod_kin as pk
from pentapod_kin.plotting import plot_pose_envelope
from pentapod_kin.workspace import pose_limits

# %%
robot = pk.Robot()
fig = plot_pose_envelope(robot)
fig.savefig("pose_workspace.png", dpi=110)
stand = [0.0, 0.0, robot.stand_height, 0.0, 0.0, 0.0]
feet = robot.neutral_feet + [0.0, 0.0, robot.stand_height]
pitch = pose_limits(robot, stand, feet, [0, 0, 0, 0, 1, 0])
print(f"wrote pose_workspace.png (nose-down pitch up to {np.degrees(pitch):.1f} degrees)")
