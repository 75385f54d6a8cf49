"""One-pose kernels: one ``(n_legs, 3)`` pose, no groups, no tables.

One control cycle calls these. Each is compiled eagerly for C-contiguous
float64 input (writeable or not), the robot's read-only parameters and
C-contiguous writeable outputs, so a call with anything else is a TypeError
and the public wrapper falls back to its checked path. Each returns False,
writing nothing, unless the shapes fit the robot. They run the scalar form of
the batch kernels' leg code with the same flags, so their results equal the
batch kernels' bit for bit.
"""

import math

from numba import njit, types

from ._config import JIT
from ._leg import beyond_sincos, foot, foot_libm, ik_constants, solve_leg, write_leg_points

_POSE = types.Array(types.float64, 2, "C")
_POSE_READONLY = types.Array(types.float64, 2, "C", readonly=True)
_MASK = types.Array(types.boolean, 1, "C")
_POINTS = types.Array(types.float64, 3, "C")


def _signatures(*outputs):
    """Signatures ``boolean(pose, params, *outputs)`` for a writeable or read-only pose."""
    return [types.boolean(pose, _POSE_READONLY, *outputs) for pose in (_POSE, _POSE_READONLY)]


@njit(inline="always", **JIT)
def _fits(pose, n):
    return pose.shape[0] == n and pose.shape[1] == 3


@njit(_signatures(_POSE, _MASK), **JIT)
def inverse_pose_kernel(feet, p, angles, ok):
    """Angles ``(n, 3)`` and mask ``(n,)`` of one pose of feet ``(n, 3)``."""
    n = p.shape[0]
    if not (_fits(feet, n) and _fits(angles, n) and ok.shape[0] == n):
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


@njit(_signatures(_MASK), **JIT)
def workspace_pose_kernel(feet, p, ok):
    """Mask ``(n,)`` of one pose of feet ``(n, 3)``: the ``ok`` of the inverse."""
    n = p.shape[0]
    if not (_fits(feet, n) and ok.shape[0] == n):
        return False
    for leg in range(n):
        ok[leg] = solve_leg(feet[leg, 0], feet[leg, 1], feet[leg, 2], ik_constants(p, leg))[3]
    return True


@njit(_signatures(_POSE), **JIT)
def forward_pose_kernel(angles, p, feet):
    """Feet ``(n, 3)`` of one pose of angles ``(n, 3)``."""
    n = p.shape[0]
    if not (_fits(angles, n) and _fits(feet, n)):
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


@njit(_signatures(_POINTS), **JIT)
def leg_points_pose_kernel(angles, p, points):
    """Hip, femur joint, knee and foot ``(n, 4, 3)`` of one pose of angles ``(n, 3)``."""
    n = p.shape[0]
    if not (_fits(angles, n) and points.shape[0] == n and points.shape[1] == 4
            and points.shape[2] == 3):
        return False
    for leg in range(n):
        write_leg_points(points[leg], angles[leg, 0], angles[leg, 1], angles[leg, 2], p, leg)
    return True
