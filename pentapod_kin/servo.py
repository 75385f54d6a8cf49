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
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._arrays import as_leg_batch, check_robot
from .robot import JOINT_NAMES, Robot

__all__ = [
    "FU3_ANGLE_TOLERANCE",
    "InterruptTable",
    "JOINT_NAMES",
    "Schedule",
    "ServoMap",
    "SlewStep",
    "TimingBudget",
    "pulse_us_from_servo_angle",
    "servo_angle_from_pulse_us",
    "slew_limit",
    "slew_max_step",
    "timer_tick_us",
    "timing_error_budget",
    "two_timer_schedule",
]

#: FU3 of the report: every servo within 5 degrees of its computed angle, radians.
FU3_ANGLE_TOLERANCE = math.radians(5.0)



#: Slack, in microseconds, for a joint limit mapped onto the edge of its pulse
#: range: round-off of the affine calibration, far below any timer tick.
_EDGE_SLACK_US = 1e-9

#: How close a period must be to a whole number of timer ticks, in ticks.
_TICK_SLACK = 1e-9

#: Pin masks are uint64: at most this many channels in an interrupt table.
_MAX_MASK_CHANNELS = 64


def _real(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array, or TypeError naming what was received."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be real numbers, got {type(value).__name__} {value!r:.60}")
    a = np.asarray(value)
    if a.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be real numbers, got dtype {a.dtype}")
    return a.astype(np.float64, copy=False)


def _finite_scalar(value: Any, name: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r:.60}")
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0):
        kind = "a positive finite" if positive else "a finite"
        raise ValueError(f"{name} must be {kind} number, got {value!r}")
    return v


def _check_endpoints(at_0_us: np.ndarray, at_180_us: np.ndarray) -> None:
    if not (np.all(np.isfinite(at_0_us)) and np.all(np.isfinite(at_180_us))):
        raise ValueError(
            f"at_0_us and at_180_us must be finite, got {at_0_us.tolist()} and "
            f"{at_180_us.tolist()}"
        )
    if np.any(at_180_us <= at_0_us):
        raise ValueError(
            "at_180_us must be greater than at_0_us (reverse a servo with direction=-1), got "
            f"{at_0_us.tolist()} and {at_180_us.tolist()}"
        )


def pulse_us_from_servo_angle(
    angle: Any, at_0_us: Any = 1000.0, at_180_us: Any = 2000.0
) -> np.ndarray:
    """Pulse width that sets a servo to an angle (the report's 1 ms = 0, 2 ms = 180 deg).

    Parameters
    ----------
    angle : array-like
        Servo angle, radians; not range-checked (a servo may travel further
        than 180 degrees; :class:`ServoMap` does the checked mapping).
    at_0_us, at_180_us : array-like, default 1000.0, 2000.0
        Pulse widths at 0 and 180 degrees, microseconds, broadcast with
        ``angle``; ``at_180_us > at_0_us``.

    Returns
    -------
    pulse_us : ndarray of float64
        Pulse widths, microseconds, of the broadcast shape.

    Raises
    ------
    TypeError
        If an argument is not real numbers.
    ValueError
        If an argument is not finite or ``at_180_us <= at_0_us``.

    Examples
    --------
    >>> import math
    >>> float(pulse_us_from_servo_angle(math.pi / 4))
    1250.0
    """
    s = _real(angle, "angle")
    lo, hi = _real(at_0_us, "at_0_us"), _real(at_180_us, "at_180_us")
    _check_endpoints(lo, hi)
    if not np.all(np.isfinite(s)):
        raise ValueError(f"angle must be finite, got {s.tolist()}")
    return lo + (hi - lo) * (s / math.pi)


def servo_angle_from_pulse_us(
    pulse_us: Any, at_0_us: Any = 1000.0, at_180_us: Any = 2000.0
) -> np.ndarray:
    """Servo angle a pulse width sets: the inverse of :func:`pulse_us_from_servo_angle`.

    Parameters
    ----------
    pulse_us : array-like
        Pulse widths, microseconds.
    at_0_us, at_180_us : array-like, default 1000.0, 2000.0
        Pulse widths at 0 and 180 degrees, microseconds; ``at_180_us > at_0_us``.

    Returns
    -------
    angle : ndarray of float64
        Servo angles, radians, of the broadcast shape.

    Raises
    ------
    TypeError, ValueError
        As :func:`pulse_us_from_servo_angle`.
    """
    p = _real(pulse_us, "pulse_us")
    lo, hi = _real(at_0_us, "at_0_us"), _real(at_180_us, "at_180_us")
    _check_endpoints(lo, hi)
    if not np.all(np.isfinite(p)):
        raise ValueError(f"pulse_us must be finite, got {p.tolist()}")
    return (p - lo) * (math.pi / (hi - lo))


