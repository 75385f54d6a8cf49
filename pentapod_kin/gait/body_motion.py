"""How far the body may move this tick: every limit checked, the motion scaled down to fit.

Each tick the planner asks for a body twist (and, on uneven ground, a change
of height and attitude: the settle). :func:`body_kernel` finds the largest
fraction of it that keeps every limit, by bisection: every stance foot
reachable inside the joint limits, within one tick's servo travel of its last
angles and reachable at swing height above itself; the stance margin; every
leg due to step still liftable once the swings land; every swing foot held
over a point in the world able to stay there.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._boundary import solve_foot
from .._core._config import JIT
from .._core._frames import integrate, rotation_rows, to_body
from .stability import due_margins, landed_feet, margin
from .swing import solve_within

__all__: list[str] = []

# Array types of the kernels' arguments (Numba compiles them for these dtypes).
_F = NDArray[np.float64]
_B = NDArray[np.bool_]
#: ``rotation_rows``: the nine entries of a rotation matrix, row by row.
_Rows = tuple[float, float, float, float, float, float, float, float, float]


@njit(**JIT)
def _held_stays(p: _F, leg: int, r: _Rows, new_pose: _F, feet: _F, held_world: _F, prev: _F,
                max_step: float, angles: _F) -> bool:
    """Whether a held swing foot can reach its held point and stay where it is in the world."""
    bx, by, bz = to_body(r, new_pose, held_world[leg, 0], held_world[leg, 1],
                         held_world[leg, 2])
    if not solve_foot(bx, by, bz, p, leg)[3]:
        return False
    bx, by, bz = to_body(r, new_pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
    still = solve_within(p, leg, bx, by, bz, prev, max_step, angles)
    angles[leg, 0] = prev[leg, 0]
    angles[leg, 1] = prev[leg, 1]
    angles[leg, 2] = prev[leg, 2]
    return still


@njit(**JIT)
def feasible(p: _F, pose: _F, twist: _F, settle: _F, scale: float, dt: float, feet: _F,
             stance: _B, prev: _F, max_step: float, floor: float, lift: float,
             target_body: _F, due: _B, due_floor: _F, landed: _F, margins: _F,
             liftable: _B, held: _B, held_world: _F, active: _B, new_pose: _F,
             angles: _F) -> bool:
    """Whether ``scale`` of the twist (and the settle) keeps every limit; writes the pose."""
    integrate(pose, scale * twist[0], scale * twist[1], scale * twist[2], dt, new_pose)
    new_pose[2] += settle[0]
    new_pose[3] += settle[1]
    new_pose[4] += settle[2]
    r = rotation_rows(new_pose[3], new_pose[4], new_pose[5])
    for leg in range(feet.shape[0]):
        if not stance[leg]:
            # a swing foot is carried by the body: its joints do not move
            angles[leg, 0] = prev[leg, 0]
            angles[leg, 1] = prev[leg, 1]
            angles[leg, 2] = prev[leg, 2]
            if held[leg] and not _held_stays(p, leg, r, new_pose, feet, held_world, prev,
                                             max_step, angles):
                return False
            continue
        bx, by, bz = to_body(r, new_pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
        if not solve_within(p, leg, bx, by, bz, prev, max_step, angles):
            return False
        # a stance foot must stay liftable: reachable at swing height above
        # itself (one that already is not, put down on uneven ground, is let be)
        if liftable[leg]:
            bx, by, bz = to_body(r, new_pose, feet[leg, 0], feet[leg, 1], feet[leg, 2] + lift)
            if not solve_foot(bx, by, bz, p, leg)[3]:
                return False
    if margin(feet, stance, new_pose[0], new_pose[1]) < floor:
        return False
    landed_feet(new_pose, feet, stance, target_body, landed)
    due_margins(landed, stance, due, active, new_pose[0], new_pose[1], margins)
    for leg in range(feet.shape[0]):
        if margins[leg] < due_floor[leg]:
            return False
    return True


@njit(**JIT)
def body_kernel(p: _F, pose: _F, twist: _F, settle: _F, dt: float, feet: _F, stance: _B,
                prev: _F, max_step: float, min_margin: float, lift_margin: float,
                lift: float, target_body: _F, due: _B, held: _B, held_world: _F,
                active: _B, bisections: int, new_pose: _F, angles: _F) -> float:
    """Largest scale in [0, 1] of ``twist`` this tick that keeps every limit.

    ``settle`` is the change of body height, roll and pitch asked this tick
    (towards the ground under the feet): first scaled down alone (bisection,
    written back) until standing with it keeps every limit, then kept while
    the twist is scaled.

    Limits: every stance foot reachable inside the joint limits, within
    ``max_step`` of its previous angles and reachable at ``lift`` above
    itself; the stance margin at least ``min_margin``; every ``due`` stance
    leg (the next to step) liftable with ``lift_margin`` once the swing feet
    have landed on their targets; every ``held`` swing foot (kept over a
    point in the world: lift-off while rising, touchdown while lowered)
    able to reach that point ``held_world`` and to stay where it is in the
    world within ``max_step``. A limit already broken may not get worse.
    Swing feet are carried by the body. Writes the pose reached and the joint
    angles there. Scale 0 (standing) always works when the previous tick was
    feasible.
    """
    n = feet.shape[0]
    landed = np.empty((n, 3))
    margins = np.empty(n)
    liftable = np.empty(n, dtype=np.bool_)
    r = rotation_rows(pose[3], pose[4], pose[5])
    for leg in range(n):
        bx, by, bz = to_body(r, pose, feet[leg, 0], feet[leg, 1], feet[leg, 2] + lift)
        liftable[leg] = stance[leg] and solve_foot(bx, by, bz, p, leg)[3]
        if held[leg]:
            bx, by, bz = to_body(r, pose, held_world[leg, 0], held_world[leg, 1],
                                 held_world[leg, 2])
            # a held point already out of reach is let go (the foot follows the body)
            held[leg] = solve_foot(bx, by, bz, p, leg)[3]
    floor = min(min_margin, margin(feet, stance, pose[0], pose[1]))
    due_floor = np.empty(n)
    landed_feet(pose, feet, stance, target_body, landed)
    due_margins(landed, stance, due, active, pose[0], pose[1], due_floor)
    for leg in range(n):
        due_floor[leg] = min(due_floor[leg], lift_margin)

    def fits(scale: float, floor: float) -> bool:
        return feasible(p, pose, twist, settle, scale, dt, feet, stance, prev, max_step, floor,
                        lift, target_body, due, due_floor, landed, margins, liftable, held,
                        held_world, active, new_pose, angles)

    if settle[0] != 0.0 or settle[1] != 0.0 or settle[2] != 0.0:
        asked = settle.copy()
        if not fits(0.0, floor):
            low, high = 0.0, 1.0
            for _ in range(bisections):
                mid = 0.5 * (low + high)
                settle[:] = mid * asked
                if fits(0.0, floor):
                    low = mid
                else:
                    high = mid
            settle[:] = low * asked
    if fits(1.0, floor):
        return 1.0
    low, high = 0.0, 1.0
    for _ in range(bisections):
        mid = 0.5 * (low + high)
        if fits(mid, floor):
            low = mid
        else:
            high = mid
    fits(low, -math.inf)
    return low
