"""Array checks the servo modules share: real input and read-only results.

Scalar options are checked by :mod:`pentapod_kin._scalars`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["finite", "readonly", "real_array"]


def real_array(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array, or TypeError naming what was received."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be real numbers, got {type(value).__name__} {value!r:.60}")
    a = np.asarray(value)
    if a.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be real numbers, got dtype {a.dtype}")
    return a.astype(np.float64, copy=False)


def finite(a: np.ndarray, name: str) -> np.ndarray:
    """Return ``a``, or raise ValueError naming it if it holds NaN or an infinity."""
    if not np.isfinite(a).all():  # the method: np.all() costs a microsecond more per call
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a


def readonly(a: np.ndarray) -> np.ndarray:
    """Mark ``a`` read-only and return it (no copy)."""
    a.flags.writeable = False
    return a
