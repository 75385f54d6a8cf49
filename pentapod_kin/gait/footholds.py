"""Look-ahead and footholds: how long a stance foot can stay, and where a swing should land.

- Look-ahead: the workspace boundary distance (closed forms unposed, a march posed) along
  each stance foot's motion under the command (at ground height and at swing
  height) gives the stance time it has left.
- Footholds: chords of the workspace parallel to the foot's motion are tried
  across a band around its neutral point; the foothold starts the stance with
  the best duty factor (stance time over stance plus swing time, each swing
  timed at servo speed from where the foot is).
- Support: for a leg that cannot lift, the foothold of another leg that best
  props the body up for it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._boundary import room_along, solve_foot
from .._core._config import JIT
from .._core._exit import MAX_EVENTS
from ..frames import pose_rotation
from ..robot import Robot
from .ground import Ground
from .params import ResolvedGaitParams
from .stability import landed_feet, margin, margin_batch
from .swing import path_angle, path_point, swing_time, swing_times
from .walk import Walk

__all__ = ["Footholds", "liftable"]

#: Foot speeds below this (m/s) count as standing still for the look-ahead.
STILL = 1e-9

class ChordRule(NamedTuple):
    """How long a stance each chord of a foothold band may take, of what it allows.

    The free gait takes all of it on every chord; the crawl only the centred
    chord's (``centred_only``), at most ``max_half`` each side.
    """

    centred_only: bool
    max_half: float


@njit(**JIT)
def apply_chord_rule(half: NDArray[np.float64], offsets: NDArray[np.float64],
                     centred_only: bool, max_half: float) -> bool:
    """Apply a :class:`ChordRule` to the half-stances ``half`` in place; True if any is > 0.

    A chord the rule leaves out gets -1; NaN stays NaN.
    """
    usable = False
    for i in range(half.size):
        if centred_only and offsets[i] != 0.0:
            half[i] = -1.0
        elif half[i] > max_half:
            half[i] = max_half
        usable |= half[i] > 0.0
    return usable


@njit(**JIT)
def liftable(p: NDArray[np.float64], leg: int, points: NDArray[np.float64], lift: float,
             clearance: float) -> NDArray[np.bool_]:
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


def stance_foot_velocity(vx: float, vy: float, wz: float, x: float,
                         y: float) -> tuple[float, float]:
    """Velocity (body frame) of a stance foot at ``(x, y)`` under the twist ``(vx, vy, wz)``."""
    return -vx + wz * y, -vy - wz * x


#: :func:`stance_foot_velocity` compiled, for the kernels (inlined into each).
foot_velocity = njit(inline="always", **JIT)(stance_foot_velocity)


@njit(inline="always", **JIT)
def stance_time(half: float, x: float, y: float, vx: float, vy: float, wz: float) -> float:
    """Seconds of a stance ``2 half`` long whose rear end is at ``(x, y)`` under the twist."""
    return 2.0 * half / max(np.hypot(*foot_velocity(vx, vy, wz, x, y)), STILL)


@njit(**JIT)
def stance_times(feet_body: NDArray[np.float64], command: NDArray[np.float64], only: int,
                 p: NDArray[np.float64], q: NDArray[np.float64], lift: float, step: float,
                 tol: float, foothold_margin: float, out: NDArray[np.float64]) -> None:
    """Seconds each body-frame stance foot can stay under ``command`` (inf if not moving).

    The boundary distance along the foot's motion at ground height and at
    ``lift`` above, the nearer less ``foothold_margin`` (at least 0), over
    its speed. With ``only >= 0`` the other legs do not move (inf). ``q`` is
    the robot's boundary table (``Robot._boundary_params``).
    """
    vx, vy, wz = command[0], command[1], command[2]
    events = np.empty(MAX_EVENTS)
    for leg in range(feet_body.shape[0]):
        x, y, z = feet_body[leg, 0], feet_body[leg, 1], feet_body[leg, 2]
        mx, my = foot_velocity(vx, vy, wz, x, y) if only < 0 or leg == only else (0.0, 0.0)
        speed = np.hypot(mx, my)
        ground = room_along(x, y, z, mx, my, p, q, leg, step, tol, events)
        high = room_along(x, y, z + lift, mx, my, p, q, leg, step, tol, events)
        # np.fmin: a NaN side gives way to the other
        room = high if math.isnan(ground) or ground > high else ground
        room -= foothold_margin
        out[leg] = (room if room >= 0.0 or math.isnan(room) else 0.0) / speed if (
            speed > STILL) else math.inf


@njit(inline="always", **JIT)
def _nan_min(a: float, b: float) -> float:
    """``np.minimum`` of two floats: NaN if either is."""
    return a if math.isnan(a) or a < b else b


@njit(**JIT)
def chord_halves(p: NDArray[np.float64], q: NDArray[np.float64], leg: int,
                 neutral: NDArray[np.float64], along: NDArray[np.float64],
                 offsets: NDArray[np.float64], span: float, lift: float, step: float,
                 tol: float, foothold_margin: float, bases: NDArray[np.float64],
                 half: NDArray[np.float64], centred_only: bool = False) -> None:
    """Half-stance each chord of a foothold band allows, for :meth:`Footholds.choose`.

    Chord ``i`` runs along the unit ``along`` through ``bases[i]``, the
    body-frame ``neutral`` point moved ``span * offsets[i]`` across; its
    half-stance is the least boundary distance from the base forwards and
    backwards, at ground height and at ``lift`` above, less
    ``foothold_margin`` (NaN where a distance is). With ``centred_only``
    (the crawl's :class:`ChordRule`, which keeps no other) only the centred
    chord is measured, the others get -1.
    """
    ax, ay = along[0], along[1]
    cx, cy = -ay, ax
    events = np.empty(MAX_EVENTS)
    for i in range(offsets.size):
        shift = span * offsets[i]
        bx = neutral[0] + shift * cx
        by = neutral[1] + shift * cy
        bases[i, 0], bases[i, 1] = bx, by
        if centred_only and offsets[i] != 0.0:
            half[i] = -1.0
            continue
        room = math.inf
        for height, sign in ((0.0, 1.0), (0.0, -1.0), (lift, 1.0), (lift, -1.0)):
            room = _nan_min(room, room_along(
                bx, by, neutral[2] + height, sign * ax, sign * ay, p, q, leg, step, tol, events))
        half[i] = room - foothold_margin


@njit(**JIT)
def foothold_candidates(half: NDArray[np.float64], bases: NDArray[np.float64],
                        along: NDArray[np.float64], ground: float, short: float,
                        touch: NDArray[np.float64], halves: NDArray[np.float64]) -> None:
    """Rear ends ``touch`` ``(2 K, 3)`` of the stances centred on each chord's base.

    The first ``K`` stances are the chords' full ``half`` each side, the
    others ``short`` of it; ``halves`` gets the half-stance of each.
    """
    k = half.size
    for i in range(2 * k):
        h = half[i] if i < k else short * half[i - k]
        halves[i] = h
        touch[i, 0] = bases[i % k, 0] - h * along[0]
        touch[i, 1] = bases[i % k, 1] - h * along[1]
        touch[i, 2] = ground


@njit(**JIT)
def best_duty(halves: NDArray[np.float64], touch: NDArray[np.float64],
              swing: NDArray[np.float64], level: NDArray[np.bool_],
              command: NDArray[np.float64]) -> int:
    """Index of the candidate foothold with the best duty factor, or -1 if none is fit.

    A candidate is fit with a positive half-stance and swing time and
    ``level``; its duty factor is its stance time (twice the half-stance
    over the stance feet's speed there under ``command``) over that plus
    its swing time. Ties go to the first, as ``np.argmax``.
    """
    vx, vy, wz = command[0], command[1], command[2]
    best, best_duty = -1, -math.inf
    for i in range(halves.size):
        if not (halves[i] > 0.0 and swing[i] > 0.0 and level[i]):
            continue
        stance = stance_time(halves[i], touch[i, 0], touch[i, 1], vx, vy, wz)
        duty = stance / (stance + swing[i])
        if math.isnan(duty):
            return -1
        if duty > best_duty:
            best, best_duty = i, duty
    return best if math.isfinite(best_duty) else -1


#: Relative slack on the bounds of :func:`best_flat_foothold`, far above
#: rounding: a bound may only ever skip a swing that cannot win.
_BOUND_SLACK = 1e-9


@njit(**JIT)
def best_flat_foothold(p: NDArray[np.float64], leg: int, start: NDArray[np.float64],
                       halves: NDArray[np.float64], touch: NDArray[np.float64],
                       command: NDArray[np.float64], lift: float, servo_speed: float,
                       min_time: float, samples: int, rise: float) -> tuple[int, float]:
    """:func:`best_duty` of :func:`~.swing.swing_times` from ``start``, on level ground.

    Returns the index and that swing's time (``-1, -1.0`` if none is fit).
    The same index and time, timing few swings in full: candidates are taken longest
    stance first; one whose duty factor cannot beat the best so far even
    with the shortest swing ends the search; the joint changes between five
    of the path's samples (rise, middle, descent) bound a swing's time from
    below and skip it, and a full timing stops once it is too slow to win.
    """
    vx, vy, wz = command[0], command[1], command[2]
    n = halves.size
    stance = np.empty(n)
    for i in range(n):
        stance[i] = (stance_time(halves[i], touch[i, 0], touch[i, 1], vx, vy, wz)
                     if halves[i] > 0.0 else -1.0)
    theta, phi, alpha, ok = solve_foot(start[0], start[1], start[2], p, leg)
    if not ok:  # every path starts outside the workspace
        return -1, -1.0
    marks = (int(math.ceil(rise * samples)), samples // 2,
             int(math.floor((1.0 - rise) * samples)), samples)
    best, best_duty, best_time = -1, -math.inf, -1.0
    for i in np.argsort(-stance, kind="mergesort"):
        s = stance[i]
        if not s > 0.0 or s / (s + min_time) < best_duty:
            break  # sorted: no later candidate can win either
        low, fit, q0, q1, q2 = 0.0, True, theta, phi, alpha
        for m in marks:
            a, b, c, ok = solve_foot(*path_point(start, touch[i], lift, m / samples, rise),
                                     p, leg)
            fit &= ok
            low += max(abs(a - q0), max(abs(b - q1), abs(c - q2)))
            q0, q1, q2 = a, b, c
        if not fit:
            continue
        if s / (s + max(low * (1.0 - _BOUND_SLACK) / servo_speed, min_time)) < best_duty:
            continue
        budget = (math.inf if best < 0 else
                  s * (1.0 - best_duty) / best_duty * servo_speed * (1.0 + _BOUND_SLACK))
        total = path_angle(p, leg, start, touch[i], lift, samples, rise, budget)
        if not 0.0 <= total < math.inf:
            continue
        seconds = max(total / servo_speed, min_time)
        duty = s / (s + seconds)
        if duty > best_duty or (duty == best_duty and i < best):
            best, best_duty, best_time = i, duty, seconds
    return best, best_time


@njit(**JIT)
def flat_foothold(p: NDArray[np.float64], q: NDArray[np.float64], leg: int,
                  neutral: NDArray[np.float64], along: NDArray[np.float64],
                  offsets: NDArray[np.float64], centred_only: bool, max_half: float,
                  span: float, lift: float, step: float, tol: float, foothold_margin: float,
                  short: float, start: NDArray[np.float64], command: NDArray[np.float64],
                  servo_speed: float, min_time: float, samples: int, rise: float,
                  bases: NDArray[np.float64], half: NDArray[np.float64],
                  touch: NDArray[np.float64], halves: NDArray[np.float64]) -> tuple[int, float]:
    """:meth:`Footholds.choose`'s search on level ground, in one call.

    :func:`chord_halves`, the rule, :func:`foothold_candidates` (into
    ``touch``) and :func:`best_flat_foothold`: the index of the foothold in
    ``touch`` and its swing time, or ``-1, -1.0`` if none is fit.
    """
    chord_halves(p, q, leg, neutral, along, offsets, span, lift, step, tol, foothold_margin,
                 bases, half, centred_only)
    if not apply_chord_rule(half, offsets, centred_only, max_half):
        return -1, -1.0
    foothold_candidates(half, bases, along, neutral[2], short, touch, halves)
    return best_flat_foothold(p, leg, start, halves, touch, command, lift, servo_speed,
                              min_time, samples, rise)


class Footholds:
    """Look-ahead, swing timing and foothold choice for one robot on one ground."""

    def __init__(self, robot: Robot, params: ResolvedGaitParams, ground: Ground) -> None:
        self.robot, self.params, self.ground = robot, params, ground
        self._offsets = np.linspace(-1.0, 1.0, params.chord_count)
        # foothold search buffers: chords, then twice as many candidates
        self._bases = np.empty((params.chord_count, 2))
        self._half = np.empty(params.chord_count)
        self._touch = np.empty((2 * params.chord_count, 3))
        self._halves = np.empty(2 * params.chord_count)
        self._swing = np.empty(2 * params.chord_count)
        self._support_points: list[np.ndarray] = []

    def find_support_points(self, neutral: np.ndarray) -> None:
        """Candidate footholds that prop the body up for a stuck leg, per leg.

        Body frame, on a grid around each neutral point at standing height:
        fixed on flat ground, so checked once; on other terrain put on the
        ground and checked per query.
        """
        p = self.params
        span = np.arange(-p.support_reach, p.support_reach + 1e-9, p.support_step)
        gx, gy = np.meshgrid(span, span)
        grid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
        self._support_points = []
        for leg in range(self.robot.n_legs):
            points = neutral[leg] + grid
            fit = liftable(self.robot._params, leg, points, p.lift_height, p.foothold_margin)
            self._support_points.append(points[fit] if self.ground.flat else points)

    def time_to_boundary(self, walk: Walk, command: np.ndarray,
                         leg: int | None = None) -> np.ndarray:
        """Seconds each foot can stay in stance under ``command`` (inf if not moving).

        With ``leg`` given, only that leg's entry is computed (the others are inf).
        """
        out = np.empty(walk.feet.shape[0])
        p = self.params
        stance_times(walk.feet_body(), command, -1 if leg is None else leg, walk.leg_params,
                     self.robot._boundary_params, p.lift_height, p.lookahead_step,
                     p.lookahead_tolerance, p.foothold_margin, out)
        return out

    def swing_time(self, walk: Walk, leg: int, target: np.ndarray, lift: float) -> float:
        """Seconds a swing of ``leg`` to ``target`` (body frame) takes; -1 if out of reach."""
        return swing_time(walk.leg_params, leg, walk.swing_start(leg), target, lift,
                          self.robot.servo_speed, self.params.min_swing_time,
                          self.params.swing_samples, self.params.rise_fraction)

    def neutral(self, walk: Walk, leg: int) -> np.ndarray:
        """Return the neutral point of ``leg`` on the ground, body frame."""
        return self.ground.body(walk.pose, walk.neutral[leg])

    def clear_lift(self, walk: Walk, leg: int, target: np.ndarray,
                   fraction: float = 1.0) -> float:
        """Swing height for ``leg`` to ``target`` (body frame) that clears the ground.

        ``fraction`` of ``lift_height`` above the line from lift-off to where
        the target will be at touchdown, plus the most the ground near that
        line rises above it.
        """
        height = fraction * self.params.lift_height
        if self.ground.flat:
            return height
        start = walk.swing_start(leg)
        duration = self.swing_time(walk, leg, target, height)
        ends = self.ground.world(walk.pose, np.stack([start, target]))
        ends[1] = self.ground.predict(walk.pose, walk.command, target[None],
                                      np.array([max(duration, 0.0)]))[0]
        return height + self.ground.rise_along(ends[0], ends[1])

    def _level(self, walk: Walk, touch: np.ndarray, swing: np.ndarray) -> np.ndarray:
        """Mask of body-frame footholds away from a block's edge once lowering starts."""
        lowering = (1.0 - self.params.rise_fraction) * np.maximum(swing, 0.0)
        return self.ground.level(self.ground.predict(walk.pose, walk.command, touch, lowering))

    def choose(self, walk: Walk, leg: int, command: np.ndarray,
               rule: ChordRule) -> tuple[np.ndarray, float | None]:
        """Body-frame foothold giving the longest next stance under ``command``.

        Chords of the workspace (at ground and at swing height, less the
        foothold margin) parallel to the foot's motion at its neutral point
        are tried across a band around that point. On each, the stance is
        centred on the band's point, as long as the shorter side allows (or
        shorter), so that the feet stay spread around the body on average; the
        foothold is the rear end of the stance with the largest duty factor.
        ``rule`` gives the half-stance to use on each chord from the one it
        allows. Also returns the swing's time to it at ``lift_height`` where
        the search timed it (level ground), else None.
        """
        p = self.params
        neutral = self.neutral(walk, leg)
        # in Python floats, uncompiled: no small-array arithmetic, no dispatch
        vx, vy, wz = command.tolist()
        mx, my = stance_foot_velocity(vx, vy, wz, float(neutral[0]), float(neutral[1]))
        speed = math.hypot(mx, my)
        if speed <= STILL:
            return neutral, None
        along = np.array([mx / speed, my / speed])
        bases, half, touch, halves = self._bases, self._half, self._touch, self._halves
        start = walk.swing_start(leg)
        if self.ground.flat:
            best, seconds = flat_foothold(
                walk.leg_params, self.robot._boundary_params, leg, neutral, along,
                self._offsets, rule.centred_only, rule.max_half, p.chord_span, p.lift_height,
                p.lookahead_step, p.lookahead_tolerance, p.foothold_margin, p.short_stance,
                start, command, self.robot.servo_speed, p.min_swing_time, p.swing_samples,
                p.rise_fraction, bases, half, touch, halves)
            return (touch[best].copy(), seconds) if best >= 0 else (neutral, None)
        chord_halves(walk.leg_params, self.robot._boundary_params, leg, neutral, along,
                     self._offsets, p.chord_span, p.lift_height, p.lookahead_step,
                     p.lookahead_tolerance, p.foothold_margin, bases, half, rule.centred_only)
        if not apply_chord_rule(half, self._offsets, rule.centred_only, rule.max_half):
            return neutral, None
        # each chord's full centred stance, and a shorter one nearer its centre
        foothold_candidates(half, bases, along, neutral[2], p.short_stance, touch, halves)
        touch = self.ground.body(walk.pose, touch)
        swing = self._swing
        swing_times(walk.leg_params, leg, start, touch, p.lift_height, self.robot.servo_speed,
                    p.min_swing_time, p.swing_samples, p.rise_fraction, swing)
        best = best_duty(halves, touch, swing, self._level(walk, touch, swing), command)
        return (touch[best], None) if best >= 0 else (neutral, None)

    def supporting(self, walk: Walk, leg: int, stuck: int) -> np.ndarray | None:
        """Find the foothold for ``leg`` that best lets ``stuck`` lift, or None.

        It is the grid point of the workspace (ground and swing height) that
        maximises the margin of the feet without ``stuck``, if that beats the
        margin now. With the body posed, the points are those fit for the posed legs.
        """
        grid = self._support_points[leg]
        if not self.ground.flat:
            grid = self.ground.body(walk.pose, grid)
        if not self.ground.flat or walk.posed:
            grid = grid[liftable(walk.leg_params, leg, grid, self.params.lift_height,
                                 self.params.foothold_margin)]
        if grid.shape[0] == 0:
            return None
        world = walk.pose[:3] + grid @ pose_rotation(walk.pose).T
        landed = np.empty_like(walk.feet)
        landed_feet(walk.pose, walk.feet, walk.contact, walk.target_body, landed)
        feet = np.repeat(landed[None, :, :2], grid.shape[0], axis=0)
        feet[:, leg] = world[:, :2]
        support = np.repeat(walk.active[None], grid.shape[0], axis=0)
        support[:, stuck] = False
        out = np.empty(grid.shape[0])
        com = walk.com()
        margin_batch(feet, support, np.broadcast_to(com, (grid.shape[0], 2)).copy(), out)
        support[0, leg] = True
        now = margin(landed, support[0], *com)
        best = int(np.argmax(out))
        return grid[best] if out[best] > now else None

    def replan(self, walk: Walk, rule: ChordRule) -> None:
        """Choose new footholds for the swings not yet far along, for a new command."""
        for leg in np.flatnonzero(~walk.contact & walk.active & (walk.phase < 0.5)).tolist():
            target, seconds = self.choose(walk, leg, walk.command, rule)
            lift = self.clear_lift(walk, leg, target)
            if seconds is None:
                seconds = self.swing_time(walk, leg, target, lift)
            if seconds >= 0:
                walk.target_body[leg] = target
                walk.swing_lift[leg] = lift
