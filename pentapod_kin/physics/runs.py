"""Open and closed loop: the gait's joint angles driving the simulated servos.

- :func:`open_loop` replays a :class:`~pentapod_kin.gait.Trajectory`'s joint
  angles as servo targets, one row per control tick; nothing is fed back.
- :func:`closed_loop` ticks a :class:`~pentapod_kin.gait.Planner` against the
  simulator. Each tick the planner gets what the robot's sensors would give:
  the feet touching the ground, as foot switches
  (``Planner.step(command, contacts=...)``: a lowered foot touches down where
  it feels the ground), and the measured horizontal body pose, by
  :meth:`Planner.reanchor <pentapod_kin.gait.Planner.reanchor>` (the planner's
  world frame is moved onto the measured ``x, y, yaw``, so footholds are
  looked up on the real ground and commands are followed from the real
  heading). Re-anchoring was chosen over an attitude correction because it
  keeps every body-relative quantity of the plan (joint angles, swings,
  margin) continuous: it can only move where the walk is planned, never make
  a joint jump. Crawling, it also gets the measured roll and pitch (an IMU),
  by which it places the feet that touch down
  (``Planner.step(tilt=...)``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._scalars import leg_indices, positive
from ..gait import GaitParams, Planner, Trajectory
from ..gait.planner import _as_params
from ..gait.simulate import _as_commands, max_ticks
from ..robot import Robot
from ..terrain import Terrain, _Heightfield
from .compliance import Compliance
from .results import PhysicsRun
from .scene import CONTACT_TIME, build_scene
from .simulation import Recorder

__all__ = ["TOUCHDOWN_HEIGHT", "closed_loop", "open_loop"]

#: Time the robot stands on its servos before the commanded motion starts, seconds.
SETTLE_TIME = 0.3

#: How high over its foothold a swing foot slows to the touchdown speed in the
#: closed loop, metres (:attr:`GaitParams.touchdown_height
#: <pentapod_kin.gait.GaitParams>`, where a gait leaves it None). The simulated
#: ground is the planner's map exactly, so a foot need feel for it only over
#: the last few millimetres. Felt for at 0.1 m/s over the whole second half of
#: every swing (30-50 mm over blocks), the swings held the body back: the
#: blocks took 1.42 times the flat ground's time. At 5 mm, in
#: ``bench/physics_spread.py 1``, all nine incline runs and all nine 22 s
#: blocks runs keep within 10 mm of slip (one blocks run falls), and 13 of the
#: fifteen 3 s blocks runs; 10 and 20 mm slip more on the incline and the
#: blocks, 2.5 mm falls more on the blocks (:doc:`/physics`).
TOUCHDOWN_HEIGHT = 0.005


def _result(rec: Recorder, planned_body: np.ndarray, commanded: np.ndarray,
            planned_contact: np.ndarray, margin: np.ndarray) -> PhysicsRun:
    s = rec.scene
    t = np.arange(planned_body.shape[0]) * rec.dt
    return PhysicsRun(t, planned_body, rec.body, commanded, rec.angles, planned_contact,
                      rec.contact, rec.slip, rec.peak_torque, rec.stall_time, rec.fell, margin,
                      rec.qpos, s.servo.stall, s.servo.speed, rec.dt)


def open_loop(robot: Robot, trajectory: Trajectory, *, servo: Any = None,
              terrain: Terrain | None = None, friction: float = 0.9,
              contact_time: float = CONTACT_TIME) -> PhysicsRun:
    """Replay a planned walk's joint angles through the simulated servos.

    Parameters
    ----------
    robot : Robot
        The robot the trajectory was planned for.
    trajectory : Trajectory
        From :func:`pentapod_kin.gait.simulate` (its tick must be a whole
        number of 1 ms physics steps).
    servo : Servo, str or ServoModel, optional
        The servo at every joint; by default ``robot.servo``.
    terrain : callable, optional
        The ground the walk was planned on (flat at ``z = 0`` by default).
    friction : float, default 0.9
        Sliding friction coefficient.
    contact_time : float, default 0.01
        Contact time constant, seconds (see :func:`~pentapod_kin.physics.build_scene`).

    Returns
    -------
    PhysicsRun
        One row per trajectory row.

    Raises
    ------
    ValueError, TypeError
        As :func:`~pentapod_kin.physics.scene.build_scene`, or for a tick that
        is not a whole number of physics steps.
    """
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory must be a Trajectory, got {type(trajectory).__name__}")
    dt = float(trajectory.t[1] - trajectory.t[0])
    rec = Recorder(build_scene(robot, servo, terrain=terrain, friction=friction,
                               contact_time=contact_time), trajectory.t.size - 1, dt)
    rec.place(trajectory.body[0], trajectory.angles[0], SETTLE_TIME)
    for k in range(1, trajectory.t.size):
        rec.tick(trajectory.angles[k])
    return _result(rec, trajectory.body.copy(), trajectory.angles.copy(),
                   trajectory.contact.copy(), trajectory.margin.copy())


def _planned_step(before: np.ndarray, after: np.ndarray, path: np.ndarray) -> np.ndarray:
    """``path`` moved on by the planner's own motion from ``before`` to ``after``."""
    c, s = np.cos(before[5]), np.sin(before[5])
    dx, dy = after[:2] - before[:2]
    local = np.array([c * dx + s * dy, -s * dx + c * dy])
    c, s = np.cos(path[5]), np.sin(path[5])
    out = after.copy()
    out[:2] = path[:2] + [c * local[0] - s * local[1], s * local[0] + c * local[1]]
    out[5] = path[5] + (after[5] - before[5])
    return out


