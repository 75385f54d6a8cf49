"""Standing up from rest and sitting down: whole trajectories, flat ground at ``z = 0``.

:func:`stand_up` goes from the body resting on the ground to the standing
pose a new :class:`~pentapod_kin.gait.Planner` starts from; :func:`sit_down`
is the same played backwards. Both work at the world origin; place them
elsewhere with :func:`placed`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._arrays import check_robot
from .._scalars import positive
from ..frames import rotation
from ..kinematics import forward, inverse
from ..robot import Robot
from .stability import support_margin
from .state import Trajectory
from .stepping import lift_sequence

__all__ = ["complete", "placed", "servo_steps", "sit_down", "stand_up"]

#: Ready stance for standing up: each foot on the ground this far from the body
#: centre along its leg's mount direction (in reach from body z = 0 up to the
#: standing height on the default robot), as a fraction of the reach from hip to
#: the farthest foot.
READY_REACH = 0.72

#: Height at which a foot comes over its ready point before it is put down, and
#: the swing height of the steps in to the neutral stance, as a fraction of the
#: leg length (30 mm on the default robot).
READY_CLEARANCE = 0.12

#: Joint-space samples per segment checked to keep the foot above the ground.
_PATH_SAMPLES = 64

#: Bisection rounds for the body's rise each tick.
_BISECTIONS = 12


def _clearance(robot: Robot) -> float:
    return READY_CLEARANCE * (robot.coxa + robot.femur + robot.tibia)


def _as_rest_angles(robot: Robot, angles: Any) -> np.ndarray:
    try:
        q = np.array(angles, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"angles must be a real ({robot.n_legs}, 3) array, got "
                         f"{angles!r:.80}") from exc
    if q.shape != (robot.n_legs, 3):
        raise ValueError(f"angles must have shape ({robot.n_legs}, 3), got shape {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError(f"angles must be finite, got {q.tolist()}")
    lim = robot.joint_limits
    if ((q < lim[..., 0]) | (q > lim[..., 1])).any():
        raise ValueError("angles must be inside robot.joint_limits")
    if (forward(robot, q)[:, 2] < 0.0).any():
        raise ValueError("angles must keep every foot at or above the ground (body frame "
                         "z >= 0 with the body resting on it)")
    return q


def _ground_path(robot: Robot, start: np.ndarray, end: np.ndarray,
                 floor: np.ndarray) -> np.ndarray | None:
    """Joint-space waypoints ``(K, n, 3)`` from ``start`` to ``end``, feet over ``floor``.

    The straight joint-space move, else one through the leg raised high
    (femur up, knee open) over its start heading; None if both dip.
    """
    raised = start.copy()
    raised[:, 1] = robot.joint_limits[:, 1, 0]
    raised[:, 2] = np.clip(2.0, robot.joint_limits[:, 2, 0], robot.joint_limits[:, 2, 1])
    for path in (np.stack([start, end]), np.stack([start, raised, end])):
        u = np.linspace(0.0, 1.0, _PATH_SAMPLES)[:, None, None]
        samples = np.concatenate([a + u * (b - a) for a, b in zip(path[:-1], path[1:],
                                                                   strict=True)])
        if (forward(robot, samples)[..., 2] >= floor - 1e-12).all():
            return path
    return None


def swing_phases(contact: np.ndarray) -> np.ndarray:
    """Swing phase of each foot over rows ``(T, n)`` of a contact mask.

    A run of ``m`` rows in the air has phases ``1/(m + 1) .. m/(m + 1)``;
    stance rows are 0, as in the planner's trajectories.
    """
    phase = np.zeros(contact.shape)
    for leg in range(contact.shape[1]):
        air = np.concatenate([[False], ~contact[:, leg], [False]])
        edges = np.flatnonzero(np.diff(air.astype(np.int8)))
        for start, stop in edges.reshape(-1, 2):
            phase[start:stop, leg] = np.arange(1, stop - start + 1) / (stop - start + 1)
    return phase


def body_twists(body: np.ndarray, dt: float) -> np.ndarray:
    """Achieved body twist ``(vx, vy, wz)`` (body frame) between rows ``(T, 6)``; 0 first."""
    twist = np.zeros((body.shape[0], 3))
    step = np.diff(body, axis=0)
    yaw = body[:-1, 5]
    c, s = np.cos(yaw), np.sin(yaw)
    twist[1:, 0] = (c * step[:, 0] + s * step[:, 1]) / dt
    twist[1:, 1] = (-s * step[:, 0] + c * step[:, 1]) / dt
    twist[1:, 2] = step[:, 5] / dt
    return twist


def servo_steps(start: np.ndarray, end: np.ndarray, max_step: float) -> list[np.ndarray]:
    """Joint angles from ``start`` (excluded) to ``end`` in equal ticks of at most ``max_step``."""
    ticks = max(1, math.ceil(np.abs(end - start).max(initial=0.0) / max_step - 1e-9))
    return [start + (end - start) * (k / ticks) for k in range(1, ticks + 1)]


class _Recorder:
    """Rows of a :class:`Trajectory` built tick by tick."""

    def __init__(self, robot: Robot, dt: float, body: np.ndarray, angles: np.ndarray,
                 contact: np.ndarray) -> None:
        self.robot, self.dt = robot, dt
        self.rows: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.add(body, angles, contact)

    def add(self, body: np.ndarray, angles: np.ndarray, contact: np.ndarray) -> None:
        self.rows.append((body.copy(), angles.copy(), contact.copy()))

    def joint_moves(self, body: np.ndarray, path: np.ndarray, contact: np.ndarray,
                    moving: np.ndarray) -> None:
        """Follow joint-space ``path`` (K, n, 3) for the ``moving`` legs at servo speed."""
        max_step = self.robot.servo_speed * self.dt
        for a, b in zip(path[:-1], path[1:], strict=True):
            for row in servo_steps(a[moving], b[moving], max_step):
                angles = self.rows[-1][1].copy()
                angles[moving] = row
                self.add(body, angles, contact)

    def foot_moves(self, body: np.ndarray, waypoints: np.ndarray, contact: np.ndarray,
                   moving: np.ndarray) -> None:
        """Move the ``moving`` feet in straight lines through ``waypoints`` at servo speed.

        ``waypoints`` (K, n, 3) are body-frame feet: a foot put down or lifted
        goes straight down or up. Raises ValueError if a foot on the way is out
        of reach.
        """
        max_step = self.robot.servo_speed * self.dt
        for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
            start = self.rows[-1][1]
            ticks = 1
            while True:
                u = (np.arange(1, ticks + 1) / ticks)[:, None, None]
                q, ok = inverse(self.robot, a + u * (b - a))
                if not ok[:, moving].all():
                    raise ValueError("a foot's straight path leaves its workspace")
                step = np.abs(np.diff(np.concatenate([start[None], q]), axis=0))[:, moving].max()
                if step <= max_step:
                    break
                ticks = math.ceil(ticks * step / max_step)
            for row in q:
                angles = start.copy()
                angles[moving] = row[moving]
                self.add(body, angles, contact)

    def trajectory(self) -> Trajectory:
        body = np.array([r[0] for r in self.rows])
        angles = np.array([r[1] for r in self.rows])
        contact = np.array([r[2] for r in self.rows])
        return complete(self.robot, self.dt, body, angles, contact)


def complete(robot: Robot, dt: float, body: np.ndarray, angles: np.ndarray,
              contact: np.ndarray) -> Trajectory:
    """Build a trajectory from rows of body poses, angles and contacts (feet, margin, ...)."""
    feet = body[:, None, :3] + np.einsum("tij,tlj->tli", rotation(body), forward(robot, angles))
    margin = support_margin(feet, contact, body[:, :2])
    return Trajectory(np.arange(body.shape[0]) * dt, body, feet, contact, angles, margin,
                      body_twists(body, dt), swing_phases(contact))


def _raise_body(robot: Robot, dt: float, record: _Recorder, ready: np.ndarray,
                angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Raise the body from the ground to the standing height over ``ready``, at servo speed."""
    body = np.zeros(6)
    every = np.ones(robot.n_legs, dtype=np.bool_)
    max_step = robot.servo_speed * dt
    while body[2] < robot.stand_height:
        low, high = 0.0, robot.stand_height - body[2]
        for attempt in range(_BISECTIONS + 1):
            dz = high if attempt == 0 else 0.5 * (low + high)
            q, ok = inverse(robot, ready - [0.0, 0.0, body[2] + dz])
            if ok.all() and np.abs(q - angles).max() <= max_step:
                low, best = dz, q
                if attempt == 0:
                    break
            else:
                high = dz
        if low == 0.0:
            raise ValueError("the body cannot be raised over the ready stance of this robot")
        body[2] = robot.stand_height if low == robot.stand_height - body[2] else body[2] + low
        angles = best
        record.add(body, angles, every)
    return body, angles


