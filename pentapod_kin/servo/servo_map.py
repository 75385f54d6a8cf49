"""``ServoMap``: joint angles <-> pulse widths of every servo, channels and limits."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._arrays import as_leg_batch, check_robot
from ..robot import JOINT_NAMES, Robot
from ._checks import finite, readonly, real_array
from ._kernels import pulses_kernel
from .calibration import _check_endpoints, pulse_us_from_servo_angle

__all__ = ["ServoMap"]

#: Slack, in microseconds, for a joint limit mapped onto the edge of its pulse
#: range: round-off of the affine calibration, far below any timer tick.
_EDGE_SLACK_US = 1e-9

#: No channel map: :func:`pulses_kernel` writes pulses per joint.
_PER_JOINT = readonly(np.zeros((0, 3), dtype=np.int64))

#: Constructor arguments after ``robot``: what to_dict writes and from_dict reads.
_SERVO_FIELDS = (
    "channels",
    "offsets",
    "directions",
    "at_0_us",
    "at_180_us",
    "trim_us",
    "pulse_range_us",
)


def _servo_name(leg: int, joint: int) -> str:
    """How a message names one servo: ``leg 2 joint alpha``."""
    return f"leg {leg} joint {JOINT_NAMES[joint]}"


def _first(mask: np.ndarray) -> tuple[int, ...]:
    """Index of the first True in ``mask``, as Python ints."""
    return tuple(int(i) for i in np.argwhere(mask)[0])


def _channels(channels: Any, n_legs: int) -> np.ndarray:
    """Return the ``(n_legs, 3)`` channel permutation, read-only int64; leg-major if None."""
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
    return readonly(c.astype(np.int64))


def _per_servo(value: Any, name: str, n_legs: int, tail: tuple[int, ...] = ()) -> np.ndarray:
    """Return a per-servo parameter as a read-only ``(n_legs, 3, *tail)`` float64 array.

    Accepted shapes: ``tail`` (the same for every servo), ``(3, *tail)`` (per
    joint, the same for every leg) and ``(n_legs, 3, *tail)``.
    """
    a = real_array(value, name)
    full = (n_legs, 3, *tail)
    if a.shape not in (tail, (3, *tail), full):
        raise ValueError(
            f"{name} must have shape {tail or '()'}, {(3, *tail)} or {full}, got shape {a.shape}"
        )
    finite(a, name)
    return readonly(np.array(np.broadcast_to(a, full), dtype=np.float64))


def _directions(value: Any, n_legs: int) -> np.ndarray:
    """Per-servo directions, each +1 or -1 (+1 if None)."""
    directions = _per_servo(1.0 if value is None else value, "directions", n_legs)
    if not np.all(np.abs(directions) == 1.0):
        raise ValueError(f"directions must be +1 or -1, got {directions.tolist()}")
    return directions


def _pulse_range(value: Any, n_legs: int) -> np.ndarray:
    """Per-servo ``[low, high]`` pulse ranges, ``0 < low < high``."""
    pulse_range = _per_servo(value, "pulse_range_us", n_legs, (2,))
    if np.any(pulse_range[..., 0] >= pulse_range[..., 1]) or np.any(pulse_range <= 0):
        raise ValueError(
            f"pulse_range_us must be [low, high] with 0 < low < high, got {pulse_range.tolist()}"
        )
    return pulse_range


def _check_limits_fit(
    limits: np.ndarray, gain: np.ndarray, bias: np.ndarray, pulse_range: np.ndarray
) -> None:
    """Raise ValueError naming the first servo whose joint limits map outside its pulse range."""
    ends = np.sort(gain[..., None] * limits + bias[..., None], axis=-1)
    outside = (ends[..., 0] < pulse_range[..., 0] - _EDGE_SLACK_US) | (
        ends[..., 1] > pulse_range[..., 1] + _EDGE_SLACK_US
    )
    if outside.any():
        leg, joint = _first(outside)
        raise ValueError(
            f"{_servo_name(leg, joint)}: its joint limits "
            f"{np.round(limits[leg, joint], 6).tolist()} rad map to pulses "
            f"{np.round(ends[leg, joint], 3).tolist()} us, outside its pulse range "
            f"{pulse_range[leg, joint].tolist()} us; change offsets, trim_us or "
            "pulse_range_us"
        )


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

    __slots__ = ("robot", *_SERVO_FIELDS, "_gain", "_bias", "_lo", "_hi", "_pulse_lo",
                 "_pulse_hi", "_joint_of_channel")

    # The fields, set once in __init__ (the instance is frozen); arrays are read-only.
    robot: Robot
    channels: NDArray[np.int64]
    offsets: NDArray[np.float64]
    directions: NDArray[np.float64]
    at_0_us: NDArray[np.float64]
    at_180_us: NDArray[np.float64]
    trim_us: NDArray[np.float64]
    pulse_range_us: NDArray[np.float64]
    _gain: NDArray[np.float64]
    _bias: NDArray[np.float64]
    _lo: NDArray[np.float64]
    _hi: NDArray[np.float64]
    _pulse_lo: NDArray[np.float64]
    _pulse_hi: NDArray[np.float64]
    _joint_of_channel: NDArray[np.intp] | None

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
        directions = _directions(directions, n)
        limits = robot.joint_limits
        if offsets is None:
            offsets = math.pi / 2 - directions * limits.mean(axis=-1)
        offsets = _per_servo(offsets, "offsets", n)
        at_0 = _per_servo(at_0_us, "at_0_us", n)
        at_180 = _per_servo(at_180_us, "at_180_us", n)
        _check_endpoints(at_0, at_180)
        trim = _per_servo(trim_us, "trim_us", n)
        pulse_range = _pulse_range(pulse_range_us, n)
        gain = directions * (at_180 - at_0) / math.pi
        bias = pulse_us_from_servo_angle(offsets, at_0, at_180) + trim
        _check_limits_fit(limits, gain, bias, pulse_range)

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

    def check(self, angles: ArrayLike) -> np.ndarray:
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
        where = _first(~ok)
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

    def pulses_us(self, angles: ArrayLike) -> np.ndarray:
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
        return self._pulses(angles, _PER_JOINT)

    def _pulses(self, angles: ArrayLike, channels: NDArray[np.int64]) -> np.ndarray:
        """Return checked pulse widths per joint (``channels`` empty) or in channel order."""
        a = as_leg_batch(angles, self.robot.n_legs, "angles")
        batch = np.ascontiguousarray(a.reshape(-1, *a.shape[-2:]), dtype=np.float64)
        out = np.empty(a.shape if channels.size == 0 else (*a.shape[:-2], channels.size))
        # angle * gain + bias, clamped to the pulse range: the construction
        # check allows round-off at the edges; never send it
        if pulses_kernel(batch, self._gain, self._bias, self._lo, self._hi, self._pulse_lo,
                         self._pulse_hi, channels, out.reshape(-1)) >= 0:
            self._require_in_limits(a)  # raises, naming the first angle outside
        return out

    def channel_pulses_us(self, angles: ArrayLike) -> np.ndarray:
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
        return self._pulses(angles, self.channels)

    def _in_channel_order(self, per_joint: np.ndarray) -> np.ndarray:
        """``(..., n_legs, 3)`` values per joint as ``(..., n_channels)`` in channel order."""
        flat = per_joint.reshape(*per_joint.shape[:-2], self.n_channels)
        if self._joint_of_channel is None:
            return flat
        return flat[..., self._joint_of_channel]

    @property
    def _us_per_rad(self) -> np.ndarray:
        """Pulse change per radian of joint angle of each servo, ``(n_legs, 3)``, > 0."""
        return np.abs(self._gain)

    def angles_from_pulses_us(self, pulses_us: ArrayLike) -> np.ndarray:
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
        ok = (p >= self._pulse_lo) & (p <= self._pulse_hi)
        if not ok.all():
            where = _first(~ok)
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
        fields = {name: getattr(self, name).tolist() for name in _SERVO_FIELDS}
        return {"robot": self.robot.to_dict(), **fields}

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


def _check_servo_map(value: Any) -> ServoMap:
    """Raise TypeError unless ``value`` is a :class:`ServoMap`."""
    if not isinstance(value, ServoMap):
        raise TypeError(f"servo_map must be a ServoMap, got {type(value).__name__}")
    return value
