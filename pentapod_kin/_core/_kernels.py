"""Batch kernels: one per job, each over ``(M, n_legs, 3)`` batches.

The batch kernels see a batch as its flat ``(M * n_legs)`` feet (or angle
triples) and run the branch-free leg equations over them in groups of
:data:`LANES` poses: the loop over a group is the one that becomes packed SIMD
code, its loads and stores are unit-stride runs of interleaved triples (split
by permutes, no gathers), and each foot's leg constants come from a table of
the packed parameters repeated :data:`LANES` times (:func:`_lane_params`), read
at the foot's place in its group, so every lane reads its own leg's constants
by unit-stride loads. The inverse solve runs as two loops over a group (the
reach and the atan2 arguments into a small scratch, then the angles and the
limits): each body is short enough that more of its iterations overlap. A
C-contiguous batch is read in place; a strided one is copied a group at a
time into a small scratch first. The constants of the atan2 and sincos
polynomials come into the loops through :func:`._vmath.opaque`, so the loops
read them from registers or the stack instead of loading each one's address
and broadcasting it from the constant pool every iteration (the inverse
solve's two loops: 330 instructions per 8 feet before, 288 after). Each
kernel comes as a serial kernel (one control cycle, small batches) and a ``*_parallel`` kernel
that splits the groups over Numba's threads; both run the same group code, so
they give bit-identical results.
"""

import math

import numpy as np
from numba import njit, prange
from numba.extending import overload

from ._config import JIT, LANES, PARALLEL_CHUNKS, PARALLEL_JIT
from ._leg import (
    beyond_sincos,
    foot_libm,
    ik_constants,
    leg_plane,
    leg_to_body,
    solve_leg_angles,
    solve_leg_reach,
    write_leg_points,
)
from ._vmath import (
    ATAN2_CONSTANTS,
    SINCOS_CONSTANTS,
    SINCOS_MAX_ARG,
    opaque,
    prefer_vector_width,
    sincos_with,
)


@njit(inline="always", **JIT)
def _lane_params(p, n_poses, extra_rows):
    """Transpose the parameters, repeating each leg's column for a group of poses.

    ``_lane_params(p, n_poses, 0).T[j]`` is the row of leg ``j % n_legs`` for
    ``j`` up to ``min(LANES, n_poses) * n_legs``, so the leg functions of
    :mod:`._leg` take it as ``p`` with the foot's place in its group as ``leg``.
    ``extra_rows`` more rows of the same width follow, uninitialised: the
    kernel's scratch, in the same allocation.
    """
    n = p.shape[0]
    lanes = min(LANES, n_poses)
    table = np.empty((p.shape[1] + extra_rows, lanes * n))
    for col in range(p.shape[1]):
        for leg in range(n):
            value = p[leg, col]
            for lane in range(lanes):  # no j % n: an integer division per entry
                table[col, lane * n + leg] = value
    return table


def _group_scratch(a):
    """Scratch for :func:`_group`: none (``a`` itself) for a C-contiguous ``a``."""
    return np.empty(LANES * a.shape[1] * 3, dtype=a.dtype)


@overload(_group_scratch, inline="always")
def _group_scratch_jit(a):
    if a.layout == "C":
        return lambda a: a.reshape(a.size)
    return lambda a: np.empty(LANES * a.shape[1] * 3, dtype=a.dtype)


def _group(a, k0, count, scratch):
    """``a[k0:k0 + count]`` flattened: a view of a C-contiguous ``a``, else a copy.

    The copy goes into ``scratch`` (:func:`_group_scratch` of ``a``).
    """
    return np.ascontiguousarray(a[k0:k0 + count]).reshape(-1)


@overload(_group, jit_options={"inline": "always"})
def _group_jit(a, k0, count, scratch):
    if a.layout == "C":
        return lambda a, k0, count, scratch: a[k0:k0 + count].reshape(count * a.shape[1] * 3)

    def copy(a, k0, count, scratch):
        n = a.shape[1]
        for i in range(count):
            for leg in range(n):
                for c in range(3):
                    scratch[(i * n + leg) * 3 + c] = a[k0 + i, leg, c]
        return scratch[: count * n * 3]

    return copy


@njit(inline="always", **JIT)
def _n_groups(n_poses):
    return (n_poses + LANES - 1) // LANES


