"""Look-ahead and footholds: how long a stance foot can stay, and where a swing should land.

- Look-ahead: :func:`~pentapod_kin.workspace.boundary_distance`'s kernel along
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
from collections.abc import Callable

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._boundary import (
    boundary_distance_kernel,
    boundary_distance_one_leg_kernel,
    solve_foot,
)
from .._core._config import JIT
from ..frames import pose_rotation
from ..robot import Robot
from .ground import Ground
from .params import ResolvedGaitParams
from .stability import landed_feet, margin, margin_batch
from .swing import swing_time, swing_times
from .walk import Walk

__all__ = ["Footholds", "liftable"]

#: Foot speeds below this (m/s) count as standing still for the look-ahead.
STILL = 1e-9

#: A chord rule: (the half-stance each chord allows, the chords' offsets across
#: the band) -> the half-stance to use (the crawl keeps only the centred chord).
ChordRule = Callable[[np.ndarray, np.ndarray], np.ndarray]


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


def foot_motion(command: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Velocity (body frame) of stance feet at ``xy`` (..., 2) under ``command``."""
    vx, vy, wz = command
    return np.stack([-vx + wz * xy[..., 1], -vy - wz * xy[..., 0]], axis=-1)


class Footholds:
    """Look-ahead, swing timing and foothold choice for one robot on one ground."""

    def __init__(self, robot: Robot, params: ResolvedGaitParams, ground: Ground) -> None:
        self.robot, self.params, self.ground = robot, params, ground
        n = robot.n_legs
        self._offsets = np.linspace(-1.0, 1.0, params.chord_count)
        # look-ahead buffers: [ground, swing height] x legs
        self._probe = np.empty((2, n, 3))
        self._directions = np.empty((2, n, 2))
        self._room = np.empty((2, n))
        self._chords = np.empty((4 * params.chord_count, 3))
        self._chord_dirs = np.empty((4 * params.chord_count, 2))
        self._chord_room = np.empty(4 * params.chord_count)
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

        With ``leg`` given, only that leg's entry is computed (the others are NaN).
        """
        fb = walk.feet_body()
        motion = foot_motion(command, fb[:, :2])
        if leg is not None:
            keep = motion[leg].copy()
            motion[:] = 0.0
            motion[leg] = keep
        speed = np.hypot(motion[:, 0], motion[:, 1])
        self._probe[0] = fb
        self._probe[1] = fb
        self._probe[1, :, 2] += self.params.lift_height
        self._directions[0] = motion
        self._directions[1] = motion
        boundary_distance_kernel(self._probe, self._directions, walk.leg_params,
                                 self.params.lookahead_step, self.params.lookahead_tolerance,
                                 self._room)
        room = np.fmin(self._room[0], self._room[1]) - self.params.foothold_margin
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(speed > STILL, np.maximum(room, 0.0) / speed, np.inf)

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
        if self.ground.flat:
            return np.ones(touch.shape[0], dtype=np.bool_)
        lowering = (1.0 - self.params.rise_fraction) * np.maximum(swing, 0.0)
        return self.ground.level(self.ground.predict(walk.pose, walk.command, touch, lowering))

    def choose(self, walk: Walk, leg: int, command: np.ndarray,
               rule: ChordRule) -> np.ndarray:
        """Body-frame foothold giving the longest next stance under ``command``.

        Chords of the workspace (at ground and at swing height, less the
        foothold margin) parallel to the foot's motion at its neutral point
        are tried across a band around that point. On each, the stance is
        centred on the band's point, as long as the shorter side allows (or
        shorter), so that the feet stay spread around the body on average; the
        foothold is the rear end of the stance with the largest duty factor.
        ``rule`` gives the half-stance to use on each chord from the one it
        allows.
        """
        p = self.params
        neutral = self.neutral(walk, leg)
        ground = neutral[2]
        motion = foot_motion(command, neutral[:2])
        speed = math.hypot(motion[0], motion[1])
        if speed <= STILL:
            return neutral
        along = motion / speed
        across = np.array([-along[1], along[0]])
        k = self._offsets.size
        bases = neutral[:2] + (p.chord_span * self._offsets)[:, None] * across
        chords, dirs = self._chords, self._chord_dirs
        for block, (height, sign) in enumerate(
            ((0.0, 1.0), (0.0, -1.0), (p.lift_height, 1.0), (p.lift_height, -1.0))
        ):
            rows = slice(block * k, (block + 1) * k)
            chords[rows, :2] = bases
            chords[rows, 2] = ground + height
            dirs[rows] = sign * along
        boundary_distance_one_leg_kernel(chords, dirs, walk.leg_params, leg,
                                         p.lookahead_step, p.lookahead_tolerance,
                                         self._chord_room)
        room = self._chord_room.reshape(4, k)
        half = np.minimum(np.minimum(room[0], room[2]), np.minimum(room[1], room[3]))
        half -= p.foothold_margin
        half = rule(half, self._offsets)
        if not (half > 0).any():
            return neutral
        # each chord's full centred stance, and a shorter one nearer its centre
        half = np.concatenate([half, p.short_stance * half])
        bases = np.concatenate([bases, bases])
        touch = np.empty((half.size, 3))
        touch[:, :2] = bases - half[:, None] * along
        touch[:, 2] = ground
        touch = self.ground.body(walk.pose, touch)
        stance = 2.0 * half / np.maximum(np.hypot(*foot_motion(command, touch[:, :2]).T), STILL)
        swing = np.empty(half.size)
        swing_times(walk.leg_params, leg, walk.swing_start(leg), touch, p.lift_height,
                    self.robot.servo_speed, p.min_swing_time, p.swing_samples,
                    p.rise_fraction, swing)
        fit = (half > 0) & (swing > 0) & self._level(walk, touch, swing)
        duty = np.where(fit, stance / (stance + swing), -np.inf)
        best = int(np.argmax(duty))
        return touch[best] if np.isfinite(duty[best]) else neutral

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
            target = self.choose(walk, leg, walk.command, rule)
            lift = self.clear_lift(walk, leg, target)
            if self.swing_time(walk, leg, target, lift) >= 0:
                walk.target_body[leg] = target
                walk.swing_lift[leg] = lift
