"""Posed kinematics kernels: the world-to-body transform fused with the leg solve.

A batch is ``M`` body poses ``(M, 6)`` with their world feet ``(M, n, 3)``.
Like the plain inverse kernels they work on blocks of :data:`BLOCK` poses: the
rotation rows (vector sine and cosine) and position of each pose of the block
go into contiguous scratch rows once, then for each leg the block's feet are moved into the body
frame and solved in one loop over contiguous rows, with the leg's constants as
scalars. Every coordinate is taken to float64 on load, so float32 input is
solved in float64 and only rounded when stored.
"""

import math

import numpy as np
from numba import njit, prange, types

from ._config import BLOCK, JIT, PARALLEL_CHUNKS, PARALLEL_JIT
from ._frames import rotation_rows, to_body, to_world
from ._leg import ik_constants, leg_plane, leg_to_body, solve_leg
from ._vmath import SINCOS_MAX_ARG, sincos

#: Scratch rows: 9 rotation entries and 3 position coordinates per pose, then
#: three body-frame coordinates and three angles of one leg.
_POSE_ROWS = 12
_LEG_ROWS = 6


@njit(inline="always", **JIT)
def _rows_of(cr, sr, cp, sp, cy, sy):
    """Return the nine entries of :func:`._frames.rotation_rows` from the angles' cos/sin."""
    return (
        cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
        -sp, cp * sr, cp * cr,
    )


@njit(inline="always", **JIT)
def _load_poses(poses, k0, count, frame):
    """Rotation rows and positions of ``poses[k0:k0 + count]`` into ``frame``.

    The vector sine and cosine (a loop that packs into SIMD code); angles
    beyond their range reduction take libm's, through ``rotation_rows``.
    """
    huge = 0
    for i in range(count):
        roll = float(poses[k0 + i, 3])
        pitch = float(poses[k0 + i, 4])
        yaw = float(poses[k0 + i, 5])
        sr, cr = sincos(roll)
        sp, cp = sincos(pitch)
        sy, cy = sincos(yaw)
        r = _rows_of(cr, sr, cp, sp, cy, sy)
        for j in range(9):
            frame[j, i] = r[j]
        frame[9, i] = float(poses[k0 + i, 0])
        frame[10, i] = float(poses[k0 + i, 1])
        frame[11, i] = float(poses[k0 + i, 2])
        huge += (abs(roll) > SINCOS_MAX_ARG) | (abs(pitch) > SINCOS_MAX_ARG) | (
            abs(yaw) > SINCOS_MAX_ARG)
    if huge:  # rare: libm
        for i in range(count):
            roll, pitch, yaw = poses[k0 + i, 3], poses[k0 + i, 4], poses[k0 + i, 5]
            if max(abs(roll), abs(pitch), abs(yaw)) > SINCOS_MAX_ARG:
                r = rotation_rows(float(roll), float(pitch), float(yaw))
                for j in range(9):
                    frame[j, i] = r[j]


@njit(inline="always", **JIT)
def _leg_to_body(feet, leg, k0, count, frame, rows):
    """World feet of ``leg`` for the block, in each pose's body frame, into ``rows[0:3]``."""
    for i in range(count):
        r = (frame[0, i], frame[1, i], frame[2, i], frame[3, i], frame[4, i], frame[5, i],
             frame[6, i], frame[7, i], frame[8, i])
        origin = (frame[9, i], frame[10, i], frame[11, i])
        rows[0, i], rows[1, i], rows[2, i] = to_body(
            r, origin, float(feet[k0 + i, leg, 0]), float(feet[k0 + i, leg, 1]),
            float(feet[k0 + i, leg, 2]))


@njit(inline="always", **JIT)
def _inverse_posed_blocks(feet, poses, p, angles, ok, first, last):
    n_poses = feet.shape[0]
    width = min(BLOCK, n_poses)
    frame = np.empty((_POSE_ROWS, width))
    rows = np.empty((_LEG_ROWS, width))
    good = np.empty(width, dtype=np.bool_)
    xs, ys, zs = rows[0], rows[1], rows[2]
    thetas, phis, alphas = rows[3], rows[4], rows[5]
    for block in range(first, last):
        k0 = block * BLOCK
        count = min(BLOCK, n_poses - k0)
        _load_poses(poses, k0, count, frame)
        for leg in range(feet.shape[1]):
            _leg_to_body(feet, leg, k0, count, frame, rows)
            k = ik_constants(p, leg)
            for i in range(count):
                theta, phi, alpha, reached = solve_leg(xs[i], ys[i], zs[i], k)
                thetas[i] = theta if reached else math.nan
                phis[i] = phi if reached else math.nan
                alphas[i] = alpha if reached else math.nan
                good[i] = reached
            for i in range(count):
                angles[k0 + i, leg, 0] = thetas[i]
                angles[k0 + i, leg, 1] = phis[i]
                angles[k0 + i, leg, 2] = alphas[i]
                ok[k0 + i, leg] = good[i]


