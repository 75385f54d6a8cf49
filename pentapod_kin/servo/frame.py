"""The servo frame of a control tick, rebuilt in place: angles to pulses to timer-2 events.

:meth:`ServoMap.channel_pulses_us <pentapod_kin.servo.ServoMap.channel_pulses_us>`
followed by :func:`~pentapod_kin.servo.two_timer_schedule` checks its options
and builds new read-only arrays and a :class:`~pentapod_kin.servo.Schedule`
each call, some tens of microseconds. A control loop calls them with the same
options every tick, so :class:`ServoFrame` checks the options once and runs
both steps as two compiled kernels into arrays it keeps: the same numbers, bit
for bit, in a few microseconds. :meth:`ServoFrame.schedule` still gives the
:class:`~pentapod_kin.servo.Schedule` of the frame for whoever wants the object.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._arrays import as_leg_batch
from .._core._typed_call import TypedCall
from .._scalars import non_negative, positive
from ._checks import readonly
from ._kernels import frame_kernel
from .schedule import Schedule, _valid_range, two_timer_schedule
from .servo_map import ServoMap, _check_servo_map

__all__ = ["ServoFrame"]


def _view(buffer: np.ndarray) -> np.ndarray:
    """Return a read-only view of ``buffer``, which the kernels go on writing."""
    return readonly(buffer.view())


class ServoFrame:
    """One frame of servo signals, updated from joint angles each control tick.

    Parameters
    ----------
    servo_map : ServoMap
    frame_us, tick_us, min_gap_us, valid_us
        As :func:`~pentapod_kin.servo.two_timer_schedule` (an ideal
        interrupt: no interrupt model).

    Attributes
    ----------
    pulses_us : ndarray, shape (n_channels,)
        Pulse widths in channel order, as ``servo_map.channel_pulses_us``.
    fall_us : ndarray, shape (n_channels,)
        When each channel falls, as :attr:`Schedule.fall_us`.
    event_of_channel : ndarray of intp, shape (n_channels,)
        As :attr:`Schedule.event_of_channel`.

    These are read-only views that each :meth:`update` rewrites.

    Raises
    ------
    TypeError
        If ``servo_map`` is not a ServoMap.
    ValueError
        If a timing option is out of range, as for ``two_timer_schedule``.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.servo import ServoFrame, ServoMap
    >>> robot = pk.Robot()
    >>> frame = ServoFrame(ServoMap(robot))
    >>> n_events = frame.update(pk.inverse(robot, robot.neutral_feet)[0])
    >>> frame.times_us.shape == (n_events,)
    True
    """

    def __init__(self, servo_map: ServoMap, frame_us: float = 20000.0, tick_us: float = 0.5,
                 min_gap_us: float = 0.0,
                 valid_us: tuple[float, float] = (500.0, 2500.0)) -> None:
        self.servo_map = _check_servo_map(servo_map)
        self.frame_us = positive(frame_us, "frame_us")
        self.tick_us = positive(tick_us, "tick_us")
        self.min_gap_us = non_negative(min_gap_us, "min_gap_us")
        self._valid = _valid_range(valid_us, self.frame_us, self.tick_us, self.min_gap_us)
        n = servo_map.n_channels
        m = servo_map
        self._servos = np.stack([m._gain, m._bias, m._lo, m._hi, m._pulse_lo, m._pulse_hi])
        # pulses, fall times, ticks, event ticks, event times, periods; order, events
        self._floats = np.zeros((6, n))
        self._ints = np.zeros((2, n), dtype=np.intp)
        self._shape = (servo_map.robot.n_legs, 3)
        self._n_events = 0
        # the kernel of every update, bound to its types: one for read-only angles, one
        # for writeable (all that varies once update's checks pass; unaligned angles, rare,
        # go through the dispatcher)
        self._frame_kernels = (TypedCall(frame_kernel), TypedCall(frame_kernel))
        self.pulses_us = _view(self._floats[0])
        self.fall_us = _view(self._floats[1])
        self.event_of_channel = _view(self._ints[1])

    def update(self, angles: Any) -> int:
        """Rebuild the frame for joint angles ``angles``.

        Parameters
        ----------
        angles : array-like, shape (n_legs, 3)
            ``(theta, phi, alpha)`` per leg, radians.

        Returns
        -------
        int
            The number of timer-2 events.

        Raises
        ------
        TypeError, ValueError
            As ``channel_pulses_us`` and ``two_timer_schedule`` (an angle outside
            its limits, a pulse outside ``valid_us``, a wrong shape); the frame
            is then left unusable until an update succeeds.
        """
        a = angles
        if not (type(a) is np.ndarray and a.dtype == np.float64 and a.shape == self._shape
                and a.flags.c_contiguous):
            a = as_leg_batch(angles, self._shape[0], "angles")
            if a.ndim != 2:
                raise ValueError(f"angles must have shape {self._shape}, got shape {a.shape}")
            a = np.ascontiguousarray(a, dtype=np.float64)
        self._n_events = 0
        lo, hi = self._valid
        flags = a.flags
        kernel = self._frame_kernels[flags.writeable].call if flags.aligned else frame_kernel
        n_events = kernel(a[None], self._servos, self.servo_map.channels, self.tick_us,
                          self.min_gap_us, lo, hi, self._floats, self._ints)
        if n_events < 0:
            self.servo_map.channel_pulses_us(a)  # raises, naming the first angle outside
        if n_events == 0:
            self.schedule()  # raises, naming the first pulse outside valid_us
        self._n_events = n_events
        return n_events

    @property
    def n_events(self) -> int:
        """Number of timer-2 events of the last update (0 before the first)."""
        return self._n_events

    @property
    def times_us(self) -> np.ndarray:
        """Timer-2 event times, as :attr:`Schedule.times_us` (read-only view)."""
        return readonly(self._floats[4, :self._n_events])

    @property
    def periods_us(self) -> np.ndarray:
        """Timer-2 periods, as :attr:`Schedule.periods_us` (read-only view)."""
        return readonly(self._floats[5, :self._n_events])

    def schedule(self) -> Schedule:
        """Build the :class:`Schedule` of the current pulses (a new object, its own arrays).

        Returns
        -------
        Schedule
            ``two_timer_schedule(self.pulses_us, ...)`` with this frame's options.
        """
        return two_timer_schedule(self._floats[0].copy(), self.frame_us, self.tick_us,
                                  self.min_gap_us, self._valid)
