"""The foothold search's compiled parts: a band of chords, its candidates, the best of them.

For a leg about to swing (:meth:`.footholds.Footholds.choose`), chords of
the workspace parallel to the stance foot's motion at its neutral point are
measured across a band around that point (:func:`chord_halves`, by the
closed-form exits of :mod:`pentapod_kin._core._exit`); a :class:`ChordRule`
says how much of each chord a stance may take; each chord gives two
candidate footholds (:func:`foothold_candidates`), and the one whose next
stance has the best duty factor wins (:func:`best_duty`, or on level ground
:func:`best_flat_foothold`, which times few swings in full). On level ground
the whole search is one call (:func:`flat_foothold`), and the re-plan of
every young swing another (:func:`replan_flat`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._boundary import room_along_both_ways, solve_foot
from .._core._config import JIT, LEAF_JIT
from .swing import Solve, joint_change, path_angle, path_solve, swing_time

__all__ = [
    "STILL",
    "YOUNG",
    "ChordRule",
    "apply_chord_rule",
    "best_duty",
    "best_flat_foothold",
    "chord_halves",
    "flat_foothold",
    "foot_velocity",
    "foothold_band",
    "foothold_candidates",
    "replan_flat",
    "stance_foot_velocity",
    "stance_time",
]

#: Foot speeds below this (m/s) count as standing still for the look-ahead.
STILL = 1e-9

#: A swing before this phase is young: a new command re-plans its foothold.
YOUNG = 0.5


class ChordRule(NamedTuple):
    """How long a stance each chord of a foothold band may take, of what it allows.

    The free gait takes all of it on every chord; the crawl only the centred
    chord's (``centred_only``), at most ``max_half`` each side.
    """

    centred_only: bool
    max_half: float


@njit(**JIT)
def apply_chord_rule(half: NDArray[np.float64], offsets: NDArray[np.float64],
                     centred_only: bool, max_half: float) -> bool:
    """Apply a :class:`ChordRule` to the half-stances ``half`` in place; True if any is > 0.

    A chord the rule leaves out gets -1; NaN stays NaN.
    """
    usable = False
    for i in range(half.size):
        if centred_only and offsets[i] != 0.0:
            half[i] = -1.0
        elif half[i] > max_half:
            half[i] = max_half
        usable |= half[i] > 0.0
    return usable


def stance_foot_velocity(vx: float, vy: float, wz: float, x: float,
                         y: float) -> tuple[float, float]:
    """Velocity (body frame) of a stance foot at ``(x, y)`` under the twist ``(vx, vy, wz)``."""
    return -vx + wz * y, -vy - wz * x


#: :func:`stance_foot_velocity` compiled, for the kernels (inlined into each).
foot_velocity = njit(inline="always", **JIT)(stance_foot_velocity)


@njit(inline="always", **JIT)
def stance_time(half: float, x: float, y: float, vx: float, vy: float, wz: float) -> float:
    """Seconds of a stance ``2 half`` long whose rear end is at ``(x, y)`` under the twist."""
    return 2.0 * half / max(np.hypot(*foot_velocity(vx, vy, wz, x, y)), STILL)


@njit(inline="always", **JIT)
def _nan_min(a: float, b: float) -> float:
    """``np.minimum`` of two floats: NaN if either is."""
    return a if math.isnan(a) or a < b else b


@njit(**LEAF_JIT)
def chord_halves(p: NDArray[np.float64], q: NDArray[np.float64], leg: int,
                 neutral: NDArray[np.float64], along: NDArray[np.float64],
                 offsets: NDArray[np.float64], span: float, lift: float, step: float,
                 tol: float, foothold_margin: float, bases: NDArray[np.float64],
                 half: NDArray[np.float64], centred_only: bool, events: NDArray[np.float64],
                 reverse: NDArray[np.float64]) -> None:
    """Half-stance each chord of a foothold band allows, for :meth:`Footholds.choose`.

    Chord ``i`` runs along the unit ``along`` through ``bases[i]``, the
    body-frame ``neutral`` point moved ``span * offsets[i]`` across; its
    half-stance is the least boundary distance from the base forwards and
    backwards, at ground height and at ``lift`` above, less
    ``foothold_margin`` (NaN where a distance is). With ``centred_only``
    (the crawl's :class:`ChordRule`, which keeps no other) only the centred
    chord is measured, the others get -1. ``events`` and ``reverse`` are the
    exits' scratch, :data:`~pentapod_kin._core._exit.MAX_EVENTS` floats each.
    """
    ax, ay = along[0], along[1]
    cx, cy = -ay, ax
    for i in range(offsets.size):
        shift = span * offsets[i]
        bx = neutral[0] + shift * cx
        by = neutral[1] + shift * cy
        bases[i, 0], bases[i, 1] = bx, by
        if centred_only and offsets[i] != 0.0:
            half[i] = -1.0
            continue
        room = math.inf
        for height in (0.0, lift):
            ahead, behind = room_along_both_ways(bx, by, neutral[2] + height, ax, ay, p, q,
                                                 leg, step, tol, events, reverse)
            room = _nan_min(_nan_min(room, ahead), behind)
        half[i] = room - foothold_margin


@njit(**JIT)
def foothold_candidates(half: NDArray[np.float64], bases: NDArray[np.float64],
                        along: NDArray[np.float64], ground: float, short: float,
                        touch: NDArray[np.float64], halves: NDArray[np.float64]) -> None:
    """Rear ends ``touch`` ``(2 K, 3)`` of the stances centred on each chord's base.

    The first ``K`` stances are the chords' full ``half`` each side, the
    others ``short`` of it; ``halves`` gets the half-stance of each.
    """
    k = half.size
    for i in range(2 * k):
        h = half[i] if i < k else short * half[i - k]
        halves[i] = h
        touch[i, 0] = bases[i % k, 0] - h * along[0]
        touch[i, 1] = bases[i % k, 1] - h * along[1]
        touch[i, 2] = ground


@njit(**JIT)
def best_duty(halves: NDArray[np.float64], touch: NDArray[np.float64],
              swing: NDArray[np.float64], level: NDArray[np.bool_],
              command: NDArray[np.float64]) -> int:
    """Index of the candidate foothold with the best duty factor, or -1 if none is fit.

    A candidate is fit with a positive half-stance and swing time and
    ``level``; its duty factor is its stance time (twice the half-stance
    over the stance feet's speed there under ``command``) over that plus
    its swing time. Ties go to the first, as ``np.argmax``.
    """
    vx, vy, wz = command[0], command[1], command[2]
    best, best_duty = -1, -math.inf
    for i in range(halves.size):
        if not (halves[i] > 0.0 and swing[i] > 0.0 and level[i]):
            continue
        stance = stance_time(halves[i], touch[i, 0], touch[i, 1], vx, vy, wz)
        duty = stance / (stance + swing[i])
        if math.isnan(duty):
            return -1
        if duty > best_duty:
            best, best_duty = i, duty
    return best if math.isfinite(best_duty) else -1


#: Relative slack on the bounds of :func:`best_flat_foothold`, far above
#: rounding: a bound may only ever skip a swing that cannot win.
_BOUND_SLACK = 1e-9

#: Seconds of swing, per second of stance, within which a duty factor
#: ``s / (s + t)`` may round to the same float as at the exact budget (a few
#: ulps of 1): a long stance rounds every swing under ``s * 2**-53`` to a duty
#: of exactly 1, where the exact budget is 0 and a lower index could still tie.
_TIE_WINDOW = 2.0**-48


@njit(inline="always", **JIT)
def _budget(stance: float, best_duty: float, servo_speed: float) -> float:
    """Joint change (radians) above which a swing's duty factor is below ``best_duty``.

    ``t <= s (1 - d) / d`` keeps ``s / (s + t) >= d``; the slacks keep every
    swing whose computed duty factor could equal ``best_duty`` (a tie, which
    the lower index wins) inside the budget.
    """
    seconds = (stance * (1.0 - best_duty) / best_duty * (1.0 + _BOUND_SLACK)
               + stance * _TIE_WINDOW / best_duty)
    return seconds * servo_speed


@njit(inline="always", **JIT)
def _too_slow(low: float, stance: float, best_duty: float, servo_speed: float,
              min_time: float) -> bool:
    """Whether a swing of at least ``low`` radians of joint change loses to ``best_duty``."""
    return stance / (stance + max(low * (1.0 - _BOUND_SLACK) / servo_speed,
                                  min_time)) < best_duty


@njit(inline="always", **JIT)
def _cannot_win(p: NDArray[np.float64], leg: int, start: NDArray[np.float64],
                touch: NDArray[np.float64], lift: float, samples: int, rise: float,
                marks: tuple[int, int, int, int], first: Solve, stance: float,
                best_duty: float, servo_speed: float, min_time: float) -> tuple[bool, Solve]:
    """Whether the swing from ``start`` (solved: ``first``) to ``touch`` can be skipped.

    It can if the path leaves the workspace at one of its ``marks`` (the
    samples of rise, middle, descent and end) or if the joint changes
    between the points solved so far, summed along the path, already make
    it too slow to beat ``best_duty`` with a stance of ``stance`` seconds.
    The swing's time sums every sample step's largest change, which is at
    least the largest change over any run of steps, so each such sum bounds
    it from below, and adding a point between two only raises the sum. The
    rise is solved first, then the end, so the lift and the whole move bound
    it from the second solve (most candidates go by then), then the middle
    and the descent; none that could win is skipped. Also returns the end's
    solve (``first`` where the rise alone skips it).
    """
    r = path_solve(p, leg, start, touch, lift, samples, rise, marks[0])
    rise_change = joint_change(first, r)
    if not r[3] or _too_slow(rise_change, stance, best_duty, servo_speed, min_time):
        return True, first
    e = path_solve(p, leg, start, touch, lift, samples, rise, marks[3])
    if not e[3] or _too_slow(rise_change + joint_change(r, e), stance, best_duty, servo_speed,
                             min_time):
        return True, e
    m = path_solve(p, leg, start, touch, lift, samples, rise, marks[1])
    low = rise_change + joint_change(r, m)
    if not m[3] or _too_slow(low + joint_change(m, e), stance, best_duty, servo_speed,
                             min_time):
        return True, e
    d = path_solve(p, leg, start, touch, lift, samples, rise, marks[2])
    return not d[3] or _too_slow(low + joint_change(m, d) + joint_change(d, e), stance,
                                 best_duty, servo_speed, min_time), e


@njit(inline="always", **JIT)
def _longest_first(stance: NDArray[np.float64], n: int, order: NDArray[np.int64]) -> None:
    """Write into ``order[:n]`` the indices of ``stance[:n]``, longest first, ties in index order.

    ``np.argsort(-stance, kind="mergesort")`` (NaN last), without making an
    array: an insertion sort, for the search's few candidates.
    """
    for i in range(n):
        key = -stance[i]
        j = i
        while j > 0 and _after(-stance[order[j - 1]], key):
            order[j] = order[j - 1]
            j -= 1
        order[j] = i


@njit(inline="always", **JIT)
def _after(a: float, b: float) -> bool:
    """Whether ``a`` sorts after ``b`` ascending, NaN last (NumPy's order)."""
    return a > b or (math.isnan(a) and not math.isnan(b))


@njit(inline="always", **JIT)
def _to_front(order: NDArray[np.int64], first: int) -> None:
    """Move the entry ``first`` of ``order`` to its front, the others keeping their order."""
    at = 0
    while order[at] != first:
        at += 1
    for j in range(at, 0, -1):
        order[j] = order[j - 1]
    order[0] = first


@njit(**LEAF_JIT)
def best_flat_foothold(p: NDArray[np.float64], leg: int, start: NDArray[np.float64],
                       halves: NDArray[np.float64], touch: NDArray[np.float64],
                       command: NDArray[np.float64], lift: float, servo_speed: float,
                       min_time: float, samples: int, rise: float, first: int,
                       stance: NDArray[np.float64],
                       order: NDArray[np.int64]) -> tuple[int, float]:
    """:func:`best_duty` of :func:`~.swing.swing_times` from ``start``, on level ground.

    Returns the index and that swing's time (``-1, -1.0`` if none is fit).
    The same index and time, timing few swings in full: candidates are taken longest
    stance first; one whose duty factor cannot beat the best so far even
    with the shortest swing ends the search; the joint changes between the
    path's start, end and three samples between (rise, middle, descent)
    bound a swing's time from below and skip it (:func:`_cannot_win`), and a
    full timing stops once it is too slow to win.

    ``first`` (an index, or -1) is timed before the others: the leg's last
    winner, which wins again about three times in four under a changing
    command, so the bounds skip most others from the start. The answer
    does not depend on it: every skip is of a swing strictly worse than
    one already timed, and ties go to the lower index whatever the order.
    ``stance`` and ``order`` are scratch of at least ``halves.size``.
    """
    vx, vy, wz = command[0], command[1], command[2]
    n = halves.size
    for i in range(n):
        stance[i] = (stance_time(halves[i], touch[i, 0], touch[i, 1], vx, vy, wz)
                     if halves[i] > 0.0 else -1.0)
    origin = solve_foot(start[0], start[1], start[2], p, leg)
    if not origin[3]:  # every path starts outside the workspace
        return -1, -1.0
    marks = (int(math.ceil(rise * samples)), samples // 2,
             int(math.floor((1.0 - rise) * samples)), samples)
    best, best_duty, best_time = -1, -math.inf, -1.0
    _longest_first(stance, n, order)
    if 0 <= first < n and stance[first] > 0.0:
        _to_front(order, first)
    for k in range(n):
        i = order[k]
        s = stance[i]
        if not s > 0.0 or s / (s + min_time) < best_duty:
            break  # sorted: no later candidate can win either
        skip, last = _cannot_win(p, leg, start, touch[i], lift, samples, rise, marks, origin,
                                 s, best_duty, servo_speed, min_time)
        if skip:
            continue
        budget = math.inf if best < 0 else _budget(s, best_duty, servo_speed)
        total = path_angle(p, leg, start, touch[i], lift, samples, rise, budget, origin, last)
        if not 0.0 <= total < math.inf:
            continue
        seconds = max(total / servo_speed, min_time)
        duty = s / (s + seconds)
        if duty > best_duty or (duty == best_duty and i < best):
            best, best_duty, best_time = i, duty, seconds
    return best, best_time


@njit(**LEAF_JIT)
def foothold_band(p: NDArray[np.float64], q: NDArray[np.float64], leg: int,
                  neutral: NDArray[np.float64], along: NDArray[np.float64],
                  offsets: NDArray[np.float64], centred_only: bool, max_half: float,
                  span: float, lift: float, step: float, tol: float, foothold_margin: float,
                  short: float, bases: NDArray[np.float64], half: NDArray[np.float64],
                  touch: NDArray[np.float64], halves: NDArray[np.float64],
                  events: NDArray[np.float64], reverse: NDArray[np.float64]) -> bool:
    """Write a band's candidate footholds (body frame, ``neutral``'s height); False if none.

    :func:`chord_halves`, the :class:`ChordRule` ``(centred_only, max_half)``
    and :func:`foothold_candidates` (each chord's full centred stance, and a
    shorter one nearer its centre) into ``touch`` and ``halves``.
    """
    chord_halves(p, q, leg, neutral, along, offsets, span, lift, step, tol, foothold_margin,
                 bases, half, centred_only, events, reverse)
    if not apply_chord_rule(half, offsets, centred_only, max_half):
        return False
    foothold_candidates(half, bases, along, neutral[2], short, touch, halves)
    return True


@njit(**LEAF_JIT)
def flat_foothold(p: NDArray[np.float64], q: NDArray[np.float64], leg: int,
                  neutral: NDArray[np.float64], along: NDArray[np.float64],
                  offsets: NDArray[np.float64], centred_only: bool, max_half: float,
                  span: float, lift: float, step: float, tol: float, foothold_margin: float,
                  short: float, start: NDArray[np.float64], command: NDArray[np.float64],
                  servo_speed: float, min_time: float, samples: int, rise: float,
                  bases: NDArray[np.float64], half: NDArray[np.float64],
                  touch: NDArray[np.float64], halves: NDArray[np.float64],
                  winners: NDArray[np.int64], events: NDArray[np.float64],
                  reverse: NDArray[np.float64], stance: NDArray[np.float64],
                  order: NDArray[np.int64]) -> tuple[int, float]:
    """:meth:`Footholds.choose`'s search on level ground, in one call.

    :func:`foothold_band` and :func:`best_flat_foothold`: the index of the
    foothold in ``touch`` and its swing time, or ``-1, -1.0`` if none is fit.
    ``winners[leg]``, the leg's last answer, is timed first and gets this one.
    The last four arrays are scratch (:func:`chord_halves`, :func:`best_flat_foothold`).
    """
    best, seconds = -1, -1.0
    if foothold_band(p, q, leg, neutral, along, offsets, centred_only, max_half, span,
                     lift, step, tol, foothold_margin, short, bases, half, touch, halves,
                     events, reverse):
        best, seconds = best_flat_foothold(p, leg, start, halves, touch, command, lift,
                                           servo_speed, min_time, samples, rise, winners[leg],
                                           stance, order)
    winners[leg] = best
    return best, seconds


@njit(**LEAF_JIT)
def replan_flat(p: NDArray[np.float64], q: NDArray[np.float64], contact: NDArray[np.bool_],
                active: NDArray[np.bool_], phase: NDArray[np.float64],
                neutral: NDArray[np.float64], ground: float, along: NDArray[np.float64],
                offsets: NDArray[np.float64], centred_only: bool, max_half: float,
                span: float, lift: float, step: float, tol: float, foothold_margin: float,
                short: float, swing_body: NDArray[np.float64], command: NDArray[np.float64],
                servo_speed: float, min_time: float, samples: int, rise: float,
                bases: NDArray[np.float64], half: NDArray[np.float64],
                touch: NDArray[np.float64], halves: NDArray[np.float64],
                winners: NDArray[np.int64], events: NDArray[np.float64],
                reverse: NDArray[np.float64], stance: NDArray[np.float64],
                order: NDArray[np.int64], point: NDArray[np.float64],
                target_body: NDArray[np.float64], swing_lift: NDArray[np.float64]) -> None:
    """:meth:`Footholds.replan` on level ground, every young swing in one call.

    A swing is young before phase :data:`YOUNG`. Its foothold is :func:`flat_foothold`'s
    from ``neutral[leg]`` at ``ground`` height along ``along[leg]`` (NaN for a
    foot that stands still: the neutral point), kept with swing height
    ``lift`` if the swing there is in reach. ``point`` (3,) is scratch, as the
    four arrays before it (:func:`flat_foothold`).
    """
    for leg in range(contact.size):
        if contact[leg] or not active[leg] or not phase[leg] < YOUNG:
            continue
        point[0], point[1], point[2] = neutral[leg, 0], neutral[leg, 1], ground
        best, seconds = -1, -1.0
        if not math.isnan(along[leg, 0]):
            best, seconds = flat_foothold(p, q, leg, point, along[leg], offsets, centred_only,
                                          max_half, span, lift, step, tol, foothold_margin,
                                          short, swing_body[leg], command, servo_speed,
                                          min_time, samples, rise, bases, half, touch, halves,
                                          winners, events, reverse, stance, order)
        if best >= 0:
            target = touch[best]
        else:  # the neutral point, not timed by the search
            target = point
            seconds = swing_time(p, leg, swing_body[leg], point, lift, servo_speed, min_time,
                                 samples, rise)
        if seconds >= 0.0:
            target_body[leg, 0], target_body[leg, 1], target_body[leg, 2] = (
                target[0], target[1], target[2])
            swing_lift[leg] = lift