def _step_in(robot: Robot, record: _Recorder, body: np.ndarray, ready: np.ndarray,
             angles: np.ndarray) -> None:
    """Step each foot in from its ready point to its neutral point, one at a time."""
    n = robot.n_legs
    lift = np.array([0.0, 0.0, _clearance(robot)])
    contact = np.ones(n, dtype=np.bool_)
    for leg in lift_sequence(n):
        foot = ready[leg] - [0.0, 0.0, body[2]]
        waypoints = [foot, foot + lift, robot.neutral_feet[leg] + lift, robot.neutral_feet[leg]]
        legs = np.tile(robot.neutral_feet, (len(waypoints), 1, 1))
        legs[:, leg] = waypoints
        q, ok = inverse(robot, legs)
        if not ok[:, leg].all():
            raise ValueError(f"leg {leg} cannot step in to its neutral point")
        path = np.repeat(angles[None], len(waypoints), axis=0)
        path[:, leg] = q[:, leg]
        moving = np.zeros(n, dtype=np.bool_)
        moving[leg] = True
        contact[leg] = False
        # straight up off the ground, over in joint space, straight down onto it
        try:
            record.foot_moves(body, legs[:2], contact, moving)
            record.joint_moves(body, path[1:3], contact, moving)
            record.foot_moves(body, legs[2:], contact, moving)
        except ValueError:
            raise ValueError(f"leg {leg} cannot step in to its neutral point") from None
        contact[leg] = True
        record.rows[-1][2][leg] = True
        angles = record.rows[-1][1]


