"""Tests of the servo layer: calibration, the two-timer schedule, budget, slew limits."""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.servo import (
    ATMEGA2560_INTERRUPT,
    FU3_ANGLE_TOLERANCE,
    InterruptModel,
    ServoMap,
    pulse_us_from_servo_angle,
    servo_angle_from_pulse_us,
    slew_limit,
    slew_max_step,
    timer_tick_us,
    timing_error_budget,
    two_timer_schedule,
)

#: Round trips of the affine calibration: a few ulps of a 2000 us pulse / angle.
ANGLE_TOL = 1e-12
PULSE_TOL = 1e-9
#: Sums of tick multiples (periods -> times), microseconds.
TIME_TOL = 1e-9

ROBOT = pk.Robot()
SERVOS = ServoMap(ROBOT)
N_CHANNELS = 3 * ROBOT.n_legs

# Table 5 of the report: servos 1..5 (channels 0..4), angle in degrees, timer in ms.
TABLE5_DEG = [45.0, 90.0, 180.0, 0.0, 90.0]
TABLE5_US = [1250.0, 1500.0, 2000.0, 1000.0, 1500.0]

def random_angles(rng, robot, shape=()):
    """Angles inside the joint limits, limits themselves included now and then."""
    lo, hi = robot.joint_limits[..., 0], robot.joint_limits[..., 1]
    u = rng.uniform(size=(*shape, robot.n_legs, 3))
    u[u < 0.05] = 0.0
    u[u > 0.95] = 1.0
    return lo + u * (hi - lo)


def random_servo_map(rng, robot):
    """A calibration with permuted channels, mixed directions, trims, wide servos."""
    n = robot.n_legs
    return ServoMap(
        robot,
        channels=rng.permutation(3 * n).reshape(n, 3),
        directions=rng.choice([-1.0, 1.0], size=(n, 3)),
        at_0_us=500.0,
        at_180_us=2500.0,
        trim_us=rng.uniform(-50.0, 50.0, size=(n, 3)),
        pulse_range_us=(500.0, 2500.0),
    )


# ---------------------------------------------------------------- the report's example


def test_table5_angles_give_table5_pulses():
    pulses = pulse_us_from_servo_angle(np.radians(TABLE5_DEG))
    np.testing.assert_allclose(pulses, TABLE5_US, atol=PULSE_TOL)


def test_worked_example_events_pins_and_periods():
    s = two_timer_schedule(TABLE5_US)
    assert s.times_us.tolist() == [1000.0, 1250.0, 1500.0, 2000.0]
    assert s.pins == ((3,), (0,), (1, 4), (2,))
    # in the report's 1-based servo numbers: 4 | 1 | 2 and 5 | 3
    assert [[c + 1 for c in event] for event in s.pins] == [[4], [1], [2, 5], [3]]
    # the walk-through writes a = 1.25 ms; by Table 6 the first period is 1.0 ms
    assert s.periods_us.tolist() == [1000.0, 250.0, 250.0, 500.0]
    assert s.idle_us == 18000.0
    assert s.max_error_us == 0.0
    assert s.merge_error_us == 0.0


def test_worked_example_interrupt_table():
    table = two_timer_schedule(TABLE5_US).interrupt_table(timer_hz=16e6, prescaler=8)
    assert table.tick_us == 0.5
    assert table.frame_ticks == 40000
    assert table.periods_ticks.dtype == np.int64
    assert table.periods_ticks.tolist() == [2000, 500, 500, 1000]
    assert table.pin_masks.tolist() == [1 << 3, 1 << 0, (1 << 1) | (1 << 4), 1 << 2]
    # running sum of the periods is each event's time in ticks
    assert np.cumsum(table.periods_ticks).tolist() == [2000, 2500, 3000, 4000]


def test_interrupt_table_finer_timer_scales_ticks():
    schedule = two_timer_schedule(TABLE5_US)
    table = schedule.interrupt_table(timer_hz=16e6, prescaler=1, counter_bits=32)
    assert table.periods_ticks.tolist() == [16000, 4000, 4000, 8000]
    assert table.frame_ticks == 320000
    # 20 ms is 320000 ticks of 16 MHz: a 16-bit timer 1 cannot count it
    with pytest.raises(ValueError, match="320000 ticks does not fit a 16-bit counter"):
        schedule.interrupt_table(timer_hz=16e6, prescaler=1)


