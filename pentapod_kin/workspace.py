"""Distance from each foot to its workspace boundary along a horizontal direction.

Shape rule: leading axes are the batch. Feet (body frame, metres) are
``(..., n_legs, 3)``, horizontal directions (body frame, any length) are
``(..., n_legs, 2)``, and the distances are ``(..., n_legs)``. The leading axes
of feet and directions broadcast against each other. Results are float64.

The workspace is where :func:`pentapod_kin.in_workspace` is True: reachable
with every joint inside ``robot.joint_limits``. The foot moves at constant
height; the distance is to the first point where it would leave.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._arrays import as_leg_batch, check_robot, is_pose_candidate
from ._core._boundary import boundary_distance_kernel, boundary_distance_pose_kernel
from .robot import Robot

__all__ = ["boundary_distance"]

#: March step along the ray before bisection, metres. A part of the workspace
#: thinner than this along the ray may be stepped over.
SCAN_STEP = 0.002

#: Bisection stops when the bracket is this narrow, metres (the contract is 1e-6).
TOLERANCE = 1e-8


def boundary_distance(robot: Robot, feet: Any, directions: Any) -> np.ndarray:
    """How far each foot can move along its direction before leaving the workspace.

    Parameters
    ----------
    robot : Robot
    feet : array-like, shape (..., n_legs, 3)
        Foot positions in the body frame, metres.
    directions : array-like, shape (..., n_legs, 2)
        Horizontal direction ``(dx, dy)`` of each foot's motion in the body
        frame; only the direction matters, not the length.

    Returns
    -------
    distance : ndarray, shape (..., n_legs)
        Distance along the direction, metres, within 1e-6 m of the boundary and
        on its inside: 0 for a foot already outside the workspace, NaN for a
        zero or non-finite direction or a non-finite foot.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot or an array is not real numbers.
    ValueError
        If the shapes are not ``(..., n_legs, 3)`` and ``(..., n_legs, 2)`` or
        their leading axes do not broadcast.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.workspace import boundary_distance
    >>> robot = pk.Robot()
    >>> d = boundary_distance(robot, robot.neutral_feet, [[1.0, 0.0]] * 5)
    >>> d.shape
    (5,)
    """
    if is_pose_candidate(robot, feet) and is_pose_candidate(robot, directions):
        # one pose: C-contiguous float64 only (TypeError otherwise), shapes checked inside
        try:
            out = np.empty(feet.shape[0])
            if boundary_distance_pose_kernel(feet, directions, robot._params, SCAN_STEP,
                                             TOLERANCE, out):
                return out
        except TypeError:
            pass
    check_robot(robot)
    n = robot.n_legs
    f = as_leg_batch(feet, n, "feet")
    u = as_leg_batch(directions, n, "directions", width=2)
    try:
        batch = np.broadcast_shapes(f.shape[:-2], u.shape[:-2])
    except ValueError as exc:
        raise ValueError(
            f"the leading axes of feet {f.shape} and directions {u.shape} do not broadcast"
        ) from exc
    f = np.ascontiguousarray(np.broadcast_to(f, (*batch, n, 3)), dtype=np.float64)
    u = np.ascontiguousarray(np.broadcast_to(u, (*batch, n, 2)), dtype=np.float64)
    out = np.empty((*batch, n))
    boundary_distance_kernel(
        f.reshape(-1, n, 3), u.reshape(-1, n, 2), robot._params, SCAN_STEP, TOLERANCE,
        out.reshape(-1, n),
    )
    return out
