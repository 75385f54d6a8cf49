"""Tests of the servo layer: calibration, the two-timer schedule, budget, slew limits."""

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


def test_timer_tick():
    assert timer_tick_us() == 0.5
    assert timer_tick_us(16e6, 64) == 4.0
    assert timer_tick_us(72e6, 72) == 1.0


# ---------------------------------------------------------------- bad input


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
