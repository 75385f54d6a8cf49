"""The ground under the robot, as the planner sees it: heights, footholds put on it, its plane.

A :class:`Ground` wraps a terrain (any vectorised ``height(x, y)``; see
:mod:`pentapod_kin.terrain`). On flat ground at ``z = 0`` it takes short
paths (no terrain calls), which keep the flat walk exactly as it was planned
before terrain existed.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..frames import pose_rotation, pose_to_body
from ..terrain import Terrain, _Incline, flat, is_flat
from .params import ResolvedGaitParams
from .stability import landed_feet
from .walk import Walk

__all__ = ["Ground"]


def _as_terrain(terrain: Any) -> Terrain:
    """``terrain`` if it is a callable ground height, flat ground for None, else TypeError."""
    if terrain is None:
        return flat()
    if not callable(terrain):
        raise TypeError(f"terrain must be a callable height(x, y), got {terrain!r:.80}")
    return terrain


def _directions(n: int) -> np.ndarray:
    """``n`` unit vectors ``(n, 2)`` evenly round the circle, the first along x."""
    angles = np.arange(n) * (2 * np.pi / n)
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def _edge_rings(ring: float, radius: float,
                incline: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Offsets ``(K, 2)`` a foothold's ground is sampled at: none higher, and none lower.

    A point foot needs no higher ground within ``ring`` (eight directions):
    it would land against a block's side. A ball foot of ``radius`` rests on
    the highest ground within its radius, so it needs none higher within
    ``radius + ring`` (two circles of sixteen), and its centre must come down
    over the top it was meant for: no lower ground within ``ring`` (sixteen
    directions) either, or, landing that far off, it comes down on the top's
    edge and slides off. On an incline (no edges, and the plane itself rises
    over a ball's reach by more than the tolerance) the point foot's test
    serves both.
    """
    if radius <= 0.0 or incline:
        return ring * _directions(8), None
    sixteen = _directions(16)
    outer = radius + ring
    return np.concatenate([0.5 * outer * sixteen, outer * sixteen]), ring * sixteen


#: A body within this of its standing pose (m, rad) needs no settling.
SETTLED = 1e-9


