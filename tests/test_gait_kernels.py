"""The gait's glue kernels against their plain-Python references (tests/reference.py)."""

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st
from numba import njit

import pentapod_kin as pk
from pentapod_kin import frames
from pentapod_kin._core._exit import MAX_EVENTS
from pentapod_kin.gait import Planner, simulate
from pentapod_kin.gait.foothold_search import (
    _longest_first,
    apply_chord_rule,
    best_duty,
    best_flat_foothold,
    chord_halves,
    foothold_candidates,
)
from pentapod_kin.gait.footholds import stance_times
from pentapod_kin.gait.ground import Ground
from pentapod_kin.gait.swing import hold_in_world, swing_masks, swing_times
from pentapod_kin.gait.walk import all_down

from . import reference

ROBOT = pk.Robot()
P = Planner(ROBOT, 0.01).params
STEP, TOL = P.lookahead_step, P.lookahead_tolerance
#: The exits' scratch that chord_halves takes.
EXIT_SCRATCH = (np.empty(MAX_EVENTS), np.empty(MAX_EVENTS))
#: The kernels' closed forms give the exit within TOL inside it; the two IKs may
#: disagree on a point within round-off of it, which moves it by at most one more TOL.
ROOM_TOL = 2 * TOL
#: Feet mid-walk, body frame: every 10th state of a short walk.
WALK = simulate(ROBOT, np.tile([0.1, 0.04, 0.3], (300, 1)))
STATES = range(0, 301, 10)

commands = st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-1.0, 1.0))


def feet_body(k):
    return frames.world_to_body(WALK.body[k], WALK.feet[k])


@given(k=st.sampled_from(STATES), command=commands, only=st.integers(-1, ROBOT.n_legs - 1))
def test_stance_times_match_the_reference(k, command, only):
    fb = np.ascontiguousarray(feet_body(k))
    got = np.empty(ROBOT.n_legs)
    stance_times(WALK.body[k], WALK.feet[k], np.array(command), only, ROBOT._params,
                 ROBOT._boundary_params, P.lift_height, STEP, TOL, P.foothold_margin, got,
                 EXIT_SCRATCH[0])
    want = reference.stance_times(ROBOT, fb.tolist(), command, only, P.lift_height,
                                  P.foothold_margin)
    speed = np.hypot(-command[0] + command[2] * fb[:, 1], -command[1] - command[2] * fb[:, 0])
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    finite = np.isfinite(want)
    assert np.all(np.abs(got[finite] - np.array(want)[finite]) <= ROOM_TOL / speed[finite])


@given(leg=st.integers(0, ROBOT.n_legs - 1), angle=st.floats(-np.pi, np.pi),
       dz=st.floats(-0.02, 0.02))
def test_chord_halves_match_the_reference(leg, angle, dz):
    neutral = ROBOT.neutral_feet[leg] + [0.0, 0.0, dz]
    along = np.array([np.cos(angle), np.sin(angle)])
    offsets = np.linspace(-1.0, 1.0, P.chord_count)
    bases, half = np.empty((offsets.size, 2)), np.empty(offsets.size)
    chord_halves(ROBOT._params, ROBOT._boundary_params, leg, neutral, along, offsets,
                 P.chord_span, P.lift_height, STEP, TOL, P.foothold_margin, bases, half, False,
                 *EXIT_SCRATCH)
    want_bases, want_half = reference.chord_halves(ROBOT, leg, neutral.tolist(), along.tolist(),
                                                   offsets.tolist(), P.chord_span,
                                                   P.lift_height, P.foothold_margin)
    np.testing.assert_allclose(bases, want_bases, rtol=0, atol=1e-15)
    np.testing.assert_allclose(half, want_half, rtol=0, atol=ROOM_TOL)
    # the crawl's rule measures the centred chord only, the same, and no other
    centred = np.empty(offsets.size)
    chord_halves(ROBOT._params, ROBOT._boundary_params, leg, neutral, along, offsets,
                 P.chord_span, P.lift_height, STEP, TOL, P.foothold_margin, bases, centred,
                 True, *EXIT_SCRATCH)
    np.testing.assert_array_equal(centred, np.where(offsets == 0.0, half, -1.0))
    rule = half.copy()
    assert apply_chord_rule(rule, offsets, True, 0.01) == bool(min(half[offsets == 0.0], 0.01) > 0)
    np.testing.assert_array_equal(rule, np.where(offsets == 0.0, np.minimum(half, 0.01), -1.0))


