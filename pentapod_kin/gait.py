"""Holonomic gait planner and kinematic simulation, on flat or uneven ground.

Shape rule: a command is ``(vx, vy, wz)`` in the body frame (m/s, m/s, rad/s,
``wz > 0`` counter-clockwise); a body pose is ``(x, y, z, roll, pitch, yaw)``
in the world frame with rotation ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``; feet are
``(n_legs, 3)`` in the world frame, joint angles ``(n_legs, 3)``, masks
``(n_legs,)``. A :class:`Trajectory` stacks them over ``T + 1`` rows.

The walk is the report's (section 3.2, equation 13; section 3.7): stance feet
stay where they are on the ground while the body translates and rotates about
its centre over them; a foot about to leave its workspace is lifted, swung and
put down. What this planner adds:

- look-ahead: each tick, :func:`~pentapod_kin.workspace.boundary_distance`
  along every stance foot's motion (at ground height and at swing height)
  gives the stance time it has left; a leg steps before it runs out;
- footholds: chords of the workspace along the foot's motion under the
  current command are searched, and the foothold starts the longest stance
  (in time) centred on the chord, not merely the neutral point;
- stepping: legs take turns two places apart (0, 2, 4, 1, 3), so steps
  spread evenly over the cycle and consecutive swings are never by
  neighbours; a leg lifts only if the stance feet left keep the centre of
  mass ``min_margin`` inside their hull, so stability decides whether one or
  two legs are in the air. A leg that cannot lift is helped by another
  stepping to where it best props the body up;
- swings at servo speed: each tick a swing foot advances along its path
  (lift, move, lower; body frame) as far as ``servo_speed`` allows; it
  rises and is lowered vertically in the world (held over its lift-off and
  touchdown points while low), so the body moving on neither scuffs it
  along the ground nor lands it beside its foothold;
- hard limits: the body's motion each tick is scaled down (bisection) until
  every stance foot is reachable (also at swing height, so it can always
  lift), inside the joint limits, no joint moves faster than
  ``servo_speed``, the stance margin holds and the next leg due to step can
  still lift. The achieved velocity reports the scale.

On uneven ground (``terrain=``, a vectorised ``height(x, y)``):

- footholds and swing targets are put on the ground straight below them,
  and footholds with higher ground within 10 mm (the foot of a block's edge,
  where the foot will be when it is lowered) are passed over;
- swings rise ``lift_height`` above the highest ground along their path (over
  the straight line from lift-off to touchdown); held vertical while low,
  they are not dragged into the side of a block;
- the body keeps ``stand_height`` above the plane fitted to the footholds
  (level, or tilted with that plane), settling at a finite speed within the
  same limits as the walk;
- the margin is always taken on the horizontal projection (gravity).

With legs disabled the others crawl: one foot up at a time, in a quadruped's
lateral sequence, each stance centred on its (evenly spread) neutral point,
the body pulled each tick towards where the next leg can lift.

Extension points (contact sensing, disabled legs, watchdog): the stepping
order comes from :func:`_lift_sequence`, a command from :func:`_as_command`,
and each tick is :meth:`Planner._advance`; the kernels take the stance mask
and the world feet, so any foot may be held on the ground or carried by the
body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from ._arrays import check_robot
from ._core._boundary import (
    boundary_distance_kernel,
    boundary_distance_one_leg_kernel,
    solve_foot,
)
from ._core._config import JIT
from .kinematics import forward, inverse
from .robot import Robot, _leg_indices
from .terrain import Terrain, flat

__all__ = ["GaitState", "Planner", "Trajectory", "simulate", "sit_down", "stand_up",
           "support_margin"]

#: Look-ahead scan step along a foot's motion, metres: coarser than the public
#: :func:`~pentapod_kin.workspace.boundary_distance` (speed per tick), still
#: finer than any feature of a leg's workspace.
_LOOKAHEAD_STEP = 0.005

#: Look-ahead bisection tolerance, metres.
_LOOKAHEAD_TOL = 1e-5

#: Bisection rounds when a tick's body motion or swing progress must shrink:
#: 2**-12 of the asked motion.
_BISECTIONS = 12

#: Lateral offsets (fractions of ``_CHORD_SPAN``) of the chords tried for a foothold.
_CHORD_OFFSETS = np.linspace(-1.0, 1.0, 9)

#: The shorter stance tried on each chord, as a fraction of its full centred one.
_SHORT_STANCE = 0.6

#: Half-width of the band of chords searched for a foothold, metres.
_CHORD_SPAN = 0.04

#: Half-width and spacing of the grid of footholds (around the neutral point)
#: searched for a foot that props up the body so that a stuck leg can lift, metres.
_SUPPORT_REACH = 0.08
_SUPPORT_STEP = 0.01

#: Samples of a swing path used to time it and check it is reachable.
_SWING_SAMPLES = 36

#: Fraction of the swing spent lifting (to full swing height) before the foot
#: moves horizontally, and lowering after it stops: the foot crosses the
#: ground at full height.
_RISE_FRACTION = 0.15

#: Extra margin, metres, kept in the lift test above ``min_margin`` so that the
#: body need not slow down as soon as a leg is up.
_LIFT_MARGIN_BUFFER = 0.003

#: Foot speeds below this (m/s) count as standing still for the look-ahead.
_STILL = 1e-9

#: Swing height, as a fraction of ``lift_height``, tried for a foot that
#: cannot lift full height where it stands (high on uneven ground).
_LOW_LIFT = 0.5

#: Crawling (legs disabled): the body is pulled towards the place where the
#: next leg can lift at this rate (1/s) on top of the command, at most at the
#: command's speed or ``_SWAY_SPEED`` (m/s), whichever is faster.
_SWAY_GAIN = 40.0
_SWAY_SPEED = 0.1

#: Margin, metres, a sway leaves beyond what the waiting lift needs.
_SWAY_MARGIN = 0.003

#: Crawling, each stance is centred on the foot's neutral point and at most
#: this long each side of it, metres: steps of equal length keep the feet in
#: the rhythm of the crawl (the longest stance lets one foot run far ahead of
#: the next to lift, which then cannot).
_CRAWL_HALF_STRIDE = 0.06

#: A crawl command turns (the legs step in order round the body) rather than
#: walks (a quadruped's lateral sequence) when its speed is below this many
#: metres per radian of its turn rate.
_CRAWL_TURNING = 0.3

#: Fractions (largest first) of the way to evenly spread headings tried for
#: the neutral feet of the working legs of a crawl.
_SPREAD_FRACTIONS = np.linspace(1.0, 0.0, 21)

#: Room, metres, a spread neutral foot keeps from its workspace boundary (for
#: the body to sway and the foot to step around it).
_GAP_ROOM = 0.04

#: Tucked poses tried for a disabled leg: (fraction of the hip-to-neutral
#: reach kept, rise above the neutral foot in metres), first in reach wins.
_TUCKS = ((0.6, 0.06), (0.6, 0.04), (0.8, 0.04), (0.8, 0.02), (1.0, 0.02))

#: Rounding allowance on times summed tick by tick, seconds.
_TIME_TOL = 1e-9

#: Body attitudes the planner keeps: level, or tilted with the ground plane.
_ATTITUDES = ("level", "ground")

#: Fastest the body settles to the ground under its feet: height (m/s) and
#: roll/pitch (rad/s).
_SETTLE_SPEED = 0.05
_TILT_SPEED = 0.5

#: Half-width of the band around a swing's path searched for high ground, and
#: the samples along it.
_SWING_BAND = 0.02
_BAND_SAMPLES = 12

#: A foothold needs no ground higher than itself by ``_FOOT_STEP_TOLERANCE``
#: within ``_FOOT_RING`` (offsets of 10 mm in eight directions): not at the foot
#: of a block's edge.
_FOOT_RING = 0.01 * np.stack([np.cos(np.arange(8) * np.pi / 4),
                              np.sin(np.arange(8) * np.pi / 4)], axis=1)
_FOOT_STEP_TOLERANCE = 0.002


# --------------------------------------------------------------------------- kernels


def _rotations(body: np.ndarray) -> np.ndarray:
    """``Rz(yaw) @ Ry(pitch) @ Rx(roll)`` for body poses ``(..., 6)`` -> ``(..., 3, 3)``.

    The NumPy twin of :func:`_rotation`, for whole trajectories.
    """
    roll, pitch, yaw = body[..., 3], body[..., 4], body[..., 5]
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
        np.stack([-sp, cp * sr, cp * cr], -1),
    ], -2)


@njit(inline="always", **JIT)
def _rotation(roll, pitch, yaw):
    """Rows of ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (
        cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
        -sp, cp * sr, cp * cr,
    )


@njit(inline="always", **JIT)
def _to_body(r, pose, x, y, z):
    """World point -> body frame for the rotation rows ``r`` and ``pose``."""
    dx, dy, dz = x - pose[0], y - pose[1], z - pose[2]
    return (
        r[0] * dx + r[3] * dy + r[6] * dz,
        r[1] * dx + r[4] * dy + r[7] * dz,
        r[2] * dx + r[5] * dy + r[8] * dz,
    )


@njit(inline="always", **JIT)
def _to_world(r, pose, x, y, z):
    """Body point -> world frame."""
    return (
        pose[0] + r[0] * x + r[1] * y + r[2] * z,
        pose[1] + r[3] * x + r[4] * y + r[5] * z,
        pose[2] + r[6] * x + r[7] * y + r[8] * z,
    )


@njit(**JIT)
def _integrate(pose, vx, vy, wz, duration, out):
    """Pose after ``duration`` at the constant body-frame twist (exact arc)."""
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
def _margin(feet, stance, cx, cy):
    """Signed distance of ``(cx, cy)`` to the hull of the stance feet, positive inside."""
    n = feet.shape[0]
    xs = np.empty(n)
    ys = np.empty(n)
    m = 0
    for leg in range(n):
        if stance[leg]:
            # insertion sort by (x, y) for the monotone chain
            j = m
            while j > 0 and (xs[j - 1] > feet[leg, 0]
                             or (xs[j - 1] == feet[leg, 0] and ys[j - 1] > feet[leg, 1])):
                xs[j] = xs[j - 1]
                ys[j] = ys[j - 1]
                j -= 1
            xs[j] = feet[leg, 0]
            ys[j] = feet[leg, 1]
            m += 1
    if m == 0:
        return -math.inf
    hx = np.empty(2 * m)
    hy = np.empty(2 * m)
    h = 0
    for sweep in range(2):
        start = h
        for i in range(m):
            k = i if sweep == 0 else m - 1 - i
            while h >= start + 2 and (
                (hx[h - 1] - hx[h - 2]) * (ys[k] - hy[h - 2])
                - (hy[h - 1] - hy[h - 2]) * (xs[k] - hx[h - 2])
            ) <= 0.0:
                h -= 1
            hx[h] = xs[k]
            hy[h] = ys[k]
            h += 1
        h -= 1  # the last point of each sweep starts the other
    if h < 1:
        h = 1
    inside = h >= 3
    best = math.inf
    for i in range(h):
        ax, ay = hx[i], hy[i]
        bx, by = hx[(i + 1) % h], hy[(i + 1) % h]
        ex, ey = bx - ax, by - ay
        length2 = ex * ex + ey * ey
        if (ex * (cy - ay) - ey * (cx - ax)) < 0.0:
            inside = False
        s = 0.0 if length2 == 0.0 else ((cx - ax) * ex + (cy - ay) * ey) / length2
        s = min(max(s, 0.0), 1.0)
        d = math.hypot(cx - ax - s * ex, cy - ay - s * ey)
        best = min(best, d)
    return best if inside else -best


