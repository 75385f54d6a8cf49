"""Robot geometry, joint limits and servo model.

A :class:`Robot` is a frozen, validated description of a legged robot with
``n_legs`` identical 3-DOF legs (coxa ``A``, femur ``B``, tibia ``C``, the
report's segments). All quantities are SI: metres, radians, seconds, kilograms.

Shape rule: per-leg arrays have the leg on the first axis, ``(n_legs, ...)``;
``hip_positions`` and ``neutral_feet`` are ``(n_legs, 3)`` in the body frame and
``joint_limits`` is ``(n_legs, 3, 2)`` holding ``[low, high]`` for
``(theta, phi, alpha)``. Every array attribute is read-only.

Frames: the body frame has its origin at the body centre in the plane of the
hips, x forward, y left, z up. Leg ``i`` is mounted at ``mount_angles[i]``; its
leg frame has the origin at the hip, x along the mount direction, y 90 degrees
counter-clockwise from it and z up.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._core._exit_lanes import pack_lane_table
from ._core._params import pack_boundary_params, pack_params
from ._robot_defaults import (
    DEFAULT_SERVO,
    SPEED_ROOM,
    default_joint_limits,
    default_stance,
    neutral_reach_at,
)
from ._scalars import _received, integer, positive, real
from .limits import MAX_LEGS, MAX_LENGTH, MIN_LENGTH

__all__ = ["JOINT_NAMES", "Robot", "default_joint_limits"]

#: Names of the three joints of a leg, in the order of the last axis of angles.
JOINT_NAMES = ("theta", "phi", "alpha")

#: Joint limits may span at most one servo's travel (180 degrees), with this slack.
_SPAN_TOLERANCE = 1e-12

#: The constructor's fields, in order: what to_dict writes and from_dict reads.
_FIELDS = (
    "n_legs",
    "body_radius",
    "coxa",
    "femur",
    "tibia",
    "mount_angles",
    "hip_positions",
    "joint_limits",
    "servo",
    "servo_speed",
    "mass",
    "stand_height",
    "neutral_feet",
)


def _check_fields(names: Iterable[str]) -> None:
    unknown = set(names) - set(_FIELDS)
    if unknown:
        shown = sorted(str(name)[:40] for name in unknown)[:10]  # any keys, cut short
        raise ValueError(f"unknown Robot field(s) {shown}; known: {list(_FIELDS)}")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64, copy=True)
    a.flags.writeable = False
    return a


def _as_float_array(value: Any, name: str, shape: tuple[int, ...]) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:  # overflow: an integer beyond float
        raise ValueError(f"{name} must be a real array of shape {shape}, got "
                         f"{_received(value)}") from exc
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a


class Robot:
    """Frozen geometry, joint limits and servo model of a legged robot.

    Parameters
    ----------
    n_legs : int, default 5
        Number of legs, 3 to :data:`~pentapod_kin.limits.MAX_LEGS` (64).
    body_radius : float, default 0.10
        Radius of the circle the hips sit on by default, metres (the report's
        200 mm body diameter), from :data:`~pentapod_kin.limits.MIN_LENGTH` (1 mm)
        to :data:`~pentapod_kin.limits.MAX_LENGTH` (1 m).
    coxa, femur, tibia : float, default 0.045, 0.075, 0.13
        Segment lengths ``A``, ``B``, ``C`` of every leg, metres, from
        ``MIN_LENGTH`` to ``MAX_LENGTH`` each.
    mount_angles : array-like, shape (n_legs,), optional
        Mount direction of each leg in the body frame, radians
        (counter-clockwise from x). Default ``i * 2*pi/n_legs``.
    hip_positions : array-like, shape (n_legs, 3), optional
        Hip positions in the body frame, metres. Default: on the circle of
        ``body_radius`` at the mount angles, in the plane ``z = 0``.
    joint_limits : array-like, shape (n_legs, 3, 2) or (3, 2), optional
        Inclusive ``[low, high]`` of ``(theta, phi, alpha)``, radians, each span
        at most pi (one servo's travel). A ``(3, 2)`` array applies to every
        leg. Default :func:`default_joint_limits`.
    servo : str or Servo, default "DS3218"
        The servo at every joint: a :data:`pentapod_kin.servo.SERVOS` entry or
        its name (the name is kept).
    servo_speed : float, optional
        Top joint speed the gait plans with, rad/s. Default: 90% of the
        servo's rated no-load speed, room for load (a loaded servo goes
        slower; see ``SPEED_ROOM`` in the source); 5.89 rad/s (0.178 s per
        60 degrees) for the DS3218.
    mass : float, default 1.5
        Total mass, kg.
    stand_height : float, optional
        Height of the hip plane above flat ground when standing, metres.
    neutral_feet : array-like, shape (n_legs, 3), optional
        Neutral foot positions in the body frame, metres.

    Notes
    -----
    When ``stand_height`` and ``neutral_feet`` are not given they are chosen to
    give the feet the most room: on a 5 mm grid of heights, the neutral foot of
    each leg is placed along its mount direction at the centre of the largest
    circle that stays reachable on the ground, 30 mm above it (swing lift) and
    20 mm below it (a step down), inside the coxa's angular range. For the
    default robot this gives ``stand_height = 0.10`` and each neutral foot
    0.137 m from its hip (0.237 m from the body centre), with room for a
    circle of about 73 mm radius. If only ``stand_height`` is given, the
    neutral reach is searched at that height.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> robot = pk.Robot()
    >>> robot.n_legs, robot.stand_height
    (5, 0.1)
    >>> hexapod = pk.Robot(n_legs=6, hip_positions=[[0.1, 0.05, 0], [0, 0.07, 0],
    ...     [-0.1, 0.05, 0], [-0.1, -0.05, 0], [0, -0.07, 0], [0.1, -0.05, 0]],
    ...     mount_angles=[0.5, 1.57, 2.6, 3.7, 4.71, 5.8])
    """

    __slots__ = (*_FIELDS, "_params", "_boundary_params", "_lane_table")

    # The fields, set once in __init__ (the instance is frozen); arrays are read-only float64.
    n_legs: int
    body_radius: float
    coxa: float
    femur: float
    tibia: float
    mount_angles: NDArray[np.float64]
    hip_positions: NDArray[np.float64]
    joint_limits: NDArray[np.float64]
    servo: str
    servo_speed: float
    mass: float
    stand_height: float
    neutral_feet: NDArray[np.float64]
    _params: NDArray[np.float64]
    _boundary_params: NDArray[np.float64]
    _lane_table: NDArray[np.float64]

    def __init__(
        self,
        n_legs: int = 5,
        body_radius: float = 0.10,
        coxa: float = 0.045,
        femur: float = 0.075,
        tibia: float = 0.13,
        mount_angles: Any = None,
        hip_positions: Any = None,
        joint_limits: Any = None,
        servo: Any = DEFAULT_SERVO,
        servo_speed: float | None = None,
        mass: float = 1.5,
        stand_height: float | None = None,
        neutral_feet: Any = None,
    ) -> None:
        n = integer(n_legs, "n_legs", low=3, high=MAX_LEGS)
        body_radius = real(body_radius, "body_radius", low=MIN_LENGTH, high=MAX_LENGTH)
        coxa = real(coxa, "coxa", low=MIN_LENGTH, high=MAX_LENGTH)
        femur = real(femur, "femur", low=MIN_LENGTH, high=MAX_LENGTH)
        tibia = real(tibia, "tibia", low=MIN_LENGTH, high=MAX_LENGTH)
        from .servo.catalogue import get_servo  # the servo package imports this module

        rating = get_servo(servo)
        if get_servo(rating.name) != rating:
            raise ValueError(f"servo must be a catalogue entry or its name, got {servo!r:.80}")
        servo_speed = positive(SPEED_ROOM * rating.speed if servo_speed is None else servo_speed,
                               "servo_speed")
        mass = positive(mass, "mass")

        if mount_angles is None:
            gamma = np.arange(n) * (2 * math.pi / n)
        else:
            gamma = _as_float_array(mount_angles, "mount_angles", (n,))

        if hip_positions is None:
            hips = np.stack(
                [body_radius * np.cos(gamma), body_radius * np.sin(gamma), np.zeros(n)], axis=1
            )
        else:
            hips = _as_float_array(hip_positions, "hip_positions", (n, 3))

        if joint_limits is None:
            limits = default_joint_limits(gamma)
        else:
            try:
                per_joint = np.shape(joint_limits) == (3, 2)
            except ValueError:  # ragged: _as_float_array names it below
                per_joint = False
            if per_joint:
                joint_limits = np.broadcast_to(joint_limits, (n, 3, 2))
            limits = _as_float_array(joint_limits, "joint_limits", (n, 3, 2))
            _check_limits(limits)

        if stand_height is None:
            if neutral_feet is not None:
                raise ValueError("neutral_feet needs stand_height to be given too")
            height, reach = default_stance(coxa, femur, tibia, limits)
        else:
            height = positive(stand_height, "stand_height")
            reach = None
        if neutral_feet is None:
            if reach is None:
                reach = neutral_reach_at(height, coxa, femur, tibia, limits)
            theta_mid = limits[:, 0].mean(axis=1)
            # leg frame: x = r sin(theta), y = r cos(theta) (eq. 1 inverted)
            lx, ly = reach * np.sin(theta_mid), reach * np.cos(theta_mid)
            c, s = np.cos(gamma), np.sin(gamma)
            feet = np.stack(
                [hips[:, 0] + c * lx - s * ly, hips[:, 1] + s * lx + c * ly, -height + 0 * lx],
                axis=1,
            )
        else:
            feet = _as_float_array(neutral_feet, "neutral_feet", (n, 3))

        set_ = object.__setattr__
        set_(self, "n_legs", n)
        set_(self, "body_radius", body_radius)
        set_(self, "coxa", coxa)
        set_(self, "femur", femur)
        set_(self, "tibia", tibia)
        set_(self, "mount_angles", _readonly(gamma))
        set_(self, "hip_positions", _readonly(hips))
        set_(self, "joint_limits", _readonly(limits))
        set_(self, "servo", rating.name)
        set_(self, "servo_speed", servo_speed)
        set_(self, "mass", mass)
        set_(self, "stand_height", height)
        set_(self, "neutral_feet", _readonly(feet))
        set_(self, "_params", _readonly(pack_params(
            self.hip_positions, self.mount_angles, self.coxa, self.femur, self.tibia,
            self.joint_limits)))
        set_(self, "_boundary_params", _readonly(pack_boundary_params(
            self.femur, self.tibia, self.joint_limits)))
        set_(self, "_lane_table", _readonly(pack_lane_table(self._params, self._boundary_params)))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"Robot is frozen; cannot set {name!r} (use Robot.replace)")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"Robot is frozen; cannot delete {name!r}")

    def __reduce__(self) -> tuple[Callable[[dict[str, Any]], Robot], tuple[dict[str, Any]]]:
        return (_robot_from_dict, (self.to_dict(),))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Robot):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(json.dumps(self.to_dict(), sort_keys=True))

    def __repr__(self) -> str:
        return (
            f"Robot(n_legs={self.n_legs}, body_radius={self.body_radius}, coxa={self.coxa}, "
            f"femur={self.femur}, tibia={self.tibia}, stand_height={self.stand_height}, "
            f"mass={self.mass}, servo={self.servo!r}, servo_speed={self.servo_speed:.4g})"
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python description, JSON-serialisable; see :meth:`from_dict`.

        Returns
        -------
        dict
            Every constructor argument, arrays as nested lists of floats.
        """
        return {
            "n_legs": self.n_legs,
            "body_radius": self.body_radius,
            "coxa": self.coxa,
            "femur": self.femur,
            "tibia": self.tibia,
            "mount_angles": self.mount_angles.tolist(),
            "hip_positions": self.hip_positions.tolist(),
            "joint_limits": self.joint_limits.tolist(),
            "servo": self.servo,
            "servo_speed": self.servo_speed,
            "mass": self.mass,
            "stand_height": self.stand_height,
            "neutral_feet": self.neutral_feet.tolist(),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Robot:
        """Build a robot from :meth:`to_dict` output (or a subset of its keys).

        Parameters
        ----------
        data : mapping
            Constructor arguments by name; missing keys take their defaults.

        Returns
        -------
        Robot

        Raises
        ------
        ValueError
            If ``data`` is not a mapping or holds an unknown key.
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"Robot.from_dict needs a mapping, got {type(data).__name__}")
        _check_fields(data)
        return cls(**dict(data))

    @property
    def has_default_joint_limits(self) -> bool:
        """Whether ``joint_limits`` are :func:`default_joint_limits` of the mount angles."""
        return bool(np.array_equal(self.joint_limits, default_joint_limits(self.mount_angles)))

    def for_disabled_legs(self, disabled_legs: Any) -> Robot:
        """Return this robot with its coxa limits re-derived for legs out of use.

        The default coxa limits share the angle between two neighbouring legs
        so that they cannot meet (:func:`default_joint_limits`). A disabled
        leg is held tucked up against the body, so a leg beside it may turn
        further into the gap it leaves: 45% of the angle to the next working
        leg on that side (64.8 degrees instead of 32.4 on the default robot).
        A crawl on the legs left needs that room: its feet spread evenly round
        the body. Everything else, the standing pose included, is kept.

        Parameters
        ----------
        disabled_legs : sequence of int
            The legs out of use (as given to the planner).

        Returns
        -------
        Robot

        Raises
        ------
        ValueError
            If ``disabled_legs`` are not distinct leg indices, or the joint
            limits are not the defaults (custom limits may be mechanical:
            widen them yourself with :meth:`replace`).

        Examples
        --------
        >>> import math, pentapod_kin as pk
        >>> robot = pk.Robot().for_disabled_legs([0])
        >>> [round(math.degrees(a), 1) for a in robot.joint_limits[1, 0]]
        [57.6, 154.8]
        """
        if not self.has_default_joint_limits:
            raise ValueError("for_disabled_legs re-derives default joint limits, but this "
                             "robot's are not the defaults; widen them with replace()")
        return self.replace(
            joint_limits=default_joint_limits(self.mount_angles, disabled_legs),
            stand_height=self.stand_height, neutral_feet=self.neutral_feet)

    def replace(self, **changes: Any) -> Robot:
        """Return a copy with some fields changed, validated like a new robot.

        Fields derived from a changed one are derived again unless given too:
        changing ``femur`` alone re-chooses the standing pose, changing
        ``body_radius`` moves the hips back onto the new circle.

        Parameters
        ----------
        **changes
            Constructor arguments to change.

        Returns
        -------
        Robot
        """
        _check_fields(changes)
        data = {**self.to_dict(), **changes}
        changed = set(changes)
        grew = True
        while grew:
            dropped = {
                field
                for field, sources in _DERIVED_FROM.items()
                if field not in changes and field in data and sources & changed
            }
            grew = bool(dropped - changed)
            changed |= dropped
            for field in dropped:
                data.pop(field)
        return Robot(**data)


#: Which constructor fields a default is derived from, for :meth:`Robot.replace`.
_DERIVED_FROM = {
    "servo_speed": {"servo"},
    "mount_angles": {"n_legs"},
    "hip_positions": {"n_legs", "body_radius", "mount_angles"},
    "joint_limits": {"n_legs", "mount_angles"},
    "stand_height": {"n_legs", "coxa", "femur", "tibia", "joint_limits"},
    "neutral_feet": {"coxa", "femur", "tibia", "hip_positions", "stand_height", "joint_limits"},
}


def _check_limits(limits: np.ndarray) -> None:
    low, high = limits[..., 0], limits[..., 1]
    bad = np.argwhere(low > high)
    if bad.size:
        leg, joint = bad[0]
        raise ValueError(
            f"joint_limits must be ordered [low, high]; leg {leg} joint "
            f"{JOINT_NAMES[joint]} has {limits[leg, joint].tolist()}"
        )
    wide = np.argwhere(high - low > math.pi + _SPAN_TOLERANCE)
    if wide.size:
        leg, joint = wide[0]
        span = math.degrees(high[leg, joint] - low[leg, joint])
        raise ValueError(
            f"joint_limits span at most 180 degrees (one servo's travel); leg {leg} "
            f"joint {JOINT_NAMES[joint]} spans {span:.1f} degrees"
        )




def _robot_from_dict(data: dict[str, Any]) -> Robot:
    return Robot.from_dict(data)
