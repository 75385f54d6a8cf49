"""Posed kinematics kernels: the world-to-body transform fused with the leg solve.

A batch is ``M`` body poses ``(M, 6)`` with their world feet ``(M, n, 3)``.
Like the plain inverse kernels they work on blocks of :data:`BLOCK` poses: the
rotation rows and position of each pose of the block go into contiguous
scratch rows once, then for each leg the block's feet are moved into the body
frame and solved in one loop over contiguous rows, with the leg's constants as
scalars. Every coordinate is taken to float64 on load, so float32 input is
solved in float64 and only rounded when stored.
"""

import math

import numpy as np
from numba import njit, prange

from ._config import BLOCK, JIT, PARALLEL_CHUNKS, PARALLEL_JIT
from ._frames import rotation_rows, to_body, to_world
from ._leg import ik_constants, leg_plane, leg_to_body, solve_leg

#: Scratch rows: 9 rotation entries and 3 position coordinates per pose, then
#: three body-frame coordinates and three angles of one leg.
_POSE_ROWS = 12
_LEG_ROWS = 6


@njit(inline="always", **JIT)
def _load_poses(poses, k0, count, frame):
    """Rotation rows and positions of ``poses[k0:k0 + count]`` into ``frame``."""
    for i in range(count):
        r = rotation_rows(float(poses[k0 + i, 3]), float(poses[k0 + i, 4]),
                          float(poses[k0 + i, 5]))
        for j in range(9):
            frame[j, i] = r[j]
        frame[9, i] = float(poses[k0 + i, 0])
        frame[10, i] = float(poses[k0 + i, 1])
        frame[11, i] = float(poses[k0 + i, 2])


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
    for block in range(first, last):
        k0 = block * BLOCK
        count = min(BLOCK, n_poses - k0)
        _load_poses(poses, k0, count, frame)
        for leg in range(feet.shape[1]):
            _leg_to_body(feet, leg, k0, count, frame, rows)
            k = ik_constants(p, leg)
            for i in range(count):
                theta, phi, alpha, good = solve_leg(rows[0, i], rows[1, i], rows[2, i], k)
                rows[3, i] = theta if good else math.nan
                rows[4, i] = phi if good else math.nan
                rows[5, i] = alpha if good else math.nan
                ok[k0 + i, leg] = good
            for i in range(count):
                angles[k0 + i, leg, 0] = rows[3, i]
                angles[k0 + i, leg, 1] = rows[4, i]
                angles[k0 + i, leg, 2] = rows[5, i]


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