@njit(**JIT)
def _margin_batch(feet, stance, com, out):
    for k in range(feet.shape[0]):
        out[k] = _margin(feet[k], stance[k], com[k, 0], com[k, 1])


@njit(inline="always", **JIT)
def _profile(u):
    """Horizontal progress (0..1) and height fraction (0..1) at swing phase ``u``."""
    a = _RISE_FRACTION
    s = min(max((u - a) / (1.0 - 2.0 * a), 0.0), 1.0)
    progress = s * s * s * (10.0 + s * (6.0 * s - 15.0))
    r = min(min(u, 1.0 - u) / a, 1.0)
    return progress, r * r * (3.0 - 2.0 * r)


@njit(**JIT)
def _solve_within(p, leg, bx, by, bz, prev, max_step, out_angles):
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
def _landed(pose, feet, stance, target_body, out):
    """World feet once every swing has landed: swing targets are carried by the body."""
    r = _rotation(pose[3], pose[4], pose[5])
    for leg in range(feet.shape[0]):
        if stance[leg]:
            out[leg, 0] = feet[leg, 0]
            out[leg, 1] = feet[leg, 1]
            out[leg, 2] = feet[leg, 2]
        else:
            x, y, z = _to_world(r, pose, target_body[leg, 0], target_body[leg, 1],
                                target_body[leg, 2])
            out[leg, 0] = x
            out[leg, 1] = y
            out[leg, 2] = z


@njit(**JIT)
def _due_margins(landed, stance, due, active, cx, cy, out):
    """For each due stance leg, the margin left if it lifts once the swings land.

    Only ``active`` legs (not disabled) ever support the body.
    """
    n = landed.shape[0]
    others = active.copy()
    for leg in range(n):
        out[leg] = math.inf
        if due[leg] and stance[leg]:
            others[leg] = False
            out[leg] = _margin(landed, others, cx, cy)
            others[leg] = True