class Ground:
    """Terrain queries of the planner, checked.

    Parameters
    ----------
    terrain : callable or None
        Ground height ``height(x, y) -> z`` (world frame, vectorised); flat
        ground at ``z = 0`` for None.
    params : GaitParams
        Resolved for the robot (no field None).

    Raises
    ------
    TypeError
        If ``terrain`` is not callable.
    """

    def __init__(self, terrain: Any, params: ResolvedGaitParams) -> None:
        self.terrain = _as_terrain(terrain)
        self.flat = is_flat(self.terrain)
        self._params = params
        self._higher, self._lower = _edge_rings(params.edge_ring, params.foot_radius or 0.0,
                                                isinstance(self.terrain, _Incline))
        #: Unit normal of the ground the feet stand on (world): an incline's
        #: plane, else vertical (flat ground, and the level tops of a
        #: heightfield's cells); what ball feet roll on (:mod:`.rolling`).
        self.normal = np.array([0.0, 0.0, 1.0])
        if isinstance(self.terrain, _Incline):
            g = self.terrain
            up = np.array([-g.grade * math.cos(g.direction), -g.grade * math.sin(g.direction), 1.0])
            self.normal = up / np.linalg.norm(up)

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height at world ``(x, y)``, checked finite and of the right shape."""
        z = np.asarray(self.terrain(x, y), dtype=np.float64)
        if z.shape != np.shape(x) or not np.isfinite(z).all():
            raise ValueError(f"terrain must give finite heights of shape {np.shape(x)}, got "
                             f"{z.dtype} of shape {z.shape}")
        return z

    def world(self, pose: np.ndarray, points_body: np.ndarray) -> np.ndarray:
        """World points on the ground straight below (or above) body-frame points."""
        world = pose[:3] + points_body @ pose_rotation(pose).T
        world[..., 2] = 0.0 if self.flat else self.height(world[..., 0], world[..., 1])
        return world

    def body(self, pose: np.ndarray, points_body: np.ndarray) -> np.ndarray:
        """Body-frame points moved along the world vertical onto the ground."""
        if self.flat:
            # the body is level on flat ground: the ground is at -z in its frame
            out = np.array(points_body, dtype=np.float64)
            out[..., 2] = -pose[2]
            return out
        return pose_to_body(pose, self.world(pose, points_body))

    def predict(self, pose: np.ndarray, command: np.ndarray, points_body: np.ndarray,
                duration: np.ndarray) -> np.ndarray:
        """World ground points ``(K, 3)`` under body points carried ``duration`` (K,) on.

        The body is taken to move at ``command`` (a straight line and a turn
        about its centre).
        """
        vx, vy, wz = command
        yaw = pose[5]
        c, s = math.cos(yaw), math.sin(yaw)
        turn = yaw + wz * duration
        ct, st = np.cos(turn), np.sin(turn)
        out = np.empty((points_body.shape[0], 3))
        out[:, 0] = pose[0] + (c * vx - s * vy) * duration
        out[:, 0] += ct * points_body[:, 0] - st * points_body[:, 1]
        out[:, 1] = pose[1] + (s * vx + c * vy) * duration
        out[:, 1] += st * points_body[:, 0] + ct * points_body[:, 1]
        out[:, 2] = self.height(out[:, 0], out[:, 1])
        return out

    def rise_along(self, start: np.ndarray, end: np.ndarray) -> float:
        """Most the ground rises above the line from ``start`` to ``end`` (world, 3).

        Sampled over a band ``swing_band`` either side of the straight path
        (and as far beyond its ends); 0 if it never rises above it.
        """
        band, samples = self._params.swing_band, self._params.band_samples
        path = end[:2] - start[:2]
        length = math.hypot(*path)
        along = path / length if length > 0 else np.array([1.0, 0.0])
        across = np.array([-along[1], along[0]])
        u = np.linspace(-band, length + band, samples)
        v = np.array([-band, 0.0, band])
        xy = start[:2] + u[:, None, None] * along + v[None, :, None] * across
        line = start[2] + (end[2] - start[2]) * np.clip(u / max(length, 1e-9), 0.0, 1.0)
        above = self.height(xy[..., 0], xy[..., 1]) - line[:, None]
        return max(0.0, float(above.max()))

    def level(self, world: np.ndarray) -> np.ndarray:
        """Mask of world footholds ``(K, 3)`` away from a block's edge (see :func:`_edge_rings`)."""
        tolerance = self._params.edge_tolerance
        ring = world[:, None, :2] + self._higher
        good = self.height(ring[..., 0], ring[..., 1]).max(axis=1) <= world[:, 2] + tolerance
        if self._lower is not None:
            ring = world[:, None, :2] + self._lower
            good &= self.height(ring[..., 0], ring[..., 1]).min(axis=1) >= world[:, 2] - tolerance
        return good

    def stance_pose(self, walk: Walk, stand_height: float, attitude: str) -> np.ndarray:
        """Body ``z, roll, pitch`` standing over the working feet once the swings land."""
        landed = np.empty_like(walk.feet)
        landed_feet(walk.pose, walk.feet, walk.contact, walk.target_body, landed)
        return self.plane_pose(landed[walk.active], walk.pose, stand_height, attitude)

    def settle(self, walk: Walk, stand_height: float, attitude: str, step: np.ndarray) -> bool:
        """Ask this tick's change of the body's height and attitude (``walk.settle``).

        Towards :meth:`stance_pose`, by at most ``step`` ``(3,)`` in ``z, roll,
        pitch``. Returns False once the body stands within :data:`SETTLED` of
        that pose on level ground (it need not settle further), else True.
        """
        error = self.stance_pose(walk, stand_height, attitude) - walk.pose[2:5]
        walk.settle[:] = np.clip(error, -step, step)
        return not (self.flat and np.abs(error).max() <= SETTLED)

    def plane_pose(self, landed: np.ndarray, pose: np.ndarray, stand_height: float,
                   attitude: str) -> np.ndarray:
        """Body ``z, roll, pitch`` standing over feet ``landed`` (world, (K, 3)).

        The plane fitted (least squares) to the feet gives the ground under
        the body: the body stands ``stand_height`` above it, level or (with
        ``attitude="ground"``) tilted with it.
        """
        design = np.column_stack([np.ones(landed.shape[0]), landed[:, :2] - pose[:2]])
        (height, gx, gy), *_ = np.linalg.lstsq(design, landed[:, 2], rcond=None)
        z = height + stand_height
        if attitude == "level":
            return np.array([z, 0.0, 0.0])
        # body z axis along the plane's normal, expressed at the body's yaw
        c, s = math.cos(pose[5]), math.sin(pose[5])
        nx, ny, nz = np.array([-gx * c - gy * s, gx * s - gy * c, 1.0]) / math.hypot(gx, gy, 1.0)
        return np.array([z, math.asin(-ny), math.atan2(nx, nz)])
