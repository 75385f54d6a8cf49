"""How far the body may move this tick: every limit checked, the motion scaled down to fit.

Before the kernel, :func:`acceleration_scale` caps how much of the twist may
be asked at all, so that the body speeds up no faster than the gait's
``max_acceleration``.

Each tick the planner asks for a body twist (and, on uneven ground, a change
of height and attitude: the settle; and, posing, a change of the body's pose
offset: the step, see :mod:`~pentapod_kin.gait.posing`). :func:`body_kernel` finds the largest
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
from .._core._config import JIT, LEAF_JIT
from .._core._frames import integrate, rotation_rows, to_body, to_world
from .._core._params import N_PARAMS
from .posing import set_offset
from .stability import due_margins, landed_feet, margin_into
from .swing import solve_within, swing_masks

__all__ = ["body_scratch"]

# Array types of the kernels' arguments (Numba compiles them for these dtypes).
_F = NDArray[np.float64]
_B = NDArray[np.bool_]
#: ``rotation_rows``: the nine entries of a rotation matrix, row by row.
_Rows = tuple[float, float, float, float, float, float, float, float, float]

#: Samples of a posed swing foot's straight way to its target, checked per trial.
_WAY_SAMPLES = 8

#: :func:`body_kernel`'s float scratch: per leg the held points and landed feet
#: (3 each), the margins and the due legs' floors (1 each); then a zero pose
#: step (6) and the settle and step asked (3, 6).
_FLOATS_PER_LEG = 8
_FLOATS = 15
#: Its bool scratch per leg: the four swing masks, the kept limits, the hull's others.
_BOOLS_PER_LEG = 6


def body_scratch(n_legs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the float, bool and hull scratch of :func:`body_kernel` for ``n_legs`` legs.

    Made once by its caller, so the kernel allocates nothing and is compiled
    without Numba's reference counting: then converting its thirty-odd
    arguments, every tick, takes no reference-counted wrapper per array. The
    hull ``(4, 2 n_legs)`` is the margins' scratch, which
    :func:`~.swing.swing_tick` takes too.
    """
    return (np.empty(_FLOATS_PER_LEG * n_legs + _FLOATS),
            np.empty(_BOOLS_PER_LEG * n_legs, dtype=np.bool_), np.empty((4, 2 * n_legs)))


def acceleration_scale(twist: _F, velocity: _F, linear: float, angular: float) -> float:
    """Largest scale in [0, 1] of ``twist`` that changes ``velocity`` by at most the limits.

    ``twist`` and ``velocity`` are ``(vx, vy, wz)``; the change of ``(vx, vy)``
    may be at most ``linear`` long, that of ``wz`` at most ``angular``. Only
    speeding up is capped: when no scale keeps a limit (the twist turns away
    from the velocity), the scale that changes it least is taken, so a stop or
    a turn of direction is never delayed.
    """
    scale = 1.0
    for part, limit in ((slice(0, 2), linear), (slice(2, 3), angular)):
        t, v = twist[part], velocity[part]
        tt = float(t @ t)
        if tt == 0.0:
            continue
        # |s t - v| <= limit: s up to the larger root of the quadratic, if it has one
        b = float(t @ v)
        disc = b * b - tt * (float(v @ v) - limit * limit)
        top = (b + math.sqrt(disc)) / tt if disc >= 0.0 else b / tt
        scale = min(scale, top)
    return min(max(scale, 0.0), 1.0)


@njit(**LEAF_JIT)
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


@njit(**LEAF_JIT)
def _swing_way(p: _F, leg: int, swing_body: _F, target_body: _F, lift: float) -> bool:
    """Whether a swing foot's ways to its target are in reach.

    Straight there (the swing kernel's fallback), and straight down onto it
    from ``lift`` above (the path's lowering: a posed body that moved that out
    of reach would have the foot land sideways, scuffing), each sampled every
    :data:`_WAY_SAMPLES` th of the way, the target included.
    """
    x, y, z = swing_body[leg, 0], swing_body[leg, 1], swing_body[leg, 2]
    tx, ty, tz = target_body[leg, 0], target_body[leg, 1], target_body[leg, 2]
    dx, dy, dz = tx - x, ty - y, tz - z
    # the point over the target at full height starts the way down: not known
    # to be in reach, as the swing foot that starts the straight way is
    if not solve_foot(tx, ty, tz + lift, p, leg)[3]:
        return False
    for i in range(1, _WAY_SAMPLES + 1):
        g = i / _WAY_SAMPLES
        if not (solve_foot(x + g * dx, y + g * dy, z + g * dz, p, leg)[3]
                and solve_foot(tx, ty, tz + (1.0 - g) * lift, p, leg)[3]):
            return False
    return True


