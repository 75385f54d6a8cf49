"""The serial link from the teleop server to the robot's microcontroller.

Each control tick, :class:`PulseLink` turns the planner's joint angles into the
15 servo pulse widths of a :class:`~pentapod_kin.servo.ServoMap` and writes them
as one pulse frame (:func:`pentapod_kin.remote.encode_pulse_frame`). A frame
that would carry a bad pulse is never sent, and a busy port drops the frame
rather than stall the control loop: both are counted. :func:`open_serial`
opens the port (pyserial, any of its URLs).
"""

from __future__ import annotations

from collections.abc import MutableMapping
from typing import Any

import numpy as np

from .remote import encode_pulse_frame

__all__ = ["PulseLink", "open_serial"]


class PulseLink:
    """Writes each tick's servo pulses to an open port as numbered pulse frames.

    Parameters
    ----------
    port : object
        An open port: ``write(bytes)`` (e.g. from :func:`open_serial`).
    servo_map : ServoMap
        The servos' calibration (angles to pulse widths, channel order).
    drops : mutable mapping of str to int
        Where failed writes are counted, under ``"serial_errors"``.
    """

    def __init__(self, port: Any, servo_map: Any, drops: MutableMapping[str, int]) -> None:
        self.port = port
        self.servo_map = servo_map
        self._drops = drops
        self._seq = 0

    def send(self, angles: np.ndarray) -> None:
        """Write one pulse frame for ``angles`` (n_legs, 3); count it if it cannot go."""
        try:
            frame = encode_pulse_frame(self._seq, self.servo_map.channel_pulses_us(angles))
            self.port.write(frame)
        except (ValueError, OSError):  # never send a bad pulse; a busy port drops the frame
            self._drops["serial_errors"] += 1
            return
        self._seq = (self._seq + 1) % 65536


def open_serial(port: str, baud: int, dt: float) -> Any:
    """Open a serial port (any pyserial URL, e.g. ``/dev/ttyUSB0`` or ``loop://``).

    Parameters
    ----------
    port : str
    baud : int
        Baud rate.
    dt : float
        Control period, seconds: a write may block at most this long.

    Returns
    -------
    serial.Serial

    Raises
    ------
    ImportError
        If pyserial is not installed.
    OSError
        If the port cannot be opened (``serial.SerialException`` is one).
    """
    try:
        import serial
    except ImportError:
        raise ImportError("--serial needs pyserial: python -m pip install pyserial") from None
    return serial.serial_for_url(port, baudrate=baud, timeout=0, write_timeout=dt)
