"""Servo firmware for the robot's microcontroller, generated from a Robot.

:func:`write_project` writes a self-contained C project for avr-libc on the
ATmega2560 at 16 MHz: a ``Makefile`` (``make -C DIR`` builds
``DIR/firmware.elf`` with avr-gcc), the fixed C sources shipped with this
package and ``config.h``/``config.c`` with the robot's and its servos'
constants baked in. The firmware takes the library's pulse frame
(:func:`pentapod_kin.remote.encode_pulse_frame`) and the foot frame of
:func:`encode_foot_frame` over USART0 and drives the servos with the
two-interrupt PWM that :data:`pentapod_kin.servo.interrupt.ATMEGA2560_INTERRUPT`
describes. ``docs/firmware.md`` documents the frames, pins and timing.
"""

from __future__ import annotations

from .frames import FOOT_SYNC, encode_foot_frame
from .project import ACOS_CLAMP_FLOAT, LIMP_FRAMES, RISE_TICK, render_config, write_project

__all__ = [
    "ACOS_CLAMP_FLOAT",
    "FOOT_SYNC",
    "LIMP_FRAMES",
    "RISE_TICK",
    "encode_foot_frame",
    "render_config",
    "write_project",
]