def test_worked_example_waveform():
    s = two_timer_schedule(TABLE5_US)
    t = np.array([0.0, 999.5, 1000.0, 1499.5, 1500.0, 1999.5, 2000.0, 19999.0, 20000.0])
    high = s.waveform(t)
    assert high.shape == (t.size, 5)
    expected_servo4 = [True, True, False, False, False, False, False, False, True]
    assert high[:, 3].tolist() == expected_servo4
    assert high[:, 2].tolist() == [True] * 6 + [False, False, True]


# ---------------------------------------------------------------- schedule properties

pulse_lists = st.integers(1, 24).flatmap(
    lambda n: st.lists(
        st.one_of(
            st.floats(500.0, 2500.0),
            # a few values repeat so channels share ticks
            st.sampled_from([1000.0, 1250.0, 1500.0, 1500.25, 1500.5, 2000.0]),
        ),
        min_size=n,
        max_size=n,
    )
)
ticks = st.sampled_from([0.5, 0.0625, 1.0, 4.0, 0.3])


@given(pulses=pulse_lists, tick=ticks)
def test_schedule_properties(pulses, tick):
    p = np.array(pulses)
    s = two_timer_schedule(p, tick_us=tick)
    n = p.size
    # every channel falls exactly once
    assert sorted(c for event in s.pins for c in event) == list(range(n))
    assert all(list(event) == sorted(event) for event in s.pins)
    np.testing.assert_array_equal(s.fall_us, s.times_us[s.event_of_channel])
    # sorted, strictly increasing, on the tick
    assert np.all(np.diff(s.times_us) > 0)
    k = s.times_us / tick
    np.testing.assert_allclose(k, np.rint(k), atol=1e-9)
    # within half a tick of the pulse; channels on one tick share an event
    assert s.max_error_us <= tick / 2 + TIME_TOL
    assert np.all(np.abs(s.fall_us - p) <= tick / 2 + TIME_TOL)
    assert s.merge_error_us == 0.0
    for event in s.pins:
        assert np.unique(np.rint(p[list(event)] / tick)).size == 1
    # periods add up to the times; the idle time fills the frame
    assert np.all(s.periods_us > 0)
    np.testing.assert_allclose(np.cumsum(s.periods_us), s.times_us, atol=TIME_TOL)
    assert s.idle_us == pytest.approx(s.frame_us - s.times_us[-1], abs=TIME_TOL)


@given(pulses=pulse_lists, tick=ticks)
def test_waveform_high_exactly_until_each_fall(pulses, tick):
    s = two_timer_schedule(pulses, tick_us=tick)
    eps = tick / 8
    fall = s.fall_us
    assert np.all(s.waveform(0.0))
    assert not np.any(np.diagonal(s.waveform(fall)))
    for offset in (0.0, s.frame_us, -s.frame_us):  # the frame repeats
        assert np.all(np.diagonal(s.waveform(offset + fall - eps)))
        assert not np.any(np.diagonal(s.waveform(offset + fall + eps)))
    # at any time the high channels are exactly those not yet fallen
    t = np.linspace(0.0, s.frame_us, 500, endpoint=False)
    np.testing.assert_array_equal(s.waveform(t), t[:, None] < fall)


@given(pulses=pulse_lists, tick=st.sampled_from([0.5, 0.0625, 1.0, 4.0]))
def test_interrupt_table_matches_schedule(pulses, tick):
    s = two_timer_schedule(pulses, tick_us=tick)
    table = s.interrupt_table(timer_hz=1e6 / tick, prescaler=1, counter_bits=32)
    assert table.periods_ticks.dtype == np.int64
    assert table.pin_masks.dtype == np.uint64
    np.testing.assert_allclose(np.cumsum(table.periods_ticks) * tick, s.times_us, atol=TIME_TOL)
    for mask, event in zip(table.pin_masks.tolist(), s.pins, strict=True):
        assert mask == sum(1 << c for c in event)


@given(
    pulses=st.lists(st.floats(1000.0, 2000.0), min_size=N_CHANNELS, max_size=N_CHANNELS),
    min_gap=st.sampled_from([0.5, 1.0, 2.0, 3.3, 5.0, 20.0, 120.0]),
)
def test_merged_schedule_keeps_gaps_and_stays_in_budget(pulses, min_gap):
    p = np.array(pulses)
    s = two_timer_schedule(p, min_gap_us=min_gap)
    assert sorted(c for event in s.pins for c in event) == list(range(N_CHANNELS))
    assert np.all(np.diff(s.times_us) >= min_gap)
    assert s.times_us[0] >= min_gap
    np.testing.assert_allclose(np.cumsum(s.periods_us), s.times_us, atol=TIME_TOL)
    # an event lies between the earliest and latest tick it lowers
    q = np.rint(p / s.tick_us) * s.tick_us
    for time, event in zip(s.times_us, s.pins, strict=True):
        assert q[list(event)].min() <= time <= q[list(event)].max()
    budget = timing_error_budget(SERVOS, tick_us=s.tick_us, min_gap_us=min_gap)
    assert s.max_error_us <= budget.pulse_error_us + TIME_TOL
    assert s.merge_error_us <= budget.merge_us + TIME_TOL


