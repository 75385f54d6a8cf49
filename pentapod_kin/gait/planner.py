"""The planner: one tick of the walk, orchestrated.

Per tick (:meth:`Planner.step`), data flows one way:

1. the command watchdog picks the command to follow (a fresh one, the last
   one until it times out, or a stop);
2. measured contacts (if given) touch down feet that feel the ground;
3. a changed command re-plans the footholds of young swings;
4. the stepping strategy (:mod:`~pentapod_kin.gait.stepping`,
   :mod:`~pentapod_kin.gait.crawl`) lifts the legs due, and gives the body
   twist to ask for;
5. on uneven ground the body's height and attitude settle towards the plane
   of the feet (:mod:`~pentapod_kin.gait.ground`);
6. the body kernel (:mod:`~pentapod_kin.gait.body_motion`) moves the body as
   far along that twist (capped first by ``max_acceleration``, if set; and
   its pose offset towards the one asked, :mod:`~pentapod_kin.gait.posing`)
   as every limit allows;
7. the swing kernel (:mod:`~pentapod_kin.gait.swing`) advances every foot in
   the air as far as its servos allow;
8. the stability margin is taken (:mod:`~pentapod_kin.gait.stability`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._arrays import check_robot
from .._core._typed_call import TypedCall
from .._scalars import leg_indices, positive, real
from ..robot import Robot
from ..terrain import Terrain
from .body_motion import acceleration_scale, body_kernel, body_scratch
from .crawl import Crawl
from .footholds import Footholds
from .ground import Ground
from .inputs import as_command, as_contacts
from .level_tick import level_tick
from .params import GaitParams, ResolvedGaitParams
from .posing import Posing
from .rolling import roll_feet
from .stability import margin
from .start import place, stand_on_working_legs
from .state import GaitState
from .stepping import FreeGait, Stepping
from .swing import (
    hold_in_world,
    probe_down,
    sense_touchdown,
    swing_tick,
)
from .tilt import as_tilt, ease_heights, place_by_tilt
from .walk import BODY_ORIGIN, Walk
from .watchdog import CommandWatchdog

__all__ = ["Planner"]

#: The keyword options of :class:`Planner` (each a field of :class:`GaitParams`).
OPTIONS = ("min_margin", "lift_height", "foothold_margin", "lookahead", "min_swing_time",
           "attitude", "command_timeout", "touchdown_speed")


def _as_params(robot: Robot, params: Any, disabled: tuple[int, ...],
               options: dict[str, Any]) -> ResolvedGaitParams:
    if params is None:
        params = GaitParams.crawl() if disabled else GaitParams()
    elif not isinstance(params, GaitParams):
        raise TypeError(f"params must be a GaitParams, got {type(params).__name__}")
    given = {name: value for name, value in options.items() if value is not None}
    resolved = params.replace(**given).for_robot(robot) if given else params.for_robot(robot)
    if resolved.foot_radius is not None and resolved.foot_radius > robot.tibia:
        raise ValueError(f"foot_radius must be at most the tibia ({robot.tibia!r} m), got "
                         f"{resolved.foot_radius!r}")
    return resolved


class Planner:
    """Streaming holonomic free-gait planner: one :meth:`step` per control tick.

    By default the robot starts standing at the world origin (yaw 0, body at
    ``robot.stand_height`` above the ground) with every foot at its neutral
    point; ``start_pose`` starts it anywhere.

    Parameters
    ----------
    robot : Robot
    dt : float
        Control period, seconds.
    params : GaitParams, optional
        Every tunable of the gait (see :class:`GaitParams`); by default
        ``GaitParams()``, or ``GaitParams.crawl()`` with ``disabled_legs``.
    min_margin, lift_height, foothold_margin, lookahead, min_swing_time, attitude, \