@given(seed=st.integers(0, 2**32 - 1))
def test_foothold_candidates_and_best_duty_match_the_reference(seed):
    rng = np.random.default_rng(seed)
    k = 9
    half = rng.uniform(-0.01, 0.04, k)
    bases = rng.uniform(-0.2, 0.2, (k, 2))
    along = np.array([0.6, 0.8])
    touch, halves = np.empty((2 * k, 3)), np.empty(2 * k)
    foothold_candidates(half, bases, along, -0.1, 0.6, touch, halves)
    want = [(h, b) for h, b in zip(list(half) + list(0.6 * half), list(bases) * 2, strict=True)]
    np.testing.assert_array_equal(halves, [h for h, _ in want])
    np.testing.assert_allclose(touch[:, :2], [b - h * along for h, b in want], rtol=0,
                               atol=1e-16)
    assert np.all(touch[:, 2] == -0.1)
    swing = rng.uniform(-0.1, 0.5, 2 * k)
    level = rng.random(2 * k) > 0.2
    command = rng.uniform(-0.2, 0.2, 3)
    got = best_duty(halves, touch, swing, level, command)
    assert got == reference.best_duty(halves.tolist(), touch.tolist(), swing.tolist(),
                                      level.tolist(), command.tolist())


def test_best_duty_finds_none_when_nothing_is_fit():
    touch = np.zeros((2, 3))
    assert best_duty(np.array([-1.0, 0.02]), touch, np.array([0.3, -1.0]),
                     np.ones(2, dtype=bool), np.array([0.1, 0.0, 0.0])) == -1


# a stance so long that every swing rounds to a duty factor of 1: a tie the lower index wins
@example(k=0, leg=0, command=(0.0, 0.0, 4.576281553406786e-34), lift=0.5, shift=0.0234375,
         centred=False, first=1)
@given(k=st.sampled_from(STATES), leg=st.integers(0, ROBOT.n_legs - 1), command=commands,
       lift=st.sampled_from([0.5, 1.0, 2.0]), shift=st.floats(-0.03, 0.03),
       centred=st.booleans(), first=st.integers(-1, 2 * P.chord_count - 1))
def test_the_bounded_foothold_search_finds_the_full_searchs_foothold(k, leg, command, lift,
                                                                     shift, centred, first):
    # the bounds only skip swings that cannot win: the index is the full search's,
    # whichever candidate is timed first
    neutral = ROBOT.neutral_feet[leg].copy()  # on the ground, body frame
    motion = np.array([-command[0] + command[2] * neutral[1],
                       -command[1] - command[2] * neutral[0]])
    along = motion / max(np.hypot(*motion), 1e-9)
    offsets = np.linspace(-1.0, 1.0, P.chord_count)
    bases, half = np.empty((offsets.size, 2)), np.empty(offsets.size)
    chord_halves(ROBOT._params, ROBOT._boundary_params, leg, neutral, along, offsets,
                 P.chord_span, P.lift_height, STEP, TOL, P.foothold_margin, bases, half, False,
                 *EXIT_SCRATCH)
    if centred:  # the crawl's rule: the middle chord only
        half = np.where(offsets == 0.0, half, -1.0)
    touch, halves = np.empty((2 * offsets.size, 3)), np.empty(2 * offsets.size)
    foothold_candidates(half, bases, along, neutral[2], P.short_stance, touch, halves)
    start = np.ascontiguousarray(feet_body(k)[leg]) + [shift, -shift, 0.0]
    args = (ROBOT._params, leg, start)
    timing = (lift * P.lift_height, ROBOT.servo_speed, P.min_swing_time, P.swing_samples,
              P.rise_fraction)
    swing = np.empty(touch.shape[0])
    swing_times(*args, touch, *timing, swing)
    want = best_duty(halves, touch, swing, np.ones(touch.shape[0], dtype=bool),
                     np.array(command))
    got, seconds = best_flat_foothold(*args, halves, touch, np.array(command), *timing, first,
                                      np.empty(halves.size), np.empty(halves.size, np.int64))
    assert got == want
    # the same sum over the path, divided by the servo speed: the fastmath flag
    # ``arcp`` may take the division as a product with the reciprocal (an ulp)
    np.testing.assert_allclose(seconds, swing[want] if want >= 0 else -1.0, rtol=1e-15)


