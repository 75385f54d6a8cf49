"""Swings: the path a foot takes through the air, at the speed its servos allow.

A swing goes from lift-off to its target (both in the body frame) in phase
``u`` from 0 to 1: for the first ``rise`` of the phase the foot only rises,
then it moves across (a quintic ease, so it starts and stops smoothly) while
staying at full height, and for the last ``rise`` it is only lowered. Each
tick the phase advances as far as the servos allow (bisection), and the foot
is kept over its world position while low, so it leaves and meets the ground
straight up and down while the body moves on.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._boundary import solve_foot
from .._core._config import JIT, LEAF_JIT
from .._core._frames import rotation_rows, to_body, to_world
from .._core._params import N_PARAMS
from ..frames import pose_to_body, pose_to_world
from .ground import Ground
from .stability import margin_into
from .walk import Walk

__all__: list[str] = []


# Array types of the kernels' arguments (Numba compiles them for these dtypes).
_F = NDArray[np.float64]
_B = NDArray[np.bool_]


@njit(inline="always", **JIT)
def profile(u: float, rise: float) -> tuple[float, float]:
    """Horizontal progress (0..1) and height fraction (0..1) at swing phase ``u``."""
    s = min(max((u - rise) / (1.0 - 2.0 * rise), 0.0), 1.0)
    progress = s * s * s * (10.0 + s * (6.0 * s - 15.0))
    r = min(min(u, 1.0 - u) / rise, 1.0)
    return progress, r * r * (3.0 - 2.0 * r)


@njit(**LEAF_JIT)
def solve_within(p: _F, leg: int, bx: float, by: float, bz: float, prev: _F, max_step: float,
                 out_angles: _F) -> bool:
    """IK of one body-frame foot, checked against the limits and ``max_step``.

    True (and the angles written) if the foot is inside the joint limits and no
    joint moves more than ``max_step`` from ``prev``.
    """
    theta, phi, alpha, ok = solve_foot(bx, by, bz, p, leg)
    if not ok:
        return False
    if (abs(theta - prev[leg, 0]) > max_step or abs(phi - prev[leg, 1]) > max_step
            or abs(alpha - prev[leg, 2]) > max_step):
        return False
    out_angles[leg, 0] = theta
    out_angles[leg, 1] = phi
    out_angles[leg, 2] = alpha
    return True


@njit(**JIT)
def swing_point(u0: float, u1: float, x: float, y: float, z: float, tx: float, ty: float,
                tz: float, z0: float, lift: float, rise: float) -> tuple[float, float, float]:
    """Body-frame foot position at phase ``u1`` from ``(x, y, z)`` at phase ``u0``.

    The horizontal position covers the fraction of the remaining distance to
    the target ``t`` that the profile covers from ``u0`` to ``u1``, so a target
    changed mid-swing is still reached at ``u1 = 1`` (once the foot is over it,
    it stays over it); the height is the line
    from the lift-off height ``z0`` to the target's plus ``lift`` times the
    height profile, plus the foot's offset from that path at ``u0`` (a target
    or lift changed mid-swing) shrinking linearly to 0 at ``u1 = 1``, so the
    foot never jumps; while lowered, never below the target before touchdown.
    """
    s0, height0 = profile(u0, rise)
    s1, height = profile(u1, rise)
    f = (s1 - s0) / (1.0 - s0) if s0 < 1.0 else 1.0
    offset = z - (z0 + (tz - z0) * s0 + lift * height0)
    fade = (1.0 - u1) / (1.0 - u0) if u0 < 1.0 else 0.0
    z1 = z0 + (tz - z0) * s1 + lift * height + offset * fade
    if s0 >= 1.0 and u1 < 1.0:
        z1 = max(z1, tz)
    return x + (tx - x) * f, y + (ty - y) * f, z1


@njit(**LEAF_JIT)
def swing_advance(p: _F, leg: int, u0: float, high: float, x: float, y: float, z: float,
                  tx: float, ty: float, tz: float, z0: float, lift: float, direct: bool,
                  prev: _F, max_step: float, max_drop: float, slow_above: float, rise: float,
                  bisections: int, angles: _F) -> tuple[float, float, float, float]:
    """Largest phase step in ``[0, high]`` the servos allow, and the foot there.

    Along the swing path, or (``direct``) straight at the target; in the
    second half of the swing the foot drops at most ``max_drop`` a step to
    below ``slow_above`` over the target. Writes the leg's angles for the
    step found.
    """
    lowering = u0 >= 0.5
    low = 0.0
    bx, by, bz = x, y, z
    for attempt in range(bisections + 1):
        du = high if attempt == 0 else 0.5 * (low + high)
        if direct:
            g = du / (1.0 - u0)
            nx, ny, nz = x + (tx - x) * g, y + (ty - y) * g, z + (tz - z) * g
        else:
            nx, ny, nz = swing_point(u0, u0 + du, x, y, z, tx, ty, tz, z0, lift, rise)
        if (not (lowering and z - nz > max_drop and nz < tz + slow_above)
                and solve_within(p, leg, nx, ny, nz, prev, max_step, angles)):
            # the last success (the largest step) wrote this foot's angles
            low = du
            bx, by, bz = nx, ny, nz
            if attempt == 0:
                break
        else:
            high = du
    return low, bx, by, bz


@njit(**LEAF_JIT)
def swing_kernel(p: _F, pose: _F, feet: _F, swing_body: _F, contact: _B, phase: _F,
                 target_body: _F, start_z: _F, lift: _F, du_max: float, prev: _F,
                 max_step: float, max_drop: float, slow_above: float, active: _B, rise: float,
                 bisections: int, angles: _F) -> None:
    """Advance every swing foot as far along its path as the servos allow.

    Swing feet move in the body frame; their world positions are then put at
    ``pose``. ``lift`` is each leg's swing height (raised over high ground).
    Where the path leaves the workspace (a hole between the samples it was
    checked at, or a target moved under a moving body), the foot heads
    straight for its target instead. A foot low in its swing (rising, with no
    horizontal progress yet, or being lowered over its target) is first put
    back over its world position of the last tick (``feet``), if the servos
    allow, so it leaves and meets the ground straight up and down while the
    body moves on. A foot coming down
    drops at most ``max_drop`` a tick once within ``slow_above`` of its
    target. A leg not ``active`` (disabled) is
    carried by the body at ``swing_body``. With posed parameters ``p`` a
    foot that finds no step keeps its place in the body frame, its angles
    solved anew.
    """
    r = rotation_rows(pose[3], pose[4], pose[5])
    for leg in range(feet.shape[0]):
        if contact[leg]:
            continue
        if not active[leg]:
            wx, wy, wz = to_world(r, pose, swing_body[leg, 0], swing_body[leg, 1],
                                  swing_body[leg, 2])
            feet[leg, 0] = wx
            feet[leg, 1] = wy
            feet[leg, 2] = wz
            continue
        u0 = phase[leg]
        x, y, z = swing_body[leg, 0], swing_body[leg, 1], swing_body[leg, 2]
        tx, ty, tz = target_body[leg, 0], target_body[leg, 1], target_body[leg, 2]
        if p.shape[1] > N_PARAMS:
            # posed legs may have moved under the foot: its angles where it is
            # stand if no step is found
            solve_within(p, leg, x, y, z, prev, max_step, angles)
        if u0 <= rise or u0 >= 1.0 - rise:
            hx, hy, hz = to_body(r, pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
            if solve_within(p, leg, hx, hy, hz, prev, max_step, angles):
                # angles written there: the held point stands if no step is found
                x, y, z = hx, hy, hz
        high = min(du_max, 1.0 - u0)
        du, x, y, z = swing_advance(p, leg, u0, high, x, y, z, tx, ty, tz, start_z[leg],
                                    lift[leg], False, prev, max_step, max_drop, slow_above, rise,
                                    bisections, angles)
        if du == 0.0:
            du, x, y, z = swing_advance(p, leg, u0, high, x, y, z, tx, ty, tz, start_z[leg],
                                        lift[leg], True, prev, max_step, max_drop, slow_above,
                                        rise, bisections, angles)
        swing_body[leg, 0], swing_body[leg, 1], swing_body[leg, 2] = x, y, z
        u = u0 + du
        if u >= 1.0 - 1e-12:
            contact[leg] = True
            phase[leg] = 0.0
        else:
            phase[leg] = u
        wx, wy, wz = to_world(r, pose, x, y, z)
        feet[leg, 0] = wx
        feet[leg, 1] = wy
        feet[leg, 2] = wz


@njit(inline="always", **JIT)
def path_point(foot: _F, target: _F, lift: float, u: float,
                rise: float) -> tuple[float, float, float]:
    """Body-frame point of a swing from ``foot`` to ``target`` at phase ``u``."""
    s, height = profile(u, rise)
    return (foot[0] + (target[0] - foot[0]) * s,
            foot[1] + (target[1] - foot[1]) * s,
            foot[2] + (target[2] - foot[2]) * s + lift * height)


#: The solve of a path point, ``theta, phi, alpha, ok``.
Solve = tuple[float, float, float, bool]


@njit(inline="always", **JIT)
def joint_change(a: Solve, b: Solve) -> float:
    """Largest joint change between two solves, radians."""
    return max(abs(a[0] - b[0]), max(abs(a[1] - b[1]), abs(a[2] - b[2])))


@njit(inline="always", **JIT)
def path_solve(p: _F, leg: int, foot: _F, target: _F, lift: float, samples: int, rise: float,
               i: int) -> Solve:
    """Solve the swing's path at its sample ``i`` of ``samples`` (theta, phi, alpha, ok)."""
    return solve_foot(*path_point(foot, target, lift, i / samples, rise), p, leg)