@njit(**LEAF_JIT)
def com(p: _F, pose: _F, r: _Rows, offset: _F, step: _F, com_body: _F) -> tuple[float, float]:
    """World ``x, y`` of the centre of mass: ``com_body`` from the body origin.

    The body is ``pose``, posed by ``offset + step`` if ``p`` is posed.
    """
    tx, ty, tz = com_body[0], com_body[1], com_body[2]
    if p.shape[1] > N_PARAMS:
        o = rotation_rows(offset[3] + step[3], offset[4] + step[4], offset[5] + step[5])
        tx, ty, tz = to_world(o, (offset[0] + step[0], offset[1] + step[1], offset[2] + step[2]),
                              tx, ty, tz)
    x, y, _ = to_world(r, pose, tx, ty, tz)
    return x, y


@njit(**LEAF_JIT)
def feasible(p: _F, pose: _F, twist: _F, settle: _F, offset: _F, step: _F, scale: float,
             dt: float, feet: _F, stance: _B, prev: _F, max_step: float, floor: float,
             lift: float, target_body: _F, swing_body: _F, due: _B, due_floor: _F,
             landed: _F, margins: _F, kept: _B, held: _B, held_world: _F, active: _B,
             com_body: _F, brake: float, new_pose: _F, angles: _F, scratch: _F,
             others: _B) -> bool:
    """Whether ``scale`` of the twist (and the settle and step) keeps every limit.

    The margins hold where the centre of mass would stop, ``brake`` times the
    speed squared further on (``brake`` 0: where it is).

    Writes the pose, and with posed parameters ``p`` the offset ``offset + step``
    into them. ``scratch`` and ``others`` are :func:`~.stability.due_margins`'.
    """
    integrate(pose, scale * twist[0], scale * twist[1], scale * twist[2], dt, new_pose)
    new_pose[2] += settle[0]
    new_pose[3] += settle[1]
    new_pose[4] += settle[2]
    r = rotation_rows(new_pose[3], new_pose[4], new_pose[5])
    posed = p.shape[1] > N_PARAMS
    if posed:
        set_offset(p, offset, step)
    cx, cy = com(p, new_pose, r, offset, step, com_body)
    for leg in range(feet.shape[0]):
        if not stance[leg]:
            # a swing foot is carried by the body: its joints do not move
            # (posed, the legs move under it: it must stay within a tick's
            # servo travel, and keep its way on if it had one)
            if posed and active[leg] and not (
                    solve_within(p, leg, swing_body[leg, 0], swing_body[leg, 1],
                                 swing_body[leg, 2], prev, max_step, angles)
                    and (not kept[leg] or _swing_way(p, leg, swing_body, target_body, lift))):
                return False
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
        if kept[leg]:
            bx, by, bz = to_body(r, new_pose, feet[leg, 0], feet[leg, 1], feet[leg, 2] + lift)
            if not solve_foot(bx, by, bz, p, leg)[3]:
                return False
    if brake > 0.0:
        dx, dy = new_pose[0] - pose[0], new_pose[1] - pose[1]
        # the way to a stop at the largest acceleration, v^2 / (2 a), along the motion
        ahead = brake * math.hypot(dx, dy) / (dt * dt)
        cx, cy = cx + ahead * dx, cy + ahead * dy
    if margin_into(feet, stance, cx, cy, scratch) < floor:
        return False
    landed_feet(new_pose, feet, stance, target_body, landed)
    due_margins(landed, stance, due, active, cx, cy, margins, scratch, others)
    for leg in range(feet.shape[0]):
        if margins[leg] < due_floor[leg]:
            return False
    return True


@njit(inline="always", **JIT)
def _any_nonzero(a: _F) -> bool:
    for k in range(a.size):
        if a[k] != 0.0:
            return True
    return False


@njit(inline="always", **JIT)
def _copy(a: _F, out: _F) -> None:
    """``out[:] = a`` element by element: the slice assignment may copy ``a`` first (allocating)."""
    for k in range(a.size):
        out[k] = a[k]


@njit(inline="always", **JIT)
def _scaled(factor: float, a: _F, out: _F) -> None:
    """``out[:] = factor * a`` without the temporary array."""
    for k in range(a.size):
        out[k] = factor * a[k]