command_timeout, touchdown_speed : optional
        The :class:`GaitParams` fields of those names, overriding ``params``.
    terrain : callable, optional
        Ground height ``height(x, y) -> z`` in the world frame, vectorised (see
        :mod:`pentapod_kin.terrain`); flat ground at ``z = 0`` by default. Feet
        are put down on it, swings clear it, and the body keeps
        ``robot.stand_height`` above the plane fitted to the footholds.
    disabled_legs : sequence of int, default ()
        Legs that do not work: each is held tucked up, clear of the ground,
        from the start (never in contact, its joints still), and the others
        crawl without it (:mod:`pentapod_kin.gait.crawl`). The crawl needs the
        coxas beside a gap to turn into it: give the robot from
        :meth:`Robot.for_disabled_legs
        <pentapod_kin.robot.Robot.for_disabled_legs>` (on the default limits
        it keeps every limit but hardly moves).
    start_pose : array-like, shape (6,), optional
        Where the body starts, ``(x, y, z, roll, pitch, yaw)`` in the world
        frame as :attr:`GaitState.body` reports it. A pose off the standing
        height or attitude settles towards the standing pose over the feet
        in the first ticks, at the settling speeds of :class:`GaitParams`
        and within the servo speed, before the body moves off.
    start_feet : array-like, shape (n_legs, 3), optional
        Where the feet start (world frame, all on the ground); by default
        the neutral feet put on the ground straight under ``start_pose``.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot, ``params`` not a GaitParams or
        ``terrain`` not callable.
    ValueError
        If an option is out of range, ``terrain`` does not give finite
        heights of the shape asked, a start foot is out of reach, or
        ``disabled_legs`` are not distinct leg indices or leave no statically
        stable gait (fewer than four working legs, say).

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.gait import Planner
    >>> planner = Planner(pk.Robot(), dt=0.01)
    >>> state = planner.step((0.1, 0.0, 0.0))
    >>> state.feet.shape, state.contact.shape
    ((5, 3), (5,))
    """

    def __init__(self, robot: Robot, dt: float, *, params: GaitParams | None = None,
                 min_margin: float | None = None, lift_height: float | None = None,
                 foothold_margin: float | None = None, lookahead: float | None = None,
                 min_swing_time: float | None = None, attitude: str | None = None,
                 command_timeout: float | None = None, touchdown_speed: float | None = None,
                 terrain: Terrain | None = None, disabled_legs: Iterable[int] = (),
                 start_pose: ArrayLike | None = None,
                 start_feet: ArrayLike | None = None) -> None:
        robot = check_robot(robot)
        self._robot = robot
        self._dt = positive(dt, "dt")
        self._disabled = leg_indices(disabled_legs, robot.n_legs)
        options = dict(min_margin=min_margin, lift_height=lift_height,
                       foothold_margin=foothold_margin, lookahead=lookahead,
                       min_swing_time=min_swing_time, attitude=attitude,
                       command_timeout=command_timeout, touchdown_speed=touchdown_speed)
        self._params = p = _as_params(robot, params, self._disabled, options)
        self._ground = Ground(terrain, p)
        self._footholds = Footholds(robot, p, self._ground)
        self._stepping: Stepping = (Crawl(robot, p, self._footholds, self._disabled, self._dt)
                                    if self._disabled else FreeGait(robot, p, self._footholds))
        self._max_step = robot.servo_speed * self._dt
        self._du_max = min(1.0, self._dt / p.min_swing_time)
        self._settle_step = np.array([p.settle_speed, p.tilt_speed, p.tilt_speed]) * self._dt
        # crawling with the acceleration limited, the margins are kept where the
        # body could stop: it is held at the margin under every step, and a stop
        # within a tick shakes the three feet down (the walk's stops are rare)
        self._brake = (0.5 / p.max_acceleration if p.max_acceleration is not None
                       and self._disabled else 0.0)
        # every tick's two kernels, called without the dispatcher's typing
        self._body_kernel, self._swing_tick = TypedCall(body_kernel), TypedCall(swing_tick)
        self._level_tick = TypedCall(level_tick)
        self.t = 0.0
        active = np.ones(robot.n_legs, dtype=np.bool_)
        active[list(self._disabled)] = False
        pose = np.array([0.0, 0.0, robot.stand_height, 0.0, 0.0, 0.0])
        self._posing = Posing(robot, p, self._dt, self._disabled)
        self._walk = w = Walk(pose, robot.neutral_feet + [0.0, 0.0, robot.stand_height],
                              robot.neutral_feet.copy(), active, self._posing.read_params)
        w.offset = self._posing.offset
        # every foot down while the robot is placed (disabled legs leave after)
        w.contact[:] = True
        self._stepping.prepare(w)
        self._settling = place(w, self._ground, robot.stand_height, p.attitude, start_pose,
                               start_feet)
        self._stepping.start(w)
        self._footholds.find_support_points(w.neutral)
        stand_on_working_legs(w, self._stepping, robot, p.lift_height)
        self._watchdog = CommandWatchdog(p.command_timeout)
        self._was_contact = w.contact.copy()
        self._next_pose = np.empty(6)
        self._next_angles = np.empty((robot.n_legs, 3))
        # the tick kernels' scratch: made once, so they allocate nothing
        self._body_scratch = body_scratch(robot.n_legs)
        self._hull = self._body_scratch[2]  # the margins', the swing kernel's too
        self._foot_radius = p.foot_radius or 0.0
        self._roll_kernel = TypedCall(roll_feet) if self._foot_radius > 0.0 else None

    # ---------------------------------------------------------------- read-only options

    @property
    def robot(self) -> Robot:
        """The robot planned for."""
        return self._robot

    @property
    def dt(self) -> float:
        """Control period, seconds (fixed at construction)."""
        return self._dt

    @property
    def params(self) -> GaitParams:
        """The gait's tunables, resolved for the robot (every field set)."""
        return self._params

    @property
    def terrain(self) -> Terrain:
        """The ground height ``height(x, y)`` walked on."""
        return self._ground.terrain

    @property
    def disabled_legs(self) -> tuple[int, ...]:
        """Legs held tucked up (the others crawl)."""
        return self._disabled

    @property
    def min_margin(self) -> float:
        """``params.min_margin``, metres."""
        return float(self._params.min_margin)

    @property
    def lift_height(self) -> float:
        """``params.lift_height``, metres."""
        return float(self._params.lift_height)

    @property
    def command_timeout(self) -> float:
        """``params.command_timeout``, seconds."""
        return self._params.command_timeout

    # ---------------------------------------------------------------- streaming

    def step(self, command: ArrayLike | None, contacts: ArrayLike | None = None,
             pose: ArrayLike | None = None, tilt: ArrayLike | None = None) -> GaitState:
        """Advance one tick of ``dt`` under ``command``.

        Parameters
        ----------
        command : array-like, shape (3,), or None
            ``(vx, vy, wz)`` in the body frame: m/s, m/s, rad/s, ``wz > 0``
            counter-clockwise. None: no fresh command this tick (a lost
            message); the last one goes on until ``command_timeout`` after it
            arrived, then the robot stops with every foot down.
        contacts : array-like of bool, shape (n_legs,), optional
            Measured foot contacts (foot switches). A swing foot being lowered
            that reads True touches down where it is; feet are lowered at
            most at ``touchdown_speed``, and one that reaches its foothold
            reading False goes on down at that speed until it reads True (or
            can reach no lower). Readings of stance feet are
            not used. Without ``contacts``, a foot touches down at its foothold.
        pose : array-like, shape (6,), optional
            Body pose offset ``(dx, dy, dz, roll, pitch, yaw)`` over the
            gait's frame (:mod:`~pentapod_kin.gait.posing`); None keeps the
            last. :attr:`GaitState.pose_offset` reports the offset reached.
        tilt : array-like, shape (2,), optional
            Measured body ``(roll, pitch)``, radians (an IMU). A foot that
            touches down is then placed at the height the measured attitude
            puts it at, not the planned one, and eased there at
            ``settle_speed`` (:mod:`~pentapod_kin.gait.tilt`): so a tilt the
            body landed in is not planned on. Without it, at the planned one.

        Returns
        -------
        GaitState
            The state at the end of the tick.

        Raises
        ------
        ValueError
            If ``command`` is not None or three finite numbers, ``contacts``
            is not a bool ``(n_legs,)`` array, or ``pose`` is not an offset
            (:func:`~pentapod_kin.gait.posing.as_offset`) or is given to a
            crawl, or ``tilt`` is not two finite angles under pi/2; the state
            is unchanged.
        """
        c = None if command is None else as_command(command)
        sensed = None if contacts is None else as_contacts(contacts, self._robot.n_legs)
        offset = None if pose is None else self._posing.check(pose)
        self.advance(c, sensed, offset, None if tilt is None else as_tilt(tilt))
        return self.state

    def reanchor(self, x: float, y: float, yaw: float) -> None:
        """Re-anchor the planner's world frame on a measured horizontal body pose.

        The planner keeps the body's pose in its world frame by integrating
        the twists it plans; a real robot's feet slip and its servos lag, so
        the true pose drifts from it. Given the measured ``x``, ``y`` and
        ``yaw`` (odometry, motion capture, an IMU's heading), the body and
        every world-frame point the planner holds (feet, swing targets, the
        crawl's escape goal) are moved by the one planar rigid motion that
        puts the planned body on the measured one. Everything relative to the
        body (joint angles, swings, the stability margin) is unchanged, so the
        walk goes on smoothly; what changes is where in the world it is
        planned, which on uneven ground is where footholds are looked up, and
        the world heading that body-frame commands are followed in. Height,
        roll and pitch stay the planner's: on the robot they follow the ground
        under the feet (which contacts already measure); an IMU's tilt places
        the feet that touch down instead (:meth:`step`'s ``tilt``).

        Without calls to this method the planner is unchanged.

        Parameters
        ----------
        x, y : float
            Measured body position in the world, metres.
        yaw : float
            Measured body heading, radians.

        Raises
        ------
        ValueError
            If a value is not a finite real number; the state is unchanged.
        """
        x, y, yaw = real(x, "x"), real(y, "y"), real(yaw, "yaw")
        self._stepping.reanchor(*self._walk.reanchor(x, y, yaw))

    @property
    def state(self) -> GaitState:
        """The current state (copies of the planner's arrays)."""
        w = self._walk
        return GaitState._of(self.t, self._posing.body(w.pose), w.feet.copy(),
                             w.contact.copy(), w.angles.copy(), w.margin, w.velocity.copy(),
                             w.phase.copy(), w.offset.copy())

    # ---------------------------------------------------------------- one tick

    def advance(self, command: np.ndarray | None, sensed: np.ndarray | None = None,
                offset: np.ndarray | None = None, tilt: np.ndarray | None = None) -> None:
        """One tick on checked input (``command`` (3,) float64 or None); see :meth:`step`."""
        if self._roll_kernel is None:
            self._tick(command, sensed, offset, tilt)
            return
        w, posing = self._walk, self._posing
        before = (posing.body(w.pose), w.angles.copy(), w.contact.copy())
        self._tick(command, sensed, offset, tilt)
        # ball feet that stood through the tick roll with their shanks
        self._roll_kernel.call(self._robot._params, *before[:2], posing.body(w.pose), w.angles,
                               before[2] & w.contact, self._foot_radius, self._ground.normal,
                               w.feet)

    def _tick(self, command: np.ndarray | None, sensed: np.ndarray | None,
              offset: np.ndarray | None, tilt: np.ndarray | None) -> None:
        """Run one tick of :meth:`advance` but the ball feet's roll."""
        w, p, rise, posing = self._walk, self._params, self._params.rise_fraction, self._posing
        command = self._watchdog.follow(command, self.t)
        if offset is not None:
            posing.ask(offset)
            w.leg_params, w.posed = posing.read_params, True
        posing.plan()
        if tilt is not None:
            down = w.contact.copy()
            ease_heights(w, p.settle_speed * self._dt)
        if sensed is not None:
            sense_touchdown(w, sensed, rise)
        if command.tolist() != w.command.tolist():  # finite (3,): np.array_equal, faster
            w.command = command
            self._footholds.replan(w, self._stepping.chord_rule)
        self._stepping.plan_lifts(w, command)
        twist = self._stepping.twist(w, command)
        if p.max_acceleration is not None:
            # speed up no faster than max_acceleration (the rim's, turning)
            limit = p.max_acceleration * self._dt
            twist = twist * acceleration_scale(twist, w.velocity, limit,
                                               limit / self._robot.body_radius)
        # on uneven ground, or feeling for it, or from an unsettled start,
        # the body settles over the feet
        if (self._settling or sensed is not None) and not self._ground.settle(
                w, self._robot.stand_height, p.attitude, self._settle_step):
            self._settling = False
        body = (posing.leg_params, w.pose, twist, w.settle, posing.offset, posing.step,
                self._dt, w.feet, w.contact, w.angles, self._max_step, p.min_margin,
                p.min_margin + p.lift_margin_buffer, p.lift_height, w.target_body, w.swing_body,
                self._stepping.due, w.phase, rise, w.target_world, w.active, w.com_body,
                self._brake, p.bisections, self._next_pose, self._next_angles, w.velocity,
                *self._body_scratch)
        if (sensed is None and tilt is None and posing.target is None and self._ground.flat
                and w.com_body is BODY_ORIGIN):
            # nothing between the two kernels to do: both in one call, the same to the bit
            w.scale, w.margin = self._level_tick.call(*body, w.leg_params, w.start_z,
                                                      w.swing_lift, self._du_max)
            w.pose, self._next_pose = self._next_pose, w.pose
            w.angles, self._next_angles = self._next_angles, w.angles
            self.t += self._dt
            return
        # low swing feet are held over the ground: no scuff at lift-off or touchdown
        w.scale = self._body_kernel.call(*body)
        w.pose, self._next_pose = self._next_pose, w.pose
        if posing.achieve():
            # the posed legs reach elsewhere: neutral points and young swings follow
            posing.neutral(p, w.neutral)
            self._footholds.replan(w, self._stepping.chord_rule)
        if sensed is not None:
            self._was_contact[:] = w.contact
        level = self._ground.flat
        if not (level or w.all_down()):
            hold_in_world(w, self._ground, rise)
            self._footholds.mend_touchdowns(w)
        w.margin = self._swing_tick.call(
            w.leg_params, w.pose, w.feet, w.swing_body, w.contact, w.phase, w.target_body,
            w.target_world, w.start_z, w.swing_lift, self._du_max, w.angles, self._max_step,
            math.inf if sensed is None else p.touchdown_speed * self._dt,
            math.inf if p.touchdown_height is None else p.touchdown_height, w.active, rise,
            p.bisections, level, *w.com(), self._next_angles, self._hull,
        )
        w.angles, self._next_angles = self._next_angles, w.angles
        if sensed is not None:
            probe_down(w, sensed, self._was_contact, self._du_max,
                       p.touchdown_speed * self._dt)
        if tilt is not None:
            place_by_tilt(w, w.contact & ~down, posing.body(w.pose), tilt)
        if sensed is not None or tilt is not None:  # feet or contacts moved since
            w.margin = float(margin(w.feet, w.contact, *w.com()))
        self.t += self._dt