def _per_servo(value: Any, name: str, n_legs: int, tail: tuple[int, ...] = ()) -> np.ndarray:
    """Return a per-servo parameter as a read-only ``(n_legs, 3, *tail)`` float64 array.

    Accepted shapes: ``tail`` (the same for every servo), ``(3, *tail)`` (per
    joint, the same for every leg) and ``(n_legs, 3, *tail)``.
    """
    a = _real(value, name)
    full = (n_legs, 3, *tail)
    if a.shape not in (tail, (3, *tail), full):
        raise ValueError(
            f"{name} must have shape {tail or '()'}, {(3, *tail)} or {full}, got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    a = np.array(np.broadcast_to(a, full), dtype=np.float64)
    a.flags.writeable = False
    return a


def _servo_name(leg: int, joint: int) -> str:
    return f"leg {leg} joint {JOINT_NAMES[joint]}"


class ServoMap:
    """Calibration between joint angles and servo pulses, one servo per joint.

    Parameters
    ----------
    robot : Robot
        The robot whose joints the servos drive; its ``joint_limits`` are the
        angles accepted.
    channels : array-like of int, shape (n_legs, 3), optional
        Output channel (pin, 0-based) of each leg's theta, phi and alpha servo:
        a permutation of ``0 .. 3*n_legs - 1``. Default leg-major,
        ``channels[leg, joint] = 3 * leg + joint``.
    offsets : array-like, shape (), (3,) or (n_legs, 3), optional
        Servo angle at joint angle 0, radians (the mounting offset). Default:
        the middle of each joint's limits sits at the servo's 90 degrees, so
        every limit span (at most 180 degrees) fits in one servo's travel.
    directions : array-like, shape (), (3,) or (n_legs, 3), optional
        +1 where the servo angle grows with the joint angle, -1 where it is
        mounted the other way round. Default +1.
    at_0_us, at_180_us : array-like, shape (), (3,) or (n_legs, 3), default 1000, 2000
        Pulse widths at servo angle 0 and 180 degrees, microseconds.
    trim_us : array-like, shape (), (3,) or (n_legs, 3), default 0
        Pulse added after the mapping, microseconds (fine calibration).
    pulse_range_us : array-like, shape (2,), (3, 2) or (n_legs, 3, 2), default (1000, 2000)
        Inclusive ``[low, high]`` pulse widths each servo accepts,
        microseconds. Every joint's limits must map inside it.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot or a parameter is not real numbers.
    ValueError
        If a parameter has the wrong shape or values, or a joint's limits map
        outside its servo's pulse range (the message names the leg and joint).

    Notes
    -----
    ``servo_angle = offset + direction * joint_angle`` and
    ``pulse_us = at_0_us + (at_180_us - at_0_us) * servo_angle / pi + trim_us``.
    With the defaults the default robot's theta (57.6..122.4 degrees) is the
    servo angle itself, 1320..1680 us.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> robot = pk.Robot()
    >>> servos = ServoMap(robot)
    >>> angles, ok = pk.inverse(robot, robot.neutral_feet)
    >>> servos.channel_pulses_us(angles).shape
    (15,)
    """

    __slots__ = (
        "robot",
        "channels",
        "offsets",
        "directions",
        "at_0_us",
        "at_180_us",
        "trim_us",
        "pulse_range_us",
        "_gain",
        "_bias",
        "_lo",
        "_hi",
        "_pulse_lo",
        "_pulse_hi",
        "_joint_of_channel",
    )

    def __init__(
        self,
        robot: Robot,
        channels: Any = None,
        offsets: Any = None,
        directions: Any = None,
        at_0_us: Any = 1000.0,
        at_180_us: Any = 2000.0,
        trim_us: Any = 0.0,
        pulse_range_us: Any = (1000.0, 2000.0),
    ) -> None:
        check_robot(robot)
        n = robot.n_legs
        channels = _channels(channels, n)
        directions = _per_servo(1.0 if directions is None else directions, "directions", n)
        if not np.all(np.abs(directions) == 1.0):
            raise ValueError(f"directions must be +1 or -1, got {directions.tolist()}")
        limits = robot.joint_limits
        if offsets is None:
            offsets = math.pi / 2 - directions * limits.mean(axis=-1)
        offsets = _per_servo(offsets, "offsets", n)
        at_0 = _per_servo(at_0_us, "at_0_us", n)
        at_180 = _per_servo(at_180_us, "at_180_us", n)
        _check_endpoints(at_0, at_180)
        trim = _per_servo(trim_us, "trim_us", n)
        pulse_range = _per_servo(pulse_range_us, "pulse_range_us", n, (2,))
        if np.any(pulse_range[..., 0] >= pulse_range[..., 1]) or np.any(pulse_range <= 0):
            raise ValueError(
                f"pulse_range_us must be [low, high] with 0 < low < high, got "
                f"{pulse_range.tolist()}"
            )

        gain = directions * (at_180 - at_0) / math.pi
        bias = pulse_us_from_servo_angle(offsets, at_0, at_180) + trim
        ends = np.sort(gain[..., None] * limits + bias[..., None], axis=-1)
        outside = (ends[..., 0] < pulse_range[..., 0] - _EDGE_SLACK_US) | (
            ends[..., 1] > pulse_range[..., 1] + _EDGE_SLACK_US
        )
        if outside.any():
            leg, joint = np.argwhere(outside)[0]
            raise ValueError(
                f"{_servo_name(leg, joint)}: its joint limits "
                f"{np.round(limits[leg, joint], 6).tolist()} rad map to pulses "
                f"{np.round(ends[leg, joint], 3).tolist()} us, outside its pulse range "
                f"{pulse_range[leg, joint].tolist()} us; change offsets, trim_us or "
                "pulse_range_us"
            )

        set_ = object.__setattr__
        set_(self, "robot", robot)
        set_(self, "channels", channels)
        set_(self, "offsets", offsets)
        set_(self, "directions", directions)
        set_(self, "at_0_us", at_0)
        set_(self, "at_180_us", at_180)
        set_(self, "trim_us", trim)
        set_(self, "pulse_range_us", pulse_range)
        set_(self, "_gain", gain)
        set_(self, "_bias", bias)
        set_(self, "_lo", np.ascontiguousarray(limits[..., 0]))
        set_(self, "_hi", np.ascontiguousarray(limits[..., 1]))
        set_(self, "_pulse_lo", np.ascontiguousarray(pulse_range[..., 0]))
        set_(self, "_pulse_hi", np.ascontiguousarray(pulse_range[..., 1]))
        order = np.argsort(channels.ravel())
        identity = bool(np.array_equal(order, np.arange(order.size)))
        set_(self, "_joint_of_channel", None if identity else order)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"ServoMap is frozen; cannot set {name!r}")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ServoMap):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]  # equal maps compare by value

    def __repr__(self) -> str:
        return f"ServoMap({self.robot!r}, n_channels={self.n_channels})"

    @property
    def n_channels(self) -> int:
        """Number of servo channels, ``3 * robot.n_legs``."""
        return self.channels.size

    def check(self, angles: Any) -> np.ndarray:
        """Which joint angles are inside their limits (inclusive), without raising.

        Parameters
        ----------
        angles : array-like, shape (..., n_legs, 3)
            ``(theta, phi, alpha)`` per leg, radians.

        Returns
        -------
        ok : ndarray of bool, shape (..., n_legs, 3)
            False where an angle is outside ``robot.joint_limits`` or NaN.

        Raises
        ------
        TypeError, ValueError
            If ``angles`` is not real numbers of shape ``(..., n_legs, 3)``.
        """
        return self._in_limits(as_leg_batch(angles, self.robot.n_legs, "angles"))

    def _in_limits(self, a: np.ndarray) -> np.ndarray:
        return (a >= self._lo) & (a <= self._hi)

    def _require_in_limits(self, a: np.ndarray) -> None:
        ok = self._in_limits(a)
        if ok.all():
            return
        where = tuple(int(i) for i in np.argwhere(~ok)[0])
        leg, joint = where[-2:]
        value = float(a[where])
        at = f"angles[{', '.join(map(str, where[:-2]))}] " if len(where) > 2 else ""
        if math.isnan(value):
            raise ValueError(f"{at}{_servo_name(leg, joint)}: angle is NaN; nothing is sent")
        lo, hi = self._lo[leg, joint], self._hi[leg, joint]
        raise ValueError(
            f"{at}{_servo_name(leg, joint)}: angle {value:.6g} rad "
            f"({math.degrees(value):.2f} deg) is outside its joint limits "
            f"[{lo:.6g}, {hi:.6g}] rad ([{math.degrees(lo):.2f}, {math.degrees(hi):.2f}] deg)"
        )

    def pulses_us(self, angles: Any) -> np.ndarray:
        """Pulse width of each joint's servo.

        Parameters
        ----------
        angles : array-like, shape (..., n_legs, 3)
            ``(theta, phi, alpha)`` per leg, radians, inside ``robot.joint_limits``.

        Returns
        -------
        pulses_us : ndarray of float64, shape (..., n_legs, 3)
            Pulse widths, microseconds, inside each servo's ``pulse_range_us``.

        Raises
        ------
        ValueError
            If an angle is outside its joint limits or NaN (the message names
            the leg and joint), or ``angles`` has the wrong shape.
        TypeError
            If ``angles`` is not real numbers.
        """
        a = as_leg_batch(angles, self.robot.n_legs, "angles")
        self._require_in_limits(a)
        p = a * self._gain
        p += self._bias
        # the construction check allows round-off at the edges; never send it
        np.maximum(p, self._pulse_lo, out=p)
        return np.minimum(p, self._pulse_hi, out=p)

    def channel_pulses_us(self, angles: Any) -> np.ndarray:
        """Pulse widths in channel order, what :func:`two_timer_schedule` takes.

        Parameters
        ----------
        angles : array-like, shape (..., n_legs, 3)
            ``(theta, phi, alpha)`` per leg, radians.

        Returns
        -------
        pulses_us : ndarray of float64, shape (..., n_channels)
            ``pulses_us[..., c]`` drives channel ``c``.

        Raises
        ------
        TypeError, ValueError
            As :meth:`pulses_us`.
        """
        p = self.pulses_us(angles)
        flat = p.reshape(*p.shape[:-2], self.n_channels)
        if self._joint_of_channel is None:
            return flat
        return flat[..., self._joint_of_channel]

    def angles_from_pulses_us(self, pulses_us: Any) -> np.ndarray:
        """Joint angles that the servos' pulse widths set: the inverse of :meth:`pulses_us`.

        Parameters
        ----------
        pulses_us : array-like, shape (..., n_legs, 3)
            Pulse width of each joint's servo, microseconds, inside its
            ``pulse_range_us``.

        Returns
        -------
        angles : ndarray of float64, shape (..., n_legs, 3)
            ``(theta, phi, alpha)`` per leg, radians.

        Raises
        ------
        ValueError
            If a pulse is outside its servo's pulse range or not finite (the
            message names the leg and joint), or the shape is wrong.
        TypeError
            If ``pulses_us`` is not real numbers.
        """
        p = as_leg_batch(pulses_us, self.robot.n_legs, "pulses_us")
        lo, hi = self.pulse_range_us[..., 0], self.pulse_range_us[..., 1]
        ok = (p >= lo) & (p <= hi)
        if not ok.all():
            where = tuple(int(i) for i in np.argwhere(~ok)[0])
            leg, joint = where[-2:]
            raise ValueError(
                f"pulses_us{list(where)} ({_servo_name(leg, joint)}) = {float(p[where])!r} us "
                f"is outside its pulse range {self.pulse_range_us[leg, joint].tolist()} us"
            )
        return (p - self._bias) / self._gain

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python description for config files; see :meth:`from_dict`.

        Returns
        -------
        dict
            ``robot`` (:meth:`Robot.to_dict`) and every constructor argument,
            arrays as nested lists.
        """
        return {
            "robot": self.robot.to_dict(),
            "channels": self.channels.tolist(),
            "offsets": self.offsets.tolist(),
            "directions": self.directions.tolist(),
            "at_0_us": self.at_0_us.tolist(),
            "at_180_us": self.at_180_us.tolist(),
            "trim_us": self.trim_us.tolist(),
            "pulse_range_us": self.pulse_range_us.tolist(),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ServoMap:
        """Build a servo map from :meth:`to_dict` output.

        Parameters
        ----------
        data : mapping
            ``robot`` (required, a :meth:`Robot.to_dict` mapping) and any
            constructor arguments by name; missing ones take their defaults.

        Returns
        -------
        ServoMap

        Raises
        ------
        ValueError
            If ``data`` is not a mapping, lacks ``robot`` or holds an unknown key.
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"ServoMap.from_dict needs a mapping, got {type(data).__name__}")
        known = ("robot", *_SERVO_FIELDS)
        unknown = set(data) - set(known)
        if unknown:
            raise ValueError(f"unknown ServoMap field(s) {sorted(unknown)}; known: {list(known)}")
        if "robot" not in data:
            raise ValueError("ServoMap.from_dict needs a 'robot' entry (Robot.to_dict output)")
        fields = {k: v for k, v in data.items() if k != "robot"}
        return cls(Robot.from_dict(data["robot"]), **fields)


