"""Leg Jacobian and quasi-static support: foot forces and the joint torques that hold them.

The robot's whole weight acts at the body centre (the origin of the body
frame) on flat ground with the body level; the legs' own masses and the
body's accelerations are neglected.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._arrays import as_leg_batch, check_out, check_robot, flat_views
from .._core._jacobian import jacobian_kernel
from ..kinematics import forward
from ..robot import Robot
from .units import GRAVITY

__all__ = ["joint_torques", "leg_jacobian", "stance_torques", "support_forces"]

#: Relative size of the Gram determinant below which the stance feet are
#: collinear (or fewer than three) and cannot carry the weight statically.
_SINGULAR = 1e-10


def leg_jacobian(robot: Robot, angles: ArrayLike,
                 out: np.ndarray | None = None) -> np.ndarray:
    """Analytic Jacobian of each foot's body-frame position by its joint angles.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians.
    out : ndarray, shape (..., n_legs, 3, 3), optional
        C-contiguous array of the result dtype to write into.

    Returns
    -------
    jac : ndarray, shape (..., n_legs, 3, 3)
        ``jac[..., i, row, joint] = d foot_i[row] / d angles_i[joint]``, metres
        per radian; a leg's foot depends only on its own joints. NaN where an
        angle is NaN.

    Raises
    ------
    TypeError, ValueError
        As :func:`pentapod_kin.forward`, for ``angles`` and ``out``.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.design import leg_jacobian
    >>> robot = pk.Robot()
    >>> angles, _ = pk.inverse(robot, robot.neutral_feet)
    >>> leg_jacobian(robot, angles).shape
    (5, 3, 3)
    """
    check_robot(robot)
    a = as_leg_batch(angles, robot.n_legs, "angles")
    shape = (*a.shape, 3)
    jac = np.empty(shape, dtype=a.dtype) if out is None else check_out(out, shape, a.dtype, "out")
    n = robot.n_legs
    for index, view in flat_views(a, 2):
        jacobian_kernel(view, robot._params, jac[index].reshape(-1, n, 3, 3))
    return jac


def _stance_mask(contact: Any, shape: tuple[int, ...]) -> np.ndarray:
    c = np.asarray(contact)
    if c.dtype != np.bool_:
        raise TypeError(f"contact must be a bool array, got dtype {c.dtype}")
    try:
        return np.broadcast_to(c, shape)
    except ValueError:
        raise ValueError(f"contact must broadcast to shape {shape}, got shape {c.shape}") from None


def support_forces(robot: Robot, feet: ArrayLike, contact: ArrayLike) -> np.ndarray:
    """Vertical ground reactions that carry the robot's weight on its stance feet.

    Parameters
    ----------
    robot : Robot
    feet : array-like, shape (..., n_legs, 3)
        Foot positions in the body frame, metres (the body level, its centre
        of mass at the origin).
    contact : array-like of bool, shape (..., n_legs)
        True for a stance foot; broadcast against the batch of ``feet``.

    Returns
    -------
    forces : ndarray, shape (..., n_legs)
        Upward force of the ground on each foot, newtons; 0 for a swing foot.
        They sum to ``robot.mass * GRAVITY`` with zero moment about the centre
        of mass. A negative force means the centre of mass is outside the
        support polygon (the pose would tip). NaN for every foot of a pose with
        fewer than three stance feet or collinear ones.

    Raises
    ------
    TypeError, ValueError
        As :func:`pentapod_kin.inverse`, for ``feet``; if ``contact`` is not
        bool or does not broadcast.

    Notes
    -----
    With ``k`` stance feet the statics give three equations (vertical force,
    moments about x and y) for ``k`` unknowns, so four or more feet are
    statically indeterminate. The minimum-norm solution is chosen: it
    minimises the sum of squared foot forces, which spreads the load as evenly
    as balance allows (each servo's share as small as it can be). It is
    ``f_i = l0 + l1 x_i + l2 y_i``, affine in the foot position, which is
    exactly the load of a rigid body resting on identical vertical springs, a
    fair model of equally compliant legs. It is unique, continuous in the
    feet (no jumps in a sweep), gives equal shares when the feet are
    symmetric about the centre of mass and is the only solution with three
    feet. Horizontal foot forces are taken as zero: on flat ground the weight
    needs none, and legs that push sideways against each other only waste
    torque.

    Examples
    --------
    >>> import numpy as np, pentapod_kin as pk
    >>> from pentapod_kin.design import support_forces
    >>> robot = pk.Robot()
    >>> f = support_forces(robot, robot.neutral_feet, np.ones(5, bool))
    >>> bool(np.allclose(f, robot.mass * 9.80665 / 5))
    True
    """
    check_robot(robot)
    f = as_leg_batch(feet, robot.n_legs, "feet")
    stance = _stance_mask(contact, f.shape[:-1])
    xy1 = np.stack([np.ones(f.shape[:-1]), f[..., 0], f[..., 1]], axis=-1).astype(np.float64)
    basis = np.where(stance[..., None], xy1, 0.0)
    gram = np.einsum("...ki,...kj->...ij", basis, basis)
    det = np.linalg.det(gram)
    scale = np.maximum(np.prod(np.diagonal(gram, axis1=-2, axis2=-1), axis=-1), 1e-300)
    singular = ~(det > _SINGULAR * scale)
    gram[singular] = np.eye(3)
    rhs = np.zeros((*gram.shape[:-1], 1))
    rhs[..., 0, 0] = robot.mass * GRAVITY
    multipliers = np.linalg.solve(gram, rhs)[..., 0]
    forces = np.einsum("...ki,...i->...k", basis, multipliers)
    forces[singular] = np.nan
    return forces


def joint_torques(robot: Robot, angles: ArrayLike, forces: ArrayLike) -> np.ndarray:
    """Compute the joint torques that hold the given foot forces: ``tau = J^T F``.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians.
    forces : array-like, shape (..., n_legs, 3)
        Force each foot exerts on the ground (the negative of the ground
        reaction), body frame, newtons; broadcast against ``angles``.

    Returns
    -------
    torques : ndarray, shape (..., n_legs, 3)
        Torque each servo must exert about ``theta, phi, alpha``, N m, positive
        in the sense of its angle. By virtual work, ``torques . dq`` equals
        ``forces . dfoot`` for a small joint motion ``dq``.

    Raises
    ------
    TypeError, ValueError
        As :func:`pentapod_kin.forward`, for ``angles`` and ``forces``.
    """
    jac = leg_jacobian(robot, angles)
    load = as_leg_batch(forces, robot.n_legs, "forces")
    try:
        return np.einsum("...rj,...r->...j", jac, load)
    except ValueError:
        raise ValueError(f"forces of shape {load.shape} do not broadcast against angles "
                         f"of shape {jac.shape[:-1]}") from None


def stance_torques(robot: Robot, angles: ArrayLike, contact: ArrayLike) -> np.ndarray:
    """Joint torques of carrying the robot's weight in a pose.

    The weight is shared by :func:`support_forces` over the stance feet, then
    :func:`joint_torques` turns each foot's push on the ground into torques.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians.
    contact : array-like of bool, shape (..., n_legs)
        True for a stance foot.

    Returns
    -------
    torques : ndarray, shape (..., n_legs, 3)
        N m; 0 for swing legs, NaN for a pose that cannot stand statically
        (fewer than three stance feet, or a NaN angle).

    Raises
    ------
    TypeError, ValueError
        As :func:`support_forces` and :func:`joint_torques`.
    """
    feet = forward(robot, angles)
    reaction = support_forces(robot, feet, contact)
    push = np.zeros(feet.shape)
    push[..., 2] = -reaction
    return joint_torques(robot, angles, push)