def _ready_stance(robot: Robot) -> np.ndarray:
    """Feet on the ground around the body at rest, ``READY_REACH`` of the reach out."""
    mount = np.stack([np.cos(robot.mount_angles), np.sin(robot.mount_angles)], axis=1)
    ready = np.zeros((robot.n_legs, 3))
    ready[:, :2] = (robot.hip_positions[:, :2]
                    + READY_REACH * (robot.coxa + robot.femur + robot.tibia) * mount)
    return ready


def stand_up(robot: Robot, angles: ArrayLike, dt: float = 0.01) -> Trajectory:
    """Stand up from the body resting on flat ground to the planner's standing pose.

    The body starts at the world origin with ``z = 0`` (resting on the ground
    at ``z = 0``), the legs at ``angles``. All legs move together (the body
    rests on the ground, so no margin is needed) to a ready stance, feet on the
    ground around the body and in reach at every body height up to standing;
    the body is raised to ``robot.stand_height`` over them; then the feet
    step in, one at a time, to their neutral points. Every move goes at most
    at ``robot.servo_speed``, inside the joint limits, and no foot goes below
    the ground. The last row is the state a new :class:`Planner` starts from,
    so walking can go on from it. ``velocity`` is the body's horizontal twist
    (zero: it only rises) and ``phase`` each foot's progress through its time
    in the air.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (n_legs, 3)
        Joint angles at power-up: inside the limits, every foot at or above the
        ground (body frame ``z >= 0``).
    dt : float, default 0.01
        Tick, seconds.

    Returns
    -------
    Trajectory
        One row per tick, the resting state first.

    Raises
    ------
    ValueError
        If ``angles`` are malformed, outside the limits or put a foot below the
        ground, or no ready stance or ground-clearing path exists for this robot.
    """
    robot = check_robot(robot)
    dt = positive(dt, "dt")
    start = _as_rest_angles(robot, angles)
    n = robot.n_legs
    ready = _ready_stance(robot)
    above = ready + [0.0, 0.0, _clearance(robot)]
    q_ready, ok_ready = inverse(robot, ready)
    q_above, ok_above = inverse(robot, above)
    if not (ok_ready.all() and ok_above.all()):
        raise ValueError("no ready stance in reach with the body on the ground for this robot")
    resting = np.zeros(6)
    air = np.zeros(n, dtype=np.bool_)
    record = _Recorder(robot, dt, resting, start, air)
    # legs to the ready stance: over it, then down onto the ground
    path = _ground_path(robot, start, q_above, np.zeros(n))
    if path is None:
        raise ValueError("no path from these angles to the ready stance keeps the feet "
                         "above the ground")
    every = np.ones(n, dtype=np.bool_)
    record.joint_moves(resting, path, air, every)
    record.foot_moves(resting, np.stack([above, ready]), air, every)
    record.rows[-1][2][:] = True
    body, angles_now = _raise_body(robot, dt, record, ready, q_ready)
    _step_in(robot, record, body, ready, angles_now)
    return record.trajectory()


