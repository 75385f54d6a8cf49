"""Body and world frames: the one home of the rotation convention.

Shape rule: a body pose is ``(..., 6)`` = ``(x, y, z, roll, pitch, yaw)`` of
the body origin in the world frame, metres and radians, with rotation
``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (the body's x axis forward, z up; as
:attr:`pentapod_kin.gait.GaitState.body` reports it); points are
``(..., K, 3)``. A world point ``w`` and its body-frame coordinates ``b``
are related by ``w = p + R @ b`` with ``p`` the pose's position.

The same maths compiled for the gait's kernels lives in
``pentapod_kin/_core/_frames.py``; these wrappers call it, so a transform
done here agrees bit for bit with one done inside a kernel.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._core._frames import rotation_rows, rotations_kernel, transform_points

__all__ = ["body_to_world", "pose_rotation", "pose_to_body", "pose_to_world", "rotation",
           "world_to_body"]


def _poses(body: Any) -> np.ndarray:
    b = np.asarray(body, dtype=np.float64)
    if b.ndim < 1 or b.shape[-1] != 6:
        raise ValueError(f"body must have shape (..., 6) = (x, y, z, roll, pitch, yaw), "
                         f"got shape {b.shape}")
    return b


def rotation(body: ArrayLike) -> np.ndarray:
    """Rotation matrices ``Rz(yaw) @ Ry(pitch) @ Rx(roll)`` of body poses.

    Parameters
    ----------
    body : array-like, shape (..., 6)
        Body poses ``(x, y, z, roll, pitch, yaw)``; only the angles are used.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Body-to-world rotations: column ``j`` is body axis ``j`` in the world.

    Raises
    ------
    ValueError
        If ``body`` does not end in an axis of 6.

    Examples
    --------
    >>> import numpy as np
    >>> from pentapod_kin.frames import rotation
    >>> np.round(rotation([0, 0, 0, 0, 0, np.pi / 2]), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    b = _poses(body)
    flat = np.ascontiguousarray(b.reshape(-1, 6))
    out = np.empty((flat.shape[0], 3, 3))
    rotations_kernel(flat, out)
    return out.reshape(*b.shape[:-1], 3, 3)


def _points(points: Any) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim < 1 or p.shape[-1] != 3:
        raise ValueError(f"points must have shape (..., K, 3), got shape {p.shape}")
    return p


def body_to_world(body: ArrayLike, points: ArrayLike) -> np.ndarray:
    """World coordinates of body-frame points: ``p + R @ b``.

    Parameters
    ----------
    body : array-like, shape (..., 6)
        Body poses.
    points : array-like, shape (..., K, 3)
        Points in the body frame; the batch axes broadcast with ``body``'s
        (for one pose, any shape ending in 3).

    Returns
    -------
    ndarray, shape (..., K, 3)

    Raises
    ------
    ValueError
        If the shapes do not fit.
    """
    b = _poses(body)
    p = _points(points)
    if b.ndim == 1:
        return pose_to_world(b, p)
    r = rotation(b)
    return b[..., None, :3] + np.einsum("...ij,...kj->...ki", r, p)


def world_to_body(body: ArrayLike, points: ArrayLike) -> np.ndarray:
    """Body-frame coordinates of world points: ``R.T @ (w - p)``.

    Parameters
    ----------
    body : array-like, shape (..., 6)
        Body poses.
    points : array-like, shape (..., K, 3)
        Points in the world frame; the batch axes broadcast with ``body``'s
        (for one pose, any shape ending in 3).

    Returns
    -------
    ndarray, shape (..., K, 3)

    Raises
    ------
    ValueError
        If the shapes do not fit.
    """
    b = _poses(body)
    p = _points(points)
    if b.ndim == 1:
        return pose_to_body(b, p)
    r = rotation(b)
    return np.einsum("...kj,...ji->...ki", p - b[..., None, :3], r)


# Unchecked single-pose versions for the package's hot paths (the gait's
# Python glue, once or twice a tick): ``pose`` a float64 (6,) array.


#: The last rotation :func:`pose_rotation` built, by its angles' bytes: the gait's
#: glue asks for the same pose's several times a tick.
_last_rotation: tuple[bytes, np.ndarray] = (b"", np.eye(3))


def pose_rotation(pose: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of one float64 pose (6,), unchecked; read-only."""
    global _last_rotation
    key = pose[3:6].tobytes()
    last = _last_rotation
    if last[0] == key:
        return last[1]
    r = np.array(rotation_rows(pose[3], pose[4], pose[5])).reshape(3, 3)
    r.flags.writeable = False
    _last_rotation = (key, r)
    return r


def pose_to_world(pose: np.ndarray, points_body: np.ndarray) -> np.ndarray:
    """World coordinates of body-frame points ``(..., 3)`` for one pose, unchecked."""
    return _transformed(pose, points_body, into_body=False)


def pose_to_body(pose: np.ndarray, points_world: np.ndarray) -> np.ndarray:
    """Body-frame coordinates of world points ``(..., 3)`` for one pose, unchecked."""
    return _transformed(pose, points_world, into_body=True)


def _transformed(pose: np.ndarray, points: Any, *, into_body: bool) -> np.ndarray:
    """``transform_points`` (``_core._frames``) over ``points`` of any batch shape."""
    p = np.asarray(points, dtype=np.float64)
    out = np.empty(p.shape)
    transform_points(pose, p.reshape(-1, 3), out.reshape(-1, 3), into_body)
    return out