@pytest.mark.parametrize("min_gap", [1.0, 3.0, 5.0])
def test_budget_is_reached_by_a_chain_of_every_channel(min_gap):
    tick = 0.5
    gap_ticks = math.ceil(min_gap / tick) - 1  # the widest gap that still merges
    p = (2400 + gap_ticks * np.arange(N_CHANNELS)) * tick
    s = two_timer_schedule(p, tick_us=tick, min_gap_us=min_gap)
    assert s.n_events == 1
    budget = timing_error_budget(SERVOS, tick_us=tick, min_gap_us=min_gap)
    assert s.merge_error_us == budget.merge_us
    assert budget.pulse_error_us == budget.merge_us + tick / 2


def test_merge_at_middle_of_group():
    # 1000, 1250, 1500, 1500 are chained by gaps under 300 us; 2000 stays alone
    s = two_timer_schedule(TABLE5_US, min_gap_us=300.0)
    assert s.pins == ((0, 1, 3, 4), (2,))
    assert s.times_us.tolist() == [1250.0, 2000.0]
    assert s.merge_error_us == 250.0
    assert s.max_error_us == 250.0


# ------------------------------------------------- the firmware's interrupt model


@given(pulses=st.lists(st.floats(1000.0, 2000.0), min_size=N_CHANNELS, max_size=N_CHANNELS))
def test_interrupt_model_schedule_plays_each_channel_at_its_own_tick(pulses):
    model = ATMEGA2560_INTERRUPT
    p = np.array(pulses)
    s = two_timer_schedule(p, valid_us=(1000.0, 2000.0), interrupt=model)
    whole = np.rint(p)  # the firmware plays whole microseconds
    np.testing.assert_array_equal(s.fall_us, whole)
    assert s.max_error_us <= 0.5
    # only equal widths share an event; distinct events are at least 2 ticks apart
    assert np.all(np.diff(s.times_us) >= 1.0)
    ticks = s.times_us / s.tick_us
    opens = np.diff(ticks, prepend=-np.inf) >= model.group_gap_ticks
    np.testing.assert_array_equal(s.interrupt_of_event, np.cumsum(opens) - 1)
    table = s.interrupt_table(interrupts=True)
    starts = np.flatnonzero(opens)
    np.testing.assert_array_equal(table.compare_ticks, ticks[starts] - model.lead_ticks)
    assert table.events_per_interrupt.sum() == s.n_events
    budget = timing_error_budget(SERVOS, interrupt=model)
    assert s.max_error_us <= budget.quantisation_us
    assert budget.pulse_error_us == 0.5 + model.jitter_us


def test_interrupt_model_keeps_fu3_and_defaults():
    budget = timing_error_budget(SERVOS, interrupt=ATMEGA2560_INTERRUPT)
    assert budget.merge_us == 0.0
    assert budget.jitter_us == 0.25  # 4 cycles at 16 MHz
    assert math.degrees(budget.worst_angle_error_rad) == pytest.approx(0.135, abs=1e-3)
    assert budget.within_tolerance
    # without a model nothing changes
    s = two_timer_schedule(TABLE5_US)
    assert s.interrupt is None and s.interrupt_of_event is None
    table = s.interrupt_table()
    assert table.compare_ticks is None and table.events_per_interrupt is None
    assert timing_error_budget(SERVOS).jitter_us == 0.0


def test_bad_interrupt_model_input():
    model = ATMEGA2560_INTERRUPT
    with pytest.raises(ValueError, match="min_gap_us must be 0"):
        two_timer_schedule(TABLE5_US, min_gap_us=5.0, interrupt=model)
    with pytest.raises(ValueError, match="tick_us must divide"):
        two_timer_schedule(TABLE5_US, tick_us=0.3, interrupt=model)
    with pytest.raises(TypeError, match="InterruptModel, got dict"):
        two_timer_schedule(TABLE5_US, interrupt={})
    with pytest.raises(TypeError, match="InterruptModel, got str"):
        timing_error_budget(SERVOS, interrupt="atmega")
    with pytest.raises(ValueError, match="needs a schedule built with an interrupt model"):
        two_timer_schedule(TABLE5_US).interrupt_table(interrupts=True)
    with pytest.raises(ValueError, match="interrupts must be True or False, got 1"):
        two_timer_schedule(TABLE5_US, interrupt=model).interrupt_table(interrupts=1)
    with pytest.raises(ValueError, match="group_gap_ticks must be an integer in"):
        InterruptModel(16e6, 1.0, 24, 10, 14, 5, 256, 68)
    with pytest.raises(ValueError, match="closer than the loop's 20 cycles"):
        two_timer_schedule(TABLE5_US, interrupt=InterruptModel(16e6, 1.0, 24, 32, 20, 5,
                                                               256, 68))


