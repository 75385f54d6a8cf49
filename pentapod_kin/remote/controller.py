"""The controller: remote commands in, one gait tick out.

:class:`Controller` holds only the link's concerns: it takes decoded
commands, applies their modes (walk, stop, sit, stand), clips the walk
velocity to what the robot may do, and passes "no fresh command" to the
planner's watchdog when a tick brings none. Walking, sitting down and
standing up again are the gait package's
(:class:`~pentapod_kin.gait.PostureMachine`), which the controller drives.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._scalars import positive
from ..gait import GaitState, Planner, Posture, PostureMachine
from .frame import Command, Mode
from .pose_frame import PoseCommand

__all__ = ["Controller", "Posture"]

#: Slack on the watchdog's time comparison, seconds (as the planner's).
_TIME_TOL = 1e-9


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
    Sit also sits down (:class:`~pentapod_kin.gait.PostureMachine`: the feet
    step in to their neutral points once the body has stopped, then
    :func:`~pentapod_kin.gait.sit_down` plays, placed where the robot is);
    walk frames while sitting, sitting down or standing up are ignored
    (counted in :attr:`ignored_walks`). A stand command then plays
    :func:`~pentapod_kin.gait.stand_up`, and a new planner with the same
    settings walks on from where the robot stood up. Every state is in the
    world frame, so the robot never jumps. Sitting needs flat ground at
    ``z = 0`` and no disabled legs; otherwise a sit command only stops
    (counted in :attr:`sit_refusals`).

    Parameters
    ----------
    planner : pentapod_kin.gait.Planner
        A planner that has not stepped yet.
    max_speed : float, default 0.2
        Largest translation speed passed on, m/s.
    max_turn_rate : float, default 1.0
        Largest ``|wz|`` passed on, rad/s.

    Raises
    ------
    TypeError
        If ``planner`` is not a Planner.
    ValueError
        If a limit is not a positive finite number.
    """

    def __init__(self, planner: Planner, *, max_speed: float = 0.2,
                 max_turn_rate: float = 1.0) -> None:
        self.max_speed = positive(max_speed, "max_speed")
        self.max_turn_rate = positive(max_turn_rate, "max_turn_rate")
        self.body = PostureMachine(planner)
        self.dt = float(planner.dt)
        #: Mode of the last command (stand until one arrives).
        self.mode = Mode.STAND
        #: True after stop or sit until a stand command.
        self.latched = False
        #: The clipped velocity last sent to the planner, ``(vx, vy, wz)``.
        self.target = np.zeros(3)
        #: Ticks since the last fresh command.
        self.ticks_since_command = 0
        #: Walk frames that arrived while sitting, sitting down or standing up.
        self.ignored_walks = 0
        #: Time since the controller started, seconds.
        self.t = 0.0
        #: The body pose offset last received, ``(dx, dy, dz, roll, pitch, yaw)``.
        self.pose = np.zeros(6)
        self._fresh = False
        self._fresh_pose = False

    @property
    def planner(self) -> Planner:
        """The planner walking now (a new one after each stand-up)."""
        return self.body.planner

    @property
    def posture(self) -> Posture:
        """What the body is doing."""
        return self.body.posture

    @property
    def state(self) -> GaitState:
        """The robot's state after the last tick, world frame."""
        return self.body.state

    @property
    def sit_refusals(self) -> int:
        """Sit commands that could only stop (see the class docstring)."""
        return self.body.sit_refusals

    @property
    def can_sit(self) -> bool:
        """Whether a sit command sits this planner's robot down."""
        return self.body.can_sit

    @property
    def command_timeout(self) -> float:
        """The planner's watchdog timeout, seconds."""
        return float(self.planner.command_timeout)

    @property
    def timed_out(self) -> bool:
        """True once the planner's ``command_timeout`` has passed without a fresh command."""
        return self.ticks_since_command * self.dt >= self.command_timeout - _TIME_TOL

    def submit(self, command: Command) -> None:
        """Hand over a decoded command: its mode now, its velocity at the next tick."""
        self.mode = command.mode
        if command.mode == Mode.STAND:
            self.latched = False
            self.body.stand()
        elif command.mode == Mode.STOP:
            self.latched = True
        elif command.mode == Mode.SIT:
            self.latched = True
            self.body.sit()
        elif self.body.sitting_wanted or self.posture is not Posture.STANDING:
            self.ignored_walks += 1
        walking = command.mode == Mode.WALK and not self.latched
        self.target = self.clip(command.velocity) if walking else np.zeros(3)
        self._fresh = True

    def submit_pose(self, command: PoseCommand) -> None:
        """Hand over a decoded pose frame: the planner aims at its offset from the next tick.

        The planner clips the offset to what the robot can reach (and brings
        the body back level before sitting down); the offset reached is the
        state's ``pose_offset``.
        """
        self.pose = np.array(command.offset, dtype=np.float64)
        self._fresh_pose = True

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
        posed, self._fresh_pose = self._fresh_pose, False
        self.ticks_since_command = 0 if fresh else self.ticks_since_command + 1
        self.t += self.dt
        return self.body.tick(self.target if fresh else None, self.t,
                              self.pose if posed else None)