_SERVO_FIELDS = (
    "channels",
    "offsets",
    "directions",
    "at_0_us",
    "at_180_us",
    "trim_us",
    "pulse_range_us",
)


def _channels(channels: Any, n_legs: int) -> np.ndarray:
    shape = (n_legs, 3)
    if channels is None:
        c = np.arange(3 * n_legs).reshape(shape)
    else:
        c = np.asarray(channels)
        if c.dtype.kind not in "iu":
            raise TypeError(f"channels must be integers, got dtype {c.dtype}")
        if c.shape != shape:
            raise ValueError(f"channels must have shape {shape}, got shape {c.shape}")
        if not np.array_equal(np.sort(c.ravel()), np.arange(c.size)):
            raise ValueError(
                f"channels must use each of 0..{c.size - 1} exactly once, got {c.tolist()}"
            )
    c = c.astype(np.int64)
    c.flags.writeable = False
    return c


def timer_tick_us(timer_hz: float = 16e6, prescaler: int = 8) -> float:
    """Length of one timer tick, microseconds: ``prescaler / timer_hz``.

    Parameters
    ----------
    timer_hz : float, default 16e6
        Timer clock, Hz.
    prescaler : int, default 8
        Clock divider in front of the counter.

    Returns
    -------
    float
        Tick, microseconds (0.5 for 16 MHz with prescaler 8).

    Raises
    ------
    TypeError, ValueError
        If ``timer_hz`` is not a positive number or ``prescaler`` not a
        positive integer.
    """
    hz = _finite_scalar(timer_hz, "timer_hz", positive=True)
    if isinstance(prescaler, bool) or not isinstance(prescaler, (int, np.integer)):
        raise TypeError(f"prescaler must be an integer, got {type(prescaler).__name__}")
    if prescaler < 1:
        raise ValueError(f"prescaler must be >= 1, got {prescaler}")
    return int(prescaler) * 1e6 / hz


