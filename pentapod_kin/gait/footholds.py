"""Look-ahead and footholds: how long a stance foot can stay, and where a swing should land.

- Look-ahead: the workspace boundary distance (closed forms unposed, a march posed) along
  each stance foot's motion under the command (at ground height and at swing
  height) gives the stance time it has left.
- Footholds: chords of the workspace parallel to the foot's motion are tried
  across a band around its neutral point; the foothold starts the stance with
  the best duty factor (stance time over stance plus swing time, each swing
  timed at servo speed from where the foot is); the compiled search is
  :mod:`.foothold_search`.
- Support: for a leg that cannot lift, the foothold of another leg that best
  props the body up for it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._boundary import room_along, solve_foot
from .._core._config import JIT, LEAF_JIT
from .._core._exit import MAX_EVENTS
from .._core._frames import rotation_rows, to_body
from .._core._typed_call import TypedCall
from ..frames import pose_rotation, pose_to_body
from ..robot import Robot
from .foothold_search import (
    STILL,
    YOUNG,
    ChordRule,
    best_duty,
    flat_foothold,
    foot_velocity,
    foothold_band,
    replan_flat,
    stance_foot_velocity,
)
from .ground import Ground
from .params import ResolvedGaitParams
from .stability import landed_feet, margin, margin_batch
from .swing import swing_time, swing_times
from .walk import Walk

__all__ = ["MEND_OFFSETS", "Footholds", "liftable"]


def _mend_offsets() -> np.ndarray:
    angles = np.arange(16) * (np.pi / 8)
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    return np.concatenate([radius * ring for radius in np.arange(1, 8) * 0.004])


#: Where :meth:`Footholds.mend_touchdowns` looks for ground off a block's edge,
#: nearest first: sixteen directions at 4 to 28 mm, metres ``(112, 2)``.
MEND_OFFSETS = _mend_offsets()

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


@njit(**LEAF_JIT)
def stance_times(pose: NDArray[np.float64], feet: NDArray[np.float64],
                 command: NDArray[np.float64], only: int, p: NDArray[np.float64],
                 q: NDArray[np.float64], lift: float, step: float, tol: float,
                 foothold_margin: float, out: NDArray[np.float64],
                 events: NDArray[np.float64]) -> None:
    """Seconds each stance foot (world ``feet``, body at ``pose``) can stay under ``command``.

    inf if the foot does not move. The boundary distance along the foot's
    motion (body frame) at ground height and at ``lift`` above, the nearer
    less ``foothold_margin`` (at least 0), over its speed. With
    ``only >= 0`` the other legs do not move (inf). ``q`` is the robot's
    boundary table (``Robot._boundary_params``), ``events`` the exits' scratch
    (:data:`~pentapod_kin._core._exit.MAX_EVENTS` floats).
    """
    vx, vy, wz = command[0], command[1], command[2]
    r = rotation_rows(pose[3], pose[4], pose[5])
    for leg in range(feet.shape[0]):
        x, y, z = to_body(r, pose, feet[leg, 0], feet[leg, 1], feet[leg, 2])
        mx, my = foot_velocity(vx, vy, wz, x, y) if only < 0 or leg == only else (0.0, 0.0)
        speed = np.hypot(mx, my)
        ground = room_along(x, y, z, mx, my, p, q, leg, step, tol, events)
        high = room_along(x, y, z + lift, mx, my, p, q, leg, step, tol, events)
        # np.fmin: a NaN side gives way to the other
        room = high if math.isnan(ground) or ground > high else ground
        room -= foothold_margin
        out[leg] = (room if room >= 0.0 or math.isnan(room) else 0.0) / speed if (
            speed > STILL) else math.inf


def _chord_direction(command: list[float], x: float, y: float) -> tuple[float, float] | None:
    """Return the unit direction of a stance foot's motion at ``(x, y)``, None if still.

    In Python floats, uncompiled: no small-array arithmetic, no dispatch.
    """
    vx, vy, wz = command
    mx, my = stance_foot_velocity(vx, vy, wz, x, y)
    speed = math.hypot(mx, my)
    return None if speed <= STILL else (mx / speed, my / speed)


def _young_swings(walk: Walk) -> list[int]:
    """Return the working legs in a young swing (phase before :data:`.foothold_search.YOUNG`).

    In Python floats: quicker than the masks of the (n,) arrays.
    """
    contact, active, phase = walk.contact.tolist(), walk.active.tolist(), walk.phase.tolist()
    return [leg for leg, down in enumerate(contact)
            if not down and active[leg] and phase[leg] < YOUNG]


class Footholds:
    """Look-ahead, swing timing and foothold choice for one robot on one ground."""

    def __init__(self, robot: Robot, params: ResolvedGaitParams, ground: Ground) -> None:
        self.robot, self.params, self.ground = robot, params, ground
        self._offsets = np.linspace(-1.0, 1.0, params.chord_count)
        # foothold search buffers: chords, then twice as many candidates
        self._bases = np.empty((params.chord_count, 2))
        self._half = np.empty(params.chord_count)
        self._touch = np.empty((2 * params.chord_count, 3))
        self._along = np.empty((robot.n_legs, 2))
        self._halves = np.empty(2 * params.chord_count)
        self._swing = np.empty(2 * params.chord_count)
        # the search's arguments that stay: the band's sizes, the swing timing, the buffers
        self._band = (params.chord_span, params.lift_height, params.lookahead_step,
                      params.lookahead_tolerance, params.foothold_margin, params.short_stance)
        self._timing = (robot.servo_speed, params.min_swing_time, params.swing_samples,
                        params.rise_fraction)
        # each leg's last foothold index, timed first by the next search (speed only)
        self._winners = np.full(robot.n_legs, -1, dtype=np.int64)
        # the kernels of every tick, called without the dispatcher's typing
        self._stance_times, self._replan_kernel = TypedCall(stance_times), TypedCall(replan_flat)
        self._buffers = (self._bases, self._half, self._touch, self._halves)
        # the search's scratch: the exits' two, each candidate's stance and their order
        self._scratch = (np.empty(MAX_EVENTS), np.empty(MAX_EVENTS),
                         np.empty(2 * params.chord_count),
                         np.empty(2 * params.chord_count, dtype=np.int64))
        self._point = np.empty(3)
        self._ball_feet = (params.foot_radius or 0.0) > 0.0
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
        self._stance_times.call(walk.pose, walk.feet, command, -1 if leg is None else leg,
                                walk.leg_params, self.robot._boundary_params, p.lift_height,
                                p.lookahead_step, p.lookahead_tolerance, p.foothold_margin, out,
                                self._scratch[0])
        return out

    def swing_time(self, walk: Walk, leg: int, target: np.ndarray, lift: float) -> float:
        """Seconds a swing of ``leg`` to ``target`` (body frame) takes; -1 if out of reach."""
        return swing_time(walk.leg_params, leg, walk.swing_start(leg), target, lift,
                          *self._timing)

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
        """Mask of body-frame footholds away from a block's edge once lowering starts.

        The body is taken on at the command, or for ball feet at its planned
        velocity: a body the limits hold back carries the target less far,
        and a ball's foothold must be right to a few millimetres
        (:func:`~.ground._edge_rings`). Point feet keep the command, with
        which their walk over blocks is the faster (``docs/physics.md``).
        """
        lowering = (1.0 - self.params.rise_fraction) * np.maximum(swing, 0.0)
        motion = walk.velocity if self._ball_feet else walk.command
        return self.ground.level(self.ground.predict(walk.pose, motion, touch, lowering))

    def mend_touchdowns(self, walk: Walk) -> None:
        """Move a touchdown point, fixed as its lowering starts, off a block's edge.

        A swing's target rides with the body until the foot is lowered; then
        it is fixed in the world (:func:`~.swing.hold_in_world`), wherever the
        body carried it, which may differ from where its foothold was checked.
        If that point fails the edge test (:meth:`Ground.level`), it moves to
        the nearest point of :data:`MEND_OFFSETS` around it that passes and
        is reachable ``foothold_margin`` inside the workspace; if none does,
        it stays (the contacts find the ground). Only for ball feet, whose
        landing point matters to a few millimetres; point feet keep theirs.
        """
        if not self._ball_feet:
            return
        lowered = ~walk.contact & walk.active & (walk.phase >= 1.0 - self.params.rise_fraction)
        fixed_now = np.flatnonzero(lowered & ~walk.lowered)
        walk.lowered = lowered
        for leg in fixed_now:
            target = walk.target_world[leg]
            if self.ground.level(target[None])[0]:
                continue
            around = np.empty((MEND_OFFSETS.shape[0], 3))
            around[:, :2] = target[:2] + MEND_OFFSETS
            around[:, 2] = self.ground.height(around[:, 0], around[:, 1])
            candidates = np.flatnonzero(self.ground.level(around))
            if candidates.size == 0:
                continue
            body = pose_to_body(walk.pose, around[candidates])
            fit = np.flatnonzero(liftable(walk.leg_params, leg, body, 0.0,
                                          self.params.foothold_margin))
            if fit.size:
                walk.target_world[leg] = around[candidates[fit[0]]]
                walk.target_body[leg] = body[fit[0]]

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
        direction = _chord_direction(command.tolist(), float(neutral[0]), float(neutral[1]))
        if direction is None:
            return neutral, None
        along = np.array(direction)
        touch, buffers = self._touch, self._buffers
        band = (walk.leg_params, self.robot._boundary_params, leg, neutral, along,
                self._offsets, *rule, *self._band)
        start = walk.swing_start(leg)
        if self.ground.flat:
            best, seconds = flat_foothold(*band, start, command, *self._timing, *buffers,
                                          self._winners, *self._scratch)
            return (touch[best].copy(), seconds) if best >= 0 else (neutral, None)
        if not foothold_band(*band, *buffers, *self._scratch[:2]):
            return neutral, None
        touch = self.ground.body(walk.pose, touch)
        swing = self._swing
        swing_times(walk.leg_params, leg, start, touch, p.lift_height, *self._timing, swing)
        best = best_duty(self._halves, touch, swing, self._level(walk, touch, swing), command)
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
        young = _young_swings(walk)
        if not young:
            return
        if self.ground.flat:
            self._replan_flat(walk, rule, young)
            return
        for leg in young:
            target, seconds = self.choose(walk, leg, walk.command, rule)
            lift = self.clear_lift(walk, leg, target)
            if seconds is None:
                seconds = self.swing_time(walk, leg, target, lift)
            if seconds >= 0:
                walk.target_body[leg] = target
                walk.swing_lift[leg] = lift

    def _replan_flat(self, walk: Walk, rule: ChordRule, young: list[int]) -> None:
        """:meth:`replan` of the ``young`` swings on level ground: :func:`replan_flat`.

        Each chord direction is taken here in Python, as :meth:`choose` takes
        it, so that both give the same foothold to the last bit
        (``math.hypot`` and the compiled ``hypot`` round differently).
        """
        command = walk.command.tolist()
        along = self._along
        for leg in young:
            direction = _chord_direction(command, *walk.neutral[leg, :2].tolist())
            along[leg] = (math.nan, math.nan) if direction is None else direction
        self._replan_kernel.call(
            walk.leg_params, self.robot._boundary_params, walk.contact, walk.active, walk.phase,
            walk.neutral, -float(walk.pose[2]), along, self._offsets, *rule, *self._band,
            walk.swing_body, walk.command, *self._timing, *self._buffers, self._winners,
            *self._scratch, self._point, walk.target_body, walk.swing_lift)