@njit(**LEAF_JIT)
def path_angle(p: _F, leg: int, foot: _F, target: _F, lift: float, samples: int, rise: float,
               budget: float, first: Solve, last: Solve) -> float:
    """Sum over the ``samples`` steps of a swing of its largest joint change, radians.

    ``first`` is the solve of the path's start (``foot``) and ``last`` that of
    its end, or any solve where ``budget`` is inf. -1 if the path leaves the
    workspace; inf as soon as the sum so far, and the change still to come
    to ``last`` (no path to it changes less), pass ``budget`` (the caller's way
    to stop a swing that cannot be fast enough).
    """
    total = 0.0
    q = first
    for i in range(1, samples + 1):
        a = path_solve(p, leg, foot, target, lift, samples, rise, i)
        if not a[3]:
            return -1.0
        total += joint_change(a, q)
        if total + joint_change(a, last) > budget:
            return np.inf
        q = a
    return total


@njit(**LEAF_JIT)
def swing_time(p: _F, leg: int, foot: _F, target: _F, lift: float, servo_speed: float,
               min_time: float, samples: int, rise: float) -> float:
    """Time-optimal duration of a body-frame swing from ``foot`` to ``target``.

    -1 if its path leaves the workspace.

    The duration is the sum over ``samples`` path steps of the largest joint
    change (:func:`path_angle`), divided by the servo speed, and at least ``min_time``.
    """
    first = solve_foot(foot[0], foot[1], foot[2], p, leg)  # the path's start, exactly
    if not first[3]:
        return -1.0
    total = path_angle(p, leg, foot, target, lift, samples, rise, np.inf, first, first)
    return -1.0 if total < 0.0 else max(total / servo_speed, min_time)