@dataclass(frozen=True)
class InterruptTable:
    """What a microcontroller loads to play one :class:`Schedule`.

    Firmware: the timer-1 interrupt (every ``frame_ticks``) sets every pin
    high, loads ``periods_ticks[0]`` into timer 2 and sets ``k = 0``; each
    timer-2 interrupt lowers the pins in ``pin_masks[k]``, increments ``k`` and
    loads ``periods_ticks[k]``, or stops timer 2 after the last event. A
    counter that runs ``0..TOP`` has ``TOP = period - 1``.

    Attributes
    ----------
    tick_us : float
        One timer tick, microseconds.
    frame_ticks : int
        Timer-1 period in ticks.
    periods_ticks : ndarray of int64, shape (n_events,)
        Timer-2 period before each event: the first from the timer-1
        interrupt, then the gaps.
    pin_masks : ndarray of uint64, shape (n_events,)
        Bit ``c`` is set where channel ``c`` falls at that event.
    """

    tick_us: float
    frame_ticks: int
    periods_ticks: np.ndarray
    pin_masks: np.ndarray


@dataclass(frozen=True, eq=False)
class Schedule:
    """One 20 ms frame of the two-timer PWM scheme; build it with :func:`two_timer_schedule`.

    Attributes
    ----------
    pulses_us : ndarray, shape (n_channels,)
        The requested pulse widths, microseconds.
    fall_us : ndarray, shape (n_channels,)
        When each channel actually falls, microseconds after the frame start.
    event_of_channel : ndarray of intp, shape (n_channels,)
        Index of the timer-2 event at which each channel falls.
    times_us : ndarray, shape (n_events,)
        Timer-2 event times from the frame start, strictly increasing, on the tick.
    periods_us : ndarray, shape (n_events,)
        Timer-2 periods: the first from the frame start, then the gaps; their
        running sum is ``times_us``.
    idle_us : float
        Time from the last event to the frame's end (timer 2 off).
    frame_us, tick_us, min_gap_us : float
        The frame (timer-1 period), the timer tick and the shortest gap
        allowed between events, microseconds.
    """

    pulses_us: np.ndarray
    fall_us: np.ndarray
    event_of_channel: np.ndarray
    times_us: np.ndarray
    periods_us: np.ndarray
    idle_us: float
    frame_us: float
    tick_us: float
    min_gap_us: float

    @property
    def max_error_us(self) -> float:
        """Worst ``|fall_us - pulses_us|``: quantisation to the tick plus merging."""
        return float(abs(self.fall_us - self.pulses_us).max())

    @property
    def merge_error_us(self) -> float:
        """What merging adds: the worst distance of a fall from its own tick."""
        own_tick = np.rint(self.pulses_us / self.tick_us) * self.tick_us
        return float(abs(self.fall_us - own_tick).max())

    @property
    def n_events(self) -> int:
        """Number of timer-2 interrupts in the frame."""
        return self.times_us.size

    @property
    def pins(self) -> tuple[tuple[int, ...], ...]:
        """Channels lowered at each event, ascending within an event."""
        order = np.argsort(self.event_of_channel, kind="stable")
        counts = np.bincount(self.event_of_channel, minlength=self.n_events)
        return tuple(tuple(g.tolist()) for g in np.split(order, np.cumsum(counts)[:-1]))

    def waveform(self, t_us: Any) -> np.ndarray:
        """Level of every channel at given times; the frame repeats every ``frame_us``.

        Parameters
        ----------
        t_us : array-like
            Times, microseconds from a frame start.

        Returns
        -------
        high : ndarray of bool, shape (*t_us.shape, n_channels)
            True while a channel is high: from the frame start (inclusive)
            until its fall (exclusive).

        Raises
        ------
        TypeError, ValueError
            If ``t_us`` is not real numbers or not finite.
        """
        t = _real(t_us, "t_us")
        if not np.all(np.isfinite(t)):
            raise ValueError(f"t_us must be finite, got {t.tolist()}")
        return np.mod(t, self.frame_us)[..., None] < self.fall_us

    def interrupt_table(
        self, timer_hz: float = 16e6, prescaler: int = 8, counter_bits: int = 16
    ) -> InterruptTable:
        """Periods in timer ticks and pin bitmasks, as a microcontroller loads them.

        Parameters
        ----------
        timer_hz : float, default 16e6
            Clock of both timers, Hz.
        prescaler : int, default 8
            Clock divider of both timers.
        counter_bits : int, default 16
            Width of the timer counters; every period must fit.

        Returns
        -------
        InterruptTable

        Raises
        ------
        ValueError
            If a period is not a whole number of this timer's ticks (build the
            schedule with ``tick_us=timer_tick_us(timer_hz, prescaler)``), a
            period does not fit the counter, or there are more than 64 channels.
        """
        tick = timer_tick_us(timer_hz, prescaler)
        if isinstance(counter_bits, bool) or not isinstance(counter_bits, (int, np.integer)):
            raise TypeError(f"counter_bits must be an integer, got {type(counter_bits).__name__}")
        if not 1 <= counter_bits <= 62:
            raise ValueError(f"counter_bits must be in 1..62, got {counter_bits}")
        n = self.fall_us.size
        if n > _MAX_MASK_CHANNELS:
            raise ValueError(f"pin masks hold at most {_MAX_MASK_CHANNELS} channels, got {n}")
        ticks = np.append(self.periods_us, self.frame_us) / tick
        whole = np.rint(ticks)
        if np.any(np.abs(ticks - whole) > _TICK_SLACK):
            raise ValueError(
                f"the schedule's times are not whole ticks of a {timer_hz:g} Hz timer with "
                f"prescaler {prescaler} (tick {tick:g} us, schedule tick {self.tick_us:g} us); "
                f"build it with tick_us=timer_tick_us({timer_hz:g}, {prescaler})"
            )
        whole = whole.astype(np.int64)
        if whole.max() > 2**counter_bits:
            raise ValueError(
                f"a period of {int(whole.max())} ticks does not fit a {counter_bits}-bit counter "
                f"(at most {2**counter_bits}); use a larger prescaler"
            )
        bits = np.left_shift(np.uint64(1), np.arange(n, dtype=np.uint64))
        masks = np.zeros(self.n_events, dtype=np.uint64)
        np.bitwise_or.at(masks, self.event_of_channel, bits)
        return InterruptTable(
            tick_us=tick,
            frame_ticks=int(whole[-1]),
            periods_ticks=_readonly(whole[:-1]),
            pin_masks=_readonly(masks),
        )


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def two_timer_schedule(
    pulses_us: Any,
    frame_us: float = 20000.0,
    tick_us: float = 0.5,
    min_gap_us: float = 0.0,
    valid_us: tuple[float, float] = (500.0, 2500.0),
) -> Schedule:
    """Build the timer-2 events of one frame that lower every channel at its pulse width.

    Each pulse is rounded to the nearest tick; channels are sorted by it and
    those on the same tick share an event. With ``min_gap_us > 0`` (the
    interrupt's own run time) consecutive events closer than it are merged,
    in chains, into one event at the middle of the group (rounded down to the
    tick), so every gap between events is at least ``min_gap_us``.

    Parameters
    ----------
    pulses_us : array-like, shape (n_channels,)
        Pulse width of each channel (0-based), microseconds.
    frame_us : float, default 20000.0
        Timer-1 period (50 Hz), microseconds.
    tick_us : float, default 0.5
        Timer tick, microseconds: 16 MHz with prescaler 8 (see :func:`timer_tick_us`).
    min_gap_us : float, default 0.0
        Shortest time allowed between two timer-2 events, microseconds.
    valid_us : (float, float), default (500.0, 2500.0)
        Inclusive range a pulse must be in, microseconds; ``tick_us <= low``
        and ``high <= frame_us - max(tick_us, min_gap_us)``.

    Returns
    -------
    Schedule

    Raises
    ------
    ValueError
        If ``pulses_us`` is not a non-empty 1-D array of finite values inside
        ``valid_us``, or a timing argument is out of its range.
    TypeError
        If an argument is not real numbers.

    Examples
    --------
    The report's worked example (Tables 5 and 6), servos 1..5 on channels 0..4:

    >>> s = two_timer_schedule([1250.0, 1500.0, 2000.0, 1000.0, 1500.0])
    >>> s.times_us.tolist(), s.pins, s.periods_us.tolist()
    ([1000.0, 1250.0, 1500.0, 2000.0], ((3,), (0,), (1, 4), (2,)), [1000.0, 250.0, 250.0, 500.0])
    """
    frame = _finite_scalar(frame_us, "frame_us", positive=True)
    tick = _finite_scalar(tick_us, "tick_us", positive=True)
    gap = _finite_scalar(min_gap_us, "min_gap_us")
    if gap < 0:
        raise ValueError(f"min_gap_us must be >= 0, got {min_gap_us!r}")
    lo, hi = _valid_range(valid_us, frame, tick, gap)
    p = _real(pulses_us, "pulses_us")
    if p.ndim != 1 or p.size == 0:
        raise ValueError(f"pulses_us must be a non-empty 1-D array (n_channels,), got shape "
                         f"{p.shape}")
    p = _readonly(p.copy())

    ticks = np.rint(p / tick)
    order = ticks.argsort(kind="stable")
    # NaN sorts last and fails both comparisons: this checks every pulse
    if not (lo <= p[order[0]] and p[order[-1]] <= hi):
        bad = int(np.flatnonzero(~((p >= lo) & (p <= hi)))[0])
        raise ValueError(
            f"pulses_us[{bad}] = {float(p[bad])!r} us is not finite or outside valid_us "
            f"[{lo:g}, {hi:g}] us"
        )
    sorted_ticks = ticks[order]
    starts_event = np.empty(p.size, dtype=np.bool_)
    starts_event[0] = True
    # distinct ticks merge while closer than min_gap: single linkage in time
    np.greater_equal(sorted_ticks[1:] - sorted_ticks[:-1], max(1.0, gap / tick),
                     out=starts_event[1:])
    event_ticks = sorted_ticks[starts_event]
    if gap > tick:
        last_ticks = np.maximum.reduceat(sorted_ticks, starts_event.nonzero()[0])
        event_ticks = np.floor(0.5 * (event_ticks + last_ticks))
    event_sorted = starts_event.cumsum()
    event_sorted -= 1
    event_of_channel = np.empty(p.size, dtype=np.intp)
    event_of_channel[order] = event_sorted
    times = event_ticks * tick
    periods = np.empty_like(times)
    periods[0] = times[0]
    np.subtract(event_ticks[1:], event_ticks[:-1], out=periods[1:])
    periods[1:] *= tick
    return Schedule(
        pulses_us=p,
        fall_us=_readonly(times[event_of_channel]),
        event_of_channel=_readonly(event_of_channel),
        times_us=_readonly(times),
        periods_us=_readonly(periods),
        idle_us=frame - float(times[-1]),
        frame_us=frame,
        tick_us=tick,
        min_gap_us=gap,
    )


