"""The controller: remote commands in, one gait planner step per tick out.

:class:`Controller` feeds the decoded commands to a gait planner at the
planner's ``dt``, clips them to what the robot can do, passes "no fresh
command" to the planner's watchdog (which stops the robot when commands stop
coming), and sits the robot down and stands it up again (:class:`Posture`).
"""

from __future__ import annotations

import copy
import itertools
import math
from collections import deque
from dataclasses import replace
from enum import IntEnum
from typing import Any

import numpy as np

from .._scalars import positive
from ..gait import GaitState, Trajectory, sit_down, stand_up, support_margin
from ..kinematics import forward, inverse
from ..terrain import flat
from .frame import Command, Mode

__all__ = ["Controller", "Posture"]


class Posture(IntEnum):
    """What the body is doing (:attr:`Controller.posture`)."""

    #: Standing or walking: the gait planner runs.
    STANDING = 0
    #: Feet stepping in to their neutral points, then :func:`gait.sit_down` playing.
    SITTING_DOWN = 1
    #: Resting on the ground, body ``z = 0``.
    SITTING = 2
    #: :func:`gait.stand_up` playing; a fresh planner takes over at its end.
    STANDING_UP = 3


#: Slack on the watchdog's time comparison, seconds (as the planner's).
_TIME_TOL = 1e-9

#: How closely the body must be level at ``stand_height``, and the planner's
#: start state match :func:`gait.sit_down`'s first row, for sitting (m, rad).
_POSE_TOL = 1e-9

#: A foot this close to its neutral point (metres) does not step in before sitting.
_AT_NEUTRAL = 1e-6


