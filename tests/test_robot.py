"""Robot: defaults, derived stance, validation, freezing and serialisation."""

import json
import math
import pickle

import numpy as np
import pytest

import pentapod_kin as pk


def test_defaults_describe_the_report_robot(robot):
    assert robot.n_legs == 5
    assert (robot.body_radius, robot.coxa, robot.femur, robot.tibia) == (0.10, 0.045, 0.075, 0.13)
    assert robot.mass == 1.5
    # a DS3218 (0.16 s per 60 degrees unloaded) planned at 90% of its rated speed
    assert robot.servo == "DS3218"
    assert robot.servo_speed == pytest.approx(0.9 * math.radians(60) / 0.16)
    np.testing.assert_allclose(robot.mount_angles, np.radians([0, 72, 144, 216, 288]))
    np.testing.assert_allclose(np.hypot(*robot.hip_positions[:, :2].T), 0.10)
    assert robot.joint_limits.shape == (5, 3, 2)
    assert robot.stand_height == 0.10
    np.testing.assert_allclose(robot.neutral_feet[:, 2], -0.10)
    reach = np.hypot(*(robot.neutral_feet - robot.hip_positions)[:, :2].T)
    np.testing.assert_allclose(reach, 0.137)


def test_default_coxa_limits_keep_neighbours_apart(robot):
    half_gap = math.pi / robot.n_legs
    theta = robot.joint_limits[:, 0]
    assert (theta[:, 0] > math.pi / 2 - half_gap).all()
    assert (theta[:, 1] < math.pi / 2 + half_gap).all()
    spans = robot.joint_limits[..., 1] - robot.joint_limits[..., 0]
    assert (spans > 0).all() and (spans <= math.pi).all()


@pytest.mark.parametrize("disabled", [(0,), (3,), (1, 2)])
def test_coxas_beside_a_disabled_leg_share_the_gap_it_leaves(robot, disabled):
    wide = robot.for_disabled_legs(disabled)
    theta = np.degrees(wide.joint_limits[:, 0])
    n = robot.n_legs
    for leg in range(n):
        if leg in disabled:
            # a disabled leg keeps its limits
            np.testing.assert_allclose(theta[leg], [57.6, 122.4])
            continue
        gaps = []
        for step in (1, -1):  # counter-clockwise side (theta low), then clockwise
            k = (leg + step) % n
            span = 72.0
            while k in disabled:
                k, span = (k + step) % n, span + 72.0
            gaps.append(min(0.45 * span, 90.0))
        np.testing.assert_allclose(theta[leg], [90.0 - gaps[0], 90.0 + gaps[1]])
    # theta above 90 degrees turns the foot clockwise (towards the previous leg)
    feet = pk.forward(wide, np.tile([1.6, 2.5, 1.5], (5, 1)))
    assert feet[0, 1] < 0
    # nothing else changes: the standing pose is kept
    assert wide.stand_height == robot.stand_height
    np.testing.assert_array_equal(wide.neutral_feet, robot.neutral_feet)
    np.testing.assert_array_equal(wide.joint_limits[:, 1:], robot.joint_limits[:, 1:])
    np.testing.assert_array_equal(robot.for_disabled_legs(()).joint_limits, robot.joint_limits)


def test_for_disabled_legs_refuses_custom_limits(robot):
    custom = robot.replace(joint_limits=[[1.2, 1.9], [1.6, 4.1], [0.5, 2.9]])
    assert robot.has_default_joint_limits and not custom.has_default_joint_limits
    assert not robot.for_disabled_legs((0,)).has_default_joint_limits
    with pytest.raises(ValueError, match="not the defaults"):
        custom.for_disabled_legs((0,))
    with pytest.raises(ValueError, match=r"disabled_legs must be distinct indices in \[0, 5\)"):
        robot.for_disabled_legs((7,))
    with pytest.raises(ValueError, match="disabled_legs must be a sequence"):
        robot.for_disabled_legs(1)


def test_neutral_stance_is_reachable_lifted_and_lowered(robot):
    for dz in (0.0, 0.03, -0.02):
        assert pk.in_workspace(robot, robot.neutral_feet + [0, 0, dz]).all()


