"""Every tunable of the gait in one frozen, validated object.

:class:`GaitParams` holds the planner's options and the settings that were
module constants before. Lengths and speeds that depend on the robot's size
default to ``None``: :meth:`GaitParams.for_robot` fills each from a fraction
of the leg length ``L = coxa + femur + tibia`` (0.25 m on the default
robot, where every default reproduces the value the planner has always used,
bit for bit), so the gait scales to a larger or smaller robot. A value given
in metres (or m/s) is used as given.

Times, gains, fractions and counts do not scale.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, cast

from .._scalars import integer, non_negative, one_of, positive, real

__all__ = ["ATTITUDES", "CRAWL_FRACTIONS", "RELATIVE", "GaitParams"]

#: Body attitudes the planner keeps: level, or tilted with the ground plane.
ATTITUDES = ("level", "ground")

#: Defaults of the size-dependent fields, as fractions of the leg length
#: (metres per metre of leg, or per second for speeds); the comment is the
#: default robot's value (L = 0.25 m).
RELATIVE: Mapping[str, float] = MappingProxyType({
    "min_margin": 0.04,           # 10 mm
    "lift_height": 0.12,          # 30 mm
    "foothold_margin": 0.02,      # 5 mm
    "touchdown_speed": 0.4,       # 0.1 m/s
    "lookahead_step": 0.02,       # 5 mm
    "lookahead_tolerance": 4e-5,  # 0.01 mm
    "chord_span": 0.16,           # 40 mm
    "support_reach": 0.32,        # 80 mm
    "support_step": 0.04,         # 10 mm
    "lift_margin_buffer": 0.012,  # 3 mm
    "settle_speed": 0.2,          # 0.05 m/s
    "swing_band": 0.08,           # 20 mm
    "edge_ring": 0.04,            # 10 mm
    "edge_tolerance": 0.008,      # 2 mm
    "sway_speed": 0.5,            # 0.125 m/s
    "sway_margin": 0.012,         # 3 mm
    "crawl_half_stride": 0.24,    # 60 mm
    "crawl_turning": 1.2,         # 0.3 m per rad/s
    "gap_room": 0.16,             # 40 mm
    "escape_reach": 0.24,         # 60 mm
    "escape_step": 0.016,         # 4 mm
    "pose_speed": 0.2,            # 0.05 m/s
})

#: The crawl preset's fractions: half the stability margin, 5 mm on the default
#: robot; a 20 mm lift and a 0.15 m/s sway, so that a step takes less time.
CRAWL_FRACTIONS: Mapping[str, float] = MappingProxyType(
    {**RELATIVE, "min_margin": 0.02, "lift_height": 0.08, "sway_speed": 0.6})


@dataclass(frozen=True)
class GaitParams:
    """Tunables of :class:`~pentapod_kin.gait.Planner`, validated on construction.

    Fields marked *scaled* may be None (the default): :meth:`for_robot` gives
    them a fraction of the leg length ``L`` (value on the default robot in
    brackets). Units are SI: metres, seconds, radians.

    Attributes
    ----------
    min_margin : float or None, scaled 0.04 L [10 mm]
        Smallest static stability margin allowed: a leg is lifted only if the
        remaining stance feet keep the centre of mass this far inside their
        hull, and the body never moves so that the margin drops below it.
    lift_height : float or None, scaled 0.12 L [30 mm]
        Swing height of a foot above the line from lift-off to touchdown
        (:meth:`crawl`'s: 0.08 L).
    foothold_margin : float or None, scaled 0.02 L [5 mm]
        Distance kept from the workspace boundary (at ground and at swing
        height) by footholds and by the look-ahead.
    lookahead : float, default 1.0
        The leg whose turn it is to step lifts once it is this many seconds
        (at the current command) from the boundary of its workspace, as
        stability allows; sooner if the body is held up.
    min_swing_time : float, default 0.1
        Shortest swing, seconds, even when the servos could go faster.
    attitude : {"level", "ground"}, default "level"
        Keep the body level, or tilt it to the plane fitted to the footholds.
    command_timeout : float, default 0.25
        Command watchdog, seconds: without a fresh command the last one goes
        on this long after it arrived; then the body stops, feet down.
    touchdown_speed : float or None, scaled 0.4 L/s [0.1 m/s]
        With measured contacts, the fastest a swing foot is lowered (within
        ``touchdown_height`` of its foothold, if set), and the speed at which
        one that reached its foothold without a contact goes on down.
    rise_fraction : float, default 0.15
        Fraction of a swing spent rising to full height before the foot moves
        horizontally, and lowering after it stops (in (0, 0.5)).
    swing_samples : int, default 36
        Samples of a swing path used to time it and check it is reachable.
    low_lift : float, default 0.5
        Fraction of ``lift_height`` tried for a foot that cannot lift full
        height where it stands (high on uneven ground).
    swing_band : float or None, scaled 0.08 L [20 mm]
        Half-width of the band around a swing's path searched for high ground.
    band_samples : int, default 12
        Samples along that band.
    lookahead_step : float or None, scaled 0.02 L [5 mm]
        Scan step of the look-ahead along a foot's motion.
    lookahead_tolerance : float or None, scaled 4e-5 L [0.01 mm]
        Bisection tolerance of the look-ahead.
    chord_span : float or None, scaled 0.16 L [40 mm]
        Half-width of the band of workspace chords searched for a foothold.
    chord_count : int, default 9
        Chords across that band (odd, so one runs through the neutral point).
    short_stance : float, default 0.6
        The shorter stance tried on each chord, as a fraction of its full one.
    support_reach, support_step : float or None, scaled 0.32 L, 0.04 L [80, 10 mm]
        Half-width and spacing of the grid of footholds searched for a foot
        that props up the body so that a stuck leg can lift.
    edge_ring, edge_tolerance : float or None, scaled 0.04 L, 0.008 L [10, 2 mm]
        A foothold needs no ground higher than itself by ``edge_tolerance``
        within ``edge_ring`` of it (not at the foot of a block's edge); for
        ball feet (``foot_radius``), none higher within ``foot_radius +
        edge_ring`` and none lower within ``edge_ring`` (not on a top's rim).
    bisections : int, default 12
        Bisection rounds when a tick's body motion or swing progress must
        shrink (``2**-bisections`` of the asked motion).
    lift_margin_buffer : float or None, scaled 0.012 L [3 mm]
        Margin kept in the lift test above ``min_margin``, so the body need
        not slow down as soon as a leg is up.
    settle_speed : float or None, scaled 0.2 L/s [0.05 m/s]
        Fastest the body's height settles to the ground under its feet.
    tilt_speed : float, default 0.5
        Fastest its roll and pitch settle, rad/s.
    sway_gain : float, default 40.0
        Crawling: rate (1/s) at which the body is pulled towards where the
        next leg can lift, on top of the command.
    sway_speed : float or None, scaled 0.5 L/s [0.125 m/s]
        Crawling: the sway's speed cap when faster than the command, and the
        speed of an escape move (:meth:`crawl`'s: 0.6 L/s).
    sway_margin : float or None, scaled 0.012 L [3 mm]
        Crawling: margin a sway leaves beyond what the waiting lift needs.
    crawl_half_stride : float or None, scaled 0.24 L [60 mm]
        Crawling: each stance is centred on the foot's neutral point and at
        most this long each side of it.
    crawl_turning : float or None, scaled 1.2 L [0.3 m per rad/s]
        Crawling: a command turns (legs step in order round the body) rather
        than walks when its speed is below this times its turn rate.
    gap_room : float or None, scaled 0.16 L [40 mm]
        Crawling: room a spread neutral foot keeps from its workspace boundary.
    escape_reach, escape_step : float or None, scaled 0.24 L, 0.016 L [60, 4 mm]
        Crawling: radius and spacing of the body offsets searched for a place
        from which a held-up crawl can lift a leg.
    pose_speed : float or None, scaled 0.2 L/s [0.05 m/s]
        Posing: fastest the body's pose offset translates (each axis).
    pose_rate : float, default 0.5
        Posing: fastest its roll, pitch and yaw change, rad/s.
    max_acceleration : float or None, default None
        Fastest the body may speed up, m/s^2 (its turning rate at this over
        ``robot.body_radius``, the rim's acceleration): each tick the twist
        asked is scaled down so that the body's velocity changes by at most
        ``max_acceleration * dt``. Slowing down is left to the limits of
        the body kernel (a stop stays a stop). None: no limit, the
        kinematic gait, which starts at full speed in one tick. A real robot
        needs one: every start in a tick is an impulse the feet must carry by
        friction (see :doc:`/physics`).
    foot_radius : float or None, default None
        Radius of ball feet centred on the foot point, metres. Above zero,
        each stance foot rolls: its centre moves with the rotation of its
        shank, so the ball's point on the ground stays where it is
        (:mod:`~pentapod_kin.gait.rolling`). None or 0: point feet, which turn
        on their spot (the kinematic gait). For a robot with ball feet, their
        radius (the exports' sphere: ``models.mass.geometry(robot).foot_radius``);
        :func:`pentapod_kin.physics.closed_loop` fills None with the
        simulated foot's.
    touchdown_height : float or None, default None
        With measured contacts, the height over its foothold, metres, above
        which a swing foot being lowered comes down as fast as its swing and
        the servos go, slowing to ``touchdown_speed`` only below it. For a
        map of the ground trusted to that height: a foot meeting ground
        higher than the map says hits it at the swing's speed. None: every
        foot feels for the ground at ``touchdown_speed`` over the whole
        second half of its swing, as a planner must that does not know the
        ground.
    fractions : mapping of str to float, default :data:`RELATIVE`
        The fraction of ``L`` that :meth:`for_robot` gives each scaled field
        left None (names missing from the mapping keep their default).

    Raises
    ------
    ValueError
        If a field is out of its range (the message names it and the value).

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> from pentapod_kin.gait import GaitParams
    >>> params = GaitParams(lift_height=0.04).for_robot(pk.Robot())
    >>> params.lift_height, params.min_margin
    (0.04, 0.01)
    """

    min_margin: float | None = None
    lift_height: float | None = None
    foothold_margin: float | None = None
    lookahead: float = 1.0
    min_swing_time: float = 0.1
    attitude: str = "level"
    command_timeout: float = 0.25
    touchdown_speed: float | None = None
    rise_fraction: float = 0.15
    swing_samples: int = 36
    low_lift: float = 0.5
    swing_band: float | None = None
    band_samples: int = 12
    lookahead_step: float | None = None
    lookahead_tolerance: float | None = None
    chord_span: float | None = None
    chord_count: int = 9
    short_stance: float = 0.6
    support_reach: float | None = None
    support_step: float | None = None
    edge_ring: float | None = None
    edge_tolerance: float | None = None
    bisections: int = 12
    lift_margin_buffer: float | None = None
    settle_speed: float | None = None
    tilt_speed: float = 0.5
    sway_gain: float = 40.0
    sway_speed: float | None = None
    sway_margin: float | None = None
    crawl_half_stride: float | None = None
    crawl_turning: float | None = None
    gap_room: float | None = None
    escape_reach: float | None = None
    escape_step: float | None = None
    pose_speed: float | None = None
    pose_rate: float = 0.5
    max_acceleration: float | None = None
    foot_radius: float | None = None
    touchdown_height: float | None = None
    fractions: Mapping[str, float] = field(default_factory=lambda: RELATIVE, hash=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "fractions", _check_fractions(self.fractions))
        for name, rule in _RULES.items():
            value = getattr(self, name)
            if value is None and (name in self.fractions or name in _OPTIONAL):
                continue
            object.__setattr__(self, name, rule(value, name))
        if self.chord_count % 2 == 0:
            raise ValueError(f"chord_count must be odd (one chord through the neutral "
                             f"point), got {self.chord_count}")

    @classmethod
    def crawl(cls, **changes: Any) -> GaitParams:
        """Return the settings a crawl on the legs left needs (legs disabled).

        A smaller stability margin by default, 0.02 L (5 mm on the default
        robot): with four working legs the body must sway over the feet down
        before every lift, and the five-legged walk's 10 mm leaves it little
        room to. A lower lift, 0.08 L (20 mm), and a faster sway, 0.6 L/s
        (0.15 m/s), so that a step takes less time: the margin is taken about
        the centre of mass, which a tucked leg moves off the body origin.
        ``changes`` override any field.

        Examples
        --------
        >>> import pentapod_kin as pk
        >>> GaitParams.crawl().for_robot(pk.Robot()).min_margin
        0.005
        """
        return cls(**{"fractions": CRAWL_FRACTIONS, **changes})

    def __reduce__(self) -> tuple[Any, ...]:
        # a mapping proxy does not pickle: rebuild from plain values (copies, Dask)
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        values["fractions"] = dict(self.fractions)
        return (_rebuild, (values,))

    def replace(self, **changes: Any) -> GaitParams:
        """Return a copy with ``changes`` applied (and validated)."""
        return dataclasses.replace(self, **changes)

    def for_robot(self, robot: Any) -> ResolvedGaitParams:
        """Return a copy with every scaled field that is None given its value for ``robot``.

        Parameters
        ----------
        robot : Robot

        Returns
        -------
        GaitParams
            No field None (typed as ``ResolvedGaitParams`` for the checker): each
            scaled one is ``fractions[name] * L`` with
            ``L = robot.coxa + robot.femur + robot.tibia``.
        """
        leg = robot.coxa + robot.femur + robot.tibia
        filled = {name: fraction * leg for name, fraction in self.fractions.items()
                  if getattr(self, name) is None}
        # every scaled field is in fractions (checked on construction), so none is left None
        return cast("ResolvedGaitParams", dataclasses.replace(self, **filled) if filled else self)


if TYPE_CHECKING:
    class ResolvedGaitParams(GaitParams):
        """A :class:`GaitParams` after :meth:`~GaitParams.for_robot`: no scaled field is None.

        Only for the type checker; at run time it is :class:`GaitParams`.
        """

        min_margin: float
        lift_height: float
        foothold_margin: float
        touchdown_speed: float
        swing_band: float
        lookahead_step: float
        lookahead_tolerance: float
        chord_span: float
        support_reach: float
        support_step: float
        edge_ring: float
        edge_tolerance: float
        lift_margin_buffer: float
        settle_speed: float
        sway_speed: float
        sway_margin: float
        crawl_half_stride: float
        crawl_turning: float
        gap_room: float
        escape_reach: float
        escape_step: float
        pose_speed: float
else:
    ResolvedGaitParams = GaitParams


def _rebuild(values: dict[str, Any]) -> GaitParams:
    return GaitParams(**values)


def _check_fractions(value: Any) -> Mapping[str, float]:
    if not isinstance(value, Mapping) or not set(value) <= set(RELATIVE):
        raise ValueError(f"fractions must map scaled field names {sorted(RELATIVE)} to "
                         f"fractions of the leg length, got {value!r:.80}")
    checked = {**RELATIVE, **{k: positive(v, f"fractions[{k!r}]") for k, v in value.items()}}
    return MappingProxyType(checked)


def _rise(value: Any, name: str) -> float:
    return real(value, name, low=0.0, high=0.5, low_open=True, high_open=True)


def _fraction(value: Any, name: str) -> float:
    return real(value, name, low=0.0, high=1.0, low_open=True)


def _count(value: Any, name: str) -> int:
    return integer(value, name, low=2, high=10_000)


_length = non_negative
_positive_length = positive


def _attitude(value: Any, name: str) -> str:
    return one_of(value, name, ATTITUDES)


#: How each field is checked (a scaled field that is None is filled later).
_RULES: dict[str, Callable[[Any, str], Any]] = {
    "min_margin": _length,
    "lift_height": _positive_length,
    "foothold_margin": _length,
    "lookahead": non_negative,
    "min_swing_time": positive,
    "attitude": _attitude,
    "command_timeout": non_negative,
    "touchdown_speed": _positive_length,
    "rise_fraction": _rise,
    "swing_samples": _count,
    "low_lift": _fraction,
    "swing_band": _length,
    "band_samples": _count,
    "lookahead_step": _positive_length,
    "lookahead_tolerance": _positive_length,
    "chord_span": _length,
    "chord_count": lambda v, n: integer(v, n, low=1, high=1001),
    "short_stance": _fraction,
    "support_reach": _length,
    "support_step": _positive_length,
    "edge_ring": _length,
    "edge_tolerance": _length,
    "bisections": lambda v, n: integer(v, n, low=1, high=60),
    "lift_margin_buffer": _length,
    "settle_speed": _positive_length,
    "tilt_speed": positive,
    "sway_gain": non_negative,
    "sway_speed": _positive_length,
    "sway_margin": _length,
    "crawl_half_stride": _positive_length,
    "crawl_turning": _length,
    "gap_room": _length,
    "escape_reach": _length,
    "escape_step": _positive_length,
    "pose_speed": _positive_length,
    "pose_rate": positive,
    "max_acceleration": positive,
    "foot_radius": _length,
    "touchdown_height": _length,
}

#: Fields that may stay None (no limit, point feet, feeling all the way down), not scaled.
_OPTIONAL = frozenset({"max_acceleration", "foot_radius", "touchdown_height"})

assert set(_RULES) | {"fractions"} == {f.name for f in dataclasses.fields(GaitParams)}