# ---------------------------------------------------------------- timing budget


def test_default_budget_is_half_a_tick():
    budget = timing_error_budget(SERVOS)
    assert budget.quantisation_us == 0.25
    assert budget.merge_us == 0.0
    # 0.25 us at 1000 us per 180 degrees
    assert budget.worst_angle_error_rad == pytest.approx(0.25 / 1000.0 * math.pi, rel=1e-12)
    assert budget.angle_error_rad.shape == (ROBOT.n_legs, 3)
    assert budget.tolerance_rad == FU3_ANGLE_TOLERANCE
    assert budget.within_tolerance


def test_budget_flags_a_long_interrupt():
    # 5 us of interrupt time: a chain of 15 channels can shift a fall by 31.5 us
    budget = timing_error_budget(SERVOS, min_gap_us=5.0)
    assert budget.merge_us == 31.5
    assert not budget.within_tolerance
    assert timing_error_budget(SERVOS, min_gap_us=4.0).within_tolerance


def test_budget_uses_each_servos_scale():
    wide = ServoMap(ROBOT, at_0_us=500.0, at_180_us=2500.0, pulse_range_us=(500.0, 2500.0))
    ratio = timing_error_budget(SERVOS).worst_angle_error_rad / timing_error_budget(
        wide
    ).worst_angle_error_rad
    assert ratio == pytest.approx(2.0, rel=1e-12)


# ---------------------------------------------------------------- calibration


def test_servo_angle_round_trip():
    rng = np.random.default_rng(1)
    s = rng.uniform(0.0, math.pi, size=(4, 7))
    lo = rng.uniform(400.0, 1000.0, size=7)
    hi = lo + rng.uniform(500.0, 2000.0, size=7)
    back = servo_angle_from_pulse_us(pulse_us_from_servo_angle(s, lo, hi), lo, hi)
    np.testing.assert_allclose(back, s, atol=ANGLE_TOL)
    assert pulse_us_from_servo_angle(0.0).item() == 1000.0
    assert pulse_us_from_servo_angle(math.pi).item() == 2000.0


def test_default_map_centres_joint_limits():
    limits = ROBOT.joint_limits
    mid = SERVOS.pulses_us(limits.mean(axis=-1))
    np.testing.assert_allclose(mid, 1500.0, atol=PULSE_TOL)
    ends = SERVOS.pulses_us(np.moveaxis(limits, -1, 0))
    assert np.all((ends >= 1000.0) & (ends <= 2000.0))
    # theta is the servo angle itself: coxa straight out at 90 degrees
    np.testing.assert_allclose(SERVOS.offsets[:, 0], 0.0, atol=ANGLE_TOL)
    assert SERVOS.channels.tolist() == np.arange(15).reshape(5, 3).tolist()
    assert SERVOS.n_channels == 15


@pytest.mark.parametrize("seed", [2, 3, 4])
def test_pulses_and_angles_invert_each_other(seed):
    rng = np.random.default_rng(seed)
    servos = random_servo_map(rng, ROBOT)
    q = random_angles(rng, ROBOT, (6, 2))
    p = servos.pulses_us(q)
    assert p.shape == q.shape
    assert p.dtype == np.float64
    assert np.all((p >= 500.0) & (p <= 2500.0))
    np.testing.assert_allclose(servos.angles_from_pulses_us(p), q, atol=ANGLE_TOL)
    # pulses -> angles -> pulses, away from the limits (a limit comes back within an ulp,
    # which may be outside it)
    lo, hi = ROBOT.joint_limits[..., 0], ROBOT.joint_limits[..., 1]
    inner = servos.pulses_us(lo + rng.uniform(0.01, 0.99, size=q.shape) * (hi - lo))
    p_back = servos.pulses_us(servos.angles_from_pulses_us(inner))
    np.testing.assert_allclose(p_back, inner, atol=PULSE_TOL)


