"""Posed kinematics: joint angles for world feet under a body pose, and back.

Shape rule: a body pose is ``(..., 6)`` = ``(x, y, z, roll, pitch, yaw)`` of
the body origin in the world frame (metres, radians; rotation
``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``, as :mod:`pentapod_kin.frames` and
:attr:`pentapod_kin.gait.GaitState.body`); world feet and joint angles are
``(..., n_legs, 3)``; masks ``(..., n_legs)``. The leading axes of the pose
and of the feet (or angles) broadcast together. float32 poses with float32
feet give float32 output, anything else real gives float64 (nothing is
silently downcast); inputs are never modified.

:func:`inverse_posed` is :func:`pentapod_kin.inverse` of
``R.T @ (feet - p)`` in one kernel: the transform and the leg solve run
together, pose by pose, with no Python loop and no intermediate array.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._arrays import as_leg_batch, check_out, check_robot, real_float_dtype
from ._core._parallel import run_batch
from ._core._posed import (
    forward_posed_kernel,
    inverse_posed_kernel,
    inverse_posed_kernel_parallel,
    inverse_posed_one_kernel,
)
from .robot import Robot

__all__ = ["as_poses", "forward_posed", "inverse_posed"]

_FLOAT64 = np.dtype(np.float64)


def as_poses(value: Any, name: str = "body_pose") -> np.ndarray:
    """``value`` as a float array of body poses, shape ``(..., 6)``.

    The dtype rules of :func:`pentapod_kin.inverse`'s feet: float32 and
    float64 kept (native byte order), integers to float64, anything else
    (bool, complex, object, strings, None, wider floats, ragged lists) a
    TypeError or ValueError naming what was received.
    """
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a real array of shape (..., 6) = (x, y, z, roll, "
                        f"pitch, yaw), got {type(value).__name__} {value!r:.60}")
    try:
        a = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{name} must be a rectangular numeric array of shape (..., 6); got "
                         f"ragged or mixed input {value!r:.60}") from exc
    a = real_float_dtype(a, name)
    if a.ndim < 1 or a.shape[-1] != 6:
        raise ValueError(f"{name} must have shape (..., 6) = (x, y, z, roll, pitch, yaw), got "
                         f"shape {a.shape}")
    return a


def _batches(robot: Robot, body_pose: Any, values: Any,
             name: str) -> tuple[np.ndarray, np.ndarray, tuple[int, ...], np.dtype]:
    """Check, broadcast and flatten poses to ``(M, 6)`` and ``values`` to ``(M, n, 3)``."""
    check_robot(robot)
    n = robot.n_legs
    poses = as_poses(body_pose)
    a = as_leg_batch(values, n, name)
    try:
        batch = np.broadcast_shapes(poses.shape[:-1], a.shape[:-2])
    except ValueError as exc:
        raise ValueError(f"the leading axes of body_pose {poses.shape} and {name} {a.shape} "
                         "do not broadcast") from exc
    dtype = np.result_type(poses.dtype, a.dtype)
    flat_poses = np.broadcast_to(poses, (*batch, 6)).reshape(-1, 6)
    flat = np.broadcast_to(a, (*batch, n, 3)).reshape(-1, n, 3)
    return flat_poses, flat, batch, dtype


def inverse_posed(
    robot: Robot, body_pose: Any, feet_world: Any,
    out: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles that put each foot at a world point, the body at a given pose.

    Parameters
    ----------
    robot : Robot
    body_pose : array-like, shape (..., 6)
        The body pose ``(x, y, z, roll, pitch, yaw)`` in the world frame: the
        absolute pose of the body origin, not an offset.
    feet_world : array-like, shape (..., n_legs, 3)
        Foot positions in the world frame, metres. Its leading axes broadcast
        with ``body_pose``'s.
    out : tuple of ndarray, optional
        ``(angles_out, ok_out)`` to write into: C-contiguous, of shapes
        ``(*batch, n_legs, 3)`` (the result dtype) and ``(*batch, n_legs)``
        (bool), ``batch`` the broadcast leading axes.

    Returns
    -------
    angles : ndarray, shape (batch..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians; NaN where ``ok`` is False.
    ok : ndarray of bool, shape (batch..., n_legs)
        True where the foot is reachable from that body pose with every joint
        inside ``robot.joint_limits`` (inclusive). A NaN or inf pose or foot
        gives False.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot or an array is not real numbers.
    ValueError
        If the shapes are not ``(..., 6)`` and ``(..., n_legs, 3)``, their
        leading axes do not broadcast, or ``out`` does not fit.

    Examples
    --------
    >>> import numpy as np, pentapod_kin as pk
    >>> robot = pk.Robot()
    >>> pose = [0.0, 0.0, robot.stand_height, 0.0, np.radians(5.0), 0.0]
    >>> feet = robot.neutral_feet + [0.0, 0.0, robot.stand_height]
    >>> angles, ok = pk.inverse_posed(robot, pose, feet)
    >>> angles.shape, bool(ok.all())
    ((5, 3), True)
    """
    if (out is None and type(robot) is Robot and type(body_pose) is np.ndarray
            and type(feet_world) is np.ndarray and body_pose.ndim == 1
            and feet_world.ndim == 2 and body_pose.dtype is _FLOAT64
            and feet_world.dtype is _FLOAT64):
        # one control cycle: the kernel checks the shapes (False: not one pose)
        angles = np.empty((robot.n_legs, 3))
        ok = np.empty(robot.n_legs, dtype=np.bool_)
        try:
            if inverse_posed_one_kernel(feet_world, body_pose, robot._params, angles, ok):
                return angles, ok
        except TypeError:  # not C-contiguous (a slow refusal, rare): the checked path
            pass
    poses, feet, batch, dtype = _batches(robot, body_pose, feet_world, "feet_world")
    n = robot.n_legs
    shape = (*batch, n, 3)
    if out is None:
        angles = np.empty(shape, dtype=dtype)
        ok = np.empty(shape[:-1], dtype=np.bool_)
    else:
        if not isinstance(out, tuple) or len(out) != 2:
            raise TypeError(f"out must be a tuple (angles_out, ok_out), got {type(out).__name__}")
        angles = check_out(out[0], shape, dtype, "out[0] (angles)")
        ok = check_out(out[1], shape[:-1], np.dtype(np.bool_), "out[1] (ok)")
    run_batch(inverse_posed_kernel, inverse_posed_kernel_parallel, feet, poses, robot._params,
              angles.reshape(-1, n, 3), ok.reshape(-1, n))
    return angles, ok


