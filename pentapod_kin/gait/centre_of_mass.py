"""The robot's centre of mass from its joint angles, by the exported models' mass model.

:func:`~pentapod_kin.models.mass_model` gives every link's mass and centre
of mass: the body's at its origin (with the coxa servos at the hips), each
link's on the line from its joint to the next (a rod, plus the servo at its
far end). So a leg's links' centres of mass lie at fixed fractions of the
way along its hip - femur joint - knee - foot chain, and the robot's centre
of mass follows its legs: a tucked leg or a swinging one moves it off the
body origin by millimetres, as much as the crawl's margin.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from .._core._config import JIT
from .._core._leg import write_leg_points
from ..models.joints import LINK_NAMES
from ..models.mass import mass_model
from ..robot import Robot
from ..servo.catalogue import get_servo

__all__ = ["MassPoints", "com_body_kernel"]

_F = NDArray[np.float64]


class MassPoints:
    """Where the robot's mass sits, as its legs move: the body's and each link's share.

    Parameters
    ----------
    robot : Robot
        Its servo (``robot.servo``) sits at every joint, as in the exported models.

    Attributes
    ----------
    body : ndarray, shape (3,)
        The body's mass moment (mass times centre of mass) in the body frame, kg m.
    links : ndarray, shape (n_legs, 3)
        Mass of each leg's coxa, femur and tibia (with the servos they carry), kg.
    fractions : ndarray, shape (n_legs, 3)
        Where each link's centre of mass lies along it, from its joint (0) to
        the next joint or the foot (1).
    total : float
        The robot's mass, kg.
    """

    def __init__(self, robot: Robot) -> None:
        model = mass_model(robot, get_servo(robot.servo))
        self._params = robot._params
        base = model["base_link"]
        self.body = base.mass * base.com
        lengths = (robot.coxa, robot.femur, robot.tibia)
        n = robot.n_legs
        self.links = np.empty((n, 3))
        self.fractions = np.empty((n, 3))
        for i in range(n):
            for k, (name, length) in enumerate(zip(LINK_NAMES, lengths, strict=True)):
                link = model[f"leg{i}_{name}"]
                self.links[i, k] = link.mass
                self.fractions[i, k] = link.com[0] / length
        self.total = float(base.mass + self.links.sum())

    def com_body(self, angles: ArrayLike) -> np.ndarray:
        """Return the centre of mass in the body frame at joint angles.

        Parameters
        ----------
        angles : array-like, shape (n_legs, 3)
            ``(theta, phi, alpha)`` of every leg, radians.

        Returns
        -------
        ndarray, shape (3,)
            Metres.

        Raises
        ------
        ValueError
            If ``angles`` is not ``(n_legs, 3)`` finite numbers.

        Examples
        --------
        >>> import pentapod_kin as pk
        >>> from pentapod_kin.gait import Planner
        >>> robot = pk.Robot().for_disabled_legs((0,))
        >>> standing = Planner(robot, 0.01, disabled_legs=(0,)).state.angles
        >>> com = MassPoints(robot).com_body(standing)
        >>> round(float(com[0]), 4)  # 11 mm towards the tucked leg 0, straight ahead
        0.011
        """
        try:
            a = np.array(angles, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"angles must be real numbers, got {angles!r:.80}") from exc
        if a.shape != self.links.shape or not np.isfinite(a).all():
            raise ValueError(f"angles must be {self.links.shape[0]} x 3 finite joint angles, "
                             f"got shape {a.shape}")
        out = np.empty(3)
        com_body_kernel(a, self._params, self.body, self.links, self.fractions, self.total, out)
        return out


@njit(**JIT)
def com_body_kernel(angles: _F, p: _F, body: _F, links: _F, fractions: _F, total: float,
                    out: _F) -> None:
    """Write the body-frame centre of mass at ``angles`` (see :class:`MassPoints`) to ``out``."""
    points = np.empty((4, 3))
    out[:] = body
    for leg in range(angles.shape[0]):
        write_leg_points(points, angles[leg, 0], angles[leg, 1], angles[leg, 2], p, leg)
        for k in range(3):
            f = fractions[leg, k]
            for axis in range(3):
                out[axis] += links[leg, k] * ((1.0 - f) * points[k, axis]
                                              + f * points[k + 1, axis])
    out /= total