@pytest.mark.parametrize("seed", [5, 6])
def test_channel_pulses_follow_the_channel_map(seed):
    rng = np.random.default_rng(seed)
    servos = random_servo_map(rng, ROBOT)
    q = random_angles(rng, ROBOT, (3, 4))
    p = servos.pulses_us(q)
    cp = servos.channel_pulses_us(q)
    assert cp.shape == (3, 4, N_CHANNELS)
    for leg in range(ROBOT.n_legs):
        for joint in range(3):
            np.testing.assert_array_equal(cp[..., servos.channels[leg, joint]], p[..., leg, joint])
    # batch equals one pose at a time
    np.testing.assert_array_equal(cp[2, 1], servos.channel_pulses_us(q[2, 1]))


def test_float32_and_list_angles():
    rng = np.random.default_rng(7)
    q = random_angles(rng, ROBOT)
    p = SERVOS.pulses_us(q)
    np.testing.assert_allclose(SERVOS.pulses_us(q.tolist()), p, atol=PULSE_TOL)
    p32 = SERVOS.pulses_us(q.astype(np.float32))
    assert p32.dtype == np.float64
    # float32 angles are within 1e-7 rad of q, i.e. 1e-4 us
    np.testing.assert_allclose(p32, p, atol=1e-4)


def test_inputs_are_not_modified():
    rng = np.random.default_rng(8)
    q = random_angles(rng, ROBOT)
    q_copy = q.copy()
    p = SERVOS.pulses_us(q)
    p_copy = p.copy()
    SERVOS.angles_from_pulses_us(p)
    two_timer_schedule(p.ravel())
    np.testing.assert_array_equal(q, q_copy)
    np.testing.assert_array_equal(p, p_copy)


def test_check_marks_bad_joints_without_raising():
    rng = np.random.default_rng(9)
    q = random_angles(rng, ROBOT, (2,))
    q[0, 1, 2] = ROBOT.joint_limits[1, 2, 1] + 1e-9
    q[1, 4, 0] = np.nan
    ok = SERVOS.check(q)
    assert ok.shape == (2, ROBOT.n_legs, 3)
    assert np.argwhere(~ok).tolist() == [[0, 1, 2], [1, 4, 0]]
    assert SERVOS.check(ROBOT.joint_limits[..., 0]).all()  # limits are inclusive


def test_dict_round_trip_and_json():
    rng = np.random.default_rng(10)
    servos = random_servo_map(rng, ROBOT)
    data = json.loads(json.dumps(servos.to_dict()))
    again = ServoMap.from_dict(data)
    assert again == servos
    assert again != SERVOS
    q = random_angles(rng, ROBOT)
    np.testing.assert_array_equal(again.pulses_us(q), servos.pulses_us(q))


def test_servo_map_is_frozen():
    with pytest.raises(AttributeError, match="frozen"):
        SERVOS.trim_us = 0.0
    with pytest.raises(ValueError, match="read-only"):
        SERVOS.offsets[0, 0] = 1.0


def test_map_for_other_robot():
    hexapod = pk.Robot(n_legs=6)
    servos = ServoMap(hexapod, directions=[1, -1, 1])
    q = random_angles(np.random.default_rng(11), hexapod)
    assert servos.channel_pulses_us(q).shape == (18,)
    np.testing.assert_allclose(
        servos.angles_from_pulses_us(servos.pulses_us(q)), q, atol=ANGLE_TOL
    )


# ---------------------------------------------------------------- slew limits

values = st.floats(-3000.0, 3000.0)


@given(
    previous=st.lists(values, min_size=1, max_size=15),
    data=st.data(),
    step=st.floats(0.0, 500.0),
)
def test_slew_limit_properties(previous, data, step):
    prev = np.array(previous)
    target = np.array(data.draw(st.lists(values, min_size=prev.size, max_size=prev.size)))
    out = slew_limit(prev, target, step)
    moved = np.abs(out - prev)
    assert np.all(moved <= step * (1 + 1e-15) + 1e-12)
    # never past the target, always toward it
    assert np.all(np.abs(target - out) <= np.abs(target - prev))
    assert np.all((out - prev) * (target - prev) >= 0)
    near = np.abs(target - prev) <= step
    np.testing.assert_array_equal(out[near], target[near])
    np.testing.assert_allclose(moved[~near], step, rtol=1e-12, atol=1e-9)


def test_slew_limit_reaches_target_in_ceil_steps():
    rng = np.random.default_rng(12)
    prev = rng.uniform(1000.0, 2000.0, 15)
    target = rng.uniform(1000.0, 2000.0, 15)
    step = rng.uniform(5.0, 50.0, 15)
    needed = np.ceil(np.abs(target - prev) / step).astype(int)
    x = prev
    for k in range(needed.max()):
        x = slew_limit(x, target, step)
        done = needed <= k + 1
        np.testing.assert_array_equal(x[done], target[done])
        assert not np.any(x[~done] == target[~done])


