"""The servo frame's kernel path: the same pulses and schedule as the checked array calls."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.servo import ServoFrame, ServoMap, two_timer_schedule

from . import reference
from .test_servo import random_angles, random_servo_map

ROBOT = pk.Robot()
SERVOS = ServoMap(ROBOT)
#: The calibration formula evaluated in another order: a few ulps of 2500 us.
PULSE_TOL = 1e-9


def assert_same_frame(frame, schedule):
    for name in ("pulses_us", "fall_us", "event_of_channel", "times_us", "periods_us"):
        np.testing.assert_array_equal(getattr(frame, name), getattr(schedule, name), err_msg=name)
    assert frame.n_events == schedule.n_events


@given(seed=st.integers(0, 2**32 - 1), tick=st.sampled_from([0.5, 0.0625, 1.0, 0.3]),
       gap=st.sampled_from([0.0, 5.0, 40.0]))
def test_frame_is_the_array_calls_bit_for_bit(seed, tick, gap):
    rng = np.random.default_rng(seed)
    servos = random_servo_map(rng, ROBOT) if seed % 2 else SERVOS
    frame = ServoFrame(servos, tick_us=tick, min_gap_us=gap)
    for _ in range(3):  # each update rewrites the frame
        angles = random_angles(rng, ROBOT)
        frame.update(angles)
        assert_same_frame(frame, two_timer_schedule(servos.channel_pulses_us(angles),
                                                    tick_us=tick, min_gap_us=gap))
    assert_same_frame(frame, frame.schedule())


@given(seed=st.integers(0, 2**32 - 1), gap=st.sampled_from([0.0, 5.0, 40.0]))
def test_frame_matches_the_reference(seed, gap):
    rng = np.random.default_rng(seed)
    servos = random_servo_map(rng, ROBOT)
    angles = random_angles(rng, ROBOT)
    frame = ServoFrame(servos, min_gap_us=gap)
    frame.update(angles.tolist())
    expected = reference.channel_pulses(servos, angles.tolist())
    np.testing.assert_allclose(frame.pulses_us, expected, rtol=0, atol=PULSE_TOL)
    times, pins = reference.two_timer_events(frame.pulses_us.tolist(), 0.5, gap)
    assert frame.times_us.tolist() == times
    assert frame.schedule().pins == tuple(pins)


def test_channel_pulses_match_the_reference():
    rng = np.random.default_rng(7)
    servos = random_servo_map(rng, ROBOT)
    angles = random_angles(rng, ROBOT, (4,))
    got = servos.channel_pulses_us(angles)
    for k in range(4):
        expected = reference.channel_pulses(servos, angles[k].tolist())
        np.testing.assert_allclose(got[k], expected, rtol=0, atol=PULSE_TOL)


def test_frame_views_are_read_only_and_follow_updates():
    frame = ServoFrame(SERVOS)
    assert frame.n_events == 0 and frame.times_us.size == 0
    angles = pk.inverse(ROBOT, ROBOT.neutral_feet)[0]
    n_events = frame.update(angles)
    assert n_events == frame.times_us.size >= 1
    with pytest.raises(ValueError, match="read-only"):
        frame.pulses_us[0] = 1500.0
    before = frame.pulses_us.copy()
    angles[0, 1] += 0.1
    frame.update(angles)
    assert frame.pulses_us[1] != before[1]


def test_frame_errors_name_what_was_received():
    frame = ServoFrame(SERVOS)
    angles = pk.inverse(ROBOT, ROBOT.neutral_feet)[0]
    bad = angles.copy()
    bad[2, 1] = 10.0
    with pytest.raises(ValueError, match="leg 2 joint phi: angle 10 rad"):
        frame.update(bad)
    assert frame.n_events == 0
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="leg 2 joint phi: angle is NaN"):
        frame.update(bad)
    with pytest.raises(ValueError, match=r"shape \(5, 3\), got shape \(2, 5, 3\)"):
        frame.update(np.stack([angles, angles]))
    with pytest.raises(TypeError, match="angles must be a real array"):
        frame.update("angles")
    narrow = ServoFrame(SERVOS, valid_us=(1400.0, 1600.0))
    with pytest.raises(ValueError, match=r"outside valid_us \[1400, 1600\] us"):
        narrow.update(angles)
    with pytest.raises(TypeError, match="servo_map must be a ServoMap, got Robot"):
        ServoFrame(ROBOT)
    with pytest.raises(ValueError, match="min_gap_us"):
        ServoFrame(SERVOS, min_gap_us=-1.0)
