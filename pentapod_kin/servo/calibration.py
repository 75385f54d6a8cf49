"""One servo's calibration: pulse width <-> servo angle (1 ms = 0, 2 ms = 180 degrees)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._checks import finite, real_array

__all__ = ["pulse_us_from_servo_angle", "servo_angle_from_pulse_us"]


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


def _endpoints(at_0_us: Any, at_180_us: Any) -> tuple[np.ndarray, np.ndarray]:
    """``at_0_us`` and ``at_180_us`` as checked float64 arrays."""
    lo, hi = real_array(at_0_us, "at_0_us"), real_array(at_180_us, "at_180_us")
    _check_endpoints(lo, hi)
    return lo, hi


def pulse_us_from_servo_angle(
    angle: ArrayLike, at_0_us: ArrayLike = 1000.0, at_180_us: ArrayLike = 2000.0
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
    s = real_array(angle, "angle")
    lo, hi = _endpoints(at_0_us, at_180_us)
    finite(s, "angle")
    return lo + (hi - lo) * (s / math.pi)


def servo_angle_from_pulse_us(
    pulse_us: ArrayLike, at_0_us: ArrayLike = 1000.0, at_180_us: ArrayLike = 2000.0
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
    p = real_array(pulse_us, "pulse_us")
    lo, hi = _endpoints(at_0_us, at_180_us)
    finite(p, "pulse_us")
    return (p - lo) * (math.pi / (hi - lo))