def test_slew_max_step_from_servo_speed():
    step = slew_max_step(SERVOS, 0.02)
    assert step.rad == pytest.approx(ROBOT.servo_speed * 0.02, rel=1e-15)
    # 90% of a DS3218's 0.16 s per 60 degrees: 6.75 degrees in 20 ms, 37.5 us at
    # 1000 us per 180 degrees
    assert math.degrees(step.rad) == pytest.approx(6.75, rel=1e-12)
    np.testing.assert_allclose(step.us, 1000.0 / 180.0 * 6.75, rtol=1e-12)
    assert step.us.shape == (N_CHANNELS,)
    assert slew_max_step(SERVOS, 0.02, speed_fraction=0.5).rad == pytest.approx(step.rad / 2)


def test_slew_max_step_in_channel_order():
    rng = np.random.default_rng(13)
    channels = rng.permutation(15).reshape(5, 3)
    at_180 = np.array([2000.0, 2500.0, 3000.0])  # us per rad differs per joint
    servos = ServoMap(ROBOT, channels=channels, at_180_us=at_180, pulse_range_us=(1000, 3000))
    step = slew_max_step(servos, 0.01)
    for leg in range(5):
        for joint in range(3):
            expected = step.rad * (at_180[joint] - 1000.0) / math.pi
            assert step.us[channels[leg, joint]] == pytest.approx(expected, rel=1e-12)


def test_timer_tick():
    assert timer_tick_us() == 0.5
    assert timer_tick_us(16e6, 64) == 4.0
    assert timer_tick_us(72e6, 72) == 1.0


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("angle", "kwargs", "error", "match"),
    [
        (np.nan, {}, ValueError, "angle must be finite"),
        (np.inf, {}, ValueError, "angle must be finite"),
        ("90", {}, TypeError, "angle must be real numbers, got str"),
        (1 + 1j, {}, TypeError, "dtype complex128"),
        (1.0, {"at_180_us": 1000.0}, ValueError, "at_180_us must be greater than at_0_us"),
        (1.0, {"at_0_us": np.nan}, ValueError, "must be finite"),
    ],
)
def test_bad_servo_angle(angle, kwargs, error, match):
    with pytest.raises(error, match=match):
        pulse_us_from_servo_angle(angle, **kwargs)


def test_bad_pulse_for_servo_angle():
    with pytest.raises(ValueError, match="pulse_us must be finite"):
        servo_angle_from_pulse_us([1500.0, np.nan])
    with pytest.raises(ValueError, match="at_180_us must be greater"):
        servo_angle_from_pulse_us(1500.0, 2000.0, 1000.0)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"channels": np.zeros((5, 3), dtype=int)}, ValueError, "each of 0..14 exactly once"),
        ({"channels": np.arange(15)}, ValueError, r"channels must have shape \(5, 3\)"),
        ({"channels": np.arange(15.0).reshape(5, 3)}, TypeError, "channels must be integers"),
        ({"directions": 0.5}, ValueError, "directions must be \\+1 or -1"),
        ({"offsets": np.zeros(4)}, ValueError, r"offsets must have shape .* got shape \(4,\)"),
        ({"offsets": np.nan}, ValueError, "offsets must be finite"),
        ({"at_180_us": 900.0}, ValueError, "at_180_us must be greater than at_0_us"),
        ({"trim_us": "x"}, TypeError, "trim_us must be real numbers"),
        ({"pulse_range_us": (2000.0, 1000.0)}, ValueError, "pulse_range_us must be"),
        ({"pulse_range_us": (-10.0, 1000.0)}, ValueError, "pulse_range_us must be"),
        ({"pulse_range_us": (1, 2, 3)}, ValueError, r"pulse_range_us must have shape \(2,\)"),
        # 200 us of trim pushes phi (1083..1917 us) past 2000 us
        ({"trim_us": 200.0}, ValueError, r"leg 0 joint phi: its joint limits .* outside"),
        ({"trim_us": [[0, 0, 0]] * 4 + [[0, 0, -120]]}, ValueError, "leg 4 joint alpha"),
    ],
)
def test_bad_servo_map(kwargs, error, match):
    with pytest.raises(error, match=match):
        ServoMap(ROBOT, **kwargs)


def test_servo_map_needs_a_robot():
    with pytest.raises(TypeError, match="robot must be a pentapod_kin.Robot, got dict"):
        ServoMap({})


