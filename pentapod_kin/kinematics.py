"""Batch inverse and forward kinematics and the workspace check.

Shape rule: leading axes are the batch. Feet (body frame, metres) and joint
angles (``theta, phi, alpha``, radians) are ``(..., n_legs, 3)``; masks are
``(..., n_legs)``; a single pose is ``(n_legs, 3)``. float32 input gives
float32 output, anything else real gives float64; inputs are never modified.

The angles are those of the report's equations 1-12, repaired as follows (the
reasons are in the design notes, ``docs/design.md``):

- ``theta = atan2(x, y)`` in the leg frame (eq. 1): pi/2 with the coxa
  straight out, growing clockwise seen from above;
- ``alpha = acos((B**2 + C**2 - D**2) / (2 B C))`` (eq. 4), the interior knee
  angle, with ``D**2 = E_x**2 + E_y**2``;
- ``phi = 3 pi / 2 - c - e`` (eq. 12) with ``c`` by the law of cosines,
  ``e = atan2(E_x, E_y)``, the signed ``E_x = reach - A`` and
  ``E_y = hip_z - foot_z``: pi with the femur in line with the coxa.

The knee is above the line from the femur joint to the foot; ``forward`` folds
the same way, so ``inverse(forward(q)) == q`` on that branch.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._arrays import (
    as_leg_batch,
    check_out,
    check_robot,
    flat_views,
    is_pose_candidate,
    is_pose_output,
    is_pose_output_pair,
)
from ._core._kernels import (
    forward_kernel,
    forward_kernel_parallel,
    inverse_kernel,
    inverse_kernel_parallel,
    leg_points_kernel,
    workspace_kernel,
    workspace_kernel_parallel,
)
from ._core._parallel import run_batch
from ._core._pose import (
    entry_point,
    forward_pose_kernel,
    inverse_pose_kernel,
    leg_points_pose_kernel,
    workspace_pose_kernel,
)
from .robot import Robot

__all__ = ["inverse", "forward", "in_workspace", "leg_points"]


#: Float arrays of the results: float64, or float32 for float32 input.
FloatArray = NDArray[np.floating[Any]]
#: Boolean masks.
BoolArray = NDArray[np.bool_]

_FLOAT64, _BOOL = np.dtype(np.float64), np.dtype(np.bool_)

# The one-pose kernels, called without the dispatcher's typing: the wrappers
# check the argument types first (is_pose_candidate, is_pose_output and its pair).
_inverse_pose = entry_point(inverse_pose_kernel)
_workspace_pose = entry_point(workspace_pose_kernel)
_forward_pose = entry_point(forward_pose_kernel)
_leg_points_pose = entry_point(leg_points_pose_kernel)


def inverse(
    robot: Robot, feet: ArrayLike, out: tuple[FloatArray, BoolArray] | None = None
) -> tuple[FloatArray, BoolArray]:
    """Joint angles that put each foot where asked.

    Parameters
    ----------
    robot : Robot
    feet : array-like, shape (..., n_legs, 3)
        Foot positions in the body frame, metres.
    out : tuple of ndarray, optional
        ``(angles_out, ok_out)`` to write into: C-contiguous, of shapes
        ``(..., n_legs, 3)`` (the result dtype) and ``(..., n_legs)`` (bool).

    Returns
    -------
    angles : ndarray, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians; NaN where ``ok`` is False.
    ok : ndarray of bool, shape (..., n_legs)
        True where the foot is reachable with every joint inside
        ``robot.joint_limits`` (inclusive). NaN or inf feet give False.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot or ``feet`` is not real numbers.
    ValueError
        If ``feet`` does not have shape ``(..., robot.n_legs, 3)`` or ``out``
        does not fit.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> robot = pk.Robot()
    >>> angles, ok = pk.inverse(robot, robot.neutral_feet)
    >>> bool(ok.all())
    True
    """
    if is_pose_candidate(feet, robot):
        # One control cycle. The kernel checks the shapes and that the outputs
        # are C-contiguous, so anything unusual falls through to the checked
        # path, which gives the same answer or the error message. len() rather
        # than shape[0]: no shape tuple to build.
        n = len(feet)
        if out is None:
            angles, ok = np.empty((n, 3)), np.empty(n, _BOOL)  # positional dtype: quicker
            if _inverse_pose(feet, robot._params, angles, ok):
                return angles, ok
        elif is_pose_output_pair(out) and _inverse_pose(feet, robot._params, out[0], out[1]):
            return out
    return _inverse(robot, feet, out)


def _inverse(robot: Robot, feet: ArrayLike,
             out: tuple[FloatArray, BoolArray] | None) -> tuple[FloatArray, BoolArray]:
    """:func:`inverse` for any input: checks, conversions, any batch shape."""
    check_robot(robot)
    a = as_leg_batch(feet, robot.n_legs, "feet")
    shape = a.shape
    if out is None:
        angles = np.empty(shape, dtype=a.dtype)
        ok = np.empty(shape[:-1], dtype=np.bool_)
    else:
        if not isinstance(out, tuple) or len(out) != 2:
            raise TypeError(f"out must be a tuple (angles_out, ok_out), got {type(out).__name__}")
        angles = check_out(out[0], shape, a.dtype, "out[0] (angles)")
        ok = check_out(out[1], shape[:-1], np.dtype(np.bool_), "out[1] (ok)")
    n = robot.n_legs
    for index, view in flat_views(a, 2):
        run_batch(inverse_kernel, inverse_kernel_parallel, view, robot._params,
                  angles[index].reshape(-1, n, 3), ok[index].reshape(-1, n))
    return angles, ok


def in_workspace(robot: Robot, feet: ArrayLike, out: BoolArray | None = None) -> BoolArray:
    """Whether each foot is reachable inside the joint limits.

    Parameters
    ----------
    robot : Robot
    feet : array-like, shape (..., n_legs, 3)
        Foot positions in the body frame, metres.
    out : ndarray of bool, shape (..., n_legs), optional
        C-contiguous array to write into.

    Returns
    -------
    ok : ndarray of bool, shape (..., n_legs)
        The same mask as ``inverse(robot, feet)[1]``.

    Raises
    ------
    TypeError, ValueError
        As :func:`inverse`.
    """
    if is_pose_candidate(feet, robot):  # one control cycle, as in inverse
        if out is None:
            mask = np.empty(len(feet), _BOOL)
            if _workspace_pose(feet, robot._params, mask):
                return mask
        elif is_pose_output(out, _BOOL, 1) and _workspace_pose(feet, robot._params, out):
            return out
    check_robot(robot)
    a = as_leg_batch(feet, robot.n_legs, "feet")
    if out is None:
        ok = np.empty(a.shape[:-1], dtype=np.bool_)
    else:
        ok = check_out(out, a.shape[:-1], np.dtype(np.bool_), "out")
    for index, view in flat_views(a, 2):
        run_batch(workspace_kernel, workspace_kernel_parallel, view, robot._params,
                  ok[index].reshape(-1, robot.n_legs))
    return ok


def forward(robot: Robot, angles: ArrayLike,
            out: FloatArray | None = None) -> FloatArray:
    """Foot positions for given joint angles.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians. Limits are not checked
        (:func:`in_workspace` of the result does that).
    out : ndarray, shape (..., n_legs, 3), optional
        C-contiguous array of the result dtype to write into.

    Returns
    -------
    feet : ndarray, shape (..., n_legs, 3)
        Foot positions in the body frame, metres; NaN for a leg with a NaN angle.

    Raises
    ------
    TypeError, ValueError
        As :func:`inverse`, for ``angles``.
    """
    if is_pose_candidate(angles, robot):  # one control cycle, as in inverse
        if out is None:
            feet = np.empty((len(angles), 3))
            if _forward_pose(angles, robot._params, feet):
                return feet
        elif is_pose_output(out, _FLOAT64, 2) and _forward_pose(angles, robot._params, out):
            return out
    check_robot(robot)
    a = as_leg_batch(angles, robot.n_legs, "angles")
    feet = np.empty(a.shape, dtype=a.dtype) if out is None else check_out(
        out, a.shape, a.dtype, "out"
    )
    for index, view in flat_views(a, 2):
        run_batch(forward_kernel, forward_kernel_parallel, view, robot._params,
                  feet[index].reshape(-1, robot.n_legs, 3))
    return feet


def leg_points(robot: Robot, angles: ArrayLike) -> FloatArray:
    """Joint positions of every leg, for plotting and collision checks.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians.

    Returns
    -------
    points : ndarray, shape (..., n_legs, 4, 3)
        Hip, femur joint (coxa tip), knee and foot of each leg in the body
        frame, metres. The last equals ``forward(robot, angles)``.

    Raises
    ------
    TypeError, ValueError
        As :func:`forward`.
    """
    if is_pose_candidate(angles, robot):  # one pose, as in inverse
        points = np.empty((len(angles), 4, 3))
        if _leg_points_pose(angles, robot._params, points):
            return points
    check_robot(robot)
    a = as_leg_batch(angles, robot.n_legs, "angles")
    points = np.empty((*a.shape[:-1], 4, 3), dtype=a.dtype)
    for index, view in flat_views(a, 2):
        leg_points_kernel(view, robot._params, points[index].reshape(-1, robot.n_legs, 4, 3))
    return points
