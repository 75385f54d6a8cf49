"""The workspace test without atan2 (``_core._inside.leg_inside``) against the IK's ``ok``.

``leg_inside`` must give the ``ok`` of ``solve_leg`` bit for bit, for every robot: the
workspace searches decide with it, and the walk is pinned to the bit. The feet here sit on
the joint limits, within 1e-16..1e-6 rad of them, beyond them and anywhere around the leg,
where a sign read too early would show.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

import pentapod_kin as pk
from pentapod_kin._core._inside import _limits_by_sign, inside_constants, leg_inside
from pentapod_kin._core._leg import ik_constants, leg_geometry, solve_leg
from pentapod_kin._core._params import BOUNDARY_QUICK


@njit(cache=False)
def _both(feet, legs, p, q):
    """``leg_inside`` and ``solve_leg``'s ok of each foot, and whether no atan2 was needed."""
    n = feet.shape[0]
    quick, solved, by_sign = np.empty(n, np.bool_), np.empty(n, np.bool_), np.empty(n, np.bool_)
    for i in range(n):
        leg = legs[i]
        k = ik_constants(p, leg)
        px, py, pz = feet[i, 0], feet[i, 1], feet[i, 2]
        quick[i] = leg_inside(px, py, pz, k, q, leg)
        solved[i] = solve_leg(px, py, pz, k)[3]
        x, y, sin_both, cos_alpha, re, im, guess, reach = leg_geometry(px, py, pz, k)
        out, unsure = _limits_by_sign(x, y, sin_both, cos_alpha, re, im, guess, k,
                                      inside_constants(q, leg))
        by_sign[i] = not reach or out or not unsure  # decided without an atan2
    return quick, solved, by_sign


def _feet_near_limits(robot, rng, n):
    """Feet of one leg each: angles on, near, inside and beyond the limits; and a box."""
    legs = rng.integers(0, robot.n_legs, n)
    low, high = robot.joint_limits[legs, :, 0], robot.joint_limits[legs, :, 1]
    span = high - low
    kind = rng.integers(0, 4, (n, 3))
    edge = np.where(rng.integers(0, 2, (n, 3)) == 0, low, high)
    near = edge + rng.choice([-1.0, 1.0], (n, 3)) * 10.0 ** rng.uniform(-16, -6, (n, 3))
    spread = rng.uniform(low - 0.3 * span, high + 0.3 * span)
    angles = np.select([kind == 0, kind == 1], [edge, near], spread)
    full = np.full((n, robot.n_legs, 3), np.nan)
    full[np.arange(n), legs] = angles
    feet = pk.forward(robot, full)[np.arange(n), legs]
    box = robot.neutral_feet[legs] + rng.uniform(-0.2, 0.2, (n, 3))
    feet = np.where(np.isfinite(feet) & (rng.uniform(size=(n, 1)) < 0.8), feet, box)
    return np.array(feet, order="C"), legs


def _robot(limits):
    """A robot with ``limits`` (3, 2), its neutral feet those of its mid-range angles."""
    middle = np.tile(np.mean(limits, axis=1), (pk.Robot().n_legs, 1))
    feet = pk.forward(pk.Robot(), middle)
    return pk.Robot(joint_limits=limits, neutral_feet=feet, stand_height=0.1)


def _check(robot, rng, n=20_000):
    feet, legs = _feet_near_limits(robot, rng, n)
    quick, solved, by_sign = _both(feet, legs, robot._params, robot._boundary_params)
    differ = np.flatnonzero(quick != solved)
    assert differ.size == 0, (f"{differ.size} feet differ, first {feet[differ[0]]} "
                              f"leg {legs[differ[0]]}")
    return solved, by_sign


def test_default_robot_bit_for_bit_and_mostly_by_signs():
    solved, by_sign = _check(pk.Robot(), np.random.default_rng(20261225))
    assert 0.1 < solved.mean() < 0.9  # both answers are well represented
    # the signs decide all but the feet on a limit or within ~1e-11 rad of one
    assert by_sign.mean() > 0.6


def test_open_limits_robot_bit_for_bit():
    limits = [[0.0, math.pi], [math.pi / 2, 1.5 * math.pi], [0.0, math.pi]]
    _check(_robot(limits), np.random.default_rng(7))


def test_limits_beyond_pi_are_always_solved():
    limits = [[2.0, 3.5], [0.5, 2.5], [0.3, 2.8]]  # theta's high past pi: no signs
    robot = _robot(limits)
    assert not robot._boundary_params[:, BOUNDARY_QUICK].any()
    _, by_sign = _check(robot, np.random.default_rng(8), 2_000)
    assert by_sign.any()  # the signs would decide; the flag keeps them out


def test_far_from_every_limit_the_signs_decide():
    robot = pk.Robot()
    feet = np.array(robot.neutral_feet)  # writeable, as every input here: one compilation
    quick, solved, by_sign = _both(feet, np.arange(robot.n_legs), robot._params,
                                   robot._boundary_params)
    assert quick.all() and solved.all() and by_sign.all()


_ANGLE = st.floats(-math.pi, math.pi, allow_nan=False)
_SPAN = st.floats(0.05, math.pi)


@settings(max_examples=40, deadline=None)
@given(st.tuples(_ANGLE, _SPAN), st.tuples(st.floats(-0.5, 4.0), _SPAN),
       st.tuples(st.floats(-0.5, math.pi), _SPAN), st.integers(0, 2**32 - 1))
def test_any_limits_bit_for_bit(theta, phi, alpha, seed):
    limits = [[lo, lo + span] for lo, span in (theta, phi, alpha)]
    _check(_robot(limits), np.random.default_rng(seed), 2_000)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_feet_are_outside(bad):
    robot = pk.Robot()
    feet = np.array(robot.neutral_feet)
    feet[:, 0] = bad
    quick, solved, _ = _both(feet, np.arange(robot.n_legs), robot._params,
                             robot._boundary_params)
    assert not quick.any() and not solved.any()
