"""Array checks the servo modules share: real input and read-only results."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["finite_scalar", "readonly", "real"]


def real(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array, or TypeError naming what was received."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be real numbers, got {type(value).__name__} {value!r:.60}")
    a = np.asarray(value)
    if a.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be real numbers, got dtype {a.dtype}")
    return a.astype(np.float64, copy=False)


def finite_scalar(value: Any, name: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r:.60}")
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0):
        kind = "a positive finite" if positive else "a finite"
        raise ValueError(f"{name} must be {kind} number, got {value!r}")
    return v



def readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a
