"""The planner's checks of what it is given each call: a command, contacts, a pose, a tilt.

Each returns the value as a float64 array, or raises ``ValueError`` with one
line naming what was received.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["as_command", "as_contacts", "as_numbers", "as_pose"]


def as_command(command: Any) -> np.ndarray:
    """``command`` as a finite float64 ``(3,)`` array, else ValueError naming it."""
    if type(command) is tuple and len(command) == 3:
        # a joystick's tuple each tick: the checks below, faster
        vx, vy, wz = command
        if (type(vx) is float and type(vy) is float and type(wz) is float
                and math.isfinite(vx) and math.isfinite(vy) and math.isfinite(wz)):
            return np.array(command)
    try:
        c = np.asarray(command, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"command must be (vx, vy, wz) real numbers, got {command!r:.80}") from exc
    if c.shape != (3,):
        raise ValueError(f"command must have shape (3,) = (vx, vy, wz), got shape {c.shape}")
    if not np.isfinite(c).all():
        raise ValueError(f"command must be finite, got {c.tolist()}")
    return c


def as_contacts(contacts: Any, n_legs: int) -> np.ndarray:
    """``contacts`` as given if a bool ``(n_legs,)`` array, else ValueError naming it."""
    c = np.asarray(contacts)
    if c.dtype != np.bool_ or c.shape != (n_legs,):
        raise ValueError(f"contacts must be bool of shape ({n_legs},), got {c.dtype} of shape "
                         f"{c.shape}")
    return c


def as_pose(value: Any, name: str) -> np.ndarray:
    """``value`` as a finite float64 ``(6,)`` body pose, else ValueError naming ``name``."""
    return as_numbers(value, name, "x, y, z, roll, pitch, yaw")


def as_numbers(value: Any, name: str, labels: str) -> np.ndarray:
    """``value`` as finite float64 numbers, one per comma-separated name in ``labels``.

    Else ValueError naming ``name``, the labels and what was received.
    """
    count = labels.count(",") + 1
    try:
        numbers = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be ({labels}) real numbers, got {value!r:.80}") from exc
    if numbers.shape != (count,) or not np.isfinite(numbers).all():
        raise ValueError(f"{name} must be {count} finite numbers ({labels}), got {value!r:.80}")
    return numbers
