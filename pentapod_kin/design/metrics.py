"""A design's metrics: ground workspace, stride, top walking speed and peak torques.

The speed metrics walk the design with the planner of
:mod:`pentapod_kin.gait`; :func:`design_metrics` gathers every metric of one
design into one record of a sweep (:mod:`pentapod_kin.design.results`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._arrays import check_robot
from .._scalars import positive, real
from ..kinematics import in_workspace
from ..limits import MAX_DESIGN_DURATION, MAX_SIM_DT, MIN_DESIGN_DURATION, MIN_SIM_DT
from ..robot import Robot
from ..workspace import boundary_distance
from .results import _DTYPE, SWEEP_FIELDS
from .statics import stance_torques

if TYPE_CHECKING:
    from ..gait import Trajectory

__all__ = [
    "AREA_STEP",
    "DEFAULT_DT",
    "DEFAULT_DURATION",
    "DEFAULT_HEADINGS",
    "DEFAULT_SPEEDS",
    "RAMP_GAIN",
    "RAMP_PATIENCE",
    "SUSTAINED_FRACTION",
    "design_metrics",
    "max_sustained_speed",
    "stride_per_heading",
    "sustained_speed",
    "walk",
    "workspace_area",
]

#: Headings of travel a design is walked in by default, radians. The default
#: five-legged layout is symmetric under 72-degree turns and under a mirror in
#: a leg's axis, so 0..36 degrees covers every direction.
DEFAULT_HEADINGS = tuple(math.radians(h) for h in (0.0, 18.0, 36.0))

#: Commanded speeds of the ramp that measures a design's top speed, m/s,
#: ascending (see :func:`max_sustained_speed`).
DEFAULT_SPEEDS = tuple(np.round(np.arange(0.1, 0.5001, 0.025), 3).tolist())

#: A walk sustains its command when its measured speed is at least this
#: fraction of it.
SUSTAINED_FRACTION = 0.9

#: The ramp of :func:`max_sustained_speed` stops after this many commands in a
#: row that are not sustained and raise the best speed by less than
#: ``RAMP_GAIN`` (relative).
RAMP_PATIENCE = 2
RAMP_GAIN = 0.01

#: Simulated time of a walk, seconds, and its control tick; the speed is
#: measured over the second half (after the start-up transient), the window
#: of ``examples/speed_table.py``.
DEFAULT_DURATION = 20.0
DEFAULT_DT = 0.01

#: Radial step of the workspace-area integral, metres.
AREA_STEP = 2e-4


def _vector(values: Any, name: str, unit: str, *, positive_values: bool = False,
            ascending: bool = False) -> np.ndarray:
    """``values`` as a non-empty 1-D float64 array of finite values.

    The one check of the array options (headings, speed ramps, swept axes):
    ``positive_values`` and ``ascending`` add their conditions, ``unit`` names the
    values in the message. Raises ValueError naming the option and the value.
    """
    try:
        v = np.asarray(values, dtype=np.float64)
    except ValueError:  # ragged, or strings
        v = np.empty((0, 0))
    ok = v.ndim == 1 and v.size > 0 and bool(np.isfinite(v).all())
    if ok and positive_values:
        ok = bool((v > 0).all())
    if ok and ascending:
        ok = bool((np.diff(v) > 0).all())
    if not ok:
        order = "ascending " if ascending else ""
        sign = "positive " if positive_values else ""
        shown = values.tolist() if isinstance(values, np.ndarray) else values
        raise ValueError(f"{name} must be a non-empty 1-D {order}array of {sign}finite {unit}, "
                         f"got {shown!r:.80}")
    return v


def _speed_ramp(speeds: Any) -> np.ndarray:
    """``speeds`` checked as a ramp of commands: ascending, positive, m/s."""
    return _vector(speeds, "speeds", "m/s", positive_values=True, ascending=True)


def _walk_options(headings: Any, speeds: Any, duration: Any, dt: Any) -> dict[str, Any]:
    """Check the walking options of :func:`design_metrics`; return them as plain values.

    Returns
    -------
    dict
        ``headings`` and ``speeds`` as lists of floats, ``duration`` and
        ``dt`` as floats: the keyword arguments of :func:`design_metrics`, in
        a form that pickles small (a sweep sends it with every task).

    Raises
    ------
    ValueError
        Naming the option that is malformed, as :func:`design_metrics`.
    """
    return {"headings": _vector(headings, "headings", "radians").tolist(),
            "speeds": _speed_ramp(speeds).tolist(),
            "duration": real(duration, "duration", low=MIN_DESIGN_DURATION,
                             high=MAX_DESIGN_DURATION),
            "dt": real(dt, "dt", low=MIN_SIM_DT, high=MAX_SIM_DT)}


def workspace_area(robot: Robot, step: float = AREA_STEP) -> np.ndarray:
    """Area of each leg's workspace on the ground when standing.

    Parameters
    ----------
    robot : Robot
    step : float, default AREA_STEP
        Radial step of the integral, metres.

    Returns
    -------
    area : ndarray, shape (n_legs,)
        Area of the region of the plane ``z = hip_z - robot.stand_height`` that
        :func:`pentapod_kin.in_workspace` accepts for each foot, m**2.

    Notes
    -----
    Reachability in the leg's vertical plane depends only on the foot's
    horizontal distance ``r`` from the hip, and the coxa angle only bounds the
    direction, so the region is a sector of annuli:
    ``area = (theta_hi - theta_lo) * integral of r over the reachable r``. The
    integral samples the workspace check along each leg's middle coxa
    direction (midpoint rule).

    Raises
    ------
    TypeError
        If ``robot`` is not a :class:`~pentapod_kin.Robot`.
    ValueError
        If ``step`` is not a positive finite number.
    """
    check_robot(robot)
    step = positive(step, "step")
    reach = robot.coxa + robot.femur + robot.tibia
    radii = (np.arange(math.ceil(reach / step)) + 0.5) * step
    limits = robot.joint_limits[:, 0]
    theta = limits.mean(axis=1)
    lx, ly = np.sin(theta), np.cos(theta)  # eq. 1 inverted, leg frame
    c, s = np.cos(robot.mount_angles), np.sin(robot.mount_angles)
    feet = np.empty((radii.size, robot.n_legs, 3))
    feet[..., 0] = robot.hip_positions[:, 0] + radii[:, None] * (c * lx - s * ly)
    feet[..., 1] = robot.hip_positions[:, 1] + radii[:, None] * (s * lx + c * ly)
    feet[..., 2] = robot.hip_positions[:, 2] - robot.stand_height
    ok = in_workspace(robot, feet)
    return (limits[:, 1] - limits[:, 0]) * (radii[:, None] * ok).sum(axis=0) * step


def _unit(headings: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(headings), np.sin(headings)], axis=-1)


def stride_per_heading(robot: Robot, headings: ArrayLike) -> np.ndarray:
    """Longest straight stance stroke through the neutral feet, per heading.

    Parameters
    ----------
    robot : Robot
    headings : array-like, shape (h,)
        Directions of travel in the body frame, radians from x, counter-clockwise.

    Returns
    -------
    stride : ndarray, shape (h,)
        For each heading, the shortest over the legs of the chord of the
        foot's ground workspace through its neutral point along the heading
        (:func:`~pentapod_kin.workspace.boundary_distance` forwards plus
        backwards), metres. A stance foot cannot sweep more than this in one
        step without a foothold away from neutral.

    Raises
    ------
    TypeError
        If ``robot`` is not a :class:`~pentapod_kin.Robot`.
    ValueError
        If ``headings`` is not a non-empty 1-D array of finite radians.
    """
    check_robot(robot)
    h = _vector(headings, "headings", "radians")
    u = np.broadcast_to(_unit(h)[:, None, :], (h.size, robot.n_legs, 2))
    ahead = boundary_distance(robot, robot.neutral_feet, u)
    behind = boundary_distance(robot, robot.neutral_feet, -u)
    return (ahead + behind).min(axis=-1)


def walk(robot: Robot, heading: float, speed: float, duration: float = DEFAULT_DURATION,
         dt: float = DEFAULT_DT) -> Trajectory:
    """Simulate a straight walk from the standing pose at a commanded speed.

    Parameters
    ----------
    robot : Robot
    heading : float
        Direction of travel in the body frame, radians.
    speed : float
        Commanded speed, m/s; the planner slows the body to what the design
        allows.
    duration : float, default DEFAULT_DURATION
        Simulated time, seconds.
    dt : float, default DEFAULT_DT
        Control tick, seconds.

    Returns
    -------
    pentapod_kin.gait.Trajectory
        The walk of :func:`pentapod_kin.gait.simulate`.

    Raises
    ------
    ValueError
        If ``heading`` or ``speed`` is not a finite number, ``duration`` or
        ``dt`` not a positive one, or the walk longer than
        :func:`pentapod_kin.gait.simulate.max_ticks` (checked before it starts).
    """
    from ..gait import simulate
    from ..gait.simulate import max_ticks

    heading, speed = real(heading, "heading"), real(speed, "speed")
    duration, dt = positive(duration, "duration"), positive(dt, "dt")
    limit = max_ticks(check_robot(robot).n_legs)
    if duration / dt > limit:  # compared as floats: the ratio may be inf
        raise ValueError(f"duration / dt must be at most {limit} ticks, got "
                         f"{duration:g} / {dt:g} = {duration / dt:.4g}")
    ticks = max(2, round(duration / dt))
    command = np.array([speed * math.cos(heading), speed * math.sin(heading), 0.0])
    return simulate(robot, np.tile(command, (ticks, 1)), dt)


def sustained_speed(trajectory: Trajectory, heading: float) -> float:
    """Mean speed along ``heading`` over the second half of a walk, m/s.

    Parameters
    ----------
    trajectory : pentapod_kin.gait.Trajectory
        A walk such as :func:`walk` returns (the body keeps its heading).
    heading : float
        Direction of travel, radians, in the frame the walk started in.

    Returns
    -------
    float
        Body displacement along ``heading`` from the middle row to the last,
        divided by the time between them: the start-up transient is left out,
        several step cycles are averaged.

    Raises
    ------
    ValueError
        If ``heading`` is not a finite number.
    """
    heading = real(heading, "heading")
    half = trajectory.t.size // 2
    moved = trajectory.body[-1, :2] - trajectory.body[half, :2]
    elapsed = trajectory.t[-1] - trajectory.t[half]
    return float(moved @ _unit(np.asarray(heading)) / elapsed)


def max_sustained_speed(
    robot: Robot,
    heading: float,
    speeds: Any = DEFAULT_SPEEDS,
    duration: float = DEFAULT_DURATION,
    dt: float = DEFAULT_DT,
) -> tuple[float, list[Trajectory]]:
    """Top speed the planner sustains in one heading, by a ramp of commands.

    Parameters
    ----------
    robot : Robot
    heading : float
        Direction of travel in the body frame, radians.
    speeds : array-like, shape (k,), default DEFAULT_SPEEDS
        Commanded speeds of the ramp, m/s, ascending.
    duration, dt : float
        Simulated time and tick of each walk, seconds (:func:`walk`).

    Returns
    -------
    speed : float
        The highest :func:`sustained_speed` of the walks, m/s.
    walks : list of pentapod_kin.gait.Trajectory
        Every walk, slowest command first.

    Notes
    -----
    The sustained speed of one command is the speed table's
    (``examples/speed_table.py``): the mean over the second half of a 20 s
    walk. The planner keeps up with a command up to what the stride, the servo
    speed and the stability margin allow, then scales the body down, so the
    speed levels off (not quite monotonically) as the command grows. The ramp
    walks the commands in order and stops after ``RAMP_PATIENCE`` commands in
    a row that neither sustain their command (``SUSTAINED_FRACTION`` of it)
    nor raise the best speed by ``RAMP_GAIN``: the level has been reached.

    Raises
    ------
    ValueError
        If ``speeds`` is not a non-empty ascending 1-D array of positive
        finite values, or as :func:`walk` for the other options.
    """
    commands = _speed_ramp(speeds)
    best, stalled, walks = 0.0, 0, []
    for command in commands.tolist():
        trajectory = walk(robot, heading, command, duration, dt)
        walks.append(trajectory)
        achieved = sustained_speed(trajectory, heading)
        if achieved >= SUSTAINED_FRACTION * command or achieved > (1.0 + RAMP_GAIN) * best:
            stalled = 0
        else:
            stalled += 1
        best = max(best, achieved)
        if stalled == RAMP_PATIENCE:
            break
    return best, walks


def design_metrics(
    robot: Robot,
    headings: Any = DEFAULT_HEADINGS,
    speeds: Any = DEFAULT_SPEEDS,
    duration: float = DEFAULT_DURATION,
    dt: float = DEFAULT_DT,
) -> np.ndarray:
    """Measure the metrics of one design, as one record of a sweep.

    Parameters
    ----------
    robot : Robot
    headings : array-like, shape (h,), default DEFAULT_HEADINGS
        Directions of travel to walk in, radians (body frame).
    speeds : array-like, shape (k,), default DEFAULT_SPEEDS
        The ramp of commanded speeds of :func:`max_sustained_speed`, m/s.
    duration, dt : float
        Simulated time and tick of each walk, seconds; positive.

    Returns
    -------
    record : ndarray, shape (), structured
        Fields :data:`SWEEP_FIELDS` (the design) then :data:`METRIC_FIELDS`:

        - ``feasible``: True (a sweep marks designs it could not build False);
        - ``workspace_area``: smallest leg's ground workspace, m**2
          (:func:`workspace_area`);
        - ``stride``: shortest stride over the headings, m
          (:func:`stride_per_heading`);
        - ``max_speed``: slowest over the headings of the top sustained
          speed (:func:`max_sustained_speed`), m/s;
        - ``margin``: smallest static stability margin over every walk of the
          ramps, m;
        - ``torque_theta``, ``torque_phi``, ``torque_alpha``: peak absolute
          torque of each joint over all legs and ticks of those walks
          (:func:`stance_torques`), N m; ``peak_torque`` the largest of them.
          With vertical foot forces only, ``torque_theta`` is 0: the coxa
          turns about a vertical axis, which a vertical force has no moment
          about.

    Raises
    ------
    TypeError
        If ``robot`` is not a :class:`~pentapod_kin.Robot`.
    ValueError
        If ``headings`` or ``speeds`` is malformed (as
        :func:`stride_per_heading` and :func:`max_sustained_speed`),
        ``duration`` outside ``[MIN_DESIGN_DURATION, MAX_DESIGN_DURATION]``
        or ``dt`` outside ``[MIN_SIM_DT, MAX_SIM_DT]`` (:mod:`pentapod_kin.limits`).
    """
    check_robot(robot)
    options = _walk_options(headings, speeds, duration, dt)
    record = np.zeros((), dtype=_DTYPE)
    for name in SWEEP_FIELDS:
        record[name] = getattr(robot, name)
    record["feasible"] = True
    record["workspace_area"] = workspace_area(robot).min()
    record["stride"] = stride_per_heading(robot, options["headings"]).min()
    top, margins, peaks = [], [], []
    for heading in options["headings"]:
        speed, walks = max_sustained_speed(robot, heading, options["speeds"],
                                           options["duration"], options["dt"])
        top.append(speed)
        for trajectory in walks:
            margins.append(trajectory.margin.min())
            torques = np.abs(stance_torques(robot, trajectory.angles, trajectory.contact))
            peaks.append(torques.max(axis=(0, 1)))
    record["max_speed"] = min(top)
    record["margin"] = min(margins)
    peak = np.max(peaks, axis=0)
    record["torque_theta"], record["torque_phi"], record["torque_alpha"] = peak
    record["peak_torque"] = peak.max()
    return record
