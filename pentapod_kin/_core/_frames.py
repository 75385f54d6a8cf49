"""Rotations and body/world transforms for one pose, as Numba functions.

A body pose is ``(x, y, z, roll, pitch, yaw)`` in the world frame with
rotation ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``. The rotation travels as its
nine entries row by row (a tuple ``r``), so kernels keep it in registers.
:mod:`pentapod_kin.frames` is the public face of the same maths; every
caller in the package goes through these functions, so the gait's kernels
and its Python glue agree bit for bit.
"""

import math

from numba import njit

from ._config import JIT


@njit(inline="always", **JIT)
def rotation_rows(roll, pitch, yaw):
    """Rows of ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``, flattened to nine entries."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (
        cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
        -sp, cp * sr, cp * cr,
    )


@njit(inline="always", **JIT)
def to_body(r, pose, x, y, z):
    """World point -> body frame, for the rotation rows ``r`` of ``pose``."""
    dx, dy, dz = x - pose[0], y - pose[1], z - pose[2]
    return (
        r[0] * dx + r[3] * dy + r[6] * dz,
        r[1] * dx + r[4] * dy + r[7] * dz,
        r[2] * dx + r[5] * dy + r[8] * dz,
    )


@njit(inline="always", **JIT)
def to_world(r, pose, x, y, z):
    """Body point -> world frame, for the rotation rows ``r`` of ``pose``."""
    return (
        pose[0] + r[0] * x + r[1] * y + r[2] * z,
        pose[1] + r[3] * x + r[4] * y + r[5] * z,
        pose[2] + r[6] * x + r[7] * y + r[8] * z,
    )


@njit(**JIT)
def transform_points(pose, points, out, into_body):
    """Move points ``(K, 3)`` of one ``pose`` into ``out`` ``(K, 3)``.

    World -> body frame if ``into_body``, else body -> world.
    """
    r = rotation_rows(pose[3], pose[4], pose[5])
    for k in range(points.shape[0]):
        x, y, z = points[k, 0], points[k, 1], points[k, 2]
        out[k, 0], out[k, 1], out[k, 2] = (to_body(r, pose, x, y, z) if into_body
                                           else to_world(r, pose, x, y, z))


@njit(**JIT)
def integrate(pose, vx, vy, wz, duration, out):
    """Pose after ``duration`` at the constant body-frame twist (exact arc).

    Height, roll and pitch are kept; the body turns about its own z axis.
    """
    turn = wz * duration
    if abs(turn) > 1e-9:
        along = math.sin(turn) / wz
        across = (1.0 - math.cos(turn)) / wz
    else:
        along = duration
        across = 0.5 * turn * duration
    bx = along * vx - across * vy
    by = across * vx + along * vy
    c, s = math.cos(pose[5]), math.sin(pose[5])
    out[0] = pose[0] + c * bx - s * by
    out[1] = pose[1] + s * bx + c * by
    out[2] = pose[2]
    out[3] = pose[3]
    out[4] = pose[4]
    out[5] = pose[5] + turn


@njit(**JIT)
def rotations_kernel(poses, out):
    """Rotation matrices ``out`` (K, 3, 3) of body poses ``poses`` (K, 6)."""
    for k in range(poses.shape[0]):
        r = rotation_rows(poses[k, 3], poses[k, 4], poses[k, 5])
        for i in range(3):
            for j in range(3):
                out[k, i, j] = r[3 * i + j]