@njit(**JIT)
def _body_feasible(p, pose, twist, settle, scale, dt, feet, stance, prev, max_step, floor, lift,
                   target_body, due, due_floor, landed, margins, liftable, held, held_world,
                   active, new_pose, angles):
    _integrate(pose, scale * twist[0], scale * twist[1], scale * twist[2], dt, new_pose)
    new_pose[2] += settle[0]
    new_pose[3] += settle[1]
    new_pose[4] += settle[2]
    r = _rotation(new_pose[3], new_pose[4], new_pose[5])
    for leg in range(feet.shape[0]):
        if not stance[leg]:
            # a swing foot is carried by the body: its joints do not move
            angles[leg, 0] = prev[leg, 0]
            angles[leg, 1] = prev[leg, 1]
            angles[leg, 2] = prev[leg, 2]
            if held[leg]:
                # one held over a point in the world must be able to reach that
                # point, and to stay where it is within the servo speed
                bx, by, bz = _to_body(r, new_pose, held_world[leg, 0], held_world[leg, 1],
                                      held_world[leg, 2])
                if not solve_foot(bx, by, bz, p, leg)[3]:
                    return False
                bx, by, bz = _to_body(r, new_pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
                still = _solve_within(p, leg, bx, by, bz, prev, max_step, angles)
                angles[leg, 0] = prev[leg, 0]
                angles[leg, 1] = prev[leg, 1]
                angles[leg, 2] = prev[leg, 2]
                if not still:
                    return False
            continue
        bx, by, bz = _to_body(r, new_pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
        if not _solve_within(p, leg, bx, by, bz, prev, max_step, angles):
            return False
        # a stance foot must stay liftable: reachable at swing height above
        # itself (one that already is not, put down on uneven ground, is let be)
        if liftable[leg]:
            bx, by, bz = _to_body(r, new_pose, feet[leg, 0], feet[leg, 1], feet[leg, 2] + lift)
            if not solve_foot(bx, by, bz, p, leg)[3]:
                return False
    if _margin(feet, stance, new_pose[0], new_pose[1]) < floor:
        return False
    _landed(new_pose, feet, stance, target_body, landed)
    _due_margins(landed, stance, due, active, new_pose[0], new_pose[1], margins)
    for leg in range(feet.shape[0]):
        if margins[leg] < due_floor[leg]:
            return False
    return True


@njit(**JIT)
def _body_kernel(p, pose, twist, settle, dt, feet, stance, prev, max_step, min_margin,
                 lift_margin, lift, target_body, due, held, held_world, active,
                 new_pose, angles):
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
    r = _rotation(pose[3], pose[4], pose[5])
    for leg in range(n):
        bx, by, bz = _to_body(r, pose, feet[leg, 0], feet[leg, 1], feet[leg, 2] + lift)
        liftable[leg] = stance[leg] and solve_foot(bx, by, bz, p, leg)[3]
        if held[leg]:
            bx, by, bz = _to_body(r, pose, held_world[leg, 0], held_world[leg, 1],
                                  held_world[leg, 2])
            # a held point already out of reach is let go (the foot follows the body)
            held[leg] = solve_foot(bx, by, bz, p, leg)[3]
    floor = min(min_margin, _margin(feet, stance, pose[0], pose[1]))
    due_floor = np.empty(n)
    _landed(pose, feet, stance, target_body, landed)
    _due_margins(landed, stance, due, active, pose[0], pose[1], due_floor)
    for leg in range(n):
        due_floor[leg] = min(due_floor[leg], lift_margin)
    if settle[0] != 0.0 or settle[1] != 0.0 or settle[2] != 0.0:
        asked = settle.copy()
        if not _body_feasible(p, pose, twist, settle, 0.0, dt, feet, stance, prev, max_step,
                              floor, lift, target_body, due, due_floor, landed, margins,
                              liftable, held, held_world, active, new_pose, angles):
            low, high = 0.0, 1.0
            for _ in range(_BISECTIONS):
                mid = 0.5 * (low + high)
                settle[:] = mid * asked
                if _body_feasible(p, pose, twist, settle, 0.0, dt, feet, stance, prev,
                                  max_step, floor, lift, target_body, due, due_floor, landed,
                                  margins, liftable, held, held_world, active, new_pose, angles):
                    low = mid
                else:
                    high = mid
            settle[:] = low * asked
    if _body_feasible(p, pose, twist, settle, 1.0, dt, feet, stance, prev, max_step, floor, lift,
                      target_body, due, due_floor, landed, margins, liftable, held, held_world,
                      active, new_pose, angles):
        return 1.0
    low, high = 0.0, 1.0
    for _ in range(_BISECTIONS):
        mid = 0.5 * (low + high)
        if _body_feasible(p, pose, twist, settle, mid, dt, feet, stance, prev, max_step, floor,
                          lift, target_body, due, due_floor, landed, margins, liftable,
                          held, held_world, active, new_pose, angles):
            low = mid
        else:
            high = mid
    _body_feasible(p, pose, twist, settle, low, dt, feet, stance, prev, max_step, -math.inf, lift,
                   target_body, due, due_floor, landed, margins, liftable, held, held_world,
                   active, new_pose, angles)
    return low


@njit(**JIT)
def _swing_point(u0, u1, x, y, z, tx, ty, tz, z0, lift):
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
    s0, height0 = _profile(u0)
    s1, height = _profile(u1)
    f = (s1 - s0) / (1.0 - s0) if s0 < 1.0 else 1.0
    offset = z - (z0 + (tz - z0) * s0 + lift * height0)
    fade = (1.0 - u1) / (1.0 - u0) if u0 < 1.0 else 0.0
    z1 = z0 + (tz - z0) * s1 + lift * height + offset * fade
    if s0 >= 1.0 and u1 < 1.0:
        z1 = max(z1, tz)
    return x + (tx - x) * f, y + (ty - y) * f, z1


@njit(**JIT)
def _swing_advance(p, leg, u0, high, x, y, z, tx, ty, tz, z0, lift, direct, prev, max_step,
                   max_drop, angles):
    """Largest phase step in ``[0, high]`` the servos allow, and the foot there.

    Along the swing path, or (``direct``) straight at the target; in the
    second half of the swing the foot drops at most ``max_drop``. Writes the leg's angles for the
    step found.
    """
    lowering = u0 >= 0.5
    low = 0.0
    bx, by, bz = x, y, z
    for attempt in range(_BISECTIONS + 1):
        du = high if attempt == 0 else 0.5 * (low + high)
        if direct:
            g = du / (1.0 - u0)
            nx, ny, nz = x + (tx - x) * g, y + (ty - y) * g, z + (tz - z) * g
        else:
            nx, ny, nz = _swing_point(u0, u0 + du, x, y, z, tx, ty, tz, z0, lift)
        if (not (lowering and z - nz > max_drop)
                and _solve_within(p, leg, nx, ny, nz, prev, max_step, angles)):
            # the last success (the largest step) wrote this foot's angles
            low = du
            bx, by, bz = nx, ny, nz
            if attempt == 0:
                break
        else:
            high = du
    return low, bx, by, bz


@njit(**JIT)
def _swing_kernel(p, pose, feet, swing_body, contact, phase, target_body, start_z, lift,
                  du_max, prev, max_step, max_drop, active, angles):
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
    drops at most ``max_drop`` a tick. A leg not ``active`` (disabled) is
    carried by the body at ``swing_body``.
    """
    r = _rotation(pose[3], pose[4], pose[5])
    for leg in range(feet.shape[0]):
        if contact[leg]:
            continue
        if not active[leg]:
            wx, wy, wz = _to_world(r, pose, swing_body[leg, 0], swing_body[leg, 1],
                                   swing_body[leg, 2])
            feet[leg, 0] = wx
            feet[leg, 1] = wy
            feet[leg, 2] = wz
            continue
        u0 = phase[leg]
        x, y, z = swing_body[leg, 0], swing_body[leg, 1], swing_body[leg, 2]
        tx, ty, tz = target_body[leg, 0], target_body[leg, 1], target_body[leg, 2]
        if u0 <= _RISE_FRACTION or u0 >= 1.0 - _RISE_FRACTION:
            hx, hy, hz = _to_body(r, pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
            if _solve_within(p, leg, hx, hy, hz, prev, max_step, angles):
                # angles written there: the held point stands if no step is found
                x, y, z = hx, hy, hz
        high = min(du_max, 1.0 - u0)
        du, x, y, z = _swing_advance(p, leg, u0, high, x, y, z, tx, ty, tz, start_z[leg],
                                     lift[leg], False, prev, max_step, max_drop, angles)
        if du == 0.0:
            du, x, y, z = _swing_advance(p, leg, u0, high, x, y, z, tx, ty, tz, start_z[leg],
                                         lift[leg], True, prev, max_step, max_drop,
                                         angles)
        swing_body[leg, 0], swing_body[leg, 1], swing_body[leg, 2] = x, y, z
        u = u0 + du
        if u >= 1.0 - 1e-12:
            contact[leg] = True
            phase[leg] = 0.0
        else:
            phase[leg] = u
        wx, wy, wz = _to_world(r, pose, x, y, z)
        feet[leg, 0] = wx
        feet[leg, 1] = wy
        feet[leg, 2] = wz


@njit(**JIT)
def _swing_time_kernel(p, leg, foot, target, lift, servo_speed, min_time):
    """Time-optimal duration of a body-frame swing from ``foot`` to ``target``.

    -1 if its path leaves the workspace.

    The duration is the sum over path samples of the largest joint change,
    divided by the servo speed, and at least ``min_time``.
    """
    total = 0.0
    q0 = q1 = q2 = 0.0
    for i in range(_SWING_SAMPLES + 1):
        u = i / _SWING_SAMPLES
        s, height = _profile(u)
        theta, phi, alpha, ok = solve_foot(
            foot[0] + (target[0] - foot[0]) * s,
            foot[1] + (target[1] - foot[1]) * s,
            foot[2] + (target[2] - foot[2]) * s + lift * height,
            p, leg,
        )
        if not ok:
            return -1.0
        if i > 0:
            total += max(abs(theta - q0), max(abs(phi - q1), abs(alpha - q2)))
        q0, q1, q2 = theta, phi, alpha
    return max(total / servo_speed, min_time)


# --------------------------------------------------------------------------- public API


def support_margin(feet: Any, contact: Any, com: Any) -> np.ndarray:
    """Compute the static stability margin of the centre of mass over the stance feet.

    Parameters
    ----------
    feet : array-like, shape (..., n_legs, 2) or (..., n_legs, 3)
        Foot positions in the world frame, metres; only x and y are used
        (the horizontal projection).
    contact : array-like of bool, shape (..., n_legs)
        Which feet are on the ground.
    com : array-like, shape (..., 2) or (..., 3)
        Centre of mass (world frame); only x and y are used.

    Returns
    -------
    margin : ndarray, shape (...)
        Signed distance from the centre of mass to the boundary of the convex
        hull of the stance feet, metres, positive inside; ``-inf`` with no
        foot down, and at most 0 with fewer than three (or collinear) feet.

    Raises
    ------
    ValueError
        If the shapes do not fit together or an array is not numeric.
    """
    f = np.asarray(feet, dtype=np.float64)
    c = np.asarray(contact)
    g = np.asarray(com, dtype=np.float64)
    if f.ndim < 2 or f.shape[-1] not in (2, 3):
        raise ValueError(f"feet must have shape (..., n_legs, 2 or 3), got shape {f.shape}")
    if c.dtype != np.bool_ or c.shape != f.shape[:-1]:
        raise ValueError(f"contact must be bool of shape {f.shape[:-1]}, got "
                         f"{c.dtype} of shape {c.shape}")
    if g.shape[-1:] not in ((2,), (3,)) or g.shape[:-1] != f.shape[:-2]:
        raise ValueError(f"com must have shape {(*f.shape[:-2], 2)}, got shape {g.shape}")
    batch = f.shape[:-2]
    out = np.empty(batch)
    _margin_batch(
        np.ascontiguousarray(f[..., :2]).reshape(-1, f.shape[-2], 2),
        np.ascontiguousarray(c).reshape(-1, f.shape[-2]),
        np.ascontiguousarray(g[..., :2]).reshape(-1, 2),
        out.reshape(-1),
    )
    return out


@dataclass(frozen=True)
class GaitState:
    """The robot after one tick of :meth:`Planner.step` (arrays are copies).

    Attributes
    ----------
    t : float
        Time since the planner started, seconds.
    body : ndarray, shape (6,)
        ``x, y, z, roll, pitch, yaw`` of the body in the world frame.
    feet : ndarray, shape (n_legs, 3)
        Foot positions in the world frame, metres.
    contact : ndarray of bool, shape (n_legs,)
        True for a foot on the ground (stance).
    angles : ndarray, shape (n_legs, 3)
        Joint angles ``theta, phi, alpha``, radians.
    margin : float
        Static stability margin, metres (see :func:`support_margin`).
    velocity : ndarray, shape (3,)
        Body velocity achieved this tick, ``(vx, vy, wz)`` in the body frame.
    phase : ndarray, shape (n_legs,)
        Swing phase in [0, 1) of each foot in the air, 0 for stance feet.
    """

    t: float
    body: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    angles: np.ndarray
    margin: float
    velocity: np.ndarray
    phase: np.ndarray


@dataclass(frozen=True)
class Trajectory:
    """A simulated walk: ``T + 1`` rows, the initial standing state first.

    Attributes
    ----------
    t : ndarray, shape (T + 1,)
        Time, seconds.
    body : ndarray, shape (T + 1, 6)
        ``x, y, z, roll, pitch, yaw`` in the world frame.
    feet : ndarray, shape (T + 1, n_legs, 3)
        Foot positions in the world frame.
    contact : ndarray of bool, shape (T + 1, n_legs)
        Stance mask.
    angles : ndarray, shape (T + 1, n_legs, 3)
        Joint angles.
    margin : ndarray, shape (T + 1,)
        Static stability margin, metres.
    velocity : ndarray, shape (T + 1, 3)
        Body velocity achieved in each tick (zeros in the first row).
    phase : ndarray, shape (T + 1, n_legs)
        Swing phase of each foot, 0 in stance.
    """

    t: np.ndarray
    body: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    angles: np.ndarray
    margin: np.ndarray
    velocity: np.ndarray
    phase: np.ndarray


def _as_command(command: Any) -> np.ndarray:
    """``command`` as a finite float64 ``(3,)`` array, else ValueError naming it."""
    try:
        c = np.asarray(command, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"command must be (vx, vy, wz) real numbers, got {command!r:.80}") from exc
    if c.shape != (3,):
        raise ValueError(f"command must have shape (3,) = (vx, vy, wz), got shape {c.shape}")
    if not np.isfinite(c).all():
        raise ValueError(f"command must be finite, got {c.tolist()}")
    return c


_FLAT_TYPE = type(flat())


def _as_terrain(terrain: Any) -> Terrain:
    """``terrain`` if it is a callable ground height, flat ground for None, else TypeError."""
    if terrain is None:
        return flat()
    if not callable(terrain):
        raise TypeError(f"terrain must be a callable height(x, y), got {terrain!r:.80}")
    return terrain


def _positive_option(value: Any, name: str, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number, got {value!r}") from exc
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{name} must be a {'non-negative' if allow_zero else 'positive'} "
                         f"finite number, got {value!r}")
    return v


class Planner:
    """Streaming holonomic free-gait planner: one :meth:`step` per control tick.

    The robot starts standing at the world origin (yaw 0, body at
    ``robot.stand_height`` above flat ground at ``z = 0``) with every foot at
    its neutral point.

    Parameters
    ----------
    robot : Robot
    dt : float
        Control period, seconds.
    min_margin : float, default 0.01
        Smallest static stability margin allowed, metres: a leg is lifted only
        if the remaining stance feet keep the centre of mass this far inside
        their hull, and the body never moves so that the margin drops below it.
    lift_height : float, default 0.03
        Swing height of a foot above the line from lift-off to touchdown, metres.
    foothold_margin : float, default 0.005
        Distance kept from the workspace boundary (at ground and at swing
        height) by footholds and by the look-ahead, metres.
    lookahead : float, default 1.0
        The leg whose turn it is to step lifts once it is this many seconds
        (at the current command, by the look-ahead) from the boundary of its
        workspace, as stability allows; sooner if the body is held up. A long
        look-ahead keeps the steps spread evenly over the cycle.
    min_swing_time : float, default 0.1
        Shortest swing, seconds: the swing path is followed in at least
        ``min_swing_time / dt`` ticks even when the servos could go faster.
    terrain : callable, optional
        Ground height ``height(x, y) -> z`` in the world frame, vectorised (see
        :mod:`pentapod_kin.terrain`); flat ground at ``z = 0`` by default. Feet
        are put down on it, swings clear it, and the body keeps
        ``robot.stand_height`` above the plane fitted to the footholds.
    attitude : {"level", "ground"}, default "level"
        Keep the body level, or tilt it to the plane fitted to the footholds.
    command_timeout : float, default 0.25
        Command watchdog, seconds: on ticks without a fresh command (see
        :meth:`step`) the last command goes on until this long after it
        arrived; then the body stops and every swing is finished, feet down.
    touchdown_speed : float, default 0.1
        With measured contacts (see :meth:`step`): the fastest a swing foot
        is lowered, m/s, so that it stops within ``touchdown_speed * dt`` of
        where it touches; and the speed at which a foot that reached its
        foothold without a contact goes on down.
    disabled_legs : sequence of int, default ()
        Legs that do not work: each is held tucked up, clear of the ground,
        from the start (never in contact, its joints still), and the others
        crawl without it: their neutral feet spread evenly round the body,
        one foot up at a time in a quadruped's lateral sequence (in order
        round the body when turning), the body swaying over the feet down so
        that the margin holds before each lift (see :meth:`_plan_crawl`). The
        crawl needs the coxas beside a gap to turn into it: give the robot
        from :meth:`Robot.for_disabled_legs
        <pentapod_kin.robot.Robot.for_disabled_legs>` (on the default limits
        it keeps every limit but hardly moves).

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot or ``terrain`` is not callable.
    ValueError
        If an option is not a positive finite number, ``attitude`` is unknown,
        ``terrain`` does not give finite heights of the shape asked, the
        standing pose cannot reach the ground, or ``disabled_legs`` are not
        distinct leg indices or leave no statically stable gait (a leg whose
        lift leaves the centre of mass less than ``min_margin`` inside the
        other working feet at their neutral points, as with fewer than four
        working legs).

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.gait import Planner
    >>> planner = Planner(pk.Robot(), dt=0.01)
    >>> state = planner.step((0.1, 0.0, 0.0))
    >>> state.feet.shape, state.contact.shape
    ((5, 3), (5,))
    """

    def __init__(
        self,
        robot: Robot,
        dt: float,
        *,
        min_margin: float = 0.01,
        lift_height: float = 0.03,
        foothold_margin: float = 0.005,
        lookahead: float = 1.0,
        min_swing_time: float = 0.1,
        terrain: Terrain | None = None,
        attitude: str = "level",
        command_timeout: float = 0.25,
        touchdown_speed: float = 0.1,
        disabled_legs: Any = (),
    ) -> None:
        self.robot = check_robot(robot)
        self.dt = _positive_option(dt, "dt")
        self.min_margin = _positive_option(min_margin, "min_margin", allow_zero=True)
        self.lift_height = _positive_option(lift_height, "lift_height")
        self.foothold_margin = _positive_option(foothold_margin, "foothold_margin",
                                                allow_zero=True)
        self.lookahead = _positive_option(lookahead, "lookahead", allow_zero=True)
        self.min_swing_time = _positive_option(min_swing_time, "min_swing_time")
        self.terrain = _as_terrain(terrain)
        if attitude not in _ATTITUDES:
            raise ValueError(f"attitude must be one of {_ATTITUDES}, got {attitude!r}")
        self.attitude = attitude
        self.command_timeout = _positive_option(command_timeout, "command_timeout",
                                                allow_zero=True)
        self.touchdown_speed = _positive_option(touchdown_speed, "touchdown_speed")
        n = robot.n_legs
        self._max_step = robot.servo_speed * dt
        self._du_max = min(1.0, dt / self.min_swing_time)
        self.t = 0.0
        self._neutral = robot.neutral_feet.copy()  # body frame, on flat ground
        self.disabled_legs = _leg_indices(disabled_legs, n)
        self._active = np.ones(n, dtype=np.bool_)
        self._active[list(self.disabled_legs)] = False
        if self.disabled_legs:
            self._spread_evenly()
            self._check_gait_exists()
        self._pose = np.array([0.0, 0.0, robot.stand_height, 0.0, 0.0, 0.0])
        self._feet = self._neutral + [0.0, 0.0, robot.stand_height]
        self._contact = np.ones(n, dtype=np.bool_)
        self._target_body = self._neutral.copy()
        self._flat = isinstance(self.terrain, _FLAT_TYPE) and self.terrain.height == 0.0
        if not self._flat:
            # stand on the terrain: feet on the ground below their neutral
            # points, the body at its standing pose over them
            for _ in range(2):
                self._feet = self._ground_world(self._pose, self._neutral)
                self._pose[2:5] = self._stance_pose()
            self._feet = self._ground_world(self._pose, self._neutral)
        self._due = np.zeros(n, dtype=np.bool_)
        self._sequence = np.array([leg for leg in _lift_sequence(n) if self._active[leg]])
        # candidate footholds that prop the body up for a stuck leg, per leg
        # (body frame, ground at standing height): fixed on flat ground, so
        # found once; on other terrain they are put on the ground per query
        span = np.arange(-_SUPPORT_REACH, _SUPPORT_REACH + 1e-9, _SUPPORT_STEP)
        gx, gy = np.meshgrid(span, span)
        grid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
        self._support_points = []
        for leg in range(n):
            points = self._neutral[leg] + grid
            fit = _liftable(robot._params, leg, points, self.lift_height, self.foothold_margin)
            self._support_points.append(points[fit] if self._flat else points)
        self._turn = 0
        self._phase = np.zeros(n)
        feet_body = self._body_feet()
        # disabled legs tucked up, carried by the body
        self._tucked = self._tucked_feet()
        feet_body[~self._active] = self._tucked[~self._active]
        self._contact &= self._active
        self._feet[~self._active] = self._pose[:3] + feet_body[~self._active] @ np.array(
            _rotation(*self._pose[3:])).reshape(3, 3).T
        self._angles = self._solve(feet_body)
        self._target_body = feet_body.copy()
        self._swing_body = feet_body.copy()
        self._start_z = np.zeros(n)
        self._swing_lift = np.full(n, self.lift_height)
        self._target_world = self._feet.copy()
        self._no_legs = np.zeros(n, dtype=np.bool_)
        self._was_contact = self._contact.copy()
        self._zero_command = np.zeros(3)
        self._received = self._zero_command
        self._received_t: float | None = None
        self._crawl_command = np.full(3, math.nan)
        self._crawl_goal: tuple[int, np.ndarray] | None = None
        self._crawl_helped: int | None = None
        self._settle = np.zeros(3)
        self._velocity = np.zeros(3)
        self._command = np.zeros(3)
        self._scale = 1.0
        self._margin = float(_margin(self._feet, self._contact, self._pose[0], self._pose[1]))
        # look-ahead buffers: [ground, swing height] x legs
        self._probe = np.empty((2, n, 3))
        self._directions = np.empty((2, n, 2))
        self._room = np.empty((2, n))
        self._next_pose = np.empty(6)
        self._next_angles = np.empty((n, 3))
        self._chords = np.empty((4 * _CHORD_OFFSETS.size, 3))
        self._chord_dirs = np.empty((4 * _CHORD_OFFSETS.size, 2))
        self._chord_room = np.empty(4 * _CHORD_OFFSETS.size)

    # ---------------------------------------------------------------- streaming

    def step(self, command: Any, contacts: Any = None) -> GaitState:
        """Advance one tick of ``dt`` under ``command``.

        Parameters
        ----------
        command : array-like, shape (3,), or None
            ``(vx, vy, wz)`` in the body frame: m/s, m/s, rad/s, ``wz > 0``
            counter-clockwise. None: no fresh command this tick (a lost
            message); the last one goes on until ``command_timeout`` after it
            arrived, then the robot stops with every foot down.
        contacts : array-like of bool, shape (n_legs,), optional
            Measured foot contacts (foot switches). A swing foot being lowered
            that reads True touches down where it is; feet are lowered at
            most at ``touchdown_speed``, and one that reaches its foothold
            reading False goes on down at that speed until it reads True (or
            can reach no lower). Readings of stance feet are
            not used. Without ``contacts``, a foot touches down at its foothold.

        Returns
        -------
        GaitState
            The state at the end of the tick.

        Raises
        ------
        ValueError
            If ``command`` is not None or three finite numbers, or ``contacts``
            is not a bool ``(n_legs,)`` array; the state is unchanged.
        """
        fresh = command is not None
        c = _as_command(command) if fresh else None
        sensed = None if contacts is None else self._as_contacts(contacts)
        self._advance(c, sensed)
        return self.state

    def _as_contacts(self, contacts: Any) -> np.ndarray:
        c = np.asarray(contacts)
        if c.dtype != np.bool_ or c.shape != (self.robot.n_legs,):
            raise ValueError(f"contacts must be bool of shape ({self.robot.n_legs},), got "
                             f"{c.dtype} of shape {c.shape}")
        return c

    def _watchdog(self, command: np.ndarray | None) -> np.ndarray:
        """Return the command to follow: a fresh one, else the last until it times out."""
        if command is not None:
            self._received, self._received_t = command, self.t
            return command
        if self._received_t is not None and (
                self.t - self._received_t < self.command_timeout - _TIME_TOL):
            return self._received
        return self._zero_command

    @property
    def state(self) -> GaitState:
        """The current state (copies of the planner's arrays)."""
        return GaitState(
            t=self.t,
            body=self._pose.copy(),
            feet=self._feet.copy(),
            contact=self._contact.copy(),
            angles=self._angles.copy(),
            margin=self._margin,
            velocity=self._velocity.copy(),
            phase=self._phase.copy(),
        )

    # ---------------------------------------------------------------- one tick

    def _advance(self, command: np.ndarray | None, sensed: np.ndarray | None = None) -> None:
        command = self._watchdog(command)
        if sensed is not None:
            self._sense_touchdown(sensed)
        if not np.array_equal(command, self._command):
            self._command = command
            self._replan_swings()
        self._plan_lifts(command)
        p = self.robot._params
        twist = self._crawl_twist(command) if self.disabled_legs else command
        # on uneven ground, or feeling for it, the body settles over the feet
        if not self._flat or sensed is not None:
            self._settle_body()
        # low swing feet are held over the ground: no scuff at lift-off or touchdown
        held, held_world = self._held()
        self._scale = _body_kernel(
            p, self._pose, twist, self._settle, self.dt, self._feet, self._contact,
            self._angles, self._max_step, self.min_margin,
            self.min_margin + _LIFT_MARGIN_BUFFER, self.lift_height, self._target_body,
            # crawling, the body walks on and sways for each lift instead
            self._no_legs if self.disabled_legs else self._due, held, held_world,
            self._active, self._next_pose, self._next_angles,
        )
        self._pose, self._next_pose = self._next_pose, self._pose
        self._velocity = self._scale * twist
        if not self._all_down():
            self._hold_swings_in_world()
        if sensed is not None:
            self._was_contact[:] = self._contact
        _swing_kernel(
            p, self._pose, self._feet, self._swing_body, self._contact, self._phase,
            self._target_body, self._start_z, self._swing_lift, self._du_max, self._angles,
            self._max_step, math.inf if sensed is None else self.touchdown_speed * self.dt,
            self._active, self._next_angles,
        )
        self._angles, self._next_angles = self._next_angles, self._angles
        if sensed is not None:
            self._probe_down(sensed)
        self._margin = float(_margin(self._feet, self._contact, self._pose[0], self._pose[1]))
        self.t += self.dt

    def _crawl_order(self, command: np.ndarray) -> None:
        """Choose the crawl's stepping order for ``command`` and the leg to start it.

        Walking, the working legs sorted round the body from the one at the
        right front of the motion, ``w0..w3``, step ``w0, w2, w1, w3``: a
        quadruped's lateral sequence (each hind foot steps up behind the fore
        foot on its side, which steps next). Turning, they step in order
        round the body, in the direction of the turn. The most urgent leg
        (least stance left) starts.
        """
        working = np.flatnonzero(self._active)
        heading = np.arctan2(self._neutral[working, 1], self._neutral[working, 0])
        vx, vy, wz = command
        if math.hypot(vx, vy) >= _CRAWL_TURNING * abs(wz):
            rank = np.mod(heading - math.atan2(vy, vx) + 0.5 * math.pi, 2.0 * math.pi)
            around = working[np.argsort(rank)]
            self._sequence = around[[0, 2, 1, 3]] if around.size == 4 else around
        else:
            around = working[np.argsort(np.mod(heading, 2.0 * math.pi))]
            self._sequence = around if wz > 0 else around[::-1]
        self._turn = int(np.argmin(self._time_to_boundary(command)[self._sequence]))
        self._crawl_goal = self._crawl_helped = None

    def _plan_crawl(self, command: np.ndarray) -> None:
        """Lift the next leg of the crawl, one foot up at a time.

        With every foot down the turn's leg lifts once the margin allows
        (:meth:`_crawl_twist` sways the body there). If the body is held up
        and it cannot, it lifts with just ``min_margin`` left; failing that,
        the nearest body position (offsets ``_ESCAPE_OFFSETS``) from which a
        leg can lift (the turn's first, then by least stance left) becomes the
        body's goal, and that leg steps next: another leg than the turn's to
        where it best props the body up for the turn's lift, the turn staying
        (the second time for the same leg, to its own foothold, and the crawl
        goes on from it).
        """
        if not np.array_equal(command, self._crawl_command):
            self._crawl_command = command.copy()
            self._crawl_order(command)
        if not self._all_down():
            return
        leg = int(self._sequence[self._turn])
        if self._crawl_goal is not None and self._crawl_goal[0] != leg:
            # another leg steps for the turn's: where it best props the body
            # up for that leg's lift, else to its own foothold; the turn stays
            helper = self._crawl_goal[0]
            if (self._try_lift(helper, command, support_for=leg)
                    or self._try_lift(helper, command)):
                self._crawl_goal = None
                self._crawl_helped = leg
            return
        held_up = self._scale == 0.0
        if (self._try_lift(leg, command)
                or (held_up and self._try_lift(leg, command, need=self.min_margin))):
            self._turn = (self._turn + 1) % self._sequence.size
            self._crawl_goal = self._crawl_helped = None
            return
        if not held_up or self._crawl_goal is not None:
            return
        stance_time = self._time_to_boundary(command)
        candidates = [leg] + [int(o) for o in np.argsort(stance_time)
                              if o != leg and self._active[o]]
        need = self.min_margin + _LIFT_MARGIN_BUFFER + _SWAY_MARGIN
        for other in candidates:
            k = _first_lift_pose(self.robot._params, self._pose, self._feet, self._contact,
                                 other, _ESCAPE_OFFSETS, need, self.lift_height)
            if k >= 0:
                self._crawl_goal = (other, self._pose[:2] + _ESCAPE_OFFSETS[k])
                if other != leg and self._crawl_helped == leg:
                    # a prop did not free it: the crawl goes on from the other leg
                    self._turn = int(np.flatnonzero(self._sequence == other)[0])
                    self._crawl_helped = None
                return

    def _crawl_twist(self, command: np.ndarray) -> np.ndarray:
        """Return this tick's twist crawling: the command plus a sway.

        The sway pulls the body (at ``_SWAY_GAIN``) towards the nearest point
        where the next leg to lift would leave ``_SWAY_MARGIN`` more than the
        lift needs, over the feet down once the swing lands; "nearest" to the
        body's place over its feet (where they would all sit at their neutral
        points) across the walk, and to where the body is along it, so that
        the sway neither drifts sideways nor holds the walk back. With an
        escape goal set (:meth:`_plan_crawl`) the body moves straight there
        instead, at ``_SWAY_SPEED``.
        """
        if not command.any():
            return command
        c, s = math.cos(self._pose[5]), math.sin(self._pose[5])
        if self._crawl_goal is not None:
            error = self._crawl_goal[1] - self._pose[:2]
            distance = math.hypot(*error)
            if distance < _STILL:
                return self._zero_command
            wx, wy = error * (min(_SWAY_SPEED, distance / self.dt) / distance)
            return np.array([c * wx + s * wy, -s * wx + c * wy, 0.0])
        landed = np.empty_like(self._feet)
        _landed(self._pose, self._feet, self._contact, self._target_body, landed)
        walk = np.array([c * command[0] - s * command[1], s * command[0] + c * command[1]])
        rotation = np.array([[c, -s], [s, c]])
        place = (landed[self._active, :2]
                 - self._neutral[self._active, :2] @ rotation.T).mean(axis=0)
        speed = math.hypot(*walk)
        if speed > _STILL:
            along = walk / speed
            place += ((self._pose[:2] - place) @ along) * along
        others = self._active.copy()
        others[self._sequence[self._turn]] = False
        need = self.min_margin + _LIFT_MARGIN_BUFFER + _SWAY_MARGIN
        tx, ty, _ = _nearest_inside(landed[others, :2], place[0], place[1], need)
        target = np.array([tx, ty])
        velocity = walk + _SWAY_GAIN * (target - self._pose[:2])
        cap = max(speed, _SWAY_SPEED)
        velocity *= min(1.0, cap / max(math.hypot(*velocity), _STILL))
        wx, wy = velocity
        return np.array([c * wx + s * wy, -s * wx + c * wy, command[2]])

    def _all_down(self) -> bool:
        """Whether every working foot is on the ground."""
        return bool((self._contact | ~self._active).all())

    def _tucked_feet(self) -> np.ndarray:
        """Body-frame feet of disabled legs: pulled in towards the hip and up, in reach."""
        tucked = self._neutral.copy()
        hips = self.robot.hip_positions
        for leg in self.disabled_legs:
            for pull, rise in _TUCKS:
                foot = hips[leg] + pull * (self._neutral[leg] - hips[leg])
                foot[2] = self._neutral[leg, 2] + rise
                if _solve_one(*foot, self.robot._params, leg)[3]:
                    tucked[leg] = foot
                    break
            else:
                raise ValueError(f"disabled leg {leg} has no tucked pose in reach")
        return tucked

    def _spread_evenly(self) -> None:
        """Spread the neutral feet of the working legs evenly round the body.

        The working legs' feet, in their order round the body, are given
        headings (about the body centre) evenly spaced and centred on the
        headings they have, so that a crawl stands on a stance as square as a
        quadruped's. Each foot turns, at its radius, the largest fraction of
        ``_SPREAD_FRACTIONS`` of the way there that keeps it reachable there
        and at swing height ``_GAP_ROOM`` from its workspace boundary (legs
        beside a gap need the coxa range of :meth:`Robot.for_disabled_legs
        <pentapod_kin.robot.Robot.for_disabled_legs>` to get far).
        """
        working = np.flatnonzero(self._active)
        heading = np.arctan2(self._neutral[working, 1], self._neutral[working, 0])
        # headings unwrapped in order round the body, from the first working leg
        unwrapped = heading[0] + np.mod(heading - heading[0], 2.0 * math.pi)
        even = 2.0 * math.pi / working.size * np.arange(working.size)
        goals = even + np.mean(unwrapped - even)
        for leg, now, goal in zip(working, unwrapped, goals, strict=True):
            radius = math.hypot(*self._neutral[leg, :2])
            for fraction in _SPREAD_FRACTIONS:
                angle = now + fraction * (goal - now)
                foot = self._neutral[leg].copy()
                foot[:2] = radius * math.cos(angle), radius * math.sin(angle)
                if _liftable(self.robot._params, leg, foot[None], self.lift_height,
                             _GAP_ROOM)[0]:
                    self._neutral[leg] = foot
                    break

    def _check_gait_exists(self) -> None:
        """Raise ValueError when a working leg cannot be lifted from any body position.

        With the feet at their neutral points, the others' hull must hold a
        point ``min_margin`` (plus the lift buffer) inside it.
        """
        need = self.min_margin + _LIFT_MARGIN_BUFFER
        working = np.flatnonzero(self._active)
        for leg in working:
            others = self._neutral[working[working != leg]]
            best = -math.inf
            if others.shape[0] >= 3:
                centre = others[:, :2].mean(axis=0)
                best = _margin(others, np.ones(others.shape[0], dtype=np.bool_), *centre)
            if best < need:
                raise ValueError(
                    f"disabled_legs {self.disabled_legs} leave no statically stable gait: "
                    f"with {working.size} working legs, lifting leg {leg} leaves at best "
                    f"{max(best, 0.0) * 1e3:.1f} mm of margin, less than "
                    f"min_margin + {_LIFT_MARGIN_BUFFER * 1e3:.0f} mm")

    def _sense_touchdown(self, sensed: np.ndarray) -> None:
        """Swing feet being lowered that measure a contact touch down where they are."""
        down = sensed & ~self._contact & (self._phase >= 1.0 - _RISE_FRACTION)
        self._contact[down] = True
        self._phase[down] = 0.0

    def _probe_down(self, sensed: np.ndarray) -> None:
        """Send on down a foot that reached its foothold without a measured contact.

        It stays a swing foot near the end of its path, its target
        ``touchdown_speed * dt`` lower each tick, until it measures a contact.
        """
        landed = self._contact & ~self._was_contact & ~sensed
        if not landed.any():
            return
        self._contact[landed] = False
        self._phase[landed] = 1.0 - self._du_max
        self._target_body[landed, 2] -= self.touchdown_speed * self.dt
        self._target_world[landed] = self._pose[:3] + self._target_body[landed] @ np.array(
            _rotation(*self._pose[3:])).reshape(3, 3).T
        self._start_z[landed] = self._target_body[landed, 2]
        self._swing_lift[landed] = 0.0

    def _body_feet(self) -> np.ndarray:
        """Feet in the body frame."""
        return self._world_to_body(self._pose, self._feet)

    @staticmethod
    def _world_to_body(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
        r = np.array(_rotation(pose[3], pose[4], pose[5])).reshape(3, 3)
        return (points - pose[:3]) @ r

    def _solve(self, feet_body: np.ndarray) -> np.ndarray:
        angles = np.empty_like(feet_body)
        for leg in range(self.robot.n_legs):
            theta, phi, alpha, ok = _solve_one(*feet_body[leg], self.robot._params, leg)
            if not ok:
                raise ValueError(f"foot of leg {leg} at {feet_body[leg].tolist()} (body frame) "
                                 "is outside its workspace")
            angles[leg] = theta, phi, alpha
        return angles

    def _held(self) -> tuple[np.ndarray, np.ndarray]:
        """Swing feet kept over a point in the world, and those points.

        A rising foot is kept over where it is, a lowered one over its
        touchdown point (see :meth:`_hold_swings_in_world`).
        """
        swing = ~self._contact & self._active
        rising = swing & (self._phase <= _RISE_FRACTION)
        lowering = swing & (self._phase >= 1.0 - _RISE_FRACTION)
        points = np.where(lowering[:, None], self._target_world, self._feet)
        return rising | lowering, points

    def _hold_swings_in_world(self) -> None:
        """Keep swings vertical in the world where they are low.

        While a swing foot is lowered it stays over its touchdown point in the
        world (:func:`_swing_kernel` holds it over its lift-off point while it
        rises): the body moving on neither scuffs it along the ground at
        lift-off or touchdown nor drags it into the side of a block. In
        between, the target moves with the body and stays on the ground under
        it.
        """
        swing = ~self._contact & self._active
        lowering = swing & (self._phase >= 1.0 - _RISE_FRACTION)
        moving = swing & ~lowering
        if moving.any():
            self._target_world[moving] = self._ground_world(self._pose,
                                                            self._target_body[moving])
        self._target_body[swing] = self._world_to_body(self._pose, self._target_world[swing])

    def _predict_world(self, points_body: np.ndarray, duration: np.ndarray) -> np.ndarray:
        """World points ``(K, 3)`` carried by the body ``duration`` (K,) seconds on.

        The body is taken to move at the current command (a straight line and
        a turn about its centre).
        """
        vx, vy, wz = self._command
        yaw = self._pose[5]
        c, s = math.cos(yaw), math.sin(yaw)
        turn = yaw + wz * duration
        ct, st = np.cos(turn), np.sin(turn)
        out = np.empty((points_body.shape[0], 3))
        out[:, 0] = self._pose[0] + (c * vx - s * vy) * duration
        out[:, 0] += ct * points_body[:, 0] - st * points_body[:, 1]
        out[:, 1] = self._pose[1] + (s * vx + c * vy) * duration
        out[:, 1] += st * points_body[:, 0] + ct * points_body[:, 1]
        out[:, 2] = self._height(out[:, 0], out[:, 1])
        return out

    def _height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height at world ``(x, y)``, checked."""
        z = np.asarray(self.terrain(x, y), dtype=np.float64)
        if z.shape != np.shape(x) or not np.isfinite(z).all():
            raise ValueError(f"terrain must give finite heights of shape {np.shape(x)}, got "
                             f"{z.dtype} of shape {z.shape}")
        return z

    def _ground_world(self, pose: np.ndarray, points_body: np.ndarray) -> np.ndarray:
        """World points on the ground straight below (or above) body-frame points."""
        r = np.array(_rotation(pose[3], pose[4], pose[5])).reshape(3, 3)
        world = pose[:3] + points_body @ r.T
        world[..., 2] = 0.0 if self._flat else self._height(world[..., 0], world[..., 1])
        return world

    def _ground_body(self, pose: np.ndarray, points_body: np.ndarray) -> np.ndarray:
        """Body-frame points moved along the world vertical onto the ground."""
        if self._flat:
            out = np.array(points_body, dtype=np.float64)
            out[..., 2] = self._ground_body_z()
            return out
        return self._world_to_body(pose, self._ground_world(pose, points_body))

    def _ground_body_z(self) -> float:
        """Height of flat ground at ``z = 0`` in the (level) body frame."""
        return -self._pose[2]

    def _neutral_foothold(self, leg: int) -> np.ndarray:
        """Return the neutral point of ``leg`` on the ground, body frame."""
        return self._ground_body(self._pose, self._neutral[leg])

    def _stance_pose(self) -> np.ndarray:
        """Body ``z, roll, pitch`` standing over the feet once the swings land.

        The plane fitted (least squares) to those feet gives the ground under
        the body: the body stands ``stand_height`` above it, level or (with
        ``attitude="ground"``) tilted with it.
        """
        landed = np.empty_like(self._feet)
        _landed(self._pose, self._feet, self._contact, self._target_body, landed)
        landed = landed[self._active]
        design = np.column_stack([np.ones(landed.shape[0]), landed[:, :2] - self._pose[:2]])
        (height, gx, gy), *_ = np.linalg.lstsq(design, landed[:, 2], rcond=None)
        z = height + self.robot.stand_height
        if self.attitude == "level":
            return np.array([z, 0.0, 0.0])
        # body z axis along the plane's normal, expressed at the body's yaw
        c, s = math.cos(self._pose[5]), math.sin(self._pose[5])
        nx, ny, nz = np.array([-gx * c - gy * s, gx * s - gy * c, 1.0]) / math.hypot(gx, gy, 1.0)
        return np.array([z, math.asin(-ny), math.atan2(nx, nz)])

    def _settle_body(self) -> None:
        """Ask this tick's change of body height and attitude, at the settling speeds."""
        error = self._stance_pose() - self._pose[2:5]
        limit = np.array([_SETTLE_SPEED, _TILT_SPEED, _TILT_SPEED]) * self.dt
        self._settle[:] = np.clip(error, -limit, limit)

    def _clear_lift(self, leg: int, target: np.ndarray, fraction: float = 1.0) -> float:
        """Swing height for ``leg`` to ``target`` (body frame) that clears the ground.

        The ground is sampled over a band ``_SWING_BAND`` either side of the
        straight path from the foot to where the target will be at touchdown
        (and as far beyond its ends); the swing rises ``lift_height`` above
        the line from lift-off to touchdown plus the most the ground there rises above that line;
        ``fraction`` of ``lift_height`` for a low swing.
        """
        if self._flat:
            return fraction * self.lift_height
        start = self._swing_body[leg] if not self._contact[leg] else self._body_feet()[leg]
        duration = self._time_swing(leg, target, fraction * self.lift_height)
        ends = self._ground_world(self._pose, np.stack([start, target]))
        ends[1] = self._predict_world(target[None], np.array([max(duration, 0.0)]))[0]
        path = ends[1, :2] - ends[0, :2]
        length = math.hypot(*path)
        along = path / length if length > 0 else np.array([1.0, 0.0])
        across = np.array([-along[1], along[0]])
        u = np.linspace(-_SWING_BAND, length + _SWING_BAND, _BAND_SAMPLES)
        v = np.array([-_SWING_BAND, 0.0, _SWING_BAND])
        xy = ends[0, :2] + u[:, None, None] * along + v[None, :, None] * across
        line = ends[0, 2] + (ends[1, 2] - ends[0, 2]) * np.clip(u / max(length, 1e-9), 0.0, 1.0)
        above = self._height(xy[..., 0], xy[..., 1]) - line[:, None]
        return fraction * self.lift_height + max(0.0, float(above.max()))

    def _level_footholds(self, touch: np.ndarray, swing: np.ndarray) -> np.ndarray:
        """Mask of body-frame footholds with no higher ground (a block's edge) near them.

        Each is looked at where it will be once lowering starts, ``swing``
        (K,) seconds of swing from now.
        """
        if self._flat:
            return np.ones(touch.shape[0], dtype=np.bool_)
        world = self._predict_world(touch, (1.0 - _RISE_FRACTION) * np.maximum(swing, 0.0))
        ring = world[:, None, :2] + _FOOT_RING
        around = self._height(ring[..., 0], ring[..., 1])
        return around.max(axis=1) <= world[:, 2] + _FOOT_STEP_TOLERANCE

    def _foot_motion(self, command: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """Velocity (body frame) of stance feet at ``xy`` (..., 2) under ``command``."""
        vx, vy, wz = command
        return np.stack([-vx + wz * xy[..., 1], -vy - wz * xy[..., 0]], axis=-1)

    def _time_to_boundary(self, command: np.ndarray, leg: int | None = None) -> np.ndarray:
        """Seconds each foot can stay in stance under ``command`` (inf if not moving).

        With ``leg`` given, only that leg's entry is computed (the others are NaN).
        """
        fb = self._body_feet()
        motion = self._foot_motion(command, fb[:, :2])
        if leg is not None:
            keep = motion[leg].copy()
            motion[:] = 0.0
            motion[leg] = keep
        speed = np.hypot(motion[:, 0], motion[:, 1])
        self._probe[0] = fb
        self._probe[1] = fb
        self._probe[1, :, 2] += self.lift_height
        self._directions[0] = motion
        self._directions[1] = motion
        boundary_distance_kernel(self._probe, self._directions, self.robot._params,
                                 _LOOKAHEAD_STEP, _LOOKAHEAD_TOL, self._room)
        room = np.fmin(self._room[0], self._room[1]) - self.foothold_margin
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(speed > _STILL, np.maximum(room, 0.0) / speed, np.inf)

    def _plan_lifts(self, command: np.ndarray) -> None:
        """Lift the next leg of the stepping sequence when its stance runs out.

        Legs take turns in :func:`_lift_sequence` order, so every leg steps
        once per cycle and the steps spread evenly over it. The leg whose turn
        it is lifts when the look-ahead says it has less than ``lookahead``
        seconds of stance left, the leg two turns back has landed, and the
        stance feet left keep the centre of mass ``min_margin`` (plus a small
        buffer) inside their hull. Consecutive legs of the sequence are never
        neighbours, so they may swing together: stability decides whether one
        or two legs are up. When the body is held up and the turn's leg cannot
        go, any other stance leg that can, most urgent first, steps instead
        and the sequence continues from it. Crawling (legs disabled), see
        :meth:`_plan_crawl`.
        """
        self._due[:] = False
        if not command.any():
            return
        if self.disabled_legs:
            self._plan_crawl(command)
            return
        sequence = self._sequence
        if self._all_down() and not self._velocity.any():
            # starting from a stand: the sequence starts at the most urgent leg
            first = int(np.argmin(np.where(self._active, self._time_to_boundary(command),
                                           np.inf)))
            self._turn = int(np.flatnonzero(sequence == first)[0])
        leg = sequence[self._turn]
        if not self._contact[leg]:
            return
        self._due[leg] = True
        held_up = self._scale < 1.0
        if self._time_to_boundary(command, leg)[leg] >= self.lookahead and not held_up:
            return
        if self._contact[sequence[self._turn - 2]] and self._try_lift(leg, command):
            self._turn = (self._turn + 1) % sequence.size
            return
        if not (held_up and self._all_down()):
            return
        # the turn's leg is stuck with every foot down: re-place another foot
        # where it best props the body up without it, most urgent first; the
        # turn stays
        stance_time = self._time_to_boundary(command)
        for other in np.argsort(stance_time):
            if other != leg and self._try_lift(other, command, support_for=leg):
                return

    def _try_lift(self, leg: int, command: np.ndarray, support_for: int | None = None,
                  need: float | None = None) -> bool:
        """Lift ``leg`` to its foothold if the feet left keep ``need`` of margin.

        The foothold is :meth:`_choose_foothold`'s, or with ``support_for``
        the one that best lets that leg lift; ``need`` defaults to
        ``min_margin`` plus the lift buffer. True if it lifted.
        """
        remaining = self._contact.copy()
        remaining[leg] = False
        if need is None:
            need = self.min_margin + _LIFT_MARGIN_BUFFER
        if _margin(self._feet, remaining, self._pose[0], self._pose[1]) < need:
            return False
        target = (self._choose_foothold(leg, command) if support_for is None
                  else self._supporting_foothold(leg, support_for))
        if support_for is not None and target is None:
            return False
        neutral = self._neutral_foothold(leg)
        for foothold, fraction in ((target, 1.0), (neutral, 1.0), (target, _LOW_LIFT),
                                   (neutral, _LOW_LIFT)):
            lift = self._clear_lift(leg, foothold, fraction)
            if self._time_swing(leg, foothold, lift) >= 0:
                target = foothold
                break
        else:
            return False
        self._contact[leg] = False
        self._due[leg] = False
        self._phase[leg] = 0.0
        self._target_body[leg] = target
        self._swing_lift[leg] = lift
        self._swing_body[leg] = self._body_feet()[leg]
        self._start_z[leg] = self._swing_body[leg, 2]
        return True

    def _replan_swings(self) -> None:
        """Choose new footholds for the swings not yet far along, for a new command."""
        for leg in np.flatnonzero(~self._contact & self._active & (self._phase < 0.5)):
            target = self._choose_foothold(leg, self._command)
            lift = self._clear_lift(leg, target)
            if self._time_swing(leg, target, lift) >= 0:
                self._target_body[leg] = target
                self._swing_lift[leg] = lift

    def _time_swing(self, leg: int, target: np.ndarray, lift: float) -> float:
        start = self._swing_body[leg] if not self._contact[leg] else self._body_feet()[leg]
        return _swing_time_kernel(self.robot._params, leg, start, target, lift,
                                  self.robot.servo_speed, self.min_swing_time)

    def _choose_foothold(self, leg: int, command: np.ndarray) -> np.ndarray:
        """Body-frame foothold giving the longest next stance under ``command``.

        Chords of the workspace (at ground and at swing height, less the
        foothold margin) parallel to the foot's motion at its neutral point
        are tried across a band around that point. On each, the stance is
        centred on the band's point, as long as the shorter side allows (or
        shorter), so that the feet stay spread around the body on average; the
        foothold is the rear end of the stance with the largest duty factor,
        stance time over stance plus swing time (each swing timed at servo
        speed from where the foot is): the longest stance for the time it
        costs to get there.
        """
        neutral = self._neutral_foothold(leg)
        ground = neutral[2]
        motion = self._foot_motion(command, neutral[:2])
        speed = math.hypot(motion[0], motion[1])
        if speed <= _STILL:
            return neutral
        along = motion / speed
        across = np.array([-along[1], along[0]])
        k = _CHORD_OFFSETS.size
        bases = neutral[:2] + (_CHORD_SPAN * _CHORD_OFFSETS)[:, None] * across
        chords, dirs = self._chords, self._chord_dirs
        for block, (height, sign) in enumerate(
            ((0.0, 1.0), (0.0, -1.0), (self.lift_height, 1.0), (self.lift_height, -1.0))
        ):
            rows = slice(block * k, (block + 1) * k)
            chords[rows, :2] = bases
            chords[rows, 2] = ground + height
            dirs[rows] = sign * along
        boundary_distance_one_leg_kernel(chords, dirs, self.robot._params, leg,
                                         _LOOKAHEAD_STEP, _LOOKAHEAD_TOL, self._chord_room)
        room = self._chord_room.reshape(4, k)
        half = np.minimum(np.minimum(room[0], room[2]), np.minimum(room[1], room[3]))
        half -= self.foothold_margin
        if self.disabled_legs:
            # crawling: the centred chord, at most _CRAWL_HALF_STRIDE each side
            half = np.where(_CHORD_OFFSETS == 0.0, np.minimum(half, _CRAWL_HALF_STRIDE), -1.0)
        if not (half > 0).any():
            return neutral
        # each chord's full centred stance, and a shorter one nearer its centre
        half = np.concatenate([half, _SHORT_STANCE * half])
        bases = np.concatenate([bases, bases])
        touch = np.empty((half.size, 3))
        touch[:, :2] = bases - half[:, None] * along
        touch[:, 2] = ground
        touch = self._ground_body(self._pose, touch)
        stance = 2.0 * half / np.maximum(np.hypot(*self._foot_motion(command, touch[:, :2]).T),
                                         _STILL)
        start = self._swing_body[leg] if not self._contact[leg] else self._body_feet()[leg]
        swing = np.empty(half.size)
        _swing_times(self.robot._params, leg, start, touch, self.lift_height,
                     self.robot.servo_speed, self.min_swing_time, swing)
        fit = (half > 0) & (swing > 0) & self._level_footholds(touch, swing)
        duty = np.where(fit, stance / (stance + swing), -np.inf)
        best = int(np.argmax(duty))
        return touch[best] if np.isfinite(duty[best]) else neutral

    def _supporting_foothold(self, leg: int, stuck: int) -> np.ndarray | None:
        """Find the foothold for ``leg`` that best lets ``stuck`` lift.

        It is the grid point of the workspace (ground and swing height) that
        maximises the margin of the feet without ``stuck``, if that beats the
        margin now; else None.
        """
        grid = self._support_points[leg]
        if not self._flat:
            grid = self._ground_body(self._pose, grid)
            grid = grid[_liftable(self.robot._params, leg, grid, self.lift_height,
                                  self.foothold_margin)]
        if grid.shape[0] == 0:
            return None
        r = np.array(_rotation(*self._pose[3:])).reshape(3, 3)
        world = self._pose[:3] + grid @ r.T
        landed = np.empty_like(self._feet)
        _landed(self._pose, self._feet, self._contact, self._target_body, landed)
        feet = np.repeat(landed[None, :, :2], grid.shape[0], axis=0)
        feet[:, leg] = world[:, :2]
        support = np.repeat(self._active[None], grid.shape[0], axis=0)
        support[:, stuck] = False
        out = np.empty(grid.shape[0])
        _margin_batch(feet, support, np.broadcast_to(self._pose[:2], (grid.shape[0], 2)).copy(),
                      out)
        support[0, leg] = True
        now = _margin(landed, support[0], self._pose[0], self._pose[1])
        best = int(np.argmax(out))
        return grid[best] if out[best] > now else None


@njit(**JIT)
def _nearest_inside(points, px, py, margin):
    """Nearest point to ``(px, py)`` at least ``margin`` inside the hull of ``points`` (K, 2).

    Searched over the triangles of the points (each lies inside the hull, so a
    point that far inside one is that far inside the hull): exact for three,
    conservative for more. Where no point is that far inside any, the incentre
    of the triangle with the largest inradius (the deepest point found).
    Returns ``(x, y, found)``.
    """
    k = points.shape[0]
    corners = np.empty((3, 2))
    best, bx, by, found = math.inf, px, py, False
    deepest = -math.inf
    for i in range(k):
        for j in range(i + 1, k):
            for m in range(j + 1, k):
                corners[0] = points[i]
                corners[1] = points[j]
                corners[2] = points[m]
                x, y, inradius = _nearest_in_triangle(corners, px, py, margin)
                if inradius > margin:
                    d = math.hypot(x - px, y - py)
                    if d < best:
                        best, bx, by, found = d, x, y, True
                elif not found and inradius > deepest:
                    deepest, bx, by = inradius, x, y
    return bx, by, found


@njit(**JIT)
def _nearest_in_triangle(corners, px, py, margin):
    """Nearest point to ``(px, py)`` at least ``margin`` inside the triangle ``corners`` (3, 2).

    Returns ``(x, y, inradius)``; where ``margin`` is not below the inradius,
    ``(x, y)`` is the incentre (the point deepest inside).
    """
    vx = corners[:, 0].copy()
    vy = corners[:, 1].copy()
    if (vx[1] - vx[0]) * (vy[2] - vy[0]) - (vy[1] - vy[0]) * (vx[2] - vx[0]) < 0.0:
        vx[1], vx[2] = vx[2], vx[1]
        vy[1], vy[2] = vy[2], vy[1]
    ex = np.empty(3)
    ey = np.empty(3)
    lengths = np.empty(3)
    for i in range(3):
        ex[i] = vx[(i + 1) % 3] - vx[i]
        ey[i] = vy[(i + 1) % 3] - vy[i]
        lengths[i] = math.hypot(ex[i], ey[i])
    perimeter = lengths.sum()
    if perimeter == 0.0:
        return vx[0], vy[0], 0.0
    inradius = abs(ex[0] * ey[1] - ey[0] * ex[1]) / perimeter
    if margin >= inradius:
        # at least the inradius: the incentre, each corner weighted by the opposite side
        return ((lengths[1] * vx[0] + lengths[2] * vx[1] + lengths[0] * vx[2]) / perimeter,
                (lengths[1] * vy[0] + lengths[2] * vy[1] + lengths[0] * vy[2]) / perimeter,
                inradius)
    # each edge moved inwards by margin (inradius > margin: no edge has length 0);
    # the shrunk corners where they meet
    ox = np.empty(3)
    oy = np.empty(3)
    for i in range(3):
        ox[i] = vx[i] - margin * ey[i] / lengths[i]
        oy[i] = vy[i] + margin * ex[i] / lengths[i]
    sx = np.empty(3)
    sy = np.empty(3)
    for i in range(3):
        j = (i + 2) % 3  # the edge before corner i
        cross = ex[j] * ey[i] - ey[j] * ex[i]
        t = ((ox[i] - ox[j]) * ey[i] - (oy[i] - oy[j]) * ex[i]) / cross
        sx[i] = ox[j] + t * ex[j]
        sy[i] = oy[j] + t * ey[j]
    inside = True
    best, bx, by = math.inf, px, py
    for i in range(3):
        dx = sx[(i + 1) % 3] - sx[i]
        dy = sy[(i + 1) % 3] - sy[i]
        if dx * (py - sy[i]) - dy * (px - sx[i]) < 0.0:
            inside = False
        u = min(max(((px - sx[i]) * dx + (py - sy[i]) * dy) / (dx * dx + dy * dy), 0.0), 1.0)
        qx, qy = sx[i] + u * dx, sy[i] + u * dy
        d = math.hypot(px - qx, py - qy)
        if d < best:
            best, bx, by = d, qx, qy
    if inside:
        return px, py, inradius
    return bx, by, inradius


def _offset_grid(reach: float, step: float) -> np.ndarray:
    """Horizontal offsets ``(K, 2)`` on a square grid within ``reach`` of 0, nearest first."""
    span = np.arange(-reach, reach + 1e-9, step)
    grid = np.stack(np.meshgrid(span, span), axis=-1).reshape(-1, 2)
    distance = np.hypot(grid[:, 0], grid[:, 1])
    keep = distance <= reach + 1e-9
    return grid[keep][np.argsort(distance[keep], kind="stable")]


#: Body offsets, metres, searched for a place from which a held-up crawl can lift a leg.
_ESCAPE_OFFSETS = _offset_grid(0.06, 0.004)


@njit(**JIT)
def _first_lift_pose(p, pose, feet, stance, leg, offsets, need, lift):
    """Index of the first body offset from which ``leg`` can lift; -1 if none.

    There, the stance feet but ``leg`` keep ``need`` of margin, and every
    stance foot is reachable where it stands and ``lift`` above it.
    """
    test = pose.copy()
    r = _rotation(pose[3], pose[4], pose[5])
    others = stance.copy()
    others[leg] = False
    for k in range(offsets.shape[0]):
        test[0] = pose[0] + offsets[k, 0]
        test[1] = pose[1] + offsets[k, 1]
        if _margin(feet, others, test[0], test[1]) < need:
            continue
        reachable = True
        for i in range(feet.shape[0]):
            if stance[i]:
                for dz in (0.0, lift):
                    bx, by, bz = _to_body(r, test, feet[i, 0], feet[i, 1], feet[i, 2] + dz)
                    reachable = reachable and solve_foot(bx, by, bz, p, i)[3]
        if reachable:
            return k
    return -1


def _lift_sequence(n_legs: int) -> np.ndarray:
    """Order in which legs take turns to step.

    Each leg two places on from the last (0, 2, 4, 1, 3 for five legs), so
    consecutive steps are never by neighbours; with an even number of legs,
    every other leg, then the rest.
    """
    if n_legs % 2:
        return (2 * np.arange(n_legs)) % n_legs
    return np.concatenate([np.arange(0, n_legs, 2), np.arange(1, n_legs, 2)])


@njit(**JIT)
def _liftable(p, leg, points, lift, clearance):
    """Mask of body-frame ground points ``(K, 3)`` fit for a foothold.

    A point is fit if it is reachable there and at ``lift`` above, at least
    ``clearance`` from the workspace boundary in eight directions.
    """
    out = np.empty(points.shape[0], dtype=np.bool_)
    for k in range(points.shape[0]):
        good = True
        for level in range(2):
            z = points[k, 2] + level * lift
            for j in range(8):
                c = math.cos(j * math.pi / 4.0) * clearance
                s = math.sin(j * math.pi / 4.0) * clearance
                if not solve_foot(points[k, 0] + c, points[k, 1] + s, z, p, leg)[3]:
                    good = False
        out[k] = good
    return out


@njit(**JIT)
def _swing_times(p, leg, start, targets, lift, servo_speed, min_time, out):
    """:func:`_swing_time_kernel` from ``start`` to each of ``targets`` (K, 3)."""
    for k in range(targets.shape[0]):
        out[k] = _swing_time_kernel(p, leg, start, targets[k], lift, servo_speed, min_time)


@njit(**JIT)
def _solve_one(x, y, z, p, leg):
    return solve_foot(x, y, z, p, leg)


def simulate(robot: Robot, commands: Any, dt: float = 0.01, received: Any = None,
             **options: Any) -> Trajectory:
    """Run a :class:`Planner` from the standing pose over one command per tick.

    Parameters
    ----------
    robot : Robot
    commands : array-like, shape (T, 3)
        ``(vx, vy, wz)`` in the body frame for each tick.
    dt : float, default 0.01
        Tick, seconds.
    received : array-like of bool, shape (T,), optional
        Which ticks' commands arrived: on the others the planner gets no
        fresh command (``Planner.step(None)``, the command watchdog). All by
        default.
    **options
        Keyword options of :class:`Planner`.

    Returns
    -------
    Trajectory
        ``T + 1`` rows: the standing state at the world origin first.

    Raises
    ------
    ValueError
        If ``commands`` is not a finite real ``(T, 3)`` array, ``received`` not a
        bool ``(T,)`` array, or an option is bad.

    Examples
    --------
    >>> import numpy as np, pentapod_kin as pk
    >>> from pentapod_kin.gait import simulate
    >>> walk = simulate(pk.Robot(), np.tile([0.1, 0.0, 0.0], (100, 1)))
    >>> walk.body.shape
    (101, 6)
    """
    try:
        c = np.asarray(commands, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"commands must be a real (T, 3) array, got {commands!r:.80}") from exc
    if c.ndim != 2 or c.shape[1] != 3:
        raise ValueError(f"commands must have shape (T, 3), got shape {c.shape}")
    if not np.isfinite(c).all():
        bad = int(np.argwhere(~np.isfinite(c))[0, 0])
        raise ValueError(f"commands must be finite; row {bad} is {c[bad].tolist()}")
    if received is None:
        fresh = np.ones(c.shape[0], dtype=np.bool_)
    else:
        fresh = np.asarray(received)
        if fresh.dtype != np.bool_ or fresh.shape != (c.shape[0],):
            raise ValueError(f"received must be bool of shape ({c.shape[0]},), got "
                             f"{fresh.dtype} of shape {fresh.shape}")
    planner = Planner(robot, dt, **options)
    rows = c.shape[0] + 1
    n = robot.n_legs
    t = np.empty(rows)
    body = np.empty((rows, 6))
    feet = np.empty((rows, n, 3))
    contact = np.empty((rows, n), dtype=np.bool_)
    angles = np.empty((rows, n, 3))
    margin = np.empty(rows)
    velocity = np.empty((rows, 3))
    phase = np.empty((rows, n))
    for i in range(rows):
        if i:
            planner._advance(c[i - 1] if fresh[i - 1] else None)
        t[i] = planner.t
        body[i] = planner._pose
        feet[i] = planner._feet
        contact[i] = planner._contact
        angles[i] = planner._angles
        margin[i] = planner._margin
        velocity[i] = planner._velocity
        phase[i] = planner._phase
    return Trajectory(t, body, feet, contact, angles, margin, velocity, phase)


# --------------------------------------------------------------------------- stand-up, sit-down

#: Ready stance for standing up: each foot on the ground this far from the body
#: centre along its leg's mount direction (in reach from body z = 0 up to the
#: standing height on the default robot), as a fraction of the reach from hip to
#: the farthest foot.
_READY_REACH = 0.72

#: Height, metres, at which a foot comes over its ready point before it is put
#: down, and the swing height of the steps in to the neutral stance.
_READY_CLEARANCE = 0.03

#: Joint-space samples per segment checked to keep the foot above the ground.
_PATH_SAMPLES = 64


def _as_rest_angles(robot: Robot, angles: Any) -> np.ndarray:
    try:
        q = np.array(angles, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"angles must be a real ({robot.n_legs}, 3) array, got "
                         f"{angles!r:.80}") from exc
    if q.shape != (robot.n_legs, 3):
        raise ValueError(f"angles must have shape ({robot.n_legs}, 3), got shape {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError(f"angles must be finite, got {q.tolist()}")
    lim = robot.joint_limits
    if ((q < lim[..., 0]) | (q > lim[..., 1])).any():
        raise ValueError("angles must be inside robot.joint_limits")
    if (forward(robot, q)[:, 2] < 0.0).any():
        raise ValueError("angles must keep every foot at or above the ground (body frame "
                         "z >= 0 with the body resting on it)")
    return q


def _ground_path(robot: Robot, start: np.ndarray, end: np.ndarray,
                 floor: np.ndarray) -> np.ndarray | None:
    """Joint-space waypoints ``(K, n, 3)`` from ``start`` to ``end``, feet over ``floor``.

    The straight joint-space move, else one through the leg raised high
    (femur up, knee open) over its start heading; None if both dip.
    """
    raised = start.copy()
    raised[:, 1] = robot.joint_limits[:, 1, 0]
    raised[:, 2] = np.clip(2.0, robot.joint_limits[:, 2, 0], robot.joint_limits[:, 2, 1])
    for path in (np.stack([start, end]), np.stack([start, raised, end])):
        u = np.linspace(0.0, 1.0, _PATH_SAMPLES)[:, None, None]
        samples = np.concatenate([a + u * (b - a) for a, b in zip(path[:-1], path[1:],
                                                                   strict=True)])
        if (forward(robot, samples)[..., 2] >= floor - 1e-12).all():
            return path
    return None


class _Recorder:
    """Rows of a :class:`Trajectory` built tick by tick."""

    def __init__(self, robot: Robot, dt: float, body: np.ndarray, angles: np.ndarray,
                 contact: np.ndarray) -> None:
        self.robot, self.dt = robot, dt
        self.rows: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.add(body, angles, contact)

    def add(self, body: np.ndarray, angles: np.ndarray, contact: np.ndarray) -> None:
        self.rows.append((body.copy(), angles.copy(), contact.copy()))

    def joint_moves(self, body: np.ndarray, path: np.ndarray, contact: np.ndarray,
                    moving: np.ndarray) -> None:
        """Follow joint-space ``path`` (K, n, 3) for the ``moving`` legs at servo speed."""
        for a, b in zip(path[:-1], path[1:], strict=True):
            step = np.abs(b - a)[moving].max(initial=0.0)
            ticks = max(1, math.ceil(step / (self.robot.servo_speed * self.dt) - 1e-9))
            for k in range(1, ticks + 1):
                angles = self.rows[-1][1].copy()
                angles[moving] = (a + (b - a) * (k / ticks))[moving]
                self.add(body, angles, contact)

    def foot_moves(self, body: np.ndarray, waypoints: np.ndarray, contact: np.ndarray,
                   moving: np.ndarray) -> None:
        """Move the ``moving`` feet in straight lines through ``waypoints`` at servo speed.

        ``waypoints`` (K, n, 3) are body-frame feet: a foot put down or lifted
        goes straight down or up. Raises ValueError if a foot on the way is out
        of reach.
        """
        max_step = self.robot.servo_speed * self.dt
        for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
            start = self.rows[-1][1]
            ticks = 1
            while True:
                u = (np.arange(1, ticks + 1) / ticks)[:, None, None]
                q, ok = inverse(self.robot, a + u * (b - a))
                if not ok[:, moving].all():
                    raise ValueError("a foot's straight path leaves its workspace")
                step = np.abs(np.diff(np.concatenate([start[None], q]), axis=0))[:, moving].max()
                if step <= max_step:
                    break
                ticks = math.ceil(ticks * step / max_step)
            for row in q:
                angles = start.copy()
                angles[moving] = row[moving]
                self.add(body, angles, contact)

    def trajectory(self) -> Trajectory:
        body = np.array([r[0] for r in self.rows])
        angles = np.array([r[1] for r in self.rows])
        contact = np.array([r[2] for r in self.rows])
        rot = _rotations(body)
        feet = body[:, None, :3] + np.einsum("tij,tlj->tli", rot, forward(self.robot, angles))
        rows = body.shape[0]
        margin = support_margin(feet, contact, body[:, :2])
        n = self.robot.n_legs
        return Trajectory(np.arange(rows) * self.dt, body, feet, contact, angles, margin,
                          np.zeros((rows, 3)), np.zeros((rows, n)))


def stand_up(robot: Robot, angles: Any, dt: float = 0.01) -> Trajectory:
    """Stand up from the body resting on flat ground to the planner's standing pose.

    The body starts at the world origin with ``z = 0`` (resting on the ground
    at ``z = 0``), the legs at ``angles``. All legs move together (the body
    rests on the ground, so no margin is needed) to a ready stance, feet on the
    ground around the body and in reach at every body height up to standing;
    the body is raised to ``robot.stand_height`` over them; then the feet
    step in, one at a time, to their neutral points. Every move goes at most
    at ``robot.servo_speed``, inside the joint limits, and no foot goes below
    the ground. The last row is the state a new :class:`Planner` starts from,
    so walking can go on from it.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (n_legs, 3)
        Joint angles at power-up: inside the limits, every foot at or above the
        ground (body frame ``z >= 0``).
    dt : float, default 0.01
        Tick, seconds.

    Returns
    -------
    Trajectory
        One row per tick, the resting state first.

    Raises
    ------
    ValueError
        If ``angles`` are malformed, outside the limits or put a foot below the
        ground, or no ready stance or ground-clearing path exists for this robot.
    """
    robot = check_robot(robot)
    dt = _positive_option(dt, "dt")
    start = _as_rest_angles(robot, angles)
    n = robot.n_legs
    hips = robot.hip_positions
    reach = robot.coxa + robot.femur + robot.tibia
    mount = np.stack([np.cos(robot.mount_angles), np.sin(robot.mount_angles)], axis=1)
    ready = np.zeros((n, 3))
    ready[:, :2] = hips[:, :2] + _READY_REACH * reach * mount
    above = ready + [0.0, 0.0, _READY_CLEARANCE]
    q_ready, ok_ready = inverse(robot, ready)
    q_above, ok_above = inverse(robot, above)
    if not (ok_ready.all() and ok_above.all()):
        raise ValueError("no ready stance in reach with the body on the ground for this robot")
    resting = np.zeros(6)
    record = _Recorder(robot, dt, resting, start, np.zeros(n, dtype=np.bool_))
    # legs to the ready stance: over it, then down onto the ground
    path = _ground_path(robot, start, q_above, np.zeros(n))
    if path is None:
        raise ValueError("no path from these angles to the ready stance keeps the feet "
                         "above the ground")
    every = np.ones(n, dtype=np.bool_)
    record.joint_moves(resting, path, np.zeros(n, dtype=np.bool_), every)
    record.foot_moves(resting, np.stack([above, ready]), np.zeros(n, dtype=np.bool_), every)
    record.rows[-1][2][:] = True
    # raise the body over the feet, as fast as the servos allow
    body = resting.copy()
    angles_now = q_ready
    max_step = robot.servo_speed * dt
    while body[2] < robot.stand_height:
        low, high = 0.0, robot.stand_height - body[2]
        for attempt in range(_BISECTIONS + 1):
            dz = high if attempt == 0 else 0.5 * (low + high)
            feet = ready - [0.0, 0.0, body[2] + dz]
            q, ok = inverse(robot, feet)
            if ok.all() and np.abs(q - angles_now).max() <= max_step:
                low, best = dz, q
                if attempt == 0:
                    break
            else:
                high = dz
        if low == 0.0:
            raise ValueError("the body cannot be raised over the ready stance of this robot")
        body[2] = robot.stand_height if low == robot.stand_height - body[2] else body[2] + low
        angles_now = best
        record.add(body, angles_now, every)
    # step each foot in to its neutral point
    contact = every.copy()
    for leg in _lift_sequence(n):
        lifted = robot.neutral_feet[leg] + [0.0, 0.0, _READY_CLEARANCE]
        waypoints = [ready[leg] - [0.0, 0.0, body[2]], ready[leg] - [0.0, 0.0, body[2]
                                                                      - _READY_CLEARANCE],
                     lifted, robot.neutral_feet[leg]]
        legs = np.tile(robot.neutral_feet, (len(waypoints), 1, 1))
        legs[:, leg] = waypoints
        q, ok = inverse(robot, legs)
        if not ok[:, leg].all():
            raise ValueError(f"leg {leg} cannot step in to its neutral point")
        path = np.repeat(angles_now[None], len(waypoints), axis=0)
        path[:, leg] = q[:, leg]
        moving = np.zeros(n, dtype=np.bool_)
        moving[leg] = True
        contact[leg] = False
        # straight up off the ground, over in joint space, straight down onto it
        try:
            record.foot_moves(body, legs[:2], contact, moving)
            record.joint_moves(body, path[1:3], contact, moving)
            record.foot_moves(body, legs[2:], contact, moving)
        except ValueError:
            raise ValueError(f"leg {leg} cannot step in to its neutral point") from None
        contact[leg] = True
        record.rows[-1][2][leg] = True
        angles_now = record.rows[-1][1]
    return record.trajectory()


def sit_down(robot: Robot, angles: Any = None, dt: float = 0.01) -> Trajectory:
    """Sit down from the planner's standing pose: :func:`stand_up` played backwards.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (n_legs, 3), optional
        Joint angles to end at with the body resting on the ground (feet at or
        above it); by default each foot just over its ready point.
    dt : float, default 0.01
        Tick, seconds.

    Returns
    -------
    Trajectory
        One row per tick, the standing state first, the body resting on the
        ground at ``z = 0`` last.

    Raises
    ------
    ValueError
        As :func:`stand_up`.
    """
    robot = check_robot(robot)
    if angles is None:
        mount = np.stack([np.cos(robot.mount_angles), np.sin(robot.mount_angles)], axis=1)
        rest = np.zeros((robot.n_legs, 3))
        rest[:, :2] = (robot.hip_positions[:, :2]
                       + _READY_REACH * (robot.coxa + robot.femur + robot.tibia) * mount)
        rest[:, 2] = _READY_CLEARANCE
        angles = inverse(robot, rest)[0]
    up = stand_up(robot, angles, dt)
    return Trajectory(up.t, *(np.ascontiguousarray(a[::-1]) for a in (
        up.body, up.feet, up.contact, up.angles, up.margin, up.velocity, up.phase)))
