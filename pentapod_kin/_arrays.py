"""Input checking shared by the public wrappers.

Every batch argument is ``(..., n_legs, k)``: leading axes are the batch. The
helpers here turn array-likes into native-endian float32/float64 arrays, name
what they received when it is malformed, and hand the kernels 3-D views
``(M, n_legs, k)`` without copying strided or broadcast input.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, TypeGuard

import numpy as np

from .robot import Robot

__all__ = ["as_leg_batch", "check_robot", "flat_views", "check_out", "is_pose_candidate",
           "is_pose_output", "is_pose_output_pair", "is_pose_pair"]

_FLOAT64 = np.dtype(np.float64)
_BOOL = np.dtype(np.bool_)
#: One global read instead of ``np.ndarray``'s two: the one-pose checks run
#: on every control cycle, and each read is a few percent of such a call.
_NDARRAY = np.ndarray


def check_robot(robot: Any) -> Robot:
    """Raise TypeError unless ``robot`` is a :class:`Robot`."""
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a pentapod_kin.Robot, got {type(robot).__name__}")
    return robot


def _describe(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape} and dtype {value.dtype}"
    return f"{type(value).__name__} {value!r:.60}"


def real_float_dtype(a: np.ndarray, name: str, received: str = "") -> np.ndarray:
    """Apply the package's dtype rules to ``a``, naming it ``name`` in errors.

    float32 and float64 are kept (native byte order), narrower floats become
    float32, integers float64; anything else is a TypeError, ``received``
    appended to its message.
    """
    kind = a.dtype.kind
    if kind in "iu":
        return a.astype(np.float64)
    if kind != "f":
        raise TypeError(f"{name} must be real numbers (float or int), got dtype {a.dtype}"
                        f"{received}")
    if a.dtype.itemsize > 8:
        raise TypeError(f"{name} has dtype {a.dtype}; use float64 or float32 "
                        "(wider floats would be silently downcast)")
    if a.dtype.itemsize < 4:
        return a.astype(np.float32)
    if not a.dtype.isnative:
        return a.astype(a.dtype.newbyteorder("="))
    return a


def as_leg_batch(value: Any, n_legs: int, name: str, width: int = 3) -> np.ndarray:
    """``value`` as a float array of shape ``(..., n_legs, width)``.

    float32 stays float32, float64 stays float64 (native byte order), integers
    become float64. Anything else (bool, complex, object, strings, None, wider
    floats that would be downcast, ragged lists) raises TypeError/ValueError
    naming what was received. The input is never modified; a view is returned
    where no conversion is needed.
    """
    if (
        type(value) is np.ndarray
        and value.dtype == np.float64
        and value.ndim >= 2
        and value.shape[-2] == n_legs
        and value.shape[-1] == width
    ):
        return value
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a real array of shape (..., {n_legs}, {width}), "
                        f"got {_describe(value)}")
    try:
        a = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{name} must be a rectangular numeric array of shape "
                         f"(..., {n_legs}, {width}); got ragged or mixed input "
                         f"{_describe(value)}") from exc
    a = real_float_dtype(a, name, f" ({_describe(value)})")
    if a.ndim < 2 or a.shape[-2:] != (n_legs, width):
        raise ValueError(f"{name} must have shape (..., {n_legs}, {width}) for a robot with "
                         f"{n_legs} legs, got shape {a.shape}")
    return a


def flat_views(a: np.ndarray, core_ndim: int) -> Iterator[tuple[tuple[int, ...], np.ndarray]]:
    """Yield ``(index, view)`` pairs whose views cover ``a`` as 3-D batches.

    ``view`` has shape ``(M, *a.shape[-core_ndim:])`` and ``index`` is the
    leading index it stands for (``()`` when one view covers everything). A
    strided or broadcast input is never copied: when its batch axes cannot be
    merged without a copy, it is walked one outer index at a time.
    """
    if a.ndim == core_ndim + 1:  # already (M, *core): the common case, no reshape
        yield (), a
        return
    core = a.shape[a.ndim - core_ndim:]
    try:
        yield (), a.reshape((-1, *core), copy=False)
        return
    except ValueError:
        pass
    for index in np.ndindex(a.shape[: a.ndim - core_ndim - 1]):
        yield index, a[index]


def check_out(out: Any, shape: tuple[int, ...], dtype: np.dtype, name: str) -> np.ndarray:
    """Check a caller's output array: exact shape and dtype, C-contiguous, writeable."""
    if type(out) is not np.ndarray:
        raise TypeError(f"{name} must be a numpy array, got {type(out).__name__}")
    if out.shape != shape or out.dtype != dtype:
        raise ValueError(f"{name} must have shape {shape} and dtype {np.dtype(dtype)}, "
                         f"got shape {out.shape} and dtype {out.dtype}")
    if not out.flags.c_contiguous or not out.flags.writeable:
        raise ValueError(f"{name} must be C-contiguous and writeable")
    return out



def is_pose_candidate(value: object, robot: Any) -> TypeGuard[np.ndarray]:
    """Whether ``value`` may be one float64 pose for the single-pose fast path.

    Exact types, 2-D, native float64 (builtin dtypes are singletons, so ``is``
    finds it): what the one-pose kernels' compiled entry points take without
    typing their arguments (:func:`._core._pose.entry_point`). The kernel
    checks the shapes.
    """
    return (
        type(robot) is Robot
        and type(value) is _NDARRAY
        and value.ndim == 2
        and value.dtype is _FLOAT64
    )


def is_pose_pair(first: object, second: object, robot: Any) -> TypeGuard[np.ndarray]:
    """Whether ``first`` and ``second`` both pass :func:`is_pose_candidate`.

    One call for the two arrays of :func:`pentapod_kin.workspace.boundary_distance`:
    at one pose a Python call costs about as much as the checks it makes.
    """
    return (
        type(robot) is Robot
        and type(first) is _NDARRAY
        and first.ndim == 2
        and first.dtype is _FLOAT64
        and type(second) is _NDARRAY
        and second.ndim == 2
        and second.dtype is _FLOAT64
    )


def is_pose_output(value: object, dtype: np.dtype, ndim: int) -> TypeGuard[np.ndarray]:
    """Whether a caller's ``value`` may be an output of a one-pose entry point.

    An ndarray of exactly ``dtype`` and ``ndim``, writeable; the kernel checks
    the shape and that it is C-contiguous.
    """
    return (
        type(value) is _NDARRAY
        and value.dtype is dtype
        and value.ndim == ndim
        and value.flags.writeable
    )


def is_pose_output_pair(out: object) -> TypeGuard[tuple[np.ndarray, np.ndarray]]:
    """Whether ``out`` may be the ``(angles_out, ok_out)`` of the one-pose inverse.

    A tuple of two arrays that pass :func:`is_pose_output`, float64 2-D and
    bool 1-D, checked in one call: at one pose a Python call costs about as
    much as the checks it makes (one call for both took 60-70 ns off the
    one-pose inverse with ``out=``, by thread time).
    """
    if type(out) is not tuple or len(out) != 2:
        return False
    angles, ok = out
    return (
        type(angles) is _NDARRAY
        and angles.dtype is _FLOAT64
        and angles.ndim == 2
        and angles.flags.writeable
        and type(ok) is _NDARRAY
        and ok.dtype is _BOOL
        and ok.ndim == 1
        and ok.flags.writeable
    )