def _valid_range(valid_us: Any, frame: float, tick: float, gap: float) -> tuple[float, float]:
    try:
        lo_value, hi_value = valid_us
    except (TypeError, ValueError) as exc:
        raise ValueError(f"valid_us must be two numbers (low, high), got {valid_us!r}") from exc
    lo = _finite_scalar(lo_value, "valid_us[0]")
    hi = _finite_scalar(hi_value, "valid_us[1]")
    if not (tick <= lo < hi <= frame - max(tick, gap)):
        raise ValueError(
            f"valid_us must satisfy tick_us <= low < high <= frame_us - max(tick_us, "
            f"min_gap_us) = {frame - max(tick, gap):g}, got {valid_us!r} with tick_us={tick:g}"
        )
    return lo, hi


@dataclass(frozen=True, eq=False)
class TimingBudget:
    """Worst timing error of the two-timer scheme, against FU3's 5 degrees.

    Attributes
    ----------
    quantisation_us : float
        Rounding to the tick, ``tick_us / 2``.
    merge_us : float
        Worst shift merging adds: a chain of every channel, each gap just
        under ``min_gap_us``, lowered at its middle.
    pulse_error_us : float
        Their sum, a bound on ``Schedule.max_error_us`` that is reached.
    angle_error_rad : ndarray, shape (n_legs, 3)
        ``pulse_error_us`` as a joint angle error through each servo's
        calibration, radians.
    tolerance_rad : float
        FU3's tolerance, :data:`FU3_ANGLE_TOLERANCE`.
    """

    quantisation_us: float
    merge_us: float
    pulse_error_us: float
    angle_error_rad: np.ndarray
    tolerance_rad: float = FU3_ANGLE_TOLERANCE

    @property
    def worst_angle_error_rad(self) -> float:
        """Largest joint angle error over the servos, radians."""
        return float(self.angle_error_rad.max())

    @property
    def within_tolerance(self) -> bool:
        """Whether the worst angle error is inside FU3's tolerance."""
        return self.worst_angle_error_rad <= self.tolerance_rad


