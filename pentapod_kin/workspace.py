"""Workspace boundaries: of each foot along a horizontal direction, and of the body's pose.

Shape rule: leading axes are the batch. Feet (body frame, metres) are
``(..., n_legs, 3)``, horizontal directions (body frame, any length) are
``(..., n_legs, 2)``, and the distances are ``(..., n_legs)``. The leading axes
of feet and directions broadcast against each other. Results are float64.

The workspace is where :func:`pentapod_kin.in_workspace` is True: reachable
with every joint inside ``robot.joint_limits``. For :func:`boundary_distance`
the foot moves at constant height; the distance is to the first point where
it would leave. For :func:`pose_limits` the feet stay planted (world frame)
and the body pose ``(..., 6)`` moves along a direction in pose space.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ._arrays import as_leg_batch, check_out, check_robot, is_pose_output, is_pose_pair
from ._core._boundary import solve_foot
from ._core._config import JIT
from ._core._exit_lanes import LANES_SCRATCH, exit_distance_kernel, exit_distance_pose_kernel
from ._core._frames import rotation_rows, to_body
from ._core._params import PARAM_A, PARAM_B, PARAM_C, PARAM_HIP_X, PARAM_HIP_Y, PARAM_HIP_Z
from ._core._pose import entry_point
from ._scalars import non_negative
from .gait.stability import margin
from .posed import as_poses
from .robot import Robot

__all__ = ["boundary_distance", "pose_limits"]

_exit_distance_pose = entry_point(exit_distance_pose_kernel)  # types checked by the caller
_FLOAT64 = np.dtype(np.float64)

#: The one-pose kernel's scratch for its rays, one for every call: the kernel
#: holds the GIL (``POSE_JIT``), so no two calls ever use it at once.
_POSE_LANES = np.empty(LANES_SCRATCH)

#: How far inside the boundary a distance lands, metres (the contract is 1e-6);
#: also where the bisections of :func:`pose_limits` stop.
TOLERANCE = 1e-8


def boundary_distance(robot: Robot, feet: ArrayLike, directions: ArrayLike,
                      out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """How far each foot can move along its direction before leaving the workspace.

    Parameters
    ----------
    robot : Robot
    feet : array-like, shape (..., n_legs, 3)
        Foot positions in the body frame, metres.
    directions : array-like, shape (..., n_legs, 2)
        Horizontal direction ``(dx, dy)`` of each foot's motion in the body
        frame; only the direction matters, not the length.
    out : ndarray, shape (..., n_legs), optional
        C-contiguous writeable float64 array to write the distances into (a
        control loop then allocates nothing).

    Returns
    -------
    distance : ndarray, shape (..., n_legs)
        Distance along the direction, metres, within 1e-6 m of the boundary and
        on its inside: 0 for a foot already outside the workspace, NaN for a
        zero or non-finite direction or a non-finite foot.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot, an array is not real numbers, or ``out``
        is not a numpy array.
    ValueError
        If the shapes are not ``(..., n_legs, 3)`` and ``(..., n_legs, 2)``,
        their leading axes do not broadcast, or ``out`` is not a C-contiguous
        writeable float64 array of the result's shape.

    Notes
    -----
    At a constant height every joint and reach limit of a leg is a circle in
    the leg's vertical plane or a vertical plane through its hip, so the exit
    is found among the ray's crossings of those (one solve per gap between
    them), not by marching: no part of the workspace along the ray is stepped
    over, however thin.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.workspace import boundary_distance
    >>> robot = pk.Robot()
    >>> d = boundary_distance(robot, robot.neutral_feet, [[1.0, 0.0]] * 5)
    >>> d.shape
    (5,)
    """
    if is_pose_pair(feet, directions, robot):
        # one pose, as kinematics.inverse: the kernel checks the shapes
        distances = np.empty(len(feet)) if out is None else out
        if (out is None or is_pose_output(out, _FLOAT64, 1)) and _exit_distance_pose(
                feet, directions, robot._params, robot._boundary_params, robot._lane_table,
                distances, TOLERANCE, _POSE_LANES):
            return distances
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
    distances = np.empty((*batch, n)) if out is None else check_out(
        out, (*batch, n), _FLOAT64, "out")
    exit_distance_kernel(f.reshape(-1, n, 3), u.reshape(-1, n, 2), robot._params,
                         robot._boundary_params, robot._lane_table, TOLERANCE,
                         distances.reshape(-1, n))
    return distances


# Array types of the kernels' arguments.
_F = NDArray[np.float64]
_B = NDArray[np.bool_]

#: March step of :func:`pose_limits` along a unit direction of pose space
#: (metres and radians together) before bisection.
POSE_SCAN_STEP = 0.002

#: A direction feasible this far is reported as this far: past a full turn
#: added to the reach bound, the body has gone round.
_FULL_TURN = 2.0 * math.pi


@njit(**JIT)
def _pose_fits(p: _F, pose: _F, u: _F, t: float, feet: _F, stance: _B, min_margin: float,
               trial: _F) -> bool:
    """Whether the body at ``pose + t u`` reaches every planted foot with margin."""
    for j in range(6):
        trial[j] = pose[j] + t * u[j]
    r = rotation_rows(trial[3], trial[4], trial[5])
    for leg in range(feet.shape[0]):
        bx, by, bz = to_body(r, trial, feet[leg, 0], feet[leg, 1], feet[leg, 2])
        if not solve_foot(bx, by, bz, p, leg)[3]:
            return False
    return min_margin == -math.inf or margin(feet, stance, trial[0], trial[1]) >= min_margin


@njit(**JIT)
def _pose_limit(p: _F, pose: _F, feet: _F, direction: _F, min_margin: float, step: float,
                tol: float, u: _F, stance: _B, trial: _F) -> float:
    norm = 0.0
    for j in range(6):
        norm += direction[j] * direction[j]
    norm = math.sqrt(norm)
    if not (norm > 0.0 and norm < math.inf):
        return math.nan
    for j in range(6):
        u[j] = direction[j] / norm
    if not _pose_fits(p, pose, u, 0.0, feet, stance, min_margin, trial):
        return 0.0
    # a foot is at most |hip| + reach from the body origin: a bound on the translation
    bound = 0.0
    for leg in range(feet.shape[0]):
        dx, dy, dz = feet[leg, 0] - pose[0], feet[leg, 1] - pose[1], feet[leg, 2] - pose[2]
        hip = math.sqrt(p[leg, PARAM_HIP_X] ** 2 + p[leg, PARAM_HIP_Y] ** 2
                        + p[leg, PARAM_HIP_Z] ** 2)
        bound = max(bound, math.sqrt(dx * dx + dy * dy + dz * dz) + hip + p[leg, PARAM_A]
                    + p[leg, PARAM_B] + p[leg, PARAM_C])
    t_max = bound + _FULL_TURN
    inside, outside = 0.0, t_max
    t = step
    while t < t_max:
        if not _pose_fits(p, pose, u, t, feet, stance, min_margin, trial):
            outside = t
            break
        inside = t
        t += step
    if outside == t_max:
        return t_max
    while outside - inside > tol:
        mid = 0.5 * (inside + outside)
        if _pose_fits(p, pose, u, mid, feet, stance, min_margin, trial):
            inside = mid
        else:
            outside = mid
    return inside


@njit(**JIT)
def pose_limits_kernel(p: _F, poses: _F, feet: _F, directions: _F, min_margin: float,
                       step: float, tol: float, out: _F) -> None:
    """Limits ``(M,)`` for poses ``(M, 6)``, planted feet ``(M, n, 3)``, directions ``(M, 6)``."""
    u = np.empty(6)
    trial = np.empty(6)
    stance = np.ones(feet.shape[1], dtype=np.bool_)
    for k in range(poses.shape[0]):
        out[k] = _pose_limit(p, poses[k], feet[k], directions[k], min_margin, step, tol, u,
                             stance, trial)


def pose_limits(robot: Robot, body_pose: ArrayLike, feet_world: ArrayLike,
                directions: ArrayLike, *, min_margin: float | None = None) -> np.ndarray:
    """How far the body can move along a direction of pose space over planted feet.

    Parameters
    ----------
    robot : Robot
    body_pose : array-like, shape (..., 6)
        Start pose ``(x, y, z, roll, pitch, yaw)`` of the body in the world frame.
    feet_world : array-like, shape (..., n_legs, 3)
        The planted feet, world frame, metres.
    directions : array-like, shape (..., 6)
        Direction ``d`` of the pose's motion: the body goes through
        ``body_pose + s d / |d|`` (the Euler angles added componentwise; the
        norm mixes metres and radians). Only the direction matters.
    min_margin : float, optional
        Also keep the static stability margin of the feet (every foot down,
        the centre of mass at the body origin) at least this, metres.

    Returns
    -------
    t : ndarray, shape ``batch``
        The largest ``t >= 0`` such that every foot stays reachable inside the
        joint limits (and the margin holds) for all ``s`` in ``[0, t]``, within
        1e-6 of the boundary and on its inside: 0 where the start pose is
        infeasible (a non-finite pose or foot included), NaN for a zero or
        non-finite direction. ``batch`` is the broadcast of the leading axes
        of the three inputs (no leg axis; 0-d for one pose and one
        direction). A direction feasible beyond the reach of the legs plus a
        full turn (it cannot be, on a robot whose feet are planted) gives
        that bound.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot or an array is not real numbers.
    ValueError
        If the shapes are not ``(..., 6)``, ``(..., n_legs, 3)`` and
        ``(..., 6)``, their leading axes do not broadcast, or ``min_margin``
        is not a non-negative number.

    Examples
    --------
    >>> import numpy as np, pentapod_kin as pk
    >>> from pentapod_kin.workspace import pose_limits
    >>> robot = pk.Robot()
    >>> pose = [0.0, 0.0, robot.stand_height, 0.0, 0.0, 0.0]
    >>> feet = robot.neutral_feet + [0.0, 0.0, robot.stand_height]
    >>> down = pose_limits(robot, pose, feet, [0, 0, -1, 0, 0, 0])  # lowest body, m
    >>> down.shape, bool(0.0 < down < robot.stand_height)
    ((), True)
    """
    check_robot(robot)
    n = robot.n_legs
    poses = as_poses(body_pose)
    f = as_leg_batch(feet_world, n, "feet_world")
    d = as_poses(directions, "directions")
    floor = -math.inf if min_margin is None else non_negative(min_margin, "min_margin")
    try:
        batch = np.broadcast_shapes(poses.shape[:-1], f.shape[:-2], d.shape[:-1])
    except ValueError as exc:
        raise ValueError(f"the leading axes of body_pose {poses.shape}, feet_world {f.shape} "
                         f"and directions {d.shape} do not broadcast") from exc

    def flat(a: np.ndarray, core: tuple[int, ...]) -> np.ndarray:
        return np.ascontiguousarray(np.broadcast_to(a, (*batch, *core)),
                                    dtype=np.float64).reshape(-1, *core)

    out = np.empty(batch)
    pose_limits_kernel(robot._params, flat(poses, (6,)), flat(f, (n, 3)), flat(d, (6,)), floor,
                       POSE_SCAN_STEP, TOLERANCE, out.reshape(-1))
    return out