def _simulated_feet(robot: Robot, radius: float, options: dict[str, Any]) -> dict[str, Any]:
    """Planner options for the simulated feet where the gait leaves them unset.

    Its ball feet roll (``foot_radius``), and swings slow to the touchdown
    speed only :data:`TOUCHDOWN_HEIGHT` over their footholds
    (``touchdown_height``): the simulated ground is the planner's map.
    """
    disabled = leg_indices(options.get("disabled_legs", ()), robot.n_legs)
    params: GaitParams = _as_params(robot, options.get("params"), disabled, {})
    if params.foot_radius is None:
        params = params.replace(foot_radius=radius)
    if params.touchdown_height is None:
        params = params.replace(touchdown_height=TOUCHDOWN_HEIGHT)
    return {**options, "params": params}


def closed_loop(robot: Robot, commands: Any, dt: float = 0.01, *, servo: Any = None,
                terrain: Terrain | None = None, friction: float = 0.9,
                contact_time: float = CONTACT_TIME, received: Any = None,
                contacts: bool = True, reanchor: bool = True, tilt: bool | None = None,
                compliance: bool = False, **options: Any) -> PhysicsRun:
    """Tick a :class:`~pentapod_kin.gait.Planner` against the simulator.

    Parameters
    ----------
    robot : Robot
    commands : array-like, shape (T, 3)
        ``(vx, vy, wz)`` in the body frame for each tick.
    dt : float, default 0.01
        Control tick, seconds (a whole number of 1 ms physics steps).
    servo, terrain, friction, contact_time
        As :func:`open_loop`.
    received : array-like of bool, shape (T,), optional
        Which ticks' commands arrived (``Planner.step(None)`` on the others:
        the command watchdog). All by default.
    contacts : bool, default True
        Give the planner the measured foot contacts (foot switches).
    reanchor : bool, default True
        Re-anchor the planner on the measured ``x, y, yaw`` each tick. With
        both False the planner plans as if open loop, tick by tick.
    tilt : bool, optional
        Give the planner the measured roll and pitch (an IMU), by which it
        places the feet that touch down (``Planner.step(tilt=...)``). By
        default when crawling (``disabled_legs`` given) and on a heightfield
        (blocks): the crawl, rocking over three feet, and the walk, its feet
        touching down on blocks of different heights, would otherwise plan on
        the tilts they landed in. On flat ground and an incline the walk
        levels with it too, but goes slower (``docs/physics.md``).
    compliance : bool, default False
        Command each stance joint past its planned angle by the static
        deflection of its servo under the leg's share of the weight
        (:class:`~pentapod_kin.physics.compliance.Compliance`), so the loaded
        servos hold the plan instead of sagging. ``commanded`` stays the
        planned angles.
    **options
        Keyword arguments of :class:`~pentapod_kin.gait.Planner`
        (``params``, ``disabled_legs``, the option fields). A ``params``
        whose ``foot_radius`` is None (the default) plans for the simulated
        ball feet, of the scene's foot radius: they roll
        (:mod:`pentapod_kin.gait.rolling`); one whose ``touchdown_height`` is
        None has it :data:`TOUCHDOWN_HEIGHT`.

    Returns
    -------
    PhysicsRun
        ``T + 1`` rows. ``planned_body`` is the planner's own body path: the
        motion it planned each tick, chained from the start (re-anchoring
        moves the planner onto the measured pose, not this path).

    Raises
    ------
    ValueError, TypeError
        For bad commands or options, as :func:`pentapod_kin.gait.simulate`
        and :func:`open_loop`; TypeError for a ``tilt`` or ``compliance``
        that is not a bool.
    """
    c = _as_commands(commands, max_ticks(robot.n_legs))
    fresh = np.ones(c.shape[0], dtype=np.bool_) if received is None else np.asarray(received)
    if fresh.dtype != np.bool_ or fresh.shape != (c.shape[0],):
        raise ValueError(f"received must be bool of shape ({c.shape[0]},), got {fresh.dtype} "
                         f"of shape {fresh.shape}")
    dt = positive(dt, "dt")
    if tilt is None:
        tilt = bool(options.get("disabled_legs")) or isinstance(terrain, _Heightfield)
    elif not isinstance(tilt, bool):
        raise TypeError(f"tilt must be a bool or None, got {tilt!r:.60}")
    if not isinstance(compliance, bool):
        raise TypeError(f"compliance must be a bool, got {compliance!r:.60}")
    scene = build_scene(robot, servo, terrain=terrain, friction=friction,
                        contact_time=contact_time)
    planner = Planner(robot, dt, terrain=terrain, **_simulated_feet(robot, scene.foot_radius,
                                                                  options))
    rec = Recorder(scene, c.shape[0], dt)
    rows = c.shape[0] + 1
    planned = np.empty((rows, 6))
    commanded = np.empty((rows, robot.n_legs, 3))
    contact = np.empty((rows, robot.n_legs), dtype=np.bool_)
    margin = np.empty(rows)
    state = planner.state
    sag = Compliance(robot, rec.scene.servo) if compliance else None
    rec.place(state.body, state.angles, SETTLE_TIME)
    planned[0], commanded[0], contact[0], margin[0] = (state.body, state.angles, state.contact,
                                                       state.margin)
    for k in range(1, rows):
        if reanchor:
            x, y, _, _, _, yaw = rec.measured_pose()
            planner.reanchor(x, y, yaw)
        before = planner.state.body
        state = planner.step(c[k - 1] if fresh[k - 1] else None,
                             contacts=rec.measured_contacts() if contacts else None,
                             tilt=rec.measured_pose()[3:5] if tilt else None)
        planned[k] = _planned_step(before, state.body, planned[k - 1])
        commanded[k], contact[k], margin[k] = state.angles, state.contact, state.margin
        rec.tick(state.angles if sag is None
                 else state.angles + sag.offsets(state.angles, state.contact))
    return _result(rec, planned, commanded, contact, margin)
