"""Tests of the servo calibration (ServoMap, angle <-> pulse) and the slew limits."""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.servo import (
    ServoMap,
    pulse_us_from_servo_angle,
    servo_angle_from_pulse_us,
    slew_limit,
    slew_max_step,
    two_timer_schedule,
)

from .test_servo import (
    ANGLE_TOL,
    N_CHANNELS,
    PULSE_TOL,
    ROBOT,
    SERVOS,
    random_angles,
    random_servo_map,
)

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