def test_out_of_limit_angle_names_leg_and_joint():
    q = ROBOT.joint_limits.mean(axis=-1)
    q[2, 2] = ROBOT.joint_limits[2, 2, 1] + 0.01
    with pytest.raises(ValueError, match=r"^leg 2 joint alpha: angle 2\.97.* outside its joint"):
        SERVOS.pulses_us(q)
    with pytest.raises(ValueError, match="leg 2 joint alpha"):
        SERVOS.channel_pulses_us(q)


def test_nan_angle_names_leg_and_joint_and_batch_index():
    q = np.broadcast_to(ROBOT.joint_limits.mean(axis=-1), (3, 5, 3)).copy()
    q[1, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"^angles\[1\] leg 3 joint phi: angle is NaN"):
        SERVOS.pulses_us(q)
    q[1, 3, 1] = -np.inf
    with pytest.raises(ValueError, match=r"angles\[1\] leg 3 joint phi: angle -inf"):
        SERVOS.pulses_us(q)


@pytest.mark.parametrize(
    ("angles", "error", "match"),
    [
        (np.zeros((5, 2)), ValueError, r"must have shape \(\.\.\., 5, 3\).*got shape \(5, 2\)"),
        (np.zeros((4, 3)), ValueError, r"got shape \(4, 3\)"),
        (None, TypeError, "angles must be a real array"),
        (np.zeros((5, 3), dtype=complex), TypeError, "dtype complex128"),
    ],
)
def test_bad_angle_shapes(angles, error, match):
    with pytest.raises(error, match=match):
        SERVOS.pulses_us(angles)
    with pytest.raises(error, match=match):
        SERVOS.check(angles)


def test_pulse_out_of_range_names_leg_and_joint():
    p = np.full((5, 3), 1500.0)
    p[0, 1] = 2000.5
    with pytest.raises(ValueError, match=r"leg 0 joint phi\) = 2000\.5 us is outside"):
        SERVOS.angles_from_pulses_us(p)
    p[0, 1] = np.nan
    with pytest.raises(ValueError, match="leg 0 joint phi"):
        SERVOS.angles_from_pulses_us(p)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ([1, 2], "needs a mapping, got list"),
        ({"robot": {}, "gain": 1}, r"unknown ServoMap field\(s\) \['gain'\]"),
        ({"trim_us": 0.0}, "needs a 'robot' entry"),
    ],
)
def test_bad_dict(data, match):
    with pytest.raises(ValueError, match=match):
        ServoMap.from_dict(data)


@pytest.mark.parametrize(
    ("pulses", "kwargs", "error", "match"),
    [
        ([[1500.0, 1500.0]], {}, ValueError, r"non-empty 1-D array .* got shape \(1, 2\)"),
        ([], {}, ValueError, r"got shape \(0,\)"),
        ([1500.0, np.nan], {}, ValueError, r"pulses_us\[1\] = nan us is not finite"),
        ([1500.0, np.inf], {}, ValueError, r"pulses_us\[1\] = inf"),
        ([499.0], {}, ValueError, r"pulses_us\[0\] = 499.0 us .* outside valid_us \[500, 2500\]"),
        ([1500.0, 2600.0], {}, ValueError, "outside valid_us"),
        ([900.0], {"valid_us": (1000.0, 2000.0)}, ValueError, r"valid_us \[1000, 2000\]"),
        (["a"], {}, TypeError, "dtype <U1"),
        ([1500.0], {"tick_us": 0.0}, ValueError, "tick_us must be a positive finite number"),
        ([1500.0], {"tick_us": "0.5"}, ValueError, "tick_us must be a real number, got '0.5'"),
        ([1500.0], {"frame_us": np.inf}, ValueError,
         "frame_us must be a positive finite number, got inf"),
        ([1500.0], {"min_gap_us": -1.0}, ValueError, "min_gap_us must be a non-negative finite"),
        ([1500.0], {"valid_us": (2000.0, 1000.0)}, ValueError, "valid_us must satisfy"),
        ([1500.0], {"valid_us": (0.1, 2000.0)}, ValueError, "tick_us <= low"),
        ([1500.0], {"valid_us": (500.0, 20000.0)}, ValueError, "high <= frame_us"),
        ([1500.0], {"valid_us": 500.0}, ValueError, "valid_us must be two numbers"),
        ([1500.0], {"valid_us": (500.0, np.nan)}, ValueError, r"valid_us\[1\] must be a finite"),
    ],
)
def test_bad_schedule_input(pulses, kwargs, error, match):
    with pytest.raises(error, match=match):
        two_timer_schedule(pulses, **kwargs)


