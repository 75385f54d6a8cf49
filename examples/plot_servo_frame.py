"""
One 20 ms servo frame of a walking pose: the two-timer PWM scheme
==================================================================

The 15 control signals of the default robot for one pose of a walk, like the
report's Figure 23: timer 1 sets every pin high at the frame start; timer 2
then fires at each distinct pulse width, in sorted order, and lowers the pins
due then (pins that fall together share one interrupt). The left panel shows
the whole frame, the right one zooms onto 0.95..2.05 ms, the servos' 1..2 ms range.

Run headless from the repository root; it writes ``servo_frame.png`` in the
working folder::

    MPLBACKEND=Agg python examples/plot_servo_frame.py
"""

# %%
# A walking pose: the body shifted 25 mm forward, 15 mm left and turned 8
# degrees over its feet, with leg 2 lifted 30 mm in its swing.
import math
import string

import matplotlib.pyplot as plt
import numpy as np

import pentapod_kin as pk
from pentapod_kin.servo import JOINT_NAMES, ServoMap, timing_error_budget, two_timer_schedule

robot = pk.Robot()
yaw = math.radians(8.0)
turn = np.array([[math.cos(yaw), math.sin(yaw), 0.0], [-math.sin(yaw), math.cos(yaw), 0.0],
                 [0.0, 0.0, 1.0]])
feet = (robot.neutral_feet - [0.025, 0.015, 0.0]) @ turn.T
feet[2, 2] += 0.03
angles, ok = pk.inverse(robot, feet)
assert ok.all(), "the pose must be reachable"

# %%
# Calibration (defaults: each joint's limits centred in one servo's 180 degrees,
# 1000..2000 us) and the schedule on a 16 MHz timer with prescaler 8 (0.5 us tick).
servos = ServoMap(robot)
pulses = servos.channel_pulses_us(angles)
schedule = two_timer_schedule(pulses)
table = schedule.interrupt_table(timer_hz=16e6, prescaler=8)
budget = timing_error_budget(servos)

print("channel  leg joint   angle(deg)  pulse(us)  falls at event")
for leg, joint in np.ndindex(robot.n_legs, 3):
    channel = servos.channels[leg, joint]
    print(f"{channel:7d}  {leg:3d} {JOINT_NAMES[joint]:>5}  "
          f"{math.degrees(angles[leg, joint]):10.2f}  {pulses[channel]:9.2f}  "
          f"{string.ascii_uppercase[1 + schedule.event_of_channel[channel]]}")
print("\nevent  time(us)  period(ticks)  pins")
for k, (time, period, mask, pins) in enumerate(zip(schedule.times_us, table.periods_ticks,
                                                   table.pin_masks, schedule.pins,
                                                   strict=True)):
    print(f"{string.ascii_uppercase[1 + k]:>5}  {time:8.1f}  {period:13d}  {pins} "
          f"mask {int(mask):#06x}")
print(f"idle {schedule.idle_us:.1f} us; worst timing error {schedule.max_error_us:.3f} us; "
      f"budget {math.degrees(budget.worst_angle_error_rad):.3f} deg (FU3: 5 deg)")

# %%
# The waveforms, drawn from :meth:`Schedule.waveform` on a 0.5 us grid from the
# end of the previous frame to the start of the next (the frame repeats).
t = np.arange(-400.0, schedule.frame_us + 400.0, 0.5)
high = schedule.waveform(t)
n = servos.n_channels
labels = [f"ch {servos.channels[leg, joint]}: leg {leg} {JOINT_NAMES[joint]}"
          for leg, joint in np.ndindex(robot.n_legs, 3)]  # leg-major = channel order

fig, (ax_frame, ax_zoom) = plt.subplots(
    1, 2, figsize=(13, 7.5), sharey=True, gridspec_kw={"width_ratios": [1, 2.6]}
)
for ax, (t0, t1) in ((ax_frame, (-0.4, 20.4)), (ax_zoom, (0.95, 2.05))):
    for c in range(n):
        y = n - 1 - c
        ax.plot(t / 1000.0, y + 0.7 * high[:, c], color=f"C{c // 3}", lw=1.2,
                drawstyle="steps-post")
    for frame_start in (0.0, schedule.frame_us / 1000.0):
        ax.axvline(frame_start, color="k", lw=1.5)
    for time in schedule.times_us / 1000.0:
        ax.axvline(time, color="0.45", lw=0.8, ls="--")
    ax.set_xlim(t0, t1)
    ax.set_xlabel("time from the timer-1 interrupt (ms)")

ax_frame.set_yticks(np.arange(n), labels[::-1])
ax_frame.set_ylim(-0.5, n + 1.2)
ax_frame.text(2.6, n + 0.1, "A: timer 1, all pins high\n(then timer 2, B..)", fontsize=8,
              va="bottom")
ax_frame.text(11.0, n - 0.4, f"timer 2 off: {schedule.idle_us / 1000:.2f} ms idle", fontsize=8,
              va="bottom", ha="center")
ax_frame.set_title("whole 20 ms frame")
for k, time in enumerate(schedule.times_us / 1000.0):
    ax_zoom.text(time, n - 0.15 + 0.4 * (k % 3), string.ascii_uppercase[1 + k], fontsize=9,
                 ha="center", va="bottom", color="0.25")
ax_zoom.set_title(
    f"zoom: {schedule.n_events} timer-2 events (B..), tick {schedule.tick_us} us, "
    f"pins falling together share one"
)
fig.suptitle(
    "Two-timer servo control of the default pentapod, one walking pose "
    "(solid: timer 1, dashed: timer 2)"
)
fig.tight_layout()
fig.savefig("servo_frame.png", dpi=110)
print("wrote servo_frame.png")
