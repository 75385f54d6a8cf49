"""The exported models' joints: names, axes, zero pose and the map to the library's angles.

A URDF joint is zero at a reference pose; the library's angles are not. The
exported models put every leg's zero at the leg stretched straight out
horizontally along its mount direction: ``theta = pi/2`` (coxa straight
out), ``phi = pi`` (femur in line with the coxa), ``alpha = pi`` (tibia in
line with the femur). Each joint axis is chosen so that its position grows
with the library's angle::

    q_coxa  = theta - pi/2     axis -z of the coxa frame (theta grows clockwise from above)
    q_femur = phi   - pi       axis +y of the femur frame (phi grows as the femur drops)
    q_tibia = alpha - pi       axis -y of the tibia frame (alpha grows as the knee opens)

Joint vectors are leg-major, ``(..., 3 * n_legs)``: leg 0's coxa, femur and
tibia joints, then leg 1's, and so on; the order of the joints in the URDF and
the MJCF, and of Pinocchio's ``q`` for a fixed base.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._arrays import as_leg_batch, check_robot
from ..robot import Robot

__all__ = [
    "JOINT_AXES",
    "LINK_NAMES",
    "REFERENCE_ANGLES",
    "from_joint_positions",
    "joint_limits",
    "joint_names",
    "to_joint_positions",
]

#: The library's ``(theta, phi, alpha)`` at which every exported joint is zero.
REFERENCE_ANGLES = (math.pi / 2.0, math.pi, math.pi)

#: The moving links of a leg, from the body out; link ``leg{i}_{name}`` turns on
#: joint ``leg{i}_{name}_joint``.
LINK_NAMES = ("coxa", "femur", "tibia")

#: Axis of the coxa, femur and tibia joints, each in its own child link's frame
#: (x along the link, z up at the zero pose).
JOINT_AXES = ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0))

_REFERENCE = np.array(REFERENCE_ANGLES)


def joint_names(robot: Robot) -> list[str]:
    """Return the names of the revolute joints, leg-major (``leg0_coxa_joint`` first).

    Parameters
    ----------
    robot : Robot

    Returns
    -------
    list of str
        ``3 * robot.n_legs`` names, in the order of a joint vector.
    """
    check_robot(robot)
    return [f"leg{i}_{link}_joint" for i in range(robot.n_legs) for link in LINK_NAMES]


def to_joint_positions(robot: Robot, angles: Any) -> np.ndarray:
    """Return the joint vector of the exported models for the library's joint angles.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians.

    Returns
    -------
    q : ndarray, shape (..., 3 * n_legs)
        Joint positions, radians, leg-major (see :func:`joint_names`); float32
        for float32 angles, else float64.

    Raises
    ------
    TypeError, ValueError
        If ``robot`` is not a Robot or ``angles`` is malformed (as
        :func:`pentapod_kin.forward`).

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.models import to_joint_positions
    >>> robot = pk.Robot()
    >>> to_joint_positions(robot, [[1.5707963267948966, 3.141592653589793, 1.0]] * 5)[:3]
    array([ 0.        ,  0.        , -2.14159265])
    """
    check_robot(robot)
    a = as_leg_batch(angles, robot.n_legs, "angles")
    q = (a - _REFERENCE).astype(a.dtype, copy=False)
    return q.reshape(*a.shape[:-2], 3 * robot.n_legs)


def from_joint_positions(robot: Robot, q: Any) -> np.ndarray:
    """Return the library's joint angles for a joint vector of the exported models.

    The inverse of :func:`to_joint_positions` (within one rounding of each
    angle: 1e-15 rad for angles of magnitude below 8).

    Parameters
    ----------
    robot : Robot
    q : array-like, shape (..., 3 * n_legs)
        Joint positions, radians, leg-major.

    Returns
    -------
    angles : ndarray, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians; float32 for float32 ``q``,
        else float64.

    Raises
    ------
    TypeError, ValueError
        If ``robot`` is not a Robot, or ``q`` is not a real array whose last
        axis has ``3 * n_legs`` entries (the message names what was received).
    """
    check_robot(robot)
    width = 3 * robot.n_legs
    if q is None or isinstance(q, (str, bytes)):
        raise TypeError(f"q must be a real array of shape (..., {width}), got "
                        f"{type(q).__name__} {q!r:.60}")
    try:
        v = np.asarray(q)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"q must be a rectangular numeric array of shape (..., {width}), "
                         f"got {type(q).__name__} {q!r:.60}") from exc
    if v.ndim == 0 or v.shape[-1] != width:
        raise ValueError(f"q must have shape (..., {width}) for a robot with {robot.n_legs} "
                         f"legs, got shape {v.shape}")
    legs = as_leg_batch(v.reshape(*v.shape[:-1], robot.n_legs, 3), robot.n_legs, "q")
    return (legs + _REFERENCE).astype(legs.dtype, copy=False)


def joint_limits(robot: Robot) -> np.ndarray:
    """Return the robot's joint limits as limits of the exported joints.

    Parameters
    ----------
    robot : Robot

    Returns
    -------
    limits : ndarray, shape (3 * n_legs, 2)
        ``[lower, upper]`` of each joint, radians, leg-major: ``robot.joint_limits``
        less :data:`REFERENCE_ANGLES`.
    """
    check_robot(robot)
    return (robot.joint_limits - _REFERENCE[:, None]).reshape(-1, 2)
