"""A whole walk at once: a :class:`~pentapod_kin.gait.Planner` run over one command per tick."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._arrays import check_robot
from ..limits import MAX_TICKS, MAX_TRAJECTORY_BYTES
from ..robot import Robot
from .planner import Planner
from .posing import as_offset
from .state import Trajectory

__all__ = ["max_ticks", "simulate"]

#: Ticks between two calls of ``simulate``'s ``progress``.
_PROGRESS_EVERY = 1000


def max_ticks(n_legs: int) -> int:
    """Most ticks :func:`simulate` runs for a robot of ``n_legs`` legs.

    The trajectory is held whole in memory: at most
    :data:`~pentapod_kin.limits.MAX_TICKS` rows and
    :data:`~pentapod_kin.limits.MAX_TRAJECTORY_BYTES` bytes.

    Returns
    -------
    int
    """
    row_bytes = 8 * (1 + 6 + 3 * n_legs + 3 * n_legs + 1 + 3 + n_legs + 6) + n_legs
    return min(MAX_TICKS, MAX_TRAJECTORY_BYTES // row_bytes - 1)


def _as_commands(commands: Any, limit: int) -> np.ndarray:
    try:
        c = np.asarray(commands, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"commands must be a real (T, 3) array, got {commands!r:.80}") from exc
    if c.ndim != 2 or c.shape[1] != 3:
        raise ValueError(f"commands must have shape (T, 3), got shape {c.shape}")
    if c.shape[0] > limit:
        raise ValueError(f"commands must hold at most {limit} ticks (the trajectory is kept "
                         f"in memory), got {c.shape[0]}")
    if not np.isfinite(c).all():
        bad = int(np.argwhere(~np.isfinite(c))[0, 0])
        raise ValueError(f"commands must be finite; row {bad} is {c[bad].tolist()}")
    return c


def _as_poses(poses: ArrayLike, ticks: int) -> np.ndarray:
    try:
        p = np.asarray(poses, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"poses must be a real (T, 6) array, got {poses!r:.80}") from exc
    if p.shape != (ticks, 6):
        raise ValueError(f"poses must have shape ({ticks}, 6), one offset per command, got "
                         f"shape {p.shape}")
    for k in range(ticks):
        as_offset(p[k], f"poses[{k}]")
    return p


def simulate(robot: Robot, commands: ArrayLike, dt: float = 0.01, received: ArrayLike | None = None,
             progress: Callable[[int, int], None] | None = None, poses: ArrayLike | None = None,
             **options: Any) -> Trajectory:
    """Run a :class:`Planner` from the standing pose over one command per tick.

    Parameters
    ----------
    robot : Robot
    commands : array-like, shape (T, 3)
        ``(vx, vy, wz)`` in the body frame for each tick.
    dt : float, default 0.01
        Tick, seconds.
    received : array-like of bool, shape (T,), optional
        Which ticks' commands arrived: on the others the planner gets no
        fresh command (``Planner.step(None)``, the command watchdog). All by
        default.
    progress : callable, optional
        Called as ``progress(done, total)`` every thousand ticks and after
        the last, ``done`` the ticks run so far.
    poses : array-like, shape (T, 6), optional
        Row ``k`` is tick ``k``'s body pose offset ``(dx, dy, dz, roll,
        pitch, yaw)`` (``Planner.step(..., pose=poses[k])``; metres and
        radians). Not posed by default.
    **options
        Keyword arguments of :class:`Planner` (``params``, ``terrain``,
        ``disabled_legs``, ``start_pose``, the option fields).

    Returns
    -------
    Trajectory
        ``T + 1`` rows: the starting state first.

    Raises
    ------
    ValueError
        If ``commands`` is not a finite real ``(T, 3)`` array, ``received`` not a
        bool ``(T,)`` array, ``T`` beyond :func:`max_ticks`, ``poses`` not
        ``(T, 6)`` offsets (see :meth:`Planner.step`), or an option is bad.
        Every check runs before the trajectory is allocated.

    Examples
    --------
    >>> import numpy as np, pentapod_kin as pk
    >>> from pentapod_kin.gait import simulate
    >>> walk = simulate(pk.Robot(), np.tile([0.1, 0.0, 0.0], (100, 1)))
    >>> walk.body.shape
    (101, 6)
    """
    c = _as_commands(commands, max_ticks(check_robot(robot).n_legs))
    if received is None:
        fresh = np.ones(c.shape[0], dtype=np.bool_)
    else:
        fresh = np.asarray(received)
        if fresh.dtype != np.bool_ or fresh.shape != (c.shape[0],):
            raise ValueError(f"received must be bool of shape ({c.shape[0]},), got "
                             f"{fresh.dtype} of shape {fresh.shape}")
    offsets = None if poses is None else _as_poses(poses, c.shape[0])
    planner = Planner(robot, dt, **options)
    if offsets is not None:
        planner._posing.check(offsets[0])  # a crawl refuses posing before it starts
    rows = c.shape[0] + 1
    n = robot.n_legs
    t = np.empty(rows)
    body = np.empty((rows, 6))
    feet = np.empty((rows, n, 3))
    contact = np.empty((rows, n), dtype=np.bool_)
    angles = np.empty((rows, n, 3))
    margin = np.empty(rows)
    velocity = np.empty((rows, 3))
    phase = np.empty((rows, n))
    pose_offset = np.zeros((rows, 6))
    walk, posing = planner._walk, planner._posing
    for i in range(rows):
        if i:
            planner.advance(c[i - 1] if fresh[i - 1] else None, None,
                            None if offsets is None else offsets[i - 1])
        t[i] = planner.t
        body[i] = posing.body(walk.pose)
        pose_offset[i] = walk.offset
        feet[i] = walk.feet
        contact[i] = walk.contact
        angles[i] = walk.angles
        margin[i] = walk.margin
        velocity[i] = walk.velocity
        phase[i] = walk.phase
        if progress is not None and i and (i % _PROGRESS_EVERY == 0 or i == rows - 1):
            progress(i, rows - 1)
    return Trajectory(t, body, feet, contact, angles, margin, velocity, phase, pose_offset)