@njit(inline="always", **JIT)
def _chunk(chunk, n_chunks, n_groups):
    """Return groups ``[first, last)`` of chunk ``chunk`` out of ``n_chunks``."""
    return chunk * n_groups // n_chunks, (chunk + 1) * n_groups // n_chunks


#: Scratch rows between the two halves of the solve (:func:`._leg.solve_leg_reach`).
_HALF_ROWS = 7


@njit(inline="always", **JIT)
def _reach_group(src, lane_p, atan2_k, rows, m):
    """First half of the solve of the ``m`` feet of ``src`` into the scratch ``rows``."""
    for j in range(m):
        theta, sin_both, cos_alpha, re, im, guess, reach = solve_leg_reach(
            src[3 * j], src[3 * j + 1], src[3 * j + 2], ik_constants(lane_p, j), atan2_k
        )
        rows[0, j] = theta
        rows[1, j] = sin_both
        rows[2, j] = cos_alpha
        rows[3, j] = re
        rows[4, j] = im
        rows[5, j] = guess
        rows[6, j] = 1.0 if reach else 0.0


@njit(inline="always", **JIT)
def _angles(rows, lane_p, atan2_k, j):
    """Second half of the solve of foot ``j`` of the group from the scratch ``rows``."""
    return solve_leg_angles(rows[0, j], rows[1, j], rows[2, j], rows[3, j], rows[4, j],
                            rows[5, j], rows[6, j] != 0.0, ik_constants(lane_p, j), atan2_k)


@njit(inline="always", **JIT)
def _solve_group(src, lane_p, atan2_k, rows, dst, ok, m):
    """Inverse solve of the ``m`` feet of ``src`` into ``dst`` and ``ok`` (flat)."""
    _reach_group(src, lane_p, atan2_k, rows, m)
    for j in range(m):
        theta, phi, alpha, good = _angles(rows, lane_p, atan2_k, j)
        dst[3 * j] = theta if good else math.nan
        dst[3 * j + 1] = phi if good else math.nan
        dst[3 * j + 2] = alpha if good else math.nan
        ok[j] = good


@njit(inline="always", **JIT)
def _check_group(src, lane_p, atan2_k, rows, ok, m):
    """Write the ``ok`` of :func:`_solve_group` alone."""
    _reach_group(src, lane_p, atan2_k, rows, m)
    for j in range(m):
        ok[j] = _angles(rows, lane_p, atan2_k, j)[3]


@njit(inline="always", **JIT)
def _inverse_groups(feet, p, angles, ok, first, last):
    prefer_vector_width()
    table = _lane_params(p, feet.shape[0], _HALF_ROWS)
    lane_p, rows = table[: p.shape[1]].T, table[p.shape[1]:]
    atan2_k = opaque(ATAN2_CONSTANTS)
    n = feet.shape[1]
    scratch = _group_scratch(feet)
    dst = angles.reshape(angles.size)
    good = ok.reshape(ok.size)
    for group in range(first, last):
        k0 = group * LANES
        count = min(LANES, feet.shape[0] - k0)
        f0 = k0 * n
        _solve_group(_group(feet, k0, count, scratch), lane_p, atan2_k, rows, dst[3 * f0:],
                     good[f0:], count * n)


@njit(inline="always", **JIT)
def _workspace_groups(feet, p, ok, first, last):
    prefer_vector_width()
    table = _lane_params(p, feet.shape[0], _HALF_ROWS)
    lane_p, rows = table[: p.shape[1]].T, table[p.shape[1]:]
    atan2_k = opaque(ATAN2_CONSTANTS)
    n = feet.shape[1]
    scratch = _group_scratch(feet)
    good = ok.reshape(ok.size)
    for group in range(first, last):
        k0 = group * LANES
        count = min(LANES, feet.shape[0] - k0)
        _check_group(_group(feet, k0, count, scratch), lane_p, atan2_k, rows, good[k0 * n:],
                     count * n)


