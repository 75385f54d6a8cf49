"""Stepping strategies: which leg lifts when, and where it goes.

A strategy is chosen once, when the planner is built: :class:`FreeGait` for a
robot with every leg working, :class:`~pentapod_kin.gait.crawl.Crawl` when
legs are disabled. Each tick the planner asks its strategy to

- :meth:`Stepping.plan_lifts`: start the swings due this tick;
- :meth:`Stepping.twist`: the body twist to ask for (the command, or the
  command plus a sway);
- :attr:`Stepping.due`: the legs that must stay liftable while the body
  moves (the body kernel keeps their lift possible);
- :attr:`Stepping.chord_rule`: how long a stance each chord of the workspace
  may give a foothold.

Both share :meth:`Stepping.try_lift`.
"""

from __future__ import annotations

import numpy as np

from ..robot import Robot
from .foothold_search import ChordRule
from .footholds import Footholds
from .params import ResolvedGaitParams
from .stability import margin
from .swing import start_swing
from .walk import Walk

__all__ = ["FreeGait", "Stepping", "lift_sequence"]

#: The free gait's chord rule: every chord, as long a stance as it allows.
_EVERY_CHORD = ChordRule(centred_only=False, max_half=np.inf)


def lift_sequence(n_legs: int) -> np.ndarray:
    """Order in which legs take turns to step.

    Each leg two places on from the last (0, 2, 4, 1, 3 for five legs), so
    consecutive steps are never by neighbours; with an even number of legs,
    every other leg, then the rest.
    """
    if n_legs % 2:
        return (2 * np.arange(n_legs)) % n_legs
    return np.concatenate([np.arange(0, n_legs, 2), np.arange(1, n_legs, 2)])


class Stepping:
    """What every strategy shares: its parts, the turn order and the lift itself.

    Parameters
    ----------
    robot : Robot
    params : GaitParams
        Resolved for the robot.
    footholds : Footholds
    """

    def __init__(self, robot: Robot, params: ResolvedGaitParams, footholds: Footholds) -> None:
        self.robot, self.params, self.footholds = robot, params, footholds
        self.due = np.zeros(robot.n_legs, dtype=np.bool_)
        self.sequence = lift_sequence(robot.n_legs)
        self.turn = 0

    def reanchor(self, turn: np.ndarray, shift: np.ndarray) -> None:
        """Move world-frame goals by the planar map ``p -> turn @ p + shift``; none here."""

    def prepare(self, walk: Walk) -> None:
        """Adjust the neutral feet before the robot stands (nothing by default)."""

    def tucked_feet(self, neutral: np.ndarray, feet_body: np.ndarray) -> np.ndarray:
        """Body-frame feet to start from: ``feet_body`` (no leg is tucked by default)."""
        return feet_body

    def start(self, walk: Walk) -> None:
        """Fix the stepping order once the robot stands on its working legs."""
        self.sequence = np.array([leg for leg in lift_sequence(self.robot.n_legs)
                                  if walk.active[leg]])

    def plan_lifts(self, walk: Walk, command: np.ndarray) -> None:
        """Start the swings due this tick under ``command``."""
        raise NotImplementedError

    def twist(self, walk: Walk, command: np.ndarray) -> np.ndarray:
        """Body twist to ask for this tick: the command."""
        return command

    @property
    def chord_rule(self) -> ChordRule:
        """Half-stance to use on each chord, of what each allows: all of it."""
        return _EVERY_CHORD

    def try_lift(self, walk: Walk, leg: int, command: np.ndarray, support_for: int | None = None,
                 need: float | None = None) -> bool:
        """Lift ``leg`` to its foothold if the feet left keep ``need`` of margin.

        The foothold is :meth:`Footholds.choose`'s, or with ``support_for``
        the one that best lets that leg lift; ``need`` defaults to
        ``min_margin`` plus the lift buffer. Where the foothold cannot be
        swung to at full height, the neutral point, then both at a low lift,
        are tried. True if it lifted.
        """
        remaining = walk.contact.copy()
        remaining[leg] = False
        if need is None:
            need = self.params.min_margin + self.params.lift_margin_buffer
        if margin(walk.feet, remaining, *walk.com()) < need:
            return False
        footholds = self.footholds
        seconds: float | None = None
        if support_for is None:
            target, seconds = footholds.choose(walk, leg, command, self.chord_rule)
        else:
            support = footholds.supporting(walk, leg, support_for)
            if support is None:  # no supporting foothold (choose always finds one)
                return False
            target = support
        neutral = footholds.neutral(walk, leg)
        low = self.params.low_lift
        for foothold, fraction in ((target, 1.0), (neutral, 1.0), (target, low),
                                   (neutral, low)):
            lift = footholds.clear_lift(walk, leg, foothold, fraction)
            # the search's own timing of the first, where it has one
            if seconds is None:
                seconds = footholds.swing_time(walk, leg, foothold, lift)
            if seconds >= 0:
                target = foothold
                break
            seconds = None
        else:
            return False
        self.due[leg] = False
        start_swing(walk, leg, target, lift)
        return True


class FreeGait(Stepping):
    """The free gait of a robot with every leg working.

    Legs take turns in :func:`lift_sequence` order, so every leg steps once
    per cycle and the steps spread evenly over it. The leg whose turn it is
    lifts when the look-ahead says it has less than ``lookahead`` seconds of
    stance left, the leg two turns back has landed, and the stance feet left
    keep the centre of mass ``min_margin`` (plus a small buffer) inside their
    hull. Consecutive legs of the sequence are never neighbours, so they may
    swing together: stability decides whether one or two legs are up. When
    the body is held up and the turn's leg cannot go, another foot steps to
    where it best props the body up for it, most urgent first; the turn stays.
    """

    def plan_lifts(self, walk: Walk, command: np.ndarray) -> None:
        """Lift the next leg of the stepping sequence when its stance runs out."""
        self.due.fill(False)
        # any() of Python floats, not of the (3,) arrays: a tenth of the time
        if not any(command.tolist()):
            return
        sequence = self.sequence
        time_left = self.footholds.time_to_boundary
        # still first: walking, that settles it without the all-down check
        if not any(walk.velocity.tolist()) and walk.all_down():
            # starting from a stand: the sequence starts at the most urgent leg
            first = int(np.argmin(np.where(walk.active, time_left(walk, command), np.inf)))
            self.turn = int(np.flatnonzero(sequence == first)[0])
        leg = sequence[self.turn]
        if not walk.contact[leg]:
            return
        self.due[leg] = True
        held_up = walk.scale < 1.0
        if time_left(walk, command, leg)[leg] >= self.params.lookahead and not held_up:
            return
        if walk.contact[sequence[self.turn - 2]] and self.try_lift(walk, leg, command):
            self.turn = (self.turn + 1) % sequence.size
            return
        if not (held_up and walk.all_down()):
            return
        # the turn's leg is stuck with every foot down: re-place another foot
        # where it best props the body up without it, most urgent first; the
        # turn stays
        for other in np.argsort(time_left(walk, command)):
            if other != leg and self.try_lift(walk, other, command, support_for=leg):
                return
