"""A whole walk at once: a :class:`~pentapod_kin.gait.Planner` run over one command per tick."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..robot import Robot
from .planner import Planner
from .state import Trajectory

__all__ = ["simulate"]


def _as_commands(commands: Any) -> np.ndarray:
    try:
        c = np.asarray(commands, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"commands must be a real (T, 3) array, got {commands!r:.80}") from exc
    if c.ndim != 2 or c.shape[1] != 3:
        raise ValueError(f"commands must have shape (T, 3), got shape {c.shape}")
    if not np.isfinite(c).all():
        bad = int(np.argwhere(~np.isfinite(c))[0, 0])
        raise ValueError(f"commands must be finite; row {bad} is {c[bad].tolist()}")
    return c


def simulate(robot: Robot, commands: ArrayLike, dt: float = 0.01, received: ArrayLike | None = None,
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
        bool ``(T,)`` array, or an option is bad.

    Examples
    --------
    >>> import numpy as np, pentapod_kin as pk
    >>> from pentapod_kin.gait import simulate
    >>> walk = simulate(pk.Robot(), np.tile([0.1, 0.0, 0.0], (100, 1)))
    >>> walk.body.shape
    (101, 6)
    """
    c = _as_commands(commands)
    if received is None:
        fresh = np.ones(c.shape[0], dtype=np.bool_)
    else:
        fresh = np.asarray(received)
        if fresh.dtype != np.bool_ or fresh.shape != (c.shape[0],):
            raise ValueError(f"received must be bool of shape ({c.shape[0]},), got "
                             f"{fresh.dtype} of shape {fresh.shape}")
    planner = Planner(robot, dt, **options)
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
    walk = planner._walk
    for i in range(rows):
        if i:
            planner.advance(c[i - 1] if fresh[i - 1] else None)
        t[i] = planner.t
        body[i] = walk.pose
        feet[i] = walk.feet
        contact[i] = walk.contact
        angles[i] = walk.angles
        margin[i] = walk.margin
        velocity[i] = walk.velocity
        phase[i] = walk.phase
    return Trajectory(t, body, feet, contact, angles, margin, velocity, phase)
