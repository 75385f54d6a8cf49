"""Workspace exits of a pose's legs side by side: the kernels of ``boundary_distance``.

:func:`._exit.exit_distance` traces one ray: its crossings of the boundary
curves (19 square roots and 3 divisions), the first two of them, and two
solves of whether the foot is inside (:func:`._inside.leg_inside`, two more
square roots and a chain of products). The legs of one pose are independent
rays, so here the :data:`RAY_LANES` rays of a group of legs take the heavy
steps together, one ray per vector lane: a loop over the lanes that LLVM
vectorises fills every ray's crossings, and after the first two crossings
of each ray are found (scalar), another reads the two tests off signs
(:func:`._inside.inside_by_sign`). What is left is scalar and short: the
rare test that signs do not decide (a limit too near: the full solve), and
the decisions of :func:`._exit.exit_decided`, which for most rays return
at once. Each distance is that of :func:`._exit.exit_distance`, bit for bit:
the same operations on the same floats, in lanes.

For LLVM to vectorise a loop over lanes it must see that no store of one
lane meets a load of another: every number the loops read or write lives
in one flat scratch, rows of :data:`RAY_LANES` floats at constant offsets
(the same loops over 2-D arrays, over views, or over more than one array,
stay scalar), and the loops hold no loop of their own. The robot's
constants are in its lane table (:func:`pack_lane_table`,
``Robot._lane_table``), copied into the head of the scratch, a row a
constant, at each call.
"""

import math

import numpy as np
from numba import njit, types

from ._config import JIT, LEAF_JIT, LLVM_INLINE_JIT, POSE_JIT
from ._exit import (
    MAX_EVENTS,
    N_RAY_CONSTANTS,
    _inside,
    _next_event,
    ends_at_foot,
    exit_decided,
    ray_constants,
    ray_events,
    ray_frame,
    test_points,
)
from ._inside import N_INSIDE_CONSTANTS, inside_by_sign, inside_constants
from ._leg import N_IK_CONSTANTS, ik_constants
from ._pose import is_contiguous, pose_signatures

__all__ = ["LANES_SCRATCH", "exit_distance_kernel", "exit_distance_pose_kernel",
           "pack_lane_table"]

#: Rays traced side by side, one a vector lane (8 doubles in a 512-bit vector).
RAY_LANES = 8

#: Rows of a group's constants, in the lane table and at the head of the
#: scratch: :func:`._leg.ik_constants`, :func:`._exit.ray_constants` and
#: :func:`._inside.inside_constants` of each lane's leg, a row a number.
_IK = 0
_RAY = _IK + N_IK_CONSTANTS
_LIMITS = _RAY + N_RAY_CONSTANTS
CONSTANT_ROWS = _LIMITS + N_INSIDE_CONSTANTS

# The scratch's rows after the constants: the foot and the direction as
# given, the unit direction, the ray in the leg frame, whether it fits (1.0;
# 0.0: its distance is NaN), its first two crossings, the two tests read off
# signs (decided, inside: 1.0 or 0.0), then its MAX_EVENTS crossings.
_PX, _PY, _PZ, _DX, _DY, _UX, _UY = range(CONSTANT_ROWS, CONSTANT_ROWS + 7)
_LEG_X, _LEG_Y, _LEG_UX, _LEG_UY, _DEPTH, _FIT = range(CONSTANT_ROWS + 7, CONSTANT_ROWS + 13)
_FIRST, _SECOND = CONSTANT_ROWS + 13, CONSTANT_ROWS + 14
_ANSWER_DECIDED, _ANSWER_IN, _NEXT_DECIDED, _NEXT_IN = range(CONSTANT_ROWS + 15,
                                                             CONSTANT_ROWS + 19)
_EVENTS = CONSTANT_ROWS + 19

#: Floats of the scratch that :func:`exit_distances` takes.
LANES_SCRATCH = (_EVENTS + MAX_EVENTS) * RAY_LANES


@njit(**LLVM_INLINE_JIT)
def _at(row, j):
    """Index of lane ``j`` of ``row`` in the scratch."""
    return row * RAY_LANES + j


@njit(inline="always", **JIT)
def _put(table, row, j, values):
    for i in range(len(values)):
        table[row + i, j] = values[i]