def timing_error_budget(
    servo_map: ServoMap, tick_us: float = 0.5, min_gap_us: float = 0.0
) -> TimingBudget:
    """Worst joint angle error that timer quantisation and event merging add.

    Parameters
    ----------
    servo_map : ServoMap
        Calibration (microseconds per radian of each servo) and channel count.
    tick_us : float, default 0.5
        Timer tick, microseconds.
    min_gap_us : float, default 0.0
        As in :func:`two_timer_schedule`.

    Returns
    -------
    TimingBudget

    Raises
    ------
    TypeError
        If ``servo_map`` is not a ServoMap.
    ValueError
        If ``tick_us`` is not positive or ``min_gap_us`` negative.

    Notes
    -----
    Distinct ticks merge while their gap is under ``g = min_gap_us / tick_us``
    ticks, so a chain of all ``n`` channels spans at most ``S = (n - 1) *
    (ceil(g) - 1)`` ticks (capped by the pulse ranges); lowered at the
    rounded-down middle, its far end is ``ceil(S / 2)`` ticks late or early,
    on top of half a tick of rounding. The chain term grows with the channel
    count: keep ``min_gap_us`` small (a few ticks) or FU3 is at risk.
    """
    if not isinstance(servo_map, ServoMap):
        raise TypeError(f"servo_map must be a ServoMap, got {type(servo_map).__name__}")
    tick = _finite_scalar(tick_us, "tick_us", positive=True)
    gap = _finite_scalar(min_gap_us, "min_gap_us")
    if gap < 0:
        raise ValueError(f"min_gap_us must be >= 0, got {min_gap_us!r}")
    merging_gap = max(math.ceil(gap / tick) - 1, 0)
    pulse_span = math.ceil(
        (servo_map.pulse_range_us[..., 1].max() - servo_map.pulse_range_us[..., 0].min()) / tick
    )
    span = min((servo_map.n_channels - 1) * merging_gap, pulse_span)
    merge = math.ceil(span / 2) * tick
    quantisation = tick / 2
    total = quantisation + merge
    return TimingBudget(
        quantisation_us=quantisation,
        merge_us=merge,
        pulse_error_us=total,
        angle_error_rad=_readonly(total / np.abs(servo_map._gain)),
    )