def test_bad_waveform_times():
    s = two_timer_schedule(TABLE5_US)
    with pytest.raises(ValueError, match="t_us must be finite"):
        s.waveform([0.0, np.nan])
    with pytest.raises(TypeError, match="t_us must be real numbers"):
        s.waveform(None)


@pytest.mark.parametrize(
    ("pulses", "kwargs", "error", "match"),
    [
        (TABLE5_US, {"prescaler": 3}, ValueError, r"not whole ticks .*\(tick 0.1875 us"),
        (TABLE5_US, {"counter_bits": 8}, ValueError, "40000 ticks does not fit a 8-bit"),
        (TABLE5_US, {"counter_bits": 0}, ValueError, r"counter_bits must be an integer in \[1, 62"),
        (TABLE5_US, {"prescaler": 0}, ValueError, r"prescaler must be an integer in \[1, inf\]"),
        (TABLE5_US, {"prescaler": 8.0}, ValueError, "prescaler must be an integer, got 8.0"),
        (TABLE5_US, {"timer_hz": -1.0}, ValueError, "timer_hz must be a positive"),
        ([1500.0] * 65, {}, ValueError, "at most 64 channels, got 65"),
    ],
)
def test_bad_interrupt_table(pulses, kwargs, error, match):
    with pytest.raises(error, match=match):
        two_timer_schedule(pulses).interrupt_table(**kwargs)


def test_bad_budget_input():
    with pytest.raises(TypeError, match="servo_map must be a ServoMap, got Robot"):
        timing_error_budget(ROBOT)
    with pytest.raises(ValueError, match="min_gap_us must be a non-negative finite"):
        timing_error_budget(SERVOS, min_gap_us=-0.5)
    with pytest.raises(ValueError, match="tick_us must be a positive"):
        timing_error_budget(SERVOS, tick_us=0.0)


@pytest.mark.parametrize(
    ("args", "error", "match"),
    [
        (([1.0, 2.0], [1.0], 1.0), ValueError, r"same shape, got \(2,\) and \(1,\)"),
        (([1.0], [2.0], -1.0), ValueError, "max_step must be >= 0"),
        (([np.nan], [2.0], 1.0), ValueError, "previous must be finite"),
        (([1.0], [np.inf], 1.0), ValueError, "target must be finite"),
        (([1.0], [2.0], np.nan), ValueError, "max_step must be finite"),
        (([1.0, 2.0], [2.0, 3.0], [1.0, 1.0, 1.0]), ValueError, r"shape \(3,\) does not broad"),
        ((["a"], [2.0], 1.0), TypeError, "previous must be real numbers"),
    ],
)
def test_bad_slew_input(args, error, match):
    with pytest.raises(error, match=match):
        slew_limit(*args)


@pytest.mark.parametrize(
    ("args", "kwargs", "error", "match"),
    [
        ((SERVOS, 0.0), {}, ValueError, "update_interval_s must be a positive"),
        ((SERVOS, 0.02), {"speed_fraction": 1.5}, ValueError, r"speed_fraction .* in \(0, 1\]"),
        ((SERVOS, 0.02), {"speed_fraction": 0.0}, ValueError, r"speed_fraction .* 1\], got 0.0"),
        ((ROBOT, 0.02), {}, TypeError, "servo_map must be a ServoMap"),
    ],
)
def test_bad_slew_step_input(args, kwargs, error, match):
    with pytest.raises(error, match=match):
        slew_max_step(*args, **kwargs)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: two_timer_schedule(TABLE5_US, min_gap_us=True), "min_gap_us"),
        (lambda: two_timer_schedule(TABLE5_US, tick_us=True), "tick_us"),
        (lambda: two_timer_schedule(TABLE5_US, frame_us=np.True_), "frame_us"),
        (lambda: two_timer_schedule(TABLE5_US, valid_us=(True, 2000.0)), r"valid_us\[0\]"),
        (lambda: two_timer_schedule(TABLE5_US).interrupt_table(prescaler=True), "prescaler"),
        (lambda: two_timer_schedule(TABLE5_US).interrupt_table(counter_bits=True), "counter_bits"),
        (lambda: timer_tick_us(timer_hz=True), "timer_hz"),
        (lambda: timing_error_budget(SERVOS, tick_us=True), "tick_us"),
        (lambda: slew_max_step(SERVOS, True), "update_interval_s"),
        (lambda: slew_max_step(SERVOS, 0.02, speed_fraction=True), "speed_fraction"),
    ],
)
def test_bool_options_are_refused(call, name):
    # True is not 1: a bool passed for a number is a mistake, named with the option
    with pytest.raises(ValueError, match=rf"^{name} must be (a real number|an integer), "):
        call()
