"""The crawl: walking on the legs left when some are disabled.

One foot up at a time, in a quadruped's lateral sequence when walking (in
order round the body when turning); each stance centred on its neutral
point, the working legs' neutral feet spread evenly round the body; the body
pulled each tick towards where the next leg can lift (the sway). A disabled
leg is held tucked up against the body.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._boundary import solve_foot
from .._core._config import JIT
from .._core._frames import rotation_rows, to_body
from ..robot import Robot
from .centre_of_mass import MassPoints
from .foothold_search import STILL, ChordRule
from .footholds import Footholds, liftable
from .params import ResolvedGaitParams
from .stability import landed_feet, margin, nearest_inside
from .stepping import Stepping
from .swing import solve_one
from .walk import Walk

__all__ = ["Crawl", "crawl_robot", "offset_grid"]

#: Fractions (largest first) of the way to evenly spread headings tried for
#: the neutral feet of the working legs.
_SPREAD_FRACTIONS = np.linspace(1.0, 0.0, 21)

#: Tucked poses tried for a disabled leg: (fraction of the hip-to-neutral
#: reach kept, rise above the neutral foot as a fraction of the leg length),
#: first in reach wins.
_TUCKS = ((0.6, 0.24), (0.6, 0.16), (0.8, 0.16), (0.8, 0.08), (1.0, 0.08))


def crawl_robot(robot: Robot, disabled_legs: Sequence[int]) -> Robot:
    """Return the robot to crawl on with ``disabled_legs``: wider coxas beside each gap.

    A robot with the default joint limits gets :meth:`Robot.for_disabled_legs`
    (its working coxas may turn into the gap a tucked leg leaves); a robot
    with limits of its own keeps them (they may be mechanical). The crawl's
    margin comes from :meth:`GaitParams.crawl`, which the planner takes when
    it is given ``disabled_legs`` and no ``params``.

    Examples
    --------
    >>> import pentapod_kin as pk
    >>> robot = crawl_robot(pk.Robot(), (0,))
    >>> float(robot.joint_limits[1, 0, 1] - pk.Robot().joint_limits[1, 0, 1]) > 0
    True
    """
    disabled = tuple(disabled_legs)
    if disabled and robot.has_default_joint_limits:
        return robot.for_disabled_legs(disabled)
    return robot


def offset_grid(reach: float, step: float) -> np.ndarray:
    """Horizontal offsets ``(K, 2)`` on a square grid within ``reach`` of 0, nearest first."""
    span = np.arange(-reach, reach + 1e-9, step)
    grid = np.stack(np.meshgrid(span, span), axis=-1).reshape(-1, 2)
    distance = np.hypot(grid[:, 0], grid[:, 1])
    keep = distance <= reach + 1e-9
    return grid[keep][np.argsort(distance[keep], kind="stable")]


@njit(**JIT)
def first_lift_pose(p: NDArray[np.float64], pose: NDArray[np.float64], feet: NDArray[np.float64],
                    stance: NDArray[np.bool_], leg: int, offsets: NDArray[np.float64],
                    need: float, lift: float, com: NDArray[np.float64]) -> int:
    """Index of the first body offset from which ``leg`` can lift; -1 if none.

    There, the stance feet but ``leg`` keep ``need`` of margin about the
    centre of mass (``com``, world ``x, y`` from the body origin), and every
    stance foot is reachable where it stands and ``lift`` above it.
    """
    test = pose.copy()
    r = rotation_rows(pose[3], pose[4], pose[5])
    others = stance.copy()
    others[leg] = False
    for k in range(offsets.shape[0]):
        test[0] = pose[0] + offsets[k, 0]
        test[1] = pose[1] + offsets[k, 1]
        if margin(feet, others, test[0] + com[0], test[1] + com[1]) < need:
            continue
        reachable = True
        for i in range(feet.shape[0]):
            if stance[i]:
                for dz in (0.0, lift):
                    bx, by, bz = to_body(r, test, feet[i, 0], feet[i, 1], feet[i, 2] + dz)
                    reachable = reachable and solve_foot(bx, by, bz, p, i)[3]
        if reachable:
            return k
    return -1


class Crawl(Stepping):
    """Stepping on the working legs, one foot up at a time.

    Parameters
    ----------
    robot : Robot
    params : GaitParams
        Resolved for the robot.
    footholds : Footholds
    disabled_legs : tuple of int
        The legs held tucked up.
    dt : float
        Control period, seconds (an escape move ends on its goal).
    """

    def __init__(self, robot: Robot, params: ResolvedGaitParams, footholds: Footholds,
                 disabled_legs: tuple[int, ...], dt: float) -> None:
        super().__init__(robot, params, footholds)
        self.disabled_legs = disabled_legs
        self._dt = dt
        self.escape_offsets = offset_grid(params.escape_reach, params.escape_step)
        self._command = np.full(3, math.nan)
        self._goal: tuple[int, np.ndarray] | None = None
        self._helped: int | None = None
        self._mass = MassPoints(robot)

    @property
    def _need(self) -> float:
        """Margin a sway or escape leaves for the next lift."""
        p = self.params
        return p.min_margin + p.lift_margin_buffer + p.sway_margin

    @property
    def chord_rule(self) -> ChordRule:
        """The centred chord only, at most ``crawl_half_stride`` each side: equal steps."""
        return ChordRule(centred_only=True, max_half=self.params.crawl_half_stride)

    def prepare(self, walk: Walk) -> None:
        """Spread the working legs' neutral feet and check that a stable crawl exists.

        Then take the centre of mass (``walk.com_body``) standing on them, the
        disabled legs tucked: a tucked leg moves it off the body origin by
        about twice the crawl's margin (11 mm towards the leg on the default
        robot), so every margin and sway of the crawl is taken about it. It is
        taken with the working feet at their neutral points: a swinging leg
        moves it too (by 4-7 mm), but a centre of mass that moved with the
        swing could leave the margin a lift was allowed on.
        """
        self._spread_evenly(walk)
        self._check_gait_exists(walk)
        feet = self.tucked_feet(walk.neutral, walk.neutral)
        angles = np.array([solve_one(*feet[leg], self.robot._params, leg)[:3]
                           for leg in range(feet.shape[0])])
        walk.com_body = self._mass.com_body(angles)

    def tucked_feet(self, neutral: np.ndarray, feet_body: np.ndarray) -> np.ndarray:
        """``feet_body`` with each disabled leg pulled in towards its hip and up, in reach."""
        tucked = feet_body.copy()
        hips = self.robot.hip_positions
        leg_length = self.robot.coxa + self.robot.femur + self.robot.tibia
        for leg in self.disabled_legs:
            for pull, rise in _TUCKS:
                foot = hips[leg] + pull * (neutral[leg] - hips[leg])
                foot[2] = neutral[leg, 2] + rise * leg_length
                if solve_one(*foot, self.robot._params, leg)[3]:
                    tucked[leg] = foot
                    break
            else:
                raise ValueError(f"disabled leg {leg} has no tucked pose in reach")
        return tucked

    def _spread_evenly(self, walk: Walk) -> None:
        """Spread the neutral feet of the working legs evenly round the body.

        The working legs' feet, in their order round the body, are given
        headings (about the body centre) evenly spaced and centred on the
        headings they have, so that a crawl stands on a stance as square as a
        quadruped's. Each foot turns, at its radius, the largest fraction of
        the way there that keeps it reachable there and at swing height
        ``gap_room`` from its workspace boundary (legs beside a gap need the
        coxa range of :meth:`Robot.for_disabled_legs
        <pentapod_kin.robot.Robot.for_disabled_legs>` to get far).
        """
        neutral = walk.neutral
        working = np.flatnonzero(walk.active)
        heading = np.arctan2(neutral[working, 1], neutral[working, 0])
        # headings unwrapped in order round the body, from the first working leg
        unwrapped = heading[0] + np.mod(heading - heading[0], 2.0 * math.pi)
        even = 2.0 * math.pi / working.size * np.arange(working.size)
        goals = even + np.mean(unwrapped - even)
        for leg, now, goal in zip(working, unwrapped, goals, strict=True):
            radius = math.hypot(*neutral[leg, :2])
            for fraction in _SPREAD_FRACTIONS:
                angle = now + fraction * (goal - now)
                foot = neutral[leg].copy()
                foot[:2] = radius * math.cos(angle), radius * math.sin(angle)
                if liftable(self.robot._params, leg, foot[None], self.params.lift_height,
                            self.params.gap_room)[0]:
                    neutral[leg] = foot
                    break

    def _check_gait_exists(self, walk: Walk) -> None:
        """Raise ValueError when a working leg cannot be lifted from any body position.

        With the feet at their neutral points, the others' hull must hold a
        point ``min_margin`` (plus the lift buffer) inside it.
        """
        buffer = self.params.lift_margin_buffer
        need = self.params.min_margin + buffer
        working = np.flatnonzero(walk.active)
        for leg in working:
            others = walk.neutral[working[working != leg]]
            best = -math.inf
            if others.shape[0] >= 3:
                centre = others[:, :2].mean(axis=0)
                best = margin(others, np.ones(others.shape[0], dtype=np.bool_), *centre)
            if best < need:
                raise ValueError(
                    f"disabled_legs {self.disabled_legs} leave no statically stable gait: "
                    f"with {working.size} working legs, lifting leg {leg} leaves at best "
                    f"{max(best, 0.0) * 1e3:.1f} mm of margin, less than "
                    f"min_margin + {buffer * 1e3:.0f} mm")

    def _order(self, walk: Walk, command: np.ndarray) -> None:
        """Choose the crawl's stepping order for ``command`` and the leg to start it.

        Walking, the working legs sorted round the body from the one at the
        right front of the motion, ``w0..w3``, step ``w0, w2, w1, w3``: a
        quadruped's lateral sequence (each hind foot steps up behind the fore
        foot on its side, which steps next). Turning, they step in order
        round the body, in the direction of the turn. The most urgent leg
        (least stance left) starts.
        """
        working = np.flatnonzero(walk.active)
        heading = np.arctan2(walk.neutral[working, 1], walk.neutral[working, 0])
        vx, vy, wz = command
        if math.hypot(vx, vy) >= self.params.crawl_turning * abs(wz):
            rank = np.mod(heading - math.atan2(vy, vx) + 0.5 * math.pi, 2.0 * math.pi)
            around = working[np.argsort(rank)]
            self.sequence = around[[0, 2, 1, 3]] if around.size == 4 else around
        else:
            around = working[np.argsort(np.mod(heading, 2.0 * math.pi))]
            self.sequence = around if wz > 0 else around[::-1]
        time_left = self.footholds.time_to_boundary(walk, command)
        self.turn = int(np.argmin(time_left[self.sequence]))
        self._goal = self._helped = None

    def plan_lifts(self, walk: Walk, command: np.ndarray) -> None:
        """Lift the next leg of the crawl, one foot up at a time.

        With every foot down the turn's leg lifts once the margin allows
        (:meth:`twist` sways the body there). If the body is held up and it
        cannot, it lifts with just ``min_margin`` left; failing that, the
        nearest body position (offsets up to ``escape_reach``) from which a
        leg can lift (the turn's first, then by least stance left) becomes the
        body's goal, and that leg steps next: another leg than the turn's to
        where it best props the body up for the turn's lift, the turn staying
        (the second time for the same leg, to its own foothold, and the crawl
        goes on from it).
        """
        if not any(command.tolist()):
            return
        if not np.array_equal(command, self._command):
            self._command = command.copy()
            self._order(walk, command)
        if not walk.all_down():
            return
        leg = int(self.sequence[self.turn])
        if self._goal is not None and self._goal[0] != leg:
            # another leg steps for the turn's: where it best props the body
            # up for that leg's lift, else to its own foothold; the turn stays
            helper = self._goal[0]
            if (self.try_lift(walk, helper, command, support_for=leg)
                    or self.try_lift(walk, helper, command)):
                self._goal = None
                self._helped = leg
            return
        held_up = walk.scale == 0.0
        if (self.try_lift(walk, leg, command)
                or (held_up and self.try_lift(walk, leg, command,
                                              need=self.params.min_margin))):
            self.turn = (self.turn + 1) % self.sequence.size
            self._goal = self._helped = None
            return
        if not held_up or self._goal is not None:
            return
        self._set_escape(walk, command, leg)

    def reanchor(self, turn: np.ndarray, shift: np.ndarray) -> None:
        """Move the escape goal (world x, y) by the planar map ``p -> turn @ p + shift``."""
        if self._goal is not None:
            self._goal = (self._goal[0], turn @ self._goal[1] + shift)

    def _set_escape(self, walk: Walk, command: np.ndarray, leg: int) -> None:
        """Make the nearest body position from which a leg can lift the body's goal."""
        stance_time = self.footholds.time_to_boundary(walk, command)
        candidates = [leg] + [int(o) for o in np.argsort(stance_time)
                              if o != leg and walk.active[o]]
        for other in candidates:
            k = first_lift_pose(self.robot._params, walk.pose, walk.feet, walk.contact, other,
                                self.escape_offsets, self._need, self.params.lift_height,
                                np.array(walk.com()) - walk.pose[:2])
            if k >= 0:
                self._goal = (other, walk.pose[:2] + self.escape_offsets[k])
                if other != leg and self._helped == leg:
                    # a prop did not free it: the crawl goes on from the other leg
                    self.turn = int(np.flatnonzero(self.sequence == other)[0])
                    self._helped = None
                return

    def twist(self, walk: Walk, command: np.ndarray) -> np.ndarray:
        """Return this tick's twist crawling: the command plus a sway.

        The sway pulls the centre of mass (at ``sway_gain``) towards the
        nearest point where the next leg to lift would leave ``sway_margin``
        more than the lift needs, over the feet down once the swing lands;
        "nearest" to its place over the feet (where it would be with them all
        at their neutral points) across the walk, and to where it is along
        it, so that the sway neither drifts sideways nor holds the walk back. With an
        escape goal set (:meth:`plan_lifts`) the body moves straight there
        instead, at ``sway_speed``.
        """
        if not any(command.tolist()):
            return command
        pose = walk.pose
        c, s = math.cos(pose[5]), math.sin(pose[5])
        if self._goal is not None:
            error = self._goal[1] - pose[:2]
            distance = math.hypot(*error)
            if distance < STILL:
                return np.zeros(3)
            wx, wy = error * (min(self.params.sway_speed, distance / self._dt) / distance)
            return np.array([c * wx + s * wy, -s * wx + c * wy, 0.0])
        landed = np.empty_like(walk.feet)
        landed_feet(pose, walk.feet, walk.contact, walk.target_body, landed)
        active = walk.active
        move = np.array([c * command[0] - s * command[1], s * command[0] + c * command[1]])
        rotation = np.array([[c, -s], [s, c]])
        com = np.array(walk.com())
        # the centre of mass' place over the feet, as the body's is
        place = (landed[active, :2] - walk.neutral[active, :2] @ rotation.T).mean(axis=0)
        place += com - pose[:2]
        speed = math.hypot(*move)
        if speed > STILL:
            along = move / speed
            place += ((com - place) @ along) * along
        others = active.copy()
        others[self.sequence[self.turn]] = False
        tx, ty, _ = nearest_inside(landed[others, :2], place[0], place[1], self._need)
        velocity = move + self.params.sway_gain * (np.array([tx, ty]) - com)
        cap = max(speed, self.params.sway_speed)
        velocity *= min(1.0, cap / max(math.hypot(*velocity), STILL))
        wx, wy = velocity
        return np.array([c * wx + s * wy, -s * wx + c * wy, command[2]])