def forward_posed(robot: Robot, body_pose: Any, angles: Any,
                  out: np.ndarray | None = None) -> np.ndarray:
    """World foot positions for given joint angles, the body at a given pose.

    Parameters
    ----------
    robot : Robot
    body_pose : array-like, shape (..., 6)
        The body pose ``(x, y, z, roll, pitch, yaw)`` in the world frame.
    angles : array-like, shape (..., n_legs, 3)
        ``(theta, phi, alpha)`` per leg, radians (limits are not checked). Its
        leading axes broadcast with ``body_pose``'s.
    out : ndarray, shape (batch..., n_legs, 3), optional
        C-contiguous array of the result dtype to write into.

    Returns
    -------
    feet_world : ndarray, shape (batch..., n_legs, 3)
        ``p + R @ forward(robot, angles)``, metres; NaN for a leg with a NaN angle.

    Raises
    ------
    TypeError, ValueError
        As :func:`inverse_posed`, for ``angles``.

    Examples
    --------
    >>> import numpy as np, pentapod_kin as pk
    >>> robot = pk.Robot()
    >>> pose = np.array([0.0, 0.0, robot.stand_height, 0.0, 0.0, 0.0])
    >>> angles, _ = pk.inverse(robot, robot.neutral_feet)
    >>> feet = pk.forward_posed(robot, pose, angles)
    >>> bool(np.allclose(feet[:, 2], 0.0))
    True
    """
    poses, a, batch, dtype = _batches(robot, body_pose, angles, "angles")
    n = robot.n_legs
    shape = (*batch, n, 3)
    feet = np.empty(shape, dtype=dtype) if out is None else check_out(out, shape, dtype, "out")
    forward_posed_kernel(a, poses, robot._params, feet.reshape(-1, n, 3))
    return feet