def _broadcasts_to(shape: tuple[int, ...], target: tuple[int, ...]) -> bool:
    try:
        return np.broadcast_shapes(shape, target) == target
    except ValueError:
        return False


def slew_limit(previous: Any, target: Any, max_step: Any) -> np.ndarray:
    """Move toward ``target`` by at most ``max_step`` per update, elementwise.

    Section 3.4 of the report: small, frequent setpoint changes instead of
    large jumps that surge the supply current. Works in the caller's unit
    (microseconds or radians).

    Parameters
    ----------
    previous, target : array-like, same shape
        Last sent and wanted setpoints.
    max_step : array-like, broadcastable to that shape
        Largest change per update, >= 0.

    Returns
    -------
    ndarray of float64
        ``target`` where it is within ``max_step`` of ``previous``, else
        ``previous`` moved ``max_step`` toward it.

    Raises
    ------
    ValueError
        If the shapes differ, a value is not finite or ``max_step < 0``.
    TypeError
        If an argument is not real numbers.
    """
    prev, goal, step = _real(previous, "previous"), _real(target, "target"), _real(
        max_step, "max_step"
    )
    if prev.shape != goal.shape:
        raise ValueError(f"previous and target must have the same shape, got {prev.shape} and "
                         f"{goal.shape}")
    if step.shape != prev.shape and not _broadcasts_to(step.shape, prev.shape):
        raise ValueError(f"max_step of shape {step.shape} does not broadcast to shape "
                         f"{prev.shape}")
    for name, a in (("previous", prev), ("target", goal), ("max_step", step)):
        if not np.isfinite(a).all():
            raise ValueError(f"{name} must be finite, got {a.tolist()}")
    if (step < 0).any():
        raise ValueError(f"max_step must be >= 0, got {step.tolist()}")
    change = goal - prev
    out = prev + np.minimum(np.maximum(change, -step), step)
    # within one step the target itself, not prev + (target - prev) with its round-off
    np.copyto(out, goal, where=abs(change) <= step)
    return out