@njit(**JIT)
def swing_times(p: _F, leg: int, start: _F, targets: _F, lift: float, servo_speed: float,
                min_time: float, samples: int, rise: float, out: _F) -> None:
    """:func:`swing_time` from ``start`` to each of ``targets`` (K, 3)."""
    for k in range(targets.shape[0]):
        out[k] = swing_time(p, leg, start, targets[k], lift, servo_speed, min_time, samples,
                            rise)


@njit(**JIT)
def solve_one(x: float, y: float, z: float, p: _F, leg: int) -> tuple[float, float, float, bool]:
    """``theta, phi, alpha, ok`` of one body-frame foot, callable from Python."""
    return solve_foot(x, y, z, p, leg)




# ---------------------------------------------------------------- swing bookkeeping


def start_swing(walk: Walk, leg: int, target: np.ndarray, lift: float) -> None:
    """Lift ``leg``: a swing from where its foot stands to ``target`` (body frame)."""
    walk.contact[leg] = False
    walk.phase[leg] = 0.0
    walk.target_body[leg] = target
    walk.swing_lift[leg] = lift
    walk.swing_body[leg] = walk.feet_body()[leg]
    walk.start_z[leg] = walk.swing_body[leg, 2]


@njit(**JIT)
def swing_masks(contact: _B, active: _B, phase: _F, rise: float, feet: _F, target_world: _F,
                out: _B, points: _F) -> int:
    """Classify the feet, ``out`` ``(4, n)`` = swing, lowered, held, moving across.

    A swing foot is held over a world point while it rises (phase at most
    ``rise``), over where it is, or is lowered (phase at least ``1 - rise``),
    over its touchdown point ``target_world``; it moves across with the body
    in between. ``points`` ``(n, 3)`` gets the touchdown point of a lowered
    foot and ``feet`` elsewhere. Returns how many feet move across.
    """
    low = 1.0 - rise
    moving = 0
    for leg in range(contact.size):
        swing = not contact[leg] and active[leg]
        lowering = swing and phase[leg] >= low
        rising = swing and phase[leg] <= rise
        out[0, leg] = swing
        out[1, leg] = lowering
        out[2, leg] = rising or lowering
        out[3, leg] = swing and not lowering
        moving += swing and not lowering
        for k in range(3):
            points[leg, k] = target_world[leg, k] if lowering else feet[leg, k]
    return moving


