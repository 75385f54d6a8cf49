"""Servo timing: calibration, pulse widths, the two-timer PWM schedule, slew limits.

The report (section 3.7) drives 15 hobby servos from plain digital pins with
two timers. Timer 1 interrupts at 50 Hz (the 20 ms frame) and sets every pin
high; timer 2 is re-armed after each of its interrupts with the gap to the next
pin that must fall, in sorted order, and pins that fall together are lowered in
one interrupt. A servo reads the width of its pulse: 1 ms is 0 degrees and 2 ms
is 180 degrees.

Shape rule: joint angles (the report's ``theta, phi, alpha``, radians) and the
pulse widths of the joints' servos (microseconds) are ``(..., n_legs, 3)``;
pulses in channel order are ``(..., n_channels)`` with ``n_channels = 3 *
n_legs``; a :class:`Schedule` is built for one frame from a 1-D
``(n_channels,)`` vector. Leading axes are the batch. Times are in microseconds
because that is the unit of the hardware; angles stay in radians.

Calibration of one servo (see :class:`ServoMap`)::

    servo_angle = offset + direction * joint_angle           # radians, 0..pi
    pulse_us    = at_0_us + (at_180_us - at_0_us) * servo_angle / pi + trim_us

Unlike the batch kinematics, this layer is the last step before hardware: an
angle outside its joint limits (or NaN) raises ``ValueError`` naming the leg and
joint, so nothing out of range is ever sent silently.

A control loop that rebuilds the frame every tick keeps a :class:`ServoFrame`:
the same pulses and events as :meth:`ServoMap.channel_pulses_us` and
:func:`two_timer_schedule`, in one compiled call into arrays it reuses, and
the :class:`Schedule` object on request.

:mod:`~pentapod_kin.servo.catalogue` holds the published ratings of common
hobby servos (:data:`SERVOS`, :func:`get_servo`), the one table the design
analysis and the robot models read.
"""

from __future__ import annotations

from ..robot import JOINT_NAMES
from .budget import FU3_ANGLE_TOLERANCE, TimingBudget, timing_error_budget
from .calibration import pulse_us_from_servo_angle, servo_angle_from_pulse_us
from .catalogue import SERVOS, Servo, get_servo
from .frame import ServoFrame
from .interrupt import ATMEGA2560_INTERRUPT, InterruptModel
from .schedule import InterruptTable, Schedule, timer_tick_us, two_timer_schedule
from .servo_map import ServoMap
from .slew import SlewStep, slew_limit, slew_max_step

__all__ = [
    "ATMEGA2560_INTERRUPT",
    "FU3_ANGLE_TOLERANCE",
    "InterruptModel",
    "InterruptTable",
    "JOINT_NAMES",
    "SERVOS",
    "Schedule",
    "Servo",
    "ServoFrame",
    "ServoMap",
    "SlewStep",
    "TimingBudget",
    "pulse_us_from_servo_angle",
    "servo_angle_from_pulse_us",
    "slew_limit",
    "slew_max_step",
    "get_servo",
    "timer_tick_us",
    "timing_error_budget",
    "two_timer_schedule",
]