@njit(inline="always", **JIT)
def _forward_group(src, lane_p, sincos_k, dst, m):
    """Write the feet of the ``m`` angle triples of ``src`` into ``dst`` (flat).

    Returns the count of angles beyond :data:`SINCOS_MAX_ARG`, whose feet are
    left wrong. The body is :func:`._leg.foot` written out: called through it,
    this loop does not vectorise.
    """
    huge = 0
    for j in range(m):
        theta, phi, alpha = float(src[3 * j]), float(src[3 * j + 1]), float(src[3 * j + 2])
        tibia = alpha - phi
        sin_theta, cos_theta = sincos_with(theta, sincos_k)
        sin_phi, cos_phi = sincos_with(phi, sincos_k)
        sin_tibia, cos_tibia = sincos_with(tibia, sincos_k)
        _, _, _, foot_r, foot_z = leg_plane(sin_phi, cos_phi, sin_tibia, cos_tibia, lane_p, j)
        dst[3 * j], dst[3 * j + 1], dst[3 * j + 2] = leg_to_body(
            sin_theta, cos_theta, foot_r, foot_z, lane_p, j
        )
        huge += (abs(theta) > SINCOS_MAX_ARG) | (abs(phi) > SINCOS_MAX_ARG) | (
            abs(tibia) > SINCOS_MAX_ARG
        )
    return huge


@njit(inline="always", **JIT)
def _forward_groups(angles, p, feet, first, last):
    prefer_vector_width()
    lane_p = _lane_params(p, angles.shape[0], 0).T
    sincos_k = opaque(SINCOS_CONSTANTS)
    n = angles.shape[1]
    scratch = _group_scratch(angles)
    dst = feet.reshape(feet.size)
    for group in range(first, last):
        k0 = group * LANES
        count = min(LANES, angles.shape[0] - k0)
        src = _group(angles, k0, count, scratch)
        out = dst[3 * k0 * n:]
        if _forward_group(src, lane_p, sincos_k, out, count * n):  # beyond sincos: libm, rare
            for j in range(count * n):
                theta, phi, alpha = src[3 * j], src[3 * j + 1], src[3 * j + 2]
                if beyond_sincos(theta, phi, alpha):
                    out[3 * j], out[3 * j + 1], out[3 * j + 2] = foot_libm(
                        theta, phi, alpha, p, j % n
                    )


@njit(**JIT)
def inverse_kernel(feet, p, angles, ok):
    """Angles ``(M, n, 3)`` and mask ``(M, n)`` for feet ``(M, n, 3)``."""
    _inverse_groups(feet, p, angles, ok, 0, _n_groups(feet.shape[0]))


@njit(**PARALLEL_JIT)
def inverse_kernel_parallel(feet, p, angles, ok):
    """:func:`inverse_kernel` on all threads."""
    n_groups = _n_groups(feet.shape[0])
    n_chunks = min(PARALLEL_CHUNKS, n_groups)
    for chunk in prange(n_chunks):
        first, last = _chunk(chunk, n_chunks, n_groups)
        _inverse_groups(feet, p, angles, ok, first, last)


@njit(**JIT)
def workspace_kernel(feet, p, ok):
    """Mask ``(M, n)``: the ``ok`` of :func:`inverse_kernel`, without angles."""
    _workspace_groups(feet, p, ok, 0, _n_groups(feet.shape[0]))


@njit(**PARALLEL_JIT)
def workspace_kernel_parallel(feet, p, ok):
    """:func:`workspace_kernel` on all threads."""
    n_groups = _n_groups(feet.shape[0])
    n_chunks = min(PARALLEL_CHUNKS, n_groups)
    for chunk in prange(n_chunks):
        first, last = _chunk(chunk, n_chunks, n_groups)
        _workspace_groups(feet, p, ok, first, last)


@njit(**JIT)
def forward_kernel(angles, p, feet):
    """Feet ``(M, n, 3)`` in the body frame for angles ``(M, n, 3)``."""
    _forward_groups(angles, p, feet, 0, _n_groups(angles.shape[0]))


@njit(**PARALLEL_JIT)
def forward_kernel_parallel(angles, p, feet):
    """:func:`forward_kernel` on all threads."""
    n_groups = _n_groups(angles.shape[0])
    n_chunks = min(PARALLEL_CHUNKS, n_groups)
    for chunk in prange(n_chunks):
        first, last = _chunk(chunk, n_chunks, n_groups)
        _forward_groups(angles, p, feet, first, last)


@njit(**JIT)
def leg_points_kernel(angles, p, points):
    """Hip, femur joint, knee and foot ``(M, n, 4, 3)`` for angles ``(M, n, 3)``."""
    for k in range(angles.shape[0]):
        for leg in range(angles.shape[1]):
            write_leg_points(points[k, leg], angles[k, leg, 0], angles[k, leg, 1],
                             angles[k, leg, 2], p, leg)