def _masks(walk: Walk, rise: float) -> tuple[np.ndarray, np.ndarray, int]:
    """:func:`swing_masks` of the walk's feet now: masks, held points, how many move."""
    n = walk.contact.size
    out, points = np.empty((4, n), dtype=np.bool_), np.empty((n, 3))
    moving = swing_masks(walk.contact, walk.active, walk.phase, rise, walk.feet,
                         walk.target_world, out, points)
    return out, points, moving


@njit(**LEAF_JIT)
def swing_tick(p: _F, pose: _F, feet: _F, swing_body: _F, contact: _B, phase: _F,
               target_body: _F, target_world: _F, start_z: _F, lift: _F, du_max: float,
               prev: _F, max_step: float, max_drop: float, slow_above: float, active: _B,
               rise: float, bisections: int, level: bool, cx: float, cy: float, angles: _F,
               hull: _F) -> float:
    """Move the swings for one tick in one call; return the stability margin after it.

    On ``level`` ground (flat, at ``z = 0``) :func:`hold_on_level_ground`
    first (elsewhere the caller holds the swings, :func:`hold_in_world`);
    then :func:`swing_kernel`; then the margin of the feet (the stance ones
    with those that touched down) about the centre of mass ``(cx, cy)``.
    ``hull`` is the margin's scratch, ``(4, 2 n_legs)``: made once by the
    caller, so nothing is allocated (no reference counting, as the kernels
    it calls).
    """
    if level:
        hold_on_level_ground(pose, contact, active, phase, rise, target_body, target_world)
    swing_kernel(p, pose, feet, swing_body, contact, phase, target_body, start_z, lift, du_max,
                 prev, max_step, max_drop, slow_above, active, rise, bisections, angles)
    return margin_into(feet, contact, cx, cy, hull)


@njit(**LEAF_JIT)
def hold_on_level_ground(pose: _F, contact: _B, active: _B, phase: _F, rise: float,
                         target_body: _F, target_world: _F) -> None:
    """:func:`hold_in_world` on flat ground at ``z = 0``, in one compiled pass."""
    r = rotation_rows(pose[3], pose[4], pose[5])
    for leg in range(contact.size):
        if contact[leg] or not active[leg]:
            continue
        if phase[leg] < 1.0 - rise:  # not lowered yet: the target rides with the body
            x, y, _ = to_world(r, pose, target_body[leg, 0], target_body[leg, 1],
                               target_body[leg, 2])
            target_world[leg, 0], target_world[leg, 1], target_world[leg, 2] = x, y, 0.0
        bx, by, bz = to_body(r, pose, target_world[leg, 0], target_world[leg, 1],
                             target_world[leg, 2])
        target_body[leg, 0], target_body[leg, 1], target_body[leg, 2] = bx, by, bz


def hold_in_world(walk: Walk, ground: Ground, rise: float) -> None:
    """Keep swings vertical in the world where they are low.

    While a swing foot is lowered it stays over its touchdown point in the
    world (:func:`swing_kernel` holds it over its lift-off point while it
    rises): the body moving on neither scuffs it along the ground at
    lift-off or touchdown nor drags it into the side of a block. In
    between, the target moves with the body and stays on the ground under
    it. This is the uneven ground's; on level ground :func:`swing_tick`
    holds them in its compiled pass (:func:`hold_on_level_ground`).
    """
    masks, _, moving = _masks(walk, rise)
    if moving:
        walk.target_world[masks[3]] = ground.world(walk.pose, walk.target_body[masks[3]])
    walk.target_body[masks[0]] = pose_to_body(walk.pose, walk.target_world[masks[0]])


def sense_touchdown(walk: Walk, sensed: np.ndarray, rise: float) -> None:
    """Swing feet being lowered that measure a contact touch down where they are."""
    down = sensed & ~walk.contact & (walk.phase >= 1.0 - rise)
    walk.contact[down] = True
    walk.phase[down] = 0.0


def probe_down(walk: Walk, sensed: np.ndarray, was_contact: np.ndarray, du_max: float,
               drop: float) -> None:
    """Send on down a foot that reached its foothold without a measured contact.

    It stays a swing foot near the end of its path, its target ``drop``
    lower each tick, until it measures a contact.
    """
    landed = walk.contact & ~was_contact & ~sensed
    if not any(landed.tolist()):
        return
    walk.contact[landed] = False
    walk.phase[landed] = 1.0 - du_max
    walk.target_body[landed, 2] -= drop
    walk.target_world[landed] = pose_to_world(walk.pose, walk.target_body[landed])
    walk.start_z[landed] = walk.target_body[landed, 2]
    walk.swing_lift[landed] = 0.0
