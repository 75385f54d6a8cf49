"""Slew limiting: small setpoint steps at the servos' top speed (section 3.4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._scalars import positive
from ._checks import finite, readonly, real_array
from .servo_map import ServoMap, _check_servo_map

__all__ = ["SlewStep", "slew_limit", "slew_max_step"]


def _broadcasts_to(shape: tuple[int, ...], target: tuple[int, ...]) -> bool:
    try:
        return np.broadcast_shapes(shape, target) == target
    except ValueError:
        return False


def slew_limit(previous: ArrayLike, target: ArrayLike, max_step: ArrayLike) -> np.ndarray:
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
    prev, goal = real_array(previous, "previous"), real_array(target, "target")
    step = real_array(max_step, "max_step")
    if prev.shape != goal.shape:
        raise ValueError(f"previous and target must have the same shape, got {prev.shape} and "
                         f"{goal.shape}")
    if step.shape != prev.shape and not _broadcasts_to(step.shape, prev.shape):
        raise ValueError(f"max_step of shape {step.shape} does not broadcast to shape "
                         f"{prev.shape}")
    for name, a in (("previous", prev), ("target", goal), ("max_step", step)):
        finite(a, name)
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
        If ``update_interval_s`` is not a positive finite number or
        ``speed_fraction`` is outside (0, 1] (bools are refused).
    """
    _check_servo_map(servo_map)
    dt = positive(update_interval_s, "update_interval_s")
    fraction = positive(speed_fraction, "speed_fraction", high=1.0)
    rad = servo_map.robot.servo_speed * fraction * dt
    us = servo_map._in_channel_order(rad * servo_map._us_per_rad)
    return SlewStep(rad=rad, us=readonly(us))
