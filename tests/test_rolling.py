"""Ball feet roll with their shanks (``pentapod_kin.gait.rolling``, ``GaitParams.foot_radius``)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.gait import GaitParams, Planner
from pentapod_kin.gait.rolling import roll_feet

from . import reference
from .strategies import random_angles

ROBOT = pk.Robot()
RADIUS = 0.0135
UP = np.array([0.0, 0.0, 1.0])
ALL = np.ones(ROBOT.n_legs, dtype=np.bool_)


def _rolled(pose0, angles0, pose1, angles1, rolling=ALL, normal=UP, feet=None):
    feet = np.zeros((ROBOT.n_legs, 3)) if feet is None else feet.copy()
    roll_feet(ROBOT._params, np.asarray(pose0, dtype=float), angles0, np.asarray(pose1, float),
              angles1, rolling, RADIUS, normal, feet)
    return feet


@given(seed=st.integers(0, 2**32 - 1), step=st.floats(1e-4, 0.05))
def test_roll_feet_matches_the_reference(seed, step):
    """Random poses, angles and normals; the tick's rotation up to ``step`` rad a joint."""
    rng = np.random.default_rng(seed)
    angles0 = random_angles(ROBOT, rng, 1)[0]
    angles1 = angles0 + rng.uniform(-step, step, angles0.shape)
    pose0 = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.3, 0.3, 3)])
    pose1 = pose0 + np.concatenate([rng.uniform(-0.01, 0.01, 3), rng.uniform(-step, step, 3)])
    normal = UP + [*rng.uniform(-0.2, 0.2, 2), 0.0]
    normal /= np.linalg.norm(normal)
    rolling = rng.uniform(size=ROBOT.n_legs) < 0.7
    feet = rng.uniform(-0.3, 0.3, (ROBOT.n_legs, 3))
    got = _rolled(pose0, angles0, pose1, angles1, rolling, normal, feet)
    want = reference.roll_feet(ROBOT, pose0, angles0, pose1, angles1, rolling, RADIUS, normal,
                               feet)
    # the kernel takes sin|w| for |w|: the two differ by |w|^3 / 6 (|w| < 3.5 step)
    np.testing.assert_allclose(got, want, rtol=0, atol=RADIUS * (3.5 * step) ** 3 / 6 + 1e-15)
    assert (got[~rolling] == feet[~rolling]).all()


def test_a_shank_turned_in_its_plane_rolls_its_ball_that_far_along_the_ground():
    """Knee bent by d: the ball rolls R d along the leg's radial line, level, on flat ground."""
    angles0 = Planner(ROBOT, 0.01).state.angles
    angles1 = angles0.copy()
    angles1[:, 2] += 1e-3
    moved = _rolled(np.zeros(6), angles0, np.zeros(6), angles1)
    np.testing.assert_allclose(np.linalg.norm(moved, axis=1), RADIUS * 1e-3, rtol=1e-6)
    np.testing.assert_allclose(moved[:, 2], 0.0, atol=1e-18)
    hips = ROBOT.hip_positions[:, :2]
    radial = np.einsum("ij,ij->i", moved[:, :2], hips / np.linalg.norm(hips, axis=1)[:, None])
    np.testing.assert_allclose(np.abs(radial), RADIUS * 1e-3, rtol=1e-6)


def test_turning_about_the_ground_normal_rolls_nothing():
    angles = Planner(ROBOT, 0.01).state.angles
    turned = angles.copy()
    turned[:, 0] += 0.01  # every coxa about the body's vertical
    yawed = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.02])
    np.testing.assert_allclose(_rolled(np.zeros(6), angles, yawed, turned), 0.0, atol=1e-18)
    # on a plane tilted from the body's vertical the same turn does roll
    tilted = np.array([0.1, 0.0, 1.0]) / math.hypot(0.1, 1.0)
    assert np.abs(_rolled(np.zeros(6), angles, yawed, turned, normal=tilted)).max() > 1e-6


def test_point_feet_plan_as_before_and_ball_feet_roll_in_stance_only():
    commands = np.tile([0.1, 0.05, 0.2], (120, 1))
    plain, zero, ball = (Planner(ROBOT, 0.01, params=GaitParams(foot_radius=r))
                         for r in (None, 0.0, RADIUS))
    for c in commands:
        a, b = plain.step(c), zero.step(c)
        assert (a.angles == b.angles).all() and (a.feet == b.feet).all()
        before = ball.state
        after = ball.step(c)
        stood = before.contact & after.contact
        # a foot that stood through the tick moves by its roll alone (the kernel's
        # sin|w| against the reference's |w|: R |w|^3 / 6, about 1e-9 m a tick here)
        rolled = reference.roll_feet(ROBOT, before.body, before.angles, after.body, after.angles,
                                     stood, RADIUS, UP, before.feet)
        np.testing.assert_allclose(after.feet[stood], rolled[stood], rtol=0, atol=1e-8)
    assert np.abs(ball.state.feet - plain.state.feet).max() > 1e-4


@pytest.mark.parametrize(("value", "message"), [
    (-0.01, r"foot_radius must be a non-negative finite number, got -0\.01"),
    (math.nan, "foot_radius must be a non-negative finite number, got nan"),
    ("big", "foot_radius must be a real number, got .big."),
])
def test_bad_foot_radius_raises(value, message):
    with pytest.raises(ValueError, match=message):
        GaitParams(foot_radius=value)


def test_a_foot_larger_than_its_shank_is_refused():
    with pytest.raises(ValueError, match=r"foot_radius must be at most the tibia \(0\.13"):
        Planner(ROBOT, 0.01, params=GaitParams(foot_radius=0.5))
