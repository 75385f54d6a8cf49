"""Slow baselines of the kinematics kernels, for benchmarks.

Two versions of :func:`~pentapod_kin.inverse`, :func:`~pentapod_kin.forward`
and :func:`~pentapod_kin.in_workspace`, computing the same equations (the
report's equations 1-12, repaired as in the design notes) with the same joint-limit
check, clamp rule and NaN marks:

- :class:`NumpyKinematics`: NumPy-vectorised over the whole batch, the way one
  would write it without Numba;
- :class:`PythonKinematics`: a plain-Python loop over legs with Python floats
  and the ``math`` module, the report's own simulation style.

The benchmarks in ``bench/`` and ``pentapod-kin bench`` time the kernels beside
these, in the same run. They are not references for tests (``tests/`` keeps its
own, written independently).

Shape rule: as :mod:`pentapod_kin.kinematics`, feet and angles are
``(..., n_legs, 3)`` and masks ``(..., n_legs)``; inputs are not checked.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .robot import Robot

__all__ = ["NumpyKinematics", "PythonKinematics"]

#: The clamp rule of the kernels: an acos argument within this of +-1 is +-1.
_ACOS_CLAMP = 1e-12


class NumpyKinematics:
    """NumPy-vectorised inverse, forward and workspace check of one robot.

    Parameters
    ----------
    robot : Robot
    """

    def __init__(self, robot: Robot) -> None:
        self.hips = np.array(robot.hip_positions)
        self.cos_mount = np.cos(robot.mount_angles)
        self.sin_mount = np.sin(robot.mount_angles)
        self.coxa, self.femur, self.tibia = robot.coxa, robot.femur, robot.tibia
        self.low = np.array(robot.joint_limits[..., 0])
        self.high = np.array(robot.joint_limits[..., 1])

    def _solve(self, feet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        feet = np.asarray(feet, dtype=np.float64)
        a, b, c = self.coxa, self.femur, self.tibia
        dx = feet[..., 0] - self.hips[:, 0]
        dy = feet[..., 1] - self.hips[:, 1]
        x = self.cos_mount * dx + self.sin_mount * dy
        y = self.cos_mount * dy - self.sin_mount * dx
        ex = np.hypot(x, y) - a
        ey = self.hips[:, 2] - feet[..., 2]
        d2 = ex * ex + ey * ey
        with np.errstate(invalid="ignore", divide="ignore"):
            cos_alpha = (b * b + c * c - d2) / (2 * b * c)
            cos_c = (b * b + d2 - c * c) / (2 * b * np.sqrt(d2))
        reach = (np.abs(cos_alpha) <= 1 + _ACOS_CLAMP) & (np.abs(cos_c) <= 1 + _ACOS_CLAMP)
        angles = np.empty(feet.shape)
        angles[..., 0] = np.arctan2(x, y)
        angles[..., 1] = (
            1.5 * np.pi - np.arccos(np.clip(cos_c, -1, 1)) - np.arctan2(ex, ey)
        )
        angles[..., 2] = np.arccos(np.clip(cos_alpha, -1, 1))
        ok = reach & np.all((angles >= self.low) & (angles <= self.high), axis=-1)
        angles[~ok] = np.nan
        return angles, ok

    def inverse(self, feet: Any) -> tuple[np.ndarray, np.ndarray]:
        """Angles ``(..., n_legs, 3)`` and mask ``(..., n_legs)``, as ``pk.inverse``."""
        return self._solve(feet)

    def in_workspace(self, feet: Any) -> np.ndarray:
        """Mask ``(..., n_legs)``, as ``pk.in_workspace``."""
        return self._solve(feet)[1]

    def forward(self, angles: Any) -> np.ndarray:
        """Feet ``(..., n_legs, 3)`` in the body frame, as ``pk.forward``."""
        angles = np.asarray(angles, dtype=np.float64)
        theta, phi, alpha = angles[..., 0], angles[..., 1], angles[..., 2]
        radial = self.coxa - self.femur * np.cos(phi) + self.tibia * np.cos(alpha - phi)
        lx, ly = radial * np.sin(theta), radial * np.cos(theta)
        feet = np.empty(angles.shape)
        feet[..., 0] = self.hips[:, 0] + self.cos_mount * lx - self.sin_mount * ly
        feet[..., 1] = self.hips[:, 1] + self.sin_mount * lx + self.cos_mount * ly
        feet[..., 2] = self.hips[:, 2] + self.femur * np.sin(phi) + self.tibia * np.sin(alpha - phi)
        return feet


class PythonKinematics:
    """Plain-Python per-leg inverse, forward and workspace check of one robot.

    Each call converts its input with ``tolist()`` and loops over poses and
    legs with Python floats and :mod:`math`, returning NumPy arrays of the same
    shapes and dtypes as the kernels.

    Parameters
    ----------
    robot : Robot
    """

    def __init__(self, robot: Robot) -> None:
        self.n_legs = robot.n_legs
        # per leg: hip x, y, z, cos and sin of the mount angle, (low, high) of each joint
        self.legs: list[tuple[float, float, float, float, float, list[tuple[float, float]]]] = []
        for leg in range(robot.n_legs):
            hx, hy, hz = (float(v) for v in robot.hip_positions[leg])
            gamma = float(robot.mount_angles[leg])
            limits = [(float(lo), float(hi)) for lo, hi in robot.joint_limits[leg]]
            self.legs.append((hx, hy, hz, math.cos(gamma), math.sin(gamma), limits))
        self.coxa, self.femur, self.tibia = robot.coxa, robot.femur, robot.tibia

    def solve_pose(self, pose: list) -> list:
        """Per leg ``(theta, phi, alpha)``, or ``None`` if unreachable or outside limits.

        Parameters
        ----------
        pose : list of ``n_legs`` ``[x, y, z]`` lists
            Foot positions in the body frame, metres.

        Returns
        -------
        list
            One tuple or ``None`` per leg.
        """
        a, b, c = self.coxa, self.femur, self.tibia
        result: list[tuple[float, float, float] | None] = []
        for (hx, hy, hz, cg, sg, limits), (px, py, pz) in zip(self.legs, pose, strict=True):
            dx, dy = px - hx, py - hy
            x, y = cg * dx + sg * dy, cg * dy - sg * dx
            theta = math.atan2(x, y)
            ex = math.sqrt(x * x + y * y) - a
            ey = hz - pz
            d2 = ex * ex + ey * ey
            if not d2 > 0.0:  # also False for NaN
                result.append(None)
                continue
            cos_alpha = (b * b + c * c - d2) / (2 * b * c)
            cos_c = (b * b + d2 - c * c) / (2 * b * math.sqrt(d2))
            if not (abs(cos_alpha) <= 1 + _ACOS_CLAMP and abs(cos_c) <= 1 + _ACOS_CLAMP):
                result.append(None)
                continue
            alpha = math.acos(min(1.0, max(-1.0, cos_alpha)))
            phi = 1.5 * math.pi - math.acos(min(1.0, max(-1.0, cos_c))) - math.atan2(ex, ey)
            (t_lo, t_hi), (p_lo, p_hi), (a_lo, a_hi) = limits
            ok = t_lo <= theta <= t_hi and p_lo <= phi <= p_hi and a_lo <= alpha <= a_hi
            result.append((theta, phi, alpha) if ok else None)
        return result

    def inverse(self, feet: Any) -> tuple[np.ndarray, np.ndarray]:
        """Angles ``(..., n_legs, 3)`` and mask ``(..., n_legs)``, as ``pk.inverse``."""
        feet = np.asarray(feet, dtype=np.float64)
        nan3 = (math.nan, math.nan, math.nan)
        solved = [self.solve_pose(pose) for pose in feet.reshape(-1, self.n_legs, 3).tolist()]
        angles = np.array([[nan3 if q is None else q for q in pose] for pose in solved])
        ok = np.array([[q is not None for q in pose] for pose in solved], dtype=bool)
        return angles.reshape(feet.shape), ok.reshape(feet.shape[:-1])

    def in_workspace(self, feet: Any) -> np.ndarray:
        """Mask ``(..., n_legs)``, as ``pk.in_workspace``."""
        feet = np.asarray(feet, dtype=np.float64)
        poses = feet.reshape(-1, self.n_legs, 3).tolist()
        ok = [[q is not None for q in self.solve_pose(pose)] for pose in poses]
        return np.array(ok, dtype=bool).reshape(feet.shape[:-1])

    def forward(self, angles: Any) -> np.ndarray:
        """Feet ``(..., n_legs, 3)`` in the body frame, as ``pk.forward``."""
        angles = np.asarray(angles, dtype=np.float64)
        a, b, c = self.coxa, self.femur, self.tibia
        feet = []
        for pose in angles.reshape(-1, self.n_legs, 3).tolist():
            for (hx, hy, hz, cg, sg, _), (theta, phi, alpha) in zip(self.legs, pose, strict=True):
                radial = a - b * math.cos(phi) + c * math.cos(alpha - phi)
                lx, ly = radial * math.sin(theta), radial * math.cos(theta)
                feet.append((hx + cg * lx - sg * ly, hy + sg * lx + cg * ly,
                             hz + b * math.sin(phi) + c * math.sin(alpha - phi)))
        return np.array(feet).reshape(angles.shape)