def test_neutral_feet_have_room_around_them(robot):
    # the chosen stance leaves a circle of ~73 mm radius reachable around each foot
    angle = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    ring = 0.070 * np.stack([np.cos(angle), np.sin(angle), 0 * angle], -1)
    feet = robot.neutral_feet[None] + ring[:, None, :]
    assert pk.in_workspace(robot, feet).all()


def test_arrays_are_read_only_and_robot_is_frozen(robot):
    for name in ("mount_angles", "hip_positions", "joint_limits", "neutral_feet"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(robot, name)[0] = 0
    with pytest.raises(AttributeError, match="frozen"):
        robot.coxa = 1.0
    with pytest.raises(AttributeError, match="frozen"):
        del robot.coxa


def test_dict_round_trip_through_json(robot):
    data = json.loads(json.dumps(robot.to_dict()))
    again = pk.Robot.from_dict(data)
    assert again == robot and hash(again) == hash(robot)
    np.testing.assert_array_equal(again.neutral_feet, robot.neutral_feet)
    assert pickle.loads(pickle.dumps(robot)) == robot


def test_from_dict_subset_and_unknown_keys():
    assert pk.Robot.from_dict({"femur": 0.08}).femur == 0.08
    with pytest.raises(ValueError, match=r"unknown Robot field\(s\) \['legs'\]"):
        pk.Robot.from_dict({"legs": 4})
    with pytest.raises(ValueError, match="needs a mapping, got list"):
        pk.Robot.from_dict([1, 2])


def test_replace_rederives_what_depends_on_a_change(robot):
    longer = robot.replace(tibia=0.15)
    assert longer.tibia == 0.15 and longer.stand_height != robot.stand_height
    assert pk.in_workspace(longer, longer.neutral_feet).all()
    wider = robot.replace(body_radius=0.12)
    np.testing.assert_allclose(np.hypot(*wider.hip_positions[:, :2].T), 0.12)
    assert pk.in_workspace(wider, wider.neutral_feet).all()
    heavier = robot.replace(mass=2.0)
    np.testing.assert_array_equal(heavier.neutral_feet, robot.neutral_feet)
    six = robot.replace(n_legs=6)
    assert six.mount_angles.shape == (6,) and six.joint_limits.shape == (6, 3, 2)
    with pytest.raises(ValueError, match="unknown Robot field"):
        robot.replace(legs=3)


def test_any_leg_count_and_custom_hips():
    for n in (3, 4, 6, 8):
        r = pk.Robot(n_legs=n)
        assert r.neutral_feet.shape == (n, 3)
        assert pk.in_workspace(r, r.neutral_feet).all()
    hips = [[0.12, 0.06, 0], [0, 0.08, 0], [-0.12, 0.06, 0], [-0.12, -0.06, 0], [0, -0.08, 0],
            [0.12, -0.06, 0]]
    rect = pk.Robot(n_legs=6, hip_positions=hips, mount_angles=np.radians(
        [45, 90, 135, 225, 270, 315]))
    np.testing.assert_array_equal(rect.hip_positions, hips)
    assert pk.in_workspace(rect, rect.neutral_feet).all()
    # every neutral foot lies along its own mount direction from its hip
    rel = rect.neutral_feet[:, :2] - rect.hip_positions[:, :2]
    np.testing.assert_allclose(np.arctan2(rel[:, 1], rel[:, 0]), np.angle(np.exp(
        1j * rect.mount_angles)), atol=1e-12)


def test_per_joint_limits_apply_to_every_leg():
    r = pk.Robot(joint_limits=np.radians([[60, 120], [90, 240], [25, 170]]))
    assert r.joint_limits.shape == (5, 3, 2)
    np.testing.assert_allclose(r.joint_limits[3, 0], np.radians([60, 120]))


def test_explicit_stance():
    r = pk.Robot(stand_height=0.08)
    assert r.stand_height == 0.08 and pk.in_workspace(r, r.neutral_feet).all()
    feet = pk.Robot().neutral_feet
    r = pk.Robot(stand_height=0.1, neutral_feet=feet)
    np.testing.assert_array_equal(r.neutral_feet, feet)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_legs": 2}, r"n_legs must be an integer in \[3, 64\], got 2"),
        ({"n_legs": 5.0}, r"n_legs must be an integer, got 5.0"),
        ({"n_legs": True}, r"n_legs must be an integer, got True"),
        ({"coxa": -0.01}, r"coxa must be a finite number in \[0.001, 1\], got -0.01"),
        ({"femur": 0}, r"femur must be a finite number in \[0.001, 1\], got 0"),
        ({"tibia": np.nan}, r"tibia must be a finite number in \[0.001, 1\], got nan"),
        ({"body_radius": "big"}, r"body_radius must be a real number, got 'big'"),
        ({"mass": -1}, r"mass must be a positive"),
        ({"servo_speed": np.inf}, r"servo_speed must be a positive finite number"),
        ({"stand_height": -0.1}, r"stand_height must be a positive"),
        ({"mount_angles": [0, 1, 2]}, r"mount_angles must have shape \(5,\), got shape \(3,\)"),
        ({"mount_angles": [0, 1, 2, 3, np.nan]}, r"mount_angles must be finite"),
        ({"hip_positions": np.zeros((5, 2))}, r"hip_positions must have shape \(5, 3\)"),
        ({"joint_limits": np.zeros((5, 3))}, r"joint_limits must have shape \(5, 3, 2\)"),
        ({"joint_limits": [[0, 1], [1, 0], [0, 1]]},
         r"ordered \[low, high\]; leg 0 joint phi has \[1.0, 0.0\]"),
        ({"joint_limits": np.radians([[0, 181], [90, 240], [25, 170]])},
         r"span at most 180 degrees.*leg 0 joint theta spans 181.0 degrees"),
        ({"joint_limits": [[0, 1], [0, 1], "x"]}, r"joint_limits must be a real array"),
        ({"neutral_feet": np.zeros((5, 3))}, r"neutral_feet needs stand_height"),
        ({"stand_height": 0.1, "neutral_feet": np.zeros((4, 3))},
         r"neutral_feet must have shape \(5, 3\), got shape \(4, 3\)"),
        ({"stand_height": 0.5}, r"stand_height=0.5 leaves some foot unreachable"),
        ({"femur": 3.93e-302}, r"femur must be a finite number in \[0.001, 1\], got 3.93e-302"),
        ({"body_radius": 2.0}, r"body_radius must be a finite number in \[0.001, 1\], got 2.0"),
        ({"joint_limits": np.radians([[60, 120], [90, 91], [25, 26]])},
         r"no standing height keeps the feet reachable"),
    ],
)
def test_validation_messages(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pk.Robot(**kwargs)


def test_the_robot_names_its_servo_and_plans_below_its_rated_speed():
    from pentapod_kin.servo import get_servo

    for name in ("SG90", "MG996R", "DS3218"):
        robot = pk.Robot(servo=name)
        assert robot.servo == name
        assert robot.servo_speed == pytest.approx(0.9 * get_servo(name).speed)
    # a catalogue entry is kept by name; a chosen speed wins over the derived one
    assert pk.Robot(servo=get_servo("MG996R")).servo == "MG996R"
    assert pk.Robot(servo="SG90", servo_speed=2.0).servo_speed == 2.0
    # changing the servo derives its speed again, unless the speed is given too
    robot = pk.Robot().replace(servo="MG996R")
    assert robot.servo_speed == pytest.approx(0.9 * get_servo("MG996R").speed)
    assert pk.Robot().replace(servo="MG996R", servo_speed=3.0).servo_speed == 3.0
    again = pk.Robot.from_dict(json.loads(json.dumps(pk.Robot(servo="SG90").to_dict())))
    sg90_speed = pytest.approx(0.9 * get_servo("SG90").speed)
    assert (again.servo, again.servo_speed) == ("SG90", sg90_speed)


@pytest.mark.parametrize("servo", ["XYZ1", "", 3, None])
def test_an_unknown_servo_is_refused(servo):
    with pytest.raises((ValueError, TypeError), match="servo"):
        pk.Robot(servo=servo)
