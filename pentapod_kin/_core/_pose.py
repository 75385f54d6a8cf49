"""One-pose kernels: one ``(n_legs, 3)`` pose, no groups, no tables.

One control cycle calls these. Each is compiled eagerly (with
:data:`._config.POSE_JIT`: holding the GIL) for one signature:
float64 input of any strides (writeable or not), the robot's read-only
parameters and writeable outputs, so a call with anything else is a TypeError and the public
wrapper falls back to its checked path. Each returns False, writing nothing,
unless the shapes fit the robot and the outputs are C-contiguous (as the
checked path requires). They run the scalar form of the batch kernels' leg
code with the same flags, so their results equal the batch kernels' bit for
bit.

At one pose the Numba dispatcher's typing of the arguments costs more than
the kernel, so the wrappers call :func:`entry_point` of each instead, having
checked themselves what the dispatcher would (:func:`._arrays.is_pose_candidate`,
:func:`._arrays.is_pose_output`): exact ndarray types, dtypes and dimensions,
writeable outputs.
"""

import math
from typing import Any

from numba import njit, types

from ._config import JIT, POSE_JIT
from ._leg import beyond_sincos, foot, foot_libm, ik_constants, solve_leg, write_leg_points

__all__ = [
    "entry_point",
    "forward_pose_kernel",
    "inverse_pose_kernel",
    "leg_points_pose_kernel",
    "pose_signatures",
    "workspace_pose_kernel",
]

_POSE = types.Array(types.float64, 2, "A")
_INPUT = types.Array(types.float64, 2, "A", readonly=True)  # writeable arrays convert to it
_PARAMS = types.Array(types.float64, 2, "C", readonly=True)
_MASK = types.Array(types.boolean, 1, "A")
_POINTS = types.Array(types.float64, 3, "A")


def pose_signatures(inputs, *outputs, tables=1):
    """Return the signature ``boolean(*inputs, *params, *outputs)``, in a list.

    ``inputs`` is the count of float64 input arrays: 2-D, any strides,
    read-only (a writeable array is taken as one); ``tables`` the count of
    the robot's parameter arrays (``Robot._params`` and its like).
    """
    return [types.boolean(*[_INPUT] * inputs, *[_PARAMS] * tables, *outputs)]


def entry_point(kernel: Any) -> Any:
    """Return the compiled function of ``kernel``'s signature, called untyped.

    Its arguments must be of exactly those types (the caller checks): an array
    of another dimension or dtype would be misread. Where Numba keeps it
    elsewhere, the dispatcher itself (which types and checks every call).
    """
    try:
        return kernel.overloads[kernel.signatures[0]].entry_point
    except (AttributeError, KeyError, IndexError, TypeError):
        return kernel


@njit(inline="always", **JIT)
def _fits(pose, n):
    return pose.shape[0] == n and pose.shape[1] == 3


@njit(inline="always", **JIT)
def is_contiguous(out):
    """Whether ``out`` is C-contiguous (its strides those of its shape)."""
    step = out.itemsize
    for axis in range(out.ndim - 1, -1, -1):
        if out.shape[axis] != 1 and out.strides[axis] != step:
            return False
        step *= out.shape[axis]
    return True


@njit(pose_signatures(1, _POSE, _MASK), **POSE_JIT)
def inverse_pose_kernel(feet, p, angles, ok):
    """Angles ``(n, 3)`` and mask ``(n,)`` of one pose of feet ``(n, 3)``."""
    n = p.shape[0]
    if not (_fits(feet, n) and _fits(angles, n) and ok.shape[0] == n and is_contiguous(angles)
            and is_contiguous(ok)):
        return False
    for leg in range(n):
        theta, phi, alpha, good = solve_leg(
            feet[leg, 0], feet[leg, 1], feet[leg, 2], ik_constants(p, leg)
        )
        angles[leg, 0] = theta if good else math.nan
        angles[leg, 1] = phi if good else math.nan
        angles[leg, 2] = alpha if good else math.nan
        ok[leg] = good
    return True


@njit(pose_signatures(1, _MASK), **POSE_JIT)
def workspace_pose_kernel(feet, p, ok):
    """Mask ``(n,)`` of one pose of feet ``(n, 3)``: the ``ok`` of the inverse."""
    n = p.shape[0]
    if not (_fits(feet, n) and ok.shape[0] == n and is_contiguous(ok)):
        return False
    for leg in range(n):
        ok[leg] = solve_leg(feet[leg, 0], feet[leg, 1], feet[leg, 2], ik_constants(p, leg))[3]
    return True


@njit(pose_signatures(1, _POSE), **POSE_JIT)
def forward_pose_kernel(angles, p, feet):
    """Feet ``(n, 3)`` of one pose of angles ``(n, 3)``."""
    n = p.shape[0]
    if not (_fits(angles, n) and _fits(feet, n) and is_contiguous(feet)):
        return False
    for leg in range(n):
        theta, phi, alpha = angles[leg, 0], angles[leg, 1], angles[leg, 2]
        if beyond_sincos(theta, phi, alpha):
            x, y, z = foot_libm(theta, phi, alpha, p, leg)
        else:
            x, y, z = foot(theta, phi, alpha, p, leg)
        feet[leg, 0] = x
        feet[leg, 1] = y
        feet[leg, 2] = z
    return True


@njit(pose_signatures(1, _POINTS), **POSE_JIT)
def leg_points_pose_kernel(angles, p, points):
    """Hip, femur joint, knee and foot ``(n, 4, 3)`` of one pose of angles ``(n, 3)``."""
    n = p.shape[0]
    if not (_fits(angles, n) and points.shape[0] == n and points.shape[1] == 4
            and points.shape[2] == 3 and is_contiguous(points)):
        return False
    for leg in range(n):
        write_leg_points(points[leg], angles[leg, 0], angles[leg, 1], angles[leg, 2], p, leg)
    return True