@dataclass(frozen=True, eq=False)
class SlewStep:
    """Largest setpoint change per update at the servos' top speed.

    Attributes
    ----------
    rad : float
        Joint angle step, radians.
    us : ndarray, shape (n_channels,)
        The same step as a pulse change of each channel, microseconds.
    """

    rad: float
    us: np.ndarray


def slew_max_step(
    servo_map: ServoMap, update_interval_s: float, speed_fraction: float = 1.0
) -> SlewStep:
    """``max_step`` for :func:`slew_limit` from ``robot.servo_speed`` and the update interval.

    Parameters
    ----------
    servo_map : ServoMap
        Its robot's ``servo_speed`` (rad/s) and the calibration (us per rad).
    update_interval_s : float
        Time between setpoint updates, seconds.
    speed_fraction : float, default 1.0
        Share of the top speed to allow, in (0, 1]; below 1 leaves headroom
        against the current surges of section 3.4.

    Returns
    -------
    SlewStep
        The step in radians and, per channel, in microseconds.

    Raises
    ------
    TypeError
        If ``servo_map`` is not a ServoMap.
    ValueError
        If ``update_interval_s`` is not positive or ``speed_fraction`` is
        outside (0, 1].
    """
    if not isinstance(servo_map, ServoMap):
        raise TypeError(f"servo_map must be a ServoMap, got {type(servo_map).__name__}")
    dt = _finite_scalar(update_interval_s, "update_interval_s", positive=True)
    fraction = _finite_scalar(speed_fraction, "speed_fraction", positive=True)
    if fraction > 1:
        raise ValueError(f"speed_fraction must be in (0, 1], got {speed_fraction!r}")
    rad = servo_map.robot.servo_speed * fraction * dt
    us = rad * np.abs(servo_map._gain).ravel()
    if servo_map._joint_of_channel is not None:
        us = us[servo_map._joint_of_channel]
    return SlewStep(rad=rad, us=_readonly(us))