@njit(**JIT)
def _pack_lane_table(p, q, table):
    n = p.shape[0]
    for g in range(table.shape[0] // CONSTANT_ROWS):
        for j in range(RAY_LANES):
            leg = g * RAY_LANES + j
            leg = leg if leg < n else g * RAY_LANES  # a valid leg whose answers are not read
            base = g * CONSTANT_ROWS
            _put(table, base + _IK, j, ik_constants(p, leg))
            _put(table, base + _RAY, j, ray_constants(p, q, leg))
            _put(table, base + _LIMITS, j, inside_constants(q, leg))


def pack_lane_table(params: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """Pack the robot's leg constants for the lanes, ``(groups * CONSTANT_ROWS, RAY_LANES)``.

    Rows ``g * CONSTANT_ROWS`` on hold group ``g``, legs ``g * RAY_LANES``
    on, lane ``j`` leg ``g * RAY_LANES + j`` (lanes past the last leg: the
    group's first leg, valid numbers whose answers are not read).
    """
    groups = -(-params.shape[0] // RAY_LANES)
    table = np.empty((groups * CONSTANT_ROWS, RAY_LANES))
    _pack_lane_table(params, boundary, table)
    return table


@njit(inline="always", **JIT)
def _lane_constants(lanes, j):
    """Lane ``j``'s ``ik_constants``, ``ray_constants`` and ``inside_constants``.

    Written out: for the loops over lanes to vectorise, each must be a tuple
    of loads at constant rows.
    """
    w = RAY_LANES
    k, r, m = _IK * w + j, _RAY * w + j, _LIMITS * w + j
    ik = (lanes[k], lanes[k + w], lanes[k + 2 * w], lanes[k + 3 * w], lanes[k + 4 * w],
          lanes[k + 5 * w], lanes[k + 6 * w], lanes[k + 7 * w], lanes[k + 8 * w],
          lanes[k + 9 * w], lanes[k + 10 * w], lanes[k + 11 * w], lanes[k + 12 * w],
          lanes[k + 13 * w], lanes[k + 14 * w], lanes[k + 15 * w], lanes[k + 16 * w],
          lanes[k + 17 * w])
    ray = (lanes[r], lanes[r + w], lanes[r + 2 * w], lanes[r + 3 * w], lanes[r + 4 * w],
           lanes[r + 5 * w], lanes[r + 6 * w], lanes[r + 7 * w], lanes[r + 8 * w],
           lanes[r + 9 * w], lanes[r + 10 * w], lanes[r + 11 * w], lanes[r + 12 * w],
           lanes[r + 13 * w])
    limits = (lanes[m], lanes[m + w], lanes[m + 2 * w], lanes[m + 3 * w], lanes[m + 4 * w],
              lanes[m + 5 * w], lanes[m + 6 * w], lanes[m + 7 * w], lanes[m + 8 * w],
              lanes[m + 9 * w], lanes[m + 10 * w], lanes[m + 11 * w], lanes[m + 12 * w],
              lanes[m + 13 * w], lanes[m + 14 * w])
    return ik, ray, limits


@njit(inline="always", **JIT)
def _set_rays(feet, directions, start, table, lanes):
    """Copy group ``start``'s constants, feet and directions into the scratch.

    A lane past the last leg gets a zero direction: it does not fit.
    """
    group = (start // RAY_LANES) * CONSTANT_ROWS
    for i in range(CONSTANT_ROWS):
        for j in range(RAY_LANES):
            lanes[_at(i, j)] = table[group + i, j]
    for j in range(RAY_LANES):
        leg = start + j
        there = leg < feet.shape[0]
        for row, value in ((_PX, feet[leg, 0] if there else 0.0),
                           (_PY, feet[leg, 1] if there else 0.0),
                           (_PZ, feet[leg, 2] if there else 0.0),
                           (_DX, directions[leg, 0] if there else 0.0),
                           (_DY, directions[leg, 1] if there else 0.0)):
            lanes[_at(row, j)] = value


@njit(inline="always", **JIT)
def _lanes_rays(lanes):
    """Every lane's ray in its leg's frame, and its crossings (vectorised)."""
    for j in range(RAY_LANES):
        ik, ray, limits = _lane_constants(lanes, j)
        fit, ux, uy, x, y, leg_ux, leg_uy, depth = ray_frame(
            lanes[_at(_PX, j)], lanes[_at(_PY, j)], lanes[_at(_PZ, j)], lanes[_at(_DX, j)],
            lanes[_at(_DY, j)], ik)
        for row, value in ((_UX, ux), (_UY, uy), (_LEG_X, x), (_LEG_Y, y), (_LEG_UX, leg_ux),
                           (_LEG_UY, leg_uy), (_DEPTH, depth), (_FIT, 1.0 if fit else 0.0)):
            lanes[_at(row, j)] = value
        ray_events(lanes, _at(_EVENTS, j), RAY_LANES, x, y, leg_ux, leg_uy, depth, ray)
        first = _next_event(lanes, _at(_EVENTS, j), RAY_LANES, 0.0)
        lanes[_at(_FIRST, j)] = first
        lanes[_at(_SECOND, j)] = _next_event(lanes, _at(_EVENTS, j), RAY_LANES, first)


@njit(inline="always", **JIT)
def _lanes_tests(lanes, tol):
    """Every lane's two tests, read off signs where they can be (vectorised)."""
    for j in range(RAY_LANES):
        ik, ray, limits = _lane_constants(lanes, j)
        px, py, pz = lanes[_at(_PX, j)], lanes[_at(_PY, j)], lanes[_at(_PZ, j)]
        ux, uy = lanes[_at(_UX, j)], lanes[_at(_UY, j)]
        inside, after = test_points(lanes[_at(_FIRST, j)], lanes[_at(_SECOND, j)], tol)
        decided, answer_in = inside_by_sign(px + inside * ux, py + inside * uy, pz, ik, limits)
        lanes[_at(_ANSWER_DECIDED, j)] = 1.0 if decided else 0.0
        lanes[_at(_ANSWER_IN, j)] = 1.0 if answer_in else 0.0
        decided, next_in = inside_by_sign(px + after * ux, py + after * uy, pz, ik, limits)
        lanes[_at(_NEXT_DECIDED, j)] = 1.0 if decided else 0.0
        lanes[_at(_NEXT_IN, j)] = 1.0 if next_in else 0.0


@njit(inline="always", **JIT)
def _test(lanes, decided_row, inside_row, j, t, p, q, leg):
    """Lane ``j``'s test at ``t`` as the lanes read it, or solved where they could not.

    Solved by :func:`._exit._inside` (its sign test undecided again, then the
    full solve): one compiled copy, not one inlined for each test.
    """
    if lanes[_at(decided_row, j)] != 0.0:
        return lanes[_at(inside_row, j)] != 0.0
    return _inside(lanes[_at(_PX, j)], lanes[_at(_PY, j)], lanes[_at(_PZ, j)],
                   lanes[_at(_UX, j)], lanes[_at(_UY, j)], t, p, q, leg)


@njit(**LEAF_JIT)
def exit_distances(feet, directions, p, q, table, tol, lanes, out):
    """Write the exit distance of every leg of one pose, :func:`._exit.exit_distance`'s.

    Feet ``(n, 3)``, directions ``(n, 2)``, ``out`` ``(n,)``; ``table`` is
    the robot's :func:`pack_lane_table`, ``lanes`` scratch of
    :data:`LANES_SCRATCH` floats.
    """
    n = p.shape[0]
    for start in range(0, n, RAY_LANES):
        _set_rays(feet, directions, start, table, lanes)
        _lanes_rays(lanes)
        _lanes_tests(lanes, tol)
        for j in range(min(RAY_LANES, n - start)):
            leg = start + j
            first, second = lanes[_at(_FIRST, j)], lanes[_at(_SECOND, j)]
            px, py, pz = lanes[_at(_PX, j)], lanes[_at(_PY, j)], lanes[_at(_PZ, j)]
            ux, uy = lanes[_at(_UX, j)], lanes[_at(_UY, j)]
            if lanes[_at(_FIT, j)] == 0.0:
                out[leg] = math.nan
            elif ends_at_foot(px, py, pz, ux, uy, p, q, leg, first):
                out[leg] = 0.0
            else:
                inside, after = test_points(first, second, tol)
                answer_in = _test(lanes, _ANSWER_DECIDED, _ANSWER_IN, j, inside, p, q, leg)
                next_in = _test(lanes, _NEXT_DECIDED, _NEXT_IN, j, after, p, q, leg)
                out[leg] = exit_decided(px, py, pz, ux, uy, p, q, leg, tol, lanes,
                                        _at(_EVENTS, j), RAY_LANES, first, second, inside,
                                        after, answer_in, next_in)


@njit(**JIT)
def exit_distance_kernel(feet, directions, p, q, table, tol, out):
    """Distances ``(M, n)`` for feet ``(M, n, 3)`` and directions ``(M, n, 2)``."""
    lanes = np.empty(LANES_SCRATCH)
    for k in range(feet.shape[0]):
        exit_distances(feet[k], directions[k], p, q, table, tol, lanes, out[k])


@njit(pose_signatures(2, types.Array(types.float64, 1, "A"), types.float64,
                      types.Array(types.float64, 1, "C"), tables=3), **POSE_JIT)
def exit_distance_pose_kernel(feet, directions, p, q, table, out, tol, lanes):
    """:func:`exit_distance_kernel` for one pose: feet ``(n, 3)``, directions ``(n, 2)``.

    Compiled as the kernels of :mod:`._pose` (any strides; anything else is a
    TypeError), allocating nothing: ``lanes`` is the scratch, at least
    :data:`LANES_SCRATCH` floats. Returns False, writing nothing, unless the
    shapes fit the robot, ``out`` is C-contiguous (as the checked path
    requires) and the scratch is long enough.
    """
    n = p.shape[0]
    if not (feet.shape[0] == n and feet.shape[1] == 3 and directions.shape[0] == n
            and directions.shape[1] == 2 and out.shape[0] == n and is_contiguous(out)
            and lanes.size >= LANES_SCRATCH):
        return False
    exit_distances(feet, directions, p, q, table, tol, lanes, out)
    return True
