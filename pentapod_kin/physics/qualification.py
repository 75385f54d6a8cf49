"""The report's qualification cases in physics: named maneuvers run closed loop.

Each :class:`Case` is a command sequence, a ground and (for the crawl) a
disabled leg; :func:`run_case` runs one on the default robot (or any) with a
servo class and returns the :class:`~pentapod_kin.physics.PhysicsRun`, whose
:meth:`~pentapod_kin.physics.PhysicsRun.failures` are the checks. The
``seconds`` of a case scale its maneuver, so a test can run a short version
and ``bench/qualify_physics.py`` the full one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import terrain as _terrain
from .._scalars import positive
from ..gait import GaitParams, crawl_robot
from ..gait.params import CRAWL_FRACTIONS
from ..robot import Robot
from .results import PhysicsRun
from .runs import closed_loop
from .servo_model import ServoModel

__all__ = ["CASES", "CRAWL_ACCELERATION", "CRAWL_SWAY_SPEED", "MAX_ACCELERATION", "Case",
           "physical_params", "run_case"]

#: The walking speed of the heading cases, m/s (the report's 100 mm/s).
SPEED = 0.1

#: The turning rate of the rotation cases, rad/s.
TURN_RATE = 0.5

#: The body's largest acceleration on the simulated robot, m/s^2
#: (:attr:`GaitParams.max_acceleration <pentapod_kin.gait.GaitParams>`). A
#: start in one tick (0 to 0.1 m/s in 10 ms, 10 m/s^2) is an impulse the stance
#: feet must carry by friction, and a lightly loaded one slips under it. At
#: ``a`` the centre of pressure moves ``h a / g`` from under the centre of mass
#: (``h`` the 0.1 m standing height): 1 m/s^2 keeps that to the walk's 10 mm
#: static margin. It takes 0.1 s to reach 0.1 m/s.
MAX_ACCELERATION = 1.0

#: The crawl's largest body acceleration on the simulated robot, m/s^2: the
#: crawl starts and stops under every step, on three feet, one of them
#: carrying little of the weight; half the walk's limit keeps its stance slip
#: within the limits.
CRAWL_ACCELERATION = 0.5

#: The crawl's sway speed on the simulated robot, leg lengths per second
#: (0.06 m/s on the default robot; the planner's crawl sways at 0.6): a sway
#: is a sideways start and stop under every step, and the foot opposite the
#: swinging one, carrying little of the weight, slips under it.
CRAWL_SWAY_SPEED = 0.24


def physical_params(disabled_legs: tuple[int, ...] = ()) -> GaitParams:
    """Return the simulated robot's gait.

    The planner's, at :data:`MAX_ACCELERATION`; crawling (``disabled_legs``),
    its crawl at :data:`CRAWL_ACCELERATION` and :data:`CRAWL_SWAY_SPEED`.
    """
    if not disabled_legs:
        return GaitParams(max_acceleration=MAX_ACCELERATION)
    return GaitParams.crawl(fractions={**CRAWL_FRACTIONS, "sway_speed": CRAWL_SWAY_SPEED},
                            max_acceleration=CRAWL_ACCELERATION)


@dataclass(frozen=True)
class Case:
    """One qualification maneuver.

    Attributes
    ----------
    name : str
    segments : tuple of (fraction, (vx, vy, wz))
        Pieces of the maneuver: a share of its duration and the command.
    seconds : float
        Duration of the full maneuver, seconds.
    terrain : callable or None
        Ground (None: flat).
    disabled_legs : tuple of int
    stop_after : float or None
        If set, commands stop arriving after this share of the maneuver (the
        watchdog must stop the robot).
    """

    name: str
    segments: tuple[tuple[float, tuple[float, float, float]], ...]
    seconds: float
    terrain: Any = None
    disabled_legs: tuple[int, ...] = field(default=())
    stop_after: float | None = None

    def commands(self, seconds: float | None = None, dt: float = 0.01) -> np.ndarray:
        """Return the ``(T, 3)`` commands over ``seconds`` (default the full maneuver)."""
        total = self.seconds if seconds is None else positive(seconds, "seconds")
        return np.concatenate([np.tile(c, (max(1, round(share * total / dt)), 1))
                               for share, c in self.segments])


def _heading(deg: int) -> Case:
    a = math.radians(deg)
    return Case(f"heading-{deg:03d}", ((1.0, (SPEED * math.cos(a), SPEED * math.sin(a), 0.0)),),
                1.0 / SPEED)


def _cases() -> dict[str, Case]:
    turn = 0.5 * math.pi / TURN_RATE + 1.0  # and the start-up
    slope = _terrain.incline(0.10)
    cases = [_heading(d) for d in range(0, 360, 30)]
    cases += [Case("turn-left-90", ((1.0, (0.0, 0.0, TURN_RATE)),), turn),
              Case("turn-right-90", ((1.0, (0.0, 0.0, -TURN_RATE)),), turn)]
    incline = ((0.3, (SPEED, 0.0, 0.0)), (0.3, (0.0, SPEED, 0.0)), (0.3, (-SPEED, 0.0, 0.0)),
               (0.1, (0.0, 0.0, TURN_RATE)))
    cases.append(Case("incline-10pct", incline, 10.0, terrain=slope))
    blocks = ((6 / 22, (0.15, 0.0, 0.0)), (6 / 22, (0.0, 0.15, 0.0)),
              (4 / 22, (0.0, 0.0, 0.6)), (6 / 22, (-0.1, -0.1, 0.0)))
    cases.append(Case("blocks-20mm", blocks, 22.0,
                      terrain=_terrain.random_blocks(max_height=0.02, seed=1, extent=1.5)))
    crawl = ((2 / 3, (SPEED, 0.0, 0.0)), (1 / 3, (0.0, 0.0, TURN_RATE)))
    cases += [Case(f"crawl-leg{leg}", crawl, 12.0, disabled_legs=(leg,)) for leg in range(5)]
    cases.append(Case("watchdog-stop", ((1.0, (SPEED, 0.0, 0.0)),), 3.0, stop_after=0.5))
    return {c.name: c for c in cases}


#: Every case by name: 12 headings 30 deg apart, turning 90 deg both ways, the
#: 10% incline (up, across, down, turning), 20 mm blocks (the kinematic terrain
#: test's maneuver), each single disabled leg crawling, the watchdog stop.
CASES: dict[str, Case] = _cases()


def run_case(case: Case | str, servo: Any = None, *, robot: Robot | None = None,
             seconds: float | None = None, friction: float = 0.9,
             dt: float = 0.01, compliance: bool = False) -> PhysicsRun:
    """Run one case closed loop (:func:`~pentapod_kin.physics.closed_loop`) and its gait.

    The gait is :func:`physical_params`'s.

    Parameters
    ----------
    case : Case or str
        A case or its name in :data:`CASES`.
    servo : Servo, str or ServoModel, optional
        The servo at every joint; by default ``robot.servo``.
    robot : Robot, optional
        By default the default robot with ``servo`` (a catalogue servo or its
        name: the planner then plans at that servo's speed); with disabled
        legs, its :func:`~pentapod_kin.gait.crawl_robot`.
    seconds : float, optional
        Run the maneuver over this time instead of its full duration.
    friction : float, default 0.9
    dt : float, default 0.01
    compliance : bool, default False
        Feed the servos' static deflection forward (``closed_loop``'s
        ``compliance``).

    Returns
    -------
    PhysicsRun

    Raises
    ------
    ValueError
        If ``case`` names no case.
    """
    if isinstance(case, str):
        if case not in CASES:
            raise ValueError(f"case must be one of {', '.join(CASES)}, got {case!r:.60}")
        case = CASES[case]
    if robot is None:
        robot = Robot() if servo is None or isinstance(servo, ServoModel) else Robot(servo=servo)
    robot = crawl_robot(robot, case.disabled_legs)
    commands = case.commands(seconds, dt)
    received = None
    if case.stop_after is not None:
        received = np.arange(commands.shape[0]) < case.stop_after * commands.shape[0]
    return closed_loop(robot, commands, dt, servo=servo, terrain=case.terrain,
                       friction=friction, received=received,
                       disabled_legs=case.disabled_legs,
                       params=physical_params(case.disabled_legs), compliance=compliance)
