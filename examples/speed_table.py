"""Speed table: the maximum sustained speed in 12 directions and the turning rate.

For each heading (30 degrees apart) the default robot is commanded straight
walks at a range of speeds from standstill; the sustained speed of a command is
the mean achieved speed over the last ``MEASURE`` seconds of a ``DURATION``
second walk (the first steps excluded), and the table gives the best command
for each heading. The turning rate is measured the same way for turns on the
spot. Prints a markdown table. Run::

    python examples/speed_table.py
"""

# %%
import math

import numpy as np

import pentapod_kin as pk
from pentapod_kin.gait import simulate

DT = 0.01
DURATION = 20.0
MEASURE = 10.0
SPEEDS = np.arange(0.10, 0.351, 0.01)
TURN_RATES = np.arange(0.5, 3.01, 0.1)


def sustained(robot, command):
    """Mean achieved (speed, turn rate) over the last MEASURE seconds, and the
    time to cover 1 m (or turn 90 degrees) from standstill."""
    ticks = int(round(DURATION / DT))
    traj = simulate(robot, np.tile(command, (ticks, 1)), dt=DT)
    last = int(round(MEASURE / DT))
    start, end = traj.body[-last - 1], traj.body[-1]
    speed = math.hypot(*(end[:2] - start[:2])) / MEASURE
    rate = abs(end[5] - start[5]) / MEASURE
    travelled = np.hypot(traj.body[:, 0], traj.body[:, 1])
    metre = traj.t[np.argmax(travelled >= 1.0)] if travelled[-1] >= 1.0 else math.nan
    turned = np.abs(traj.body[:, 5])
    quarter = traj.t[np.argmax(turned >= math.pi / 2)] if turned[-1] >= math.pi / 2 else math.nan
    return speed, rate, metre, quarter, traj.margin.min()


# %%
robot = pk.Robot()
print("| heading (deg) | best command (m/s) | sustained speed (m/s) | 1 m from standstill (s) "
      "| min margin (mm) |")
print("|---:|---:|---:|---:|---:|")
speeds = []
for heading_deg in range(0, 360, 30):
    h = math.radians(heading_deg)
    best = max(
        ((v, *sustained(robot, [v * math.cos(h), v * math.sin(h), 0.0])) for v in SPEEDS),
        key=lambda row: row[1],
    )
    speeds.append(best[1])
    command, speed, _, metre, _, margin = best
    print(f"| {heading_deg} | {command:.2f} | {speed:.3f} | {metre:.2f} | {1e3 * margin:.1f} |")
print(f"\nSlowest heading: {min(speeds):.3f} m/s; mean over headings: {np.mean(speeds):.3f} m/s.")

best = max(((w, *sustained(robot, [0.0, 0.0, w])) for w in TURN_RATES), key=lambda row: row[2])
print(f"\nTurning on the spot: best command {best[0]:.1f} rad/s sustains {best[2]:.2f} rad/s "
      f"({math.degrees(best[2]):.0f} deg/s); 90 degrees from standstill in {best[4]:.2f} s; "
      f"min margin {1e3 * best[5]:.1f} mm.")