def _placed(origin: np.ndarray, body: np.ndarray,
            feet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``body`` (6,) and ``feet`` (n_legs, 3) given in a frame at ``origin``, in the world.

    ``origin`` is ``(x, y, yaw)`` of that frame in the world.
    """
    x, y, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    world_body = body.copy()
    world_body[:2] = x + c * body[0] - s * body[1], y + s * body[0] + c * body[1]
    world_body[5] += yaw
    world_feet = feet.copy()
    world_feet[:, 0] = x + c * feet[:, 0] - s * feet[:, 1]
    world_feet[:, 1] = y + s * feet[:, 0] + c * feet[:, 1]
    return world_body, world_feet


def _rows_after_first(frames: Trajectory) -> list[GaitState]:
    """Return the rows of ``frames`` after its first (the state the robot is already in)."""
    return [GaitState(0.0, frames.body[k], frames.feet[k], frames.contact[k], frames.angles[k],
                      float(frames.margin[k]), frames.velocity[k], frames.phase[k])
            for k in range(1, frames.t.size)]


class Controller:
    """Feeds remote commands to a gait planner, one :meth:`tick` per ``planner.dt``.

    A submitted command's mode takes effect at once (a stop or sit is never
    lost behind a walk frame in the same tick); at the next tick the planner's
    step gets the newest walk velocity, clipped to ``max_speed`` (length of
    ``(vx, vy)``, direction kept) and ``max_turn_rate``. A tick without a
    fresh command passes "no fresh command" (``step(None)``) to the planner's
    watchdog, which goes on with the last command for the planner's
    ``command_timeout`` and then stops the body with every foot down: a lost
    link stops the robot.

    Stop and sit latch: walk commands are held at zero until a stand command.
    Sit also sits down: once the body has stopped with every foot down, the
    feet step in one at a time to their neutral points (the standing pose a
    new planner starts from; the foot lifted is the one that leaves the largest
    stability margin, at least the planner's ``min_margin``), then
    :func:`pentapod_kin.gait.sit_down` plays one row per tick down to the body
    resting on the ground. Walk frames while sitting are ignored (counted in
    :attr:`ignored_walks`). A stand command then plays
    :func:`pentapod_kin.gait.stand_up` from the sat angles, and a fresh copy of
    the planner as it was handed over walks on from its last row.

    :func:`~pentapod_kin.gait.sit_down` and :func:`~pentapod_kin.gait.stand_up`
    work at the world origin, and a planner always starts there; the
    controller places them, and each planner after a stand-up, where the robot
    sat: every state it returns is in the world frame (the first planner's),
    so the robot never jumps. Sitting needs flat ground at ``z = 0`` and a
    planner that starts in the standing pose of ``sit_down`` (no disabled
    legs); otherwise a sit command only stops (counted in :attr:`sit_refusals`).

    Parameters
    ----------
    planner : pentapod_kin.gait.Planner
        A planner that has not stepped yet (a copy of it is kept for each
        stand-up).
    max_speed : float, default 0.2
        Largest translation speed passed on, m/s.
    max_turn_rate : float, default 1.0
        Largest ``|wz|`` passed on, rad/s.

    Raises
    ------
    ValueError
        If a limit is not a positive finite number.
    """

    def __init__(self, planner: Any, *, max_speed: float = 0.2,
                 max_turn_rate: float = 1.0) -> None:
        self.max_speed = positive(max_speed, "max_speed")
        self.max_turn_rate = positive(max_turn_rate, "max_turn_rate")
        self.planner = planner
        self.dt = float(planner.dt)
        #: Mode of the last command (stand until one arrives).
        self.mode = Mode.STAND
        #: True after stop or sit until a stand command.
        self.latched = False
        #: What the body is doing.
        self.posture = Posture.STANDING
        #: The clipped velocity last sent to the planner, ``(vx, vy, wz)``.
        self.target = np.zeros(3)
        #: Ticks since the last fresh command.
        self.ticks_since_command = 0
        #: Walk frames that arrived while sitting, sitting down or standing up.
        self.ignored_walks = 0
        #: Sit frames that could only stop (see the class docstring).
        self.sit_refusals = 0
        #: ``(x, y, yaw)`` in the world of the current planner's origin.
        self.origin = np.zeros(3)
        #: Time since the controller started, seconds.
        self.t = 0.0
        self._start = copy.deepcopy(planner)
        self._sit_frames = self._sit_down_frames()
        self._sit_wanted = False
        self._rows: deque[GaitState] = deque()
        self._fresh = False
        self.state = self._world(planner.state)

    @property
    def command_timeout(self) -> float:
        """The planner's watchdog timeout, seconds."""
        return float(self.planner.command_timeout)

    @property
    def timed_out(self) -> bool:
        """True once the planner's ``command_timeout`` has passed without a fresh command."""
        return self.ticks_since_command * self.dt >= self.command_timeout - _TIME_TOL

    @property
    def can_sit(self) -> bool:
        """Whether a sit command sits this planner's robot down (see the class docstring)."""
        return self._sit_frames is not None

    def submit(self, command: Command) -> None:
        """Hand over a decoded command: its mode now, its velocity at the next tick."""
        self._apply(command)
        self._fresh = True

    def clip(self, velocity: Any) -> np.ndarray:
        """``velocity`` limited to ``max_speed`` and ``max_turn_rate``.

        Parameters
        ----------
        velocity : array-like, shape (3,)
            ``(vx, vy, wz)``, body frame.

        Returns
        -------
        ndarray, shape (3,)
            The same direction of translation at most ``max_speed`` long, and
            ``wz`` clamped to ``[-max_turn_rate, max_turn_rate]``.
        """
        v = np.array(velocity, dtype=np.float64)
        speed = math.hypot(v[0], v[1])
        if speed > self.max_speed:
            v[:2] *= self.max_speed / speed
        v[2] = min(max(v[2], -self.max_turn_rate), self.max_turn_rate)
        return v

    def tick(self) -> GaitState:
        """Advance one ``dt``; returns the robot's state in the world frame."""
        fresh, self._fresh = self._fresh, False
        self.ticks_since_command = 0 if fresh else self.ticks_since_command + 1
        self.t += self.dt
        if self.posture is Posture.SITTING and not self._sit_wanted:
            self._queue(Posture.STANDING_UP, _rows_after_first(
                stand_up(self.planner.robot, self.state.angles, self.dt)))
        if self._rows:
            self.state = replace(self._rows.popleft(), t=self.t)
            if not self._rows:
                self._sequence_done()
        elif self.posture is Posture.STANDING:
            self.state = self._world(self.planner.step(self.target if fresh else None))
            if self._sit_wanted and self.state.contact.all() and not self.state.velocity.any():
                self._begin_sitting()
        else:
            self.state = replace(self.state, t=self.t)
        return self.state

    def _apply(self, command: Command) -> None:
        self.mode = command.mode
        if command.mode == Mode.STAND:
            self.latched = False
            self._sit_wanted = False
        elif command.mode == Mode.STOP:
            self.latched = True
        elif command.mode == Mode.SIT:
            self.latched = True
            if self.can_sit:
                self._sit_wanted = True
            else:
                self.sit_refusals += 1
        elif self._sit_wanted or self.posture is not Posture.STANDING:
            self.ignored_walks += 1
        walking = command.mode == Mode.WALK and not self.latched
        self.target = self.clip(command.velocity) if walking else np.zeros(3)

    def _world(self, state: GaitState) -> GaitState:
        body, feet = _placed(self.origin, state.body, state.feet)
        return replace(state, t=self.t, body=body, feet=feet)

    def _sit_down_frames(self) -> Trajectory | None:
        """:func:`gait.sit_down` at this planner's ``dt``, or None if it cannot sit."""
        terrain = getattr(self._start, "terrain", None)
        if not (isinstance(terrain, type(flat())) and terrain(0.0, 0.0) == 0.0):
            return None
        try:
            frames = sit_down(self._start.robot, dt=self.dt)
        except ValueError:
            return None
        start = self._start.state
        matches = all(np.allclose(a, b, rtol=0.0, atol=_POSE_TOL) for a, b in (
            (frames.body[0], start.body), (frames.feet[0], start.feet),
            (frames.angles[0], start.angles)))
        return frames if matches else None

    def _begin_sitting(self) -> None:
        """Queue the steps in to the neutral stance and the sit-down, placed where the robot is."""
        body = self.state.body
        robot = self.planner.robot
        level = (abs(body[2] - robot.stand_height) <= _POSE_TOL
                 and abs(body[3]) <= _POSE_TOL and abs(body[4]) <= _POSE_TOL)
        origin = np.array([body[0], body[1], body[5]])
        c, s = math.cos(origin[2]), math.sin(origin[2])
        relative = self.state.feet - [body[0], body[1], body[2]]
        feet_body = relative.copy()
        feet_body[:, 0] = c * relative[:, 0] + s * relative[:, 1]
        feet_body[:, 1] = -s * relative[:, 0] + c * relative[:, 1]
        steps = self._steps_to_neutral(feet_body, self.state.angles) if level else None
        if steps is None:
            self.sit_refusals += 1
            self._sit_wanted = False
            return
        self.origin = origin
        self._queue(Posture.SITTING_DOWN, steps + _rows_after_first(self._sit_frames))

    def _steps_to_neutral(self, feet_body: np.ndarray,
                          angles: np.ndarray) -> list[GaitState] | None:
        """Return rows (body at the origin) stepping each foot in to its neutral point, or None.

        One foot at a time: lifted by the planner's ``lift_height``, carried
        over its neutral point and put down, each joint at most at
        ``servo_speed``; the foot lifted is the one whose lift leaves the
        largest margin, which must be at least ``min_margin``. None if no such
        order exists or a foot would leave its workspace or touch the ground
        on the way.
        """
        robot = self.planner.robot
        n = robot.n_legs
        height = robot.stand_height
        lift = np.array([0.0, 0.0, self.planner.lift_height])
        body = np.array([0.0, 0.0, height, 0.0, 0.0, 0.0])
        feet, angles = feet_body.copy(), angles.copy()
        contact = np.ones(n, dtype=np.bool_)
        max_step = robot.servo_speed * self.dt
        rows: list[GaitState] = []
        away = [leg for leg in range(n)
                if np.linalg.norm(feet[leg] - robot.neutral_feet[leg]) > _AT_NEUTRAL]
        while away:
            margins = []
            for leg in away:
                contact[leg] = False
                margins.append(float(support_margin(feet, contact, np.zeros(2))))
                contact[leg] = True
            best = int(np.argmax(margins))
            if margins[best] < self.planner.min_margin:
                return None
            leg = away.pop(best)
            waypoints = np.repeat(feet[None], 4, axis=0)
            waypoints[:, leg] = (feet[leg], feet[leg] + lift, robot.neutral_feet[leg] + lift,
                                 robot.neutral_feet[leg])
            q, ok = inverse(robot, waypoints)
            if not ok[:, leg].all():
                return None
            q[0, leg] = angles[leg]
            path = q[:, leg]
            contact[leg] = False
            moves = []
            for a, b in itertools.pairwise(path):
                ticks = max(1, math.ceil(np.abs(b - a).max() / max_step - _TIME_TOL))
                moves.extend(a + (b - a) * (k / ticks) for k in range(1, ticks + 1))
            for k, leg_angles in enumerate(moves, start=1):
                angles[leg] = leg_angles
                feet[leg] = forward(robot, angles)[leg]
                if k == len(moves):
                    contact[leg] = True
                elif feet[leg, 2] < -height - _POSE_TOL:
                    return None
                phase = np.zeros(n)
                phase[leg] = 0.0 if contact[leg] else k / len(moves)
                rows.append(GaitState(0.0, body.copy(), feet + body[:3], contact.copy(),
                                      angles.copy(), float(support_margin(feet, contact,
                                                                          np.zeros(2))),
                                      np.zeros(3), phase))
        return rows

    def _queue(self, posture: Posture, rows: list[GaitState]) -> None:
        """Play ``rows`` (frame at :attr:`origin`), one per tick, in ``posture``."""
        self.posture = posture
        self._rows.extend(self._world(row) for row in rows)
        if not self._rows:
            self._sequence_done()

    def _sequence_done(self) -> None:
        if self.posture is Posture.SITTING_DOWN:
            self.posture = Posture.SITTING
        elif self.posture is Posture.STANDING_UP:
            self.planner = copy.deepcopy(self._start)
            self.posture = Posture.STANDING