@given(seed=st.integers(0, 2**32 - 1), rise=st.sampled_from([0.15, 0.2, 0.5]))
def test_swing_masks_match_the_reference(seed, rise):
    rng = np.random.default_rng(seed)
    n = 6
    contact, active = rng.random(n) > 0.5, rng.random(n) > 0.2
    phase = np.where(contact, 0.0, rng.choice([0.0, rise, 0.5, 1.0 - rise, 0.99], n))
    feet, target = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    out, points = np.empty((4, n), dtype=bool), np.empty((n, 3))
    moving = swing_masks(contact, active, phase, rise, feet, target, out, points)
    want = reference.swing_masks(contact.tolist(), active.tolist(), phase.tolist(), rise)
    assert out.tolist() == want
    assert moving == sum(want[3])
    np.testing.assert_array_equal(points, np.where(np.array(want[1])[:, None], target, feet))
    assert all_down(contact, active) == all(c or not a for c, a in zip(contact, active,
                                                                          strict=True))



@given(seed=st.integers(0, 2**32 - 1), rise=st.sampled_from([0.15, 0.2, 0.5]))
def test_holding_swings_on_level_ground_matches_the_terrain_path(seed, rise):
    # the compiled flat-ground pass against the general one on a terrain of height 0
    rng = np.random.default_rng(seed)
    planners = [Planner(ROBOT, 0.01) for _ in range(2)]
    walks = [p._walk for p in planners]
    n = ROBOT.n_legs
    contact, active = rng.random(n) > 0.5, rng.random(n) > 0.2
    phase = np.where(contact, 0.0, rng.choice([0.0, rise, 0.5, 1.0 - rise, 0.99], n))
    pose = np.concatenate([rng.normal(0.0, 0.1, 3), rng.normal(0.0, 0.2, 3)])
    target_body, target_world = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    for w in walks:
        w.contact[:], w.active[:], w.phase[:], w.pose[:] = contact, active, phase, pose
        w.target_body[:], w.target_world[:] = target_body, target_world
    level = Ground(None, P)
    assert level.flat
    zero = Ground(lambda x, y: np.zeros(np.shape(x)), P)
    assert not zero.flat
    hold_in_world(walks[0], level, rise)
    hold_in_world(walks[1], zero, rise)
    np.testing.assert_allclose(walks[0].target_world, walks[1].target_world, rtol=0,
                               atol=1e-15)
    np.testing.assert_allclose(walks[0].target_body, walks[1].target_body, rtol=0, atol=1e-15)


@given(ticks=st.integers(1, 200), command=commands, posed=st.booleans())
def test_the_level_ground_replan_chooses_each_young_swing_as_choose_does(ticks, command, posed):
    # one compiled call for every young swing: the footholds and swing heights
    # of choose and swing_time, leg by leg, bit for bit
    planner = Planner(ROBOT, 0.01)
    pose = (0.0, 0.01, -0.01, 0.05, -0.05, 0.1) if posed else None
    for _ in range(ticks):
        planner.step((0.1, 0.04, 0.3), pose=pose)
    walk, footholds = planner._walk, planner._footholds
    walk.command = np.array(command)
    rule = planner._stepping.chord_rule
    want_target, want_lift = walk.target_body.copy(), walk.swing_lift.copy()
    for leg in np.flatnonzero(~walk.contact & walk.active & (walk.phase < 0.5)):
        target, seconds = footholds.choose(walk, leg, walk.command, rule)
        if seconds is None:
            seconds = footholds.swing_time(walk, leg, target, P.lift_height)
        if seconds >= 0:
            want_target[leg], want_lift[leg] = target, P.lift_height
    footholds.replan(walk, rule)
    np.testing.assert_array_equal(walk.target_body, want_target)
    np.testing.assert_array_equal(walk.swing_lift, want_lift)


@njit
def _order_of(stance):
    order = np.empty(stance.size, dtype=np.int64)
    _longest_first(stance, stance.size, order)
    return order


@given(st.lists(st.sampled_from([-1.0, 0.0, 0.2, 0.2, 0.5, np.inf, -np.inf, np.nan])
                | st.floats(-1.0, 1.0), min_size=0, max_size=18))
def test_the_searchs_candidate_order_is_numpys_stable_sort_longest_first(values):
    # ties keep their index order and NaN goes last, as np.argsort of the negated stances
    stance = np.array(values, dtype=np.float64)
    np.testing.assert_array_equal(_order_of(stance), np.argsort(-stance, kind="mergesort"))
