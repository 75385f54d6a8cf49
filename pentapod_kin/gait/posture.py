"""Posture: standing, sitting down and standing up again, as one state machine over a planner.

:class:`PostureMachine` owns a :class:`~pentapod_kin.gait.Planner` and plays
the posture changes a remote user asks for, one row per tick, in the world
frame (the robot never jumps):

- *standing*: the planner walks;
- *sit*: once the body has stopped with every foot down, the feet step in
  one at a time to their neutral points (the foot lifted is the one whose
  lift leaves the largest margin, at least ``min_margin``), then
  :func:`~pentapod_kin.gait.sit_down` plays, placed where the robot stands;
- *stand*: :func:`~pentapod_kin.gait.stand_up` plays from the sat angles,
  and a new planner with the same settings starts (``start_pose``) where it
  ends.

Sitting needs flat ground at ``z = 0`` and no disabled legs (the sit-down
starts from the five-legged standing pose); otherwise a sit request is
refused (it only stops).
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from dataclasses import replace
from enum import IntEnum

import numpy as np

from ..kinematics import forward, inverse
from ..terrain import is_flat
from .planner import Planner
from .stability import support_margin
from .standing import complete, placed, servo_steps, sit_down, stand_up
from .state import GaitState, Trajectory

__all__ = ["Posture", "PostureMachine", "steps_to_neutral"]

#: How closely the body must be level at ``stand_height``, and the sit-down's
#: first row match the standing pose, for sitting (m, rad).
_POSE_TOL = 1e-9

#: A foot this close to its neutral point (metres) does not step in before sitting.
_AT_NEUTRAL = 1e-6


class Posture(IntEnum):
    """What the body is doing (:attr:`PostureMachine.posture`)."""

    #: Standing or walking: the gait planner runs.
    STANDING = 0
    #: Feet stepping in to their neutral points, then :func:`gait.sit_down` playing.
    SITTING_DOWN = 1
    #: Resting on the ground, body ``z = 0``.
    SITTING = 2
    #: :func:`gait.stand_up` playing; a new planner takes over at its end.
    STANDING_UP = 3


def steps_to_neutral(planner: Planner, state: GaitState) -> Trajectory | None:
    """Step each foot of a stopped, level robot in to its neutral point, one at a time.

    Worked at the world origin (``state``'s body moved there, yaw 0): each
    foot is lifted by the planner's ``lift_height``, carried over its neutral
    point and put down, each joint at most at ``servo_speed``; the foot
    lifted is the one whose lift leaves the largest margin, which must be at
    least ``min_margin``.

    Returns
    -------
    Trajectory or None
        Rows from ``state`` (first) to every foot at its neutral point; None
        if no such order exists, or a foot would leave its workspace or touch
        the ground on the way.
    """
    robot, dt = planner.robot, planner.dt
    n = robot.n_legs
    height = robot.stand_height
    c, s = math.cos(state.body[5]), math.sin(state.body[5])
    relative = state.feet - state.body[:3]
    feet = relative.copy()
    feet[:, 0] = c * relative[:, 0] + s * relative[:, 1]
    feet[:, 1] = -s * relative[:, 0] + c * relative[:, 1]
    angles = state.angles.copy()
    lift = np.array([0.0, 0.0, planner.lift_height])
    contact = np.ones(n, dtype=np.bool_)
    max_step = robot.servo_speed * dt
    rows = [(angles.copy(), contact.copy())]
    away = [leg for leg in range(n)
            if np.linalg.norm(feet[leg] - robot.neutral_feet[leg]) > _AT_NEUTRAL]
    while away:
        margins = []
        for leg in away:
            contact[leg] = False
            margins.append(float(support_margin(feet, contact, np.zeros(2))))
            contact[leg] = True
        best = int(np.argmax(margins))
        if margins[best] < planner.min_margin:
            return None
        leg = away.pop(best)
        waypoints = np.repeat(feet[None], 4, axis=0)
        waypoints[:, leg] = (feet[leg], feet[leg] + lift, robot.neutral_feet[leg] + lift,
                             robot.neutral_feet[leg])
        q, ok = inverse(robot, waypoints)
        if not ok[:, leg].all():
            return None
        q[0, leg] = angles[leg]
        contact[leg] = False
        moves = [row for a, b in itertools.pairwise(q[:, leg])
                 for row in servo_steps(a, b, max_step)]
        for k, leg_angles in enumerate(moves, start=1):
            angles[leg] = leg_angles
            feet[leg] = forward(robot, angles)[leg]
            if k == len(moves):
                contact[leg] = True
            elif feet[leg, 2] < -height - _POSE_TOL:
                return None
            rows.append((angles.copy(), contact.copy()))
    body = np.tile([0.0, 0.0, height, 0.0, 0.0, 0.0], (len(rows), 1))
    return complete(robot, dt, body, np.array([r[0] for r in rows]),
                    np.array([r[1] for r in rows]))


class PostureMachine:
    """A planner that can also sit down and stand up, one :meth:`tick` per ``dt``.

    Parameters
    ----------
    planner : Planner
        The planner that walks; it must not have stepped yet. After each
        stand-up a new one with the same robot, ``dt``, params, terrain and
        disabled legs takes over where the robot stands.

    Attributes
    ----------
    planner : Planner
        The planner walking now.
    posture : Posture
        What the body is doing.
    sit_refusals : int
        Sit requests that could only stop (see the module docstring).
    """

    def __init__(self, planner: Planner) -> None:
        if not isinstance(planner, Planner):
            raise TypeError(f"planner must be a pentapod_kin.gait.Planner, got "
                            f"{type(planner).__name__}")
        self.planner = planner
        self.posture = Posture.STANDING
        self.sit_refusals = 0
        self.state = planner.state
        self._sit_frames = self._sit_down_frames()
        self._sit_wanted = False
        self._rows: deque[GaitState] = deque()

    @property
    def can_sit(self) -> bool:
        """Whether a sit request sits this planner's robot down."""
        return self._sit_frames is not None

    @property
    def sitting_wanted(self) -> bool:
        """True from an accepted sit request until a stand request."""
        return self._sit_wanted

    def sit(self) -> bool:
        """Ask to sit down once stopped; False (and counted) if this robot cannot sit."""
        if not self.can_sit:
            self.sit_refusals += 1
            return False
        self._sit_wanted = True
        return True

    def stand(self) -> None:
        """Ask to stand (up, if sitting); walking goes on once standing."""
        self._sit_wanted = False

    def tick(self, command: np.ndarray | None, t: float,
             pose: np.ndarray | None = None) -> GaitState:
        """Advance one ``dt``: walk on ``command`` (None: no fresh one) or play a posture row.

        ``t`` is the time stamped on the state returned; ``pose`` is the body's
        pose offset for :meth:`Planner.step` (None keeps the last). A posed
        body is brought back to a zero offset before it sits down.
        """
        if self.posture is Posture.SITTING and not self._sit_wanted:
            self._queue(Posture.STANDING_UP,
                        stand_up(self.planner.robot, self.state.angles, self.planner.dt),
                        self._origin())
        if self._rows:
            self.state = replace(self._rows.popleft(), t=t)
            if not self._rows:
                self._sequence_done()
        elif self.posture is Posture.STANDING:
            posed = self.state.pose_offset.any()
            if self._sit_wanted and posed:
                pose = np.zeros(6)
            state = (self.planner.step(command) if pose is None
                     else self.planner.step(command, pose=pose))
            self.state = replace(state, t=t)
            if (self._sit_wanted and self.state.contact.all() and not self.state.velocity.any()
                    and not self.state.pose_offset.any()):
                self._begin_sitting()
        else:
            self.state = replace(self.state, t=t)
        return self.state

    def _sit_down_frames(self) -> Trajectory | None:
        """:func:`sit_down` at this planner's ``dt`` at the origin, or None if it cannot sit."""
        planner = self.planner
        robot = planner.robot
        if not is_flat(planner.terrain) or planner.disabled_legs:
            return None
        try:
            frames = sit_down(robot, dt=planner.dt)
        except ValueError:
            return None
        standing = np.array([0.0, 0.0, robot.stand_height, 0.0, 0.0, 0.0])
        angles, ok = inverse(robot, robot.neutral_feet)
        matches = ok.all() and all(np.allclose(a, b, rtol=0.0, atol=_POSE_TOL) for a, b in (
            (frames.body[0], standing), (frames.angles[0], angles)))
        return frames if matches else None

    def _begin_sitting(self) -> None:
        """Queue the steps in to the neutral stance and the sit-down, placed where the robot is."""
        body = self.state.body
        robot = self.planner.robot
        level = (abs(body[2] - robot.stand_height) <= _POSE_TOL
                 and abs(body[3]) <= _POSE_TOL and abs(body[4]) <= _POSE_TOL)
        steps = steps_to_neutral(self.planner, self.state) if level else None
        if steps is None or self._sit_frames is None:
            self.sit_refusals += 1
            self._sit_wanted = False
            return
        origin = self._origin()
        self._queue(Posture.SITTING_DOWN, steps, origin)
        self._queue(Posture.SITTING_DOWN, self._sit_frames, origin)

    def _origin(self) -> np.ndarray:
        """``(x, y, yaw)`` of the body now."""
        return self.state.body[[0, 1, 5]]

    def _queue(self, posture: Posture, frames: Trajectory, origin: np.ndarray) -> None:
        """Play ``frames`` (worked at the world origin) after their first row, placed at ``origin``.

        ``origin`` is ``(x, y, yaw)`` of the body where the posture change starts.
        """
        self.posture = posture
        world = placed(frames, *origin)
        self._rows.extend(world.row(k) for k in range(1, frames.t.size))
        if not self._rows:
            self._sequence_done()

    def _sequence_done(self) -> None:
        if self.posture is Posture.SITTING_DOWN:
            self.posture = Posture.SITTING
        elif self.posture is Posture.STANDING_UP:
            old = self.planner
            self.planner = Planner(old.robot, old.dt, params=old.params, terrain=old.terrain,
                                   disabled_legs=old.disabled_legs, start_pose=self.state.body)
            self.posture = Posture.STANDING