@njit(**LEAF_JIT)
def body_kernel(p: _F, pose: _F, twist: _F, settle: _F, offset: _F, step: _F, dt: float,
                feet: _F, stance: _B, prev: _F, max_step: float, min_margin: float,
                lift_margin: float, lift: float, target_body: _F, swing_body: _F, due: _B,
                phase: _F, rise: float, target_world: _F, active: _B, com_body: _F,
                brake: float, bisections: int, new_pose: _F, angles: _F,
                velocity: _F, floats: _F, bools: _B, scratch: _F) -> float:
    """Largest scale in [0, 1] of ``twist`` this tick that keeps every limit.

    ``settle`` is the change of body height, roll and pitch asked this tick
    (towards the ground under the feet), ``step`` the change of the pose
    offset ``offset`` (posed parameters ``p`` only; zeros otherwise): first
    scaled down together, alone (bisection, written back), until standing
    with them keeps every limit, then kept while the twist is scaled. The
    centre of mass is ``com_body`` (body frame) from the posed body's origin.

    Limits: every stance foot reachable inside the joint limits, within
    ``max_step`` of its previous angles and reachable at ``lift`` above
    itself; the stance margin at least ``min_margin``; every ``due`` stance
    leg (the next to step) liftable with ``lift_margin`` once the swing feet
    have landed on their targets; every held swing foot (kept over a point
    in the world, :func:`~.swing.swing_masks` of ``phase`` and ``rise``:
    where it is while rising, its touchdown point ``target_world`` while
    lowered) able to reach that point and to stay where it is in the world
    within ``max_step``. A limit already broken may not get worse.
    Swing feet are carried by the body (posed, each swing foot ``swing_body``
    must stay within ``max_step`` of its angles and, if its ways to its target
    are in reach, straight there and down onto it from ``lift`` above, keep
    them so).
    Writes the pose reached, the joint angles there and the body velocity
    achieved (the scale times ``twist``). Scale 0 (standing) always works
    when the previous tick was feasible. ``floats``, ``bools`` and ``scratch``
    are :func:`body_scratch` of the legs.
    """
    n = feet.shape[0]
    held_world, landed = floats[:3 * n].reshape((n, 3)), floats[3 * n:6 * n].reshape((n, 3))
    margins, due_floor = floats[6 * n:7 * n], floats[7 * n:8 * n]
    no_step = floats[8 * n:8 * n + 6]
    asked, asked_step = floats[8 * n + 6:8 * n + 9], floats[8 * n + 9:8 * n + 15]
    masks, others = bools[:4 * n].reshape((4, n)), bools[5 * n:6 * n]
    # the held swing feet and their points, as the swing kernel holds them
    swing_masks(stance, active, phase, rise, feet, target_world, masks, held_world)
    held = masks[2]
    # the limits a leg keeps if it keeps them now: a stance foot liftable, a
    # posed swing foot with its ways on to its target
    kept = bools[4 * n:5 * n]
    posed = p.shape[1] > N_PARAMS
    r = rotation_rows(pose[3], pose[4], pose[5])
    for leg in range(n):
        bx, by, bz = to_body(r, pose, feet[leg, 0], feet[leg, 1], feet[leg, 2] + lift)
        kept[leg] = stance[leg] and solve_foot(bx, by, bz, p, leg)[3]
        if posed and not stance[leg] and active[leg]:
            kept[leg] = _swing_way(p, leg, swing_body, target_body, lift)
        if held[leg]:
            bx, by, bz = to_body(r, pose, held_world[leg, 0], held_world[leg, 1],
                                 held_world[leg, 2])
            # a held point already out of reach is let go (the foot follows the body)
            held[leg] = solve_foot(bx, by, bz, p, leg)[3]
    no_step[:] = 0.0
    cx, cy = com(p, pose, r, offset, no_step, com_body)
    floor = min(min_margin, margin_into(feet, stance, cx, cy, scratch))
    landed_feet(pose, feet, stance, target_body, landed)
    due_margins(landed, stance, due, active, cx, cy, due_floor, scratch, others)
    for leg in range(n):
        due_floor[leg] = min(due_floor[leg], lift_margin)

    def fits(scale: float, floor: float) -> bool:
        return feasible(p, pose, twist, settle, offset, step, scale, dt, feet, stance, prev,
                        max_step, floor, lift, target_body, swing_body, due, due_floor, landed,
                        margins, kept, held, held_world, active, com_body, brake, new_pose,
                        angles, scratch, others)

    if _any_nonzero(settle) or _any_nonzero(step):
        _copy(settle, asked)
        _copy(step, asked_step)
        if not fits(0.0, floor):
            low, high = 0.0, 1.0
            for _ in range(bisections):
                mid = 0.5 * (low + high)
                _scaled(mid, asked, settle)
                _scaled(mid, asked_step, step)
                if fits(0.0, floor):
                    low = mid
                else:
                    high = mid
            _scaled(low, asked, settle)
            _scaled(low, asked_step, step)
    scale = 1.0
    if not fits(1.0, floor):
        low, high = 0.0, 1.0
        for _ in range(bisections):
            mid = 0.5 * (low + high)
            if fits(mid, floor):
                low = mid
            else:
                high = mid
        fits(low, -math.inf)
        scale = low
    for k in range(3):
        velocity[k] = scale * twist[k]
    return scale