@njit(inline="always", **JIT)
def _n_blocks(n_poses):
    return (n_poses + BLOCK - 1) // BLOCK


@njit(**JIT)
def inverse_posed_kernel(feet, poses, p, angles, ok):
    """Angles ``(M, n, 3)`` and mask ``(M, n)`` of world feet ``(M, n, 3)``, body at ``poses``."""
    _inverse_posed_blocks(feet, poses, p, angles, ok, 0, _n_blocks(feet.shape[0]))


@njit(**PARALLEL_JIT)
def inverse_posed_kernel_parallel(feet, poses, p, angles, ok):
    """:func:`inverse_posed_kernel` on all threads (the same block code, bit-identical)."""
    n_blocks = _n_blocks(feet.shape[0])
    n_chunks = min(PARALLEL_CHUNKS, n_blocks)
    for chunk in prange(n_chunks):
        first = chunk * n_blocks // n_chunks
        last = (chunk + 1) * n_blocks // n_chunks
        _inverse_posed_blocks(feet, poses, p, angles, ok, first, last)


_ROW_READONLY = types.Array(types.float64, 1, "C", readonly=True)
_LEGS = types.Array(types.float64, 2, "C")
_LEGS_READONLY = types.Array(types.float64, 2, "C", readonly=True)
_MASK = types.Array(types.boolean, 1, "C")


@njit([types.boolean(_LEGS_READONLY, _ROW_READONLY, _LEGS_READONLY, _LEGS, _MASK)], **JIT)
def inverse_posed_one_kernel(feet, pose, p, angles, ok):
    """:func:`inverse_posed_kernel` for one pose ``(6,)`` and its feet ``(n, 3)``.

    Compiled only for C-contiguous float64 input and writeable outputs
    (anything else is a TypeError), so a control cycle pays no type dispatch.
    The inputs' one signature is read-only, which takes writeable arrays
    too (about 10 ns a conversion): each signature more is about 3 s of
    compilation at import. Returns False, writing nothing, unless the shapes
    fit the robot.
    """
    n = p.shape[0]
    if not (feet.shape[0] == n and feet.shape[1] == 3 and pose.shape[0] == 6
            and angles.shape[0] == n and angles.shape[1] == 3 and ok.shape[0] == n):
        return False
    sr, cr = sincos(pose[3])
    sp, cp = sincos(pose[4])
    sy, cy = sincos(pose[5])
    r = _rows_of(cr, sr, cp, sp, cy, sy)
    if max(abs(pose[3]), abs(pose[4]), abs(pose[5])) > SINCOS_MAX_ARG:
        r = rotation_rows(pose[3], pose[4], pose[5])
    for leg in range(n):
        bx, by, bz = to_body(r, pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
        theta, phi, alpha, reached = solve_leg(bx, by, bz, ik_constants(p, leg))
        angles[leg, 0] = theta if reached else math.nan
        angles[leg, 1] = phi if reached else math.nan
        angles[leg, 2] = alpha if reached else math.nan
        ok[leg] = reached
    return True


@njit(**JIT)
def forward_posed_kernel(angles, poses, p, feet):
    """World feet ``(M, n, 3)`` for joint angles ``(M, n, 3)`` under ``poses`` (M, 6).

    libm's sine and cosine (any argument size); a leg with a NaN angle is NaN
    in every coordinate.
    """
    for k in range(angles.shape[0]):
        r = rotation_rows(float(poses[k, 3]), float(poses[k, 4]), float(poses[k, 5]))
        origin = (float(poses[k, 0]), float(poses[k, 1]), float(poses[k, 2]))
        for leg in range(angles.shape[1]):
            theta = float(angles[k, leg, 0])
            phi = float(angles[k, leg, 1])
            tibia = float(angles[k, leg, 2]) - phi
            _, _, _, foot_r, foot_z = leg_plane(math.sin(phi), math.cos(phi), math.sin(tibia),
                                                math.cos(tibia), p, leg)
            bx, by, bz = leg_to_body(math.sin(theta), math.cos(theta), foot_r, foot_z, p, leg)
            feet[k, leg, 0], feet[k, leg, 1], feet[k, leg, 2] = to_world(r, origin, bx, by, bz)