def sit_down(robot: Robot, angles: ArrayLike | None = None, dt: float = 0.01) -> Trajectory:
    """Sit down from the planner's standing pose: :func:`stand_up` played backwards.

    Parameters
    ----------
    robot : Robot
    angles : array-like, shape (n_legs, 3), optional
        Joint angles to end at with the body resting on the ground (feet at or
        above it); by default each foot just over its ready point.
    dt : float, default 0.01
        Tick, seconds.

    Returns
    -------
    Trajectory
        One row per tick, the standing state first, the body resting on the
        ground at ``z = 0`` last.

    Raises
    ------
    ValueError
        As :func:`stand_up`.
    """
    robot = check_robot(robot)
    dt = positive(dt, "dt")
    if angles is None:
        rest = _ready_stance(robot)
        rest[:, 2] = _clearance(robot)
        angles = inverse(robot, rest)[0]
    up = stand_up(robot, angles, dt)
    body, angles_down, contact = (np.ascontiguousarray(a[::-1])
                                  for a in (up.body, up.angles, up.contact))
    return complete(robot, dt, body, angles_down, contact)


def placed(frames: Trajectory, x: float, y: float, yaw: float) -> Trajectory:
    """``frames`` worked out at the world origin, moved to ``(x, y)`` and turned by ``yaw``.

    Parameters
    ----------
    frames : Trajectory
        From :func:`stand_up` or :func:`sit_down` (or any trajectory).
    x, y, yaw : float
        Where its origin goes in the world, metres and radians.

    Returns
    -------
    Trajectory
        The same motion there: bodies and feet moved, angles, contacts,
        margins, twists (body frame) and phases unchanged.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    body = frames.body.copy()
    body[:, 0] = x + c * frames.body[:, 0] - s * frames.body[:, 1]
    body[:, 1] = y + s * frames.body[:, 0] + c * frames.body[:, 1]
    body[:, 5] += yaw
    feet = frames.feet.copy()
    feet[..., 0] = x + c * frames.feet[..., 0] - s * frames.feet[..., 1]
    feet[..., 1] = y + s * frames.feet[..., 0] + c * frames.feet[..., 1]
    return Trajectory(frames.t, body, feet, frames.contact, frames.angles, frames.margin,
                      frames.velocity, frames.phase)
