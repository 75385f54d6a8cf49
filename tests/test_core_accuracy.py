"""The vectorised math of the kernels against libm, and the kernels' code paths.

The kernels replace libm's atan2/acos/sin/cos by branch-free versions
(``_core/_vmath.py``) and take each acos as an atan2 with Heron's formula. This
checks them over their whole input range, at the domain edges, on the NaN path,
and that the serial, parallel and single-pose paths give identical results,
also when Python threads call the parallel path at once.
"""

import math
import os
import subprocess
import sys
import threading

import numpy as np
import pytest
from numba import njit

import pentapod_kin as pk
from pentapod_kin._core import _parallel
from pentapod_kin._core._config import JIT
from pentapod_kin._core._kernels import (
    forward_kernel,
    forward_kernel_parallel,
    inverse_kernel,
    inverse_kernel_parallel,
    workspace_kernel,
    workspace_kernel_parallel,
)
from pentapod_kin._core._pose import forward_pose_kernel, inverse_pose_kernel, workspace_pose_kernel
from pentapod_kin._core._vmath import SINCOS_MAX_ARG, atan2, sincos

from . import reference
from .strategies import random_angles

#: atan2 against libm, in units in the last place of the answer.
ATAN2_ULP = 2
#: sin and cos against libm, absolute (2 ulp of 1).
SINCOS_ABS = 4.5e-16
#: IK angles against the libm reference: well conditioned, and at the edges.
IK_WELL_RAD = 1e-12
IK_EDGE_RAD = 1e-7
#: Distance of each acos argument from +-1 that counts as well conditioned.
WELL_CONDITIONED = 1e-4
#: Forward kinematics against a libm formula, metres.
FK_M = 1e-12


@njit(**JIT)
def _atan2_array(y, x):
    out = np.empty_like(y)
    for i in range(y.size):
        out[i] = atan2(float(y[i]), float(x[i]))
    return out


@njit(**JIT)
def _sincos_array(x):
    s, c = np.empty_like(x), np.empty_like(x)
    for i in range(x.size):
        s[i], c[i] = sincos(float(x[i]))
    return s, c


def _log_uniform(rng, n, lo, hi):
    """Signed values with magnitudes spread evenly over decades [lo, hi]."""
    return rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(lo, hi, n)


def test_atan2_matches_libm_over_the_whole_range():
    rng = np.random.default_rng(20)
    n = 200_000
    y, x = _log_uniform(rng, n, -300, 300), _log_uniform(rng, n, -300, 300)
    # and many of similar size, where the reduction around pi/4 matters
    y[: n // 2] = x[: n // 2] * rng.uniform(-3, 3, n // 2)
    got, want = _atan2_array(y, x), np.arctan2(y, x)
    assert (np.abs(got - want) <= ATAN2_ULP * np.spacing(np.abs(want))).all()


@pytest.mark.parametrize("y", [0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310])
@pytest.mark.parametrize("x", [0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310])
def test_atan2_signed_zeros_and_subnormals_as_libm(y, x):
    got = _atan2_array(np.array([y]), np.array([x]))[0]
    want = math.atan2(y, x)
    assert got == want and math.copysign(1, got) == math.copysign(1, want)


def test_atan2_nan_gives_nan_and_one_inf_as_libm():
    y = np.array([np.nan, 1.0, np.nan, np.inf, 1.0, -np.inf, 1.0, np.inf])
    x = np.array([1.0, np.nan, np.nan, 1.0, np.inf, 1.0, -np.inf, np.inf])
    got = _atan2_array(y, x)
    assert np.isnan(got[:3]).all() and np.isnan(got[-1])  # both infinite: NaN, not pi/4
    np.testing.assert_array_equal(got[3:-1], np.arctan2(y[3:-1], x[3:-1]))


def test_sincos_matches_libm_up_to_its_range():
    rng = np.random.default_rng(21)
    x = np.concatenate([
        rng.uniform(-10, 10, 100_000),
        _log_uniform(rng, 100_000, -300, math.log10(SINCOS_MAX_ARG)),
        # next to multiples of pi/2, where the reduction cancels most
        np.arange(-2000, 2000) * (math.pi / 2) + rng.uniform(-1e-9, 1e-9, 4000),
        [0.0, -0.0, SINCOS_MAX_ARG, -SINCOS_MAX_ARG],
    ])
    s, c = _sincos_array(x)
    np.testing.assert_allclose(s, [math.sin(v) for v in x], rtol=0, atol=SINCOS_ABS)
    np.testing.assert_allclose(c, [math.cos(v) for v in x], rtol=0, atol=SINCOS_ABS)


def test_sincos_of_nan_is_nan():
    s, c = _sincos_array(np.array([np.nan]))
    assert np.isnan(s).all() and np.isnan(c).all()


def _foot_libm(robot, q):
    """Forward kinematics of one leg with libm, in the kernel's order of terms."""
    leg, (theta, phi, alpha) = q
    a, b, c = robot.coxa, robot.femur, robot.tibia
    radial = a - b * math.cos(phi) + c * math.cos(alpha - phi)
    height = b * math.sin(phi) + c * math.sin(alpha - phi)
    lx, ly = radial * math.sin(theta), radial * math.cos(theta)
    g = float(robot.mount_angles[leg])
    hx, hy, hz = robot.hip_positions[leg]
    return [hx + math.cos(g) * lx - math.sin(g) * ly, hy + math.sin(g) * lx + math.cos(g) * ly,
            hz + height]


def test_forward_beyond_the_vector_range_uses_libm(robot):
    rng = np.random.default_rng(22)
    angles = random_angles(robot, rng, 300)
    # some legs get huge angles (libm's reduction), the rest stay on the vector path
    huge = rng.uniform(size=angles.shape) < 0.1
    angles[huge] += rng.choice([-1, 1], huge.sum()) * 10.0 ** rng.uniform(6, 300, huge.sum())
    feet = pk.forward(robot, angles)
    want = [[_foot_libm(robot, (leg, q)) for leg, q in enumerate(pose)] for pose in angles]
    np.testing.assert_allclose(feet, want, rtol=0, atol=FK_M)


@pytest.fixture(scope="module")
def open_robot():
    """Limits wide enough that every reachable foot of the test clouds is ok."""
    limits = [[0.0, math.pi], [math.pi / 2, 1.5 * math.pi], [0.0, math.pi]]
    return pk.Robot(joint_limits=limits, stand_height=0.1)


def _acos_arguments(robot, feet):
    """Both acos arguments of the equations as written, per leg."""
    b, c = robot.femur, robot.tibia
    rel = feet - robot.hip_positions
    g = robot.mount_angles
    x = np.cos(g) * rel[..., 0] + np.sin(g) * rel[..., 1]
    y = np.cos(g) * rel[..., 1] - np.sin(g) * rel[..., 0]
    ex, ey = np.hypot(x, y) - robot.coxa, -rel[..., 2]
    d2 = ex * ex + ey * ey
    with np.errstate(divide="ignore", invalid="ignore"):
        return (b * b + c * c - d2) / (2 * b * c), (b * b + d2 - c * c) / (2 * b * np.sqrt(d2))


def _check_against_reference(robot, feet):
    angles, ok = pk.inverse(robot, feet)
    ref_angles, ref_ok = reference.inverse(robot, feet)
    np.testing.assert_array_equal(ok, ref_ok)
    assert np.isnan(angles[~ok]).all()
    cos_alpha, cos_c = _acos_arguments(robot, feet)
    margin = np.minimum(1 - np.abs(cos_alpha), 1 - np.abs(cos_c))
    well = ok & (margin >= WELL_CONDITIONED)
    edge = ok & ~well
    err = np.abs(angles - ref_angles).max(axis=-1)
    assert (err[well] <= IK_WELL_RAD).all(), err[well].max()
    assert (err[edge] <= IK_EDGE_RAD).all(), err[edge].max()
    return well.sum(), edge.sum()


def test_inverse_matches_libm_over_the_whole_workspace(open_robot):
    rng = np.random.default_rng(23)
    span = open_robot.coxa + open_robot.femur + open_robot.tibia + 0.02
    feet = open_robot.hip_positions + rng.uniform(-span, span, (3000, open_robot.n_legs, 3))
    well, _ = _check_against_reference(open_robot, feet)
    assert well > 1000


def test_inverse_at_the_singular_edges(open_robot):
    """Feet a hair inside the fully stretched and the fully folded leg."""
    rng = np.random.default_rng(24)
    n = 2000
    q = random_angles(open_robot, rng, n)
    delta = 10.0 ** rng.uniform(-9, -2, (n, open_robot.n_legs))
    q[..., 2] = np.where(rng.uniform(size=delta.shape) < 0.5, math.pi - delta, delta)
    _, edge = _check_against_reference(open_robot, pk.forward(open_robot, q))
    assert edge > 500


@pytest.mark.parametrize(("excess", "reachable"), [(-1e-9, True), (0.0, True), (4e-13, True),
                                                   (2e-12, False), (1e-9, False)])
def test_reach_boundary_clamp_rule(open_robot, excess, reachable):
    """cos(alpha) = -1 - excess at the foot: clamped within 1e-12, beyond unreachable."""
    a, b, c = open_robot.coxa, open_robot.femur, open_robot.tibia
    d = math.sqrt(b * b + c * c + (1 + excess) * 2 * b * c)
    feet = open_robot.neutral_feet.copy()
    feet[0] = open_robot.hip_positions[0] + [a + d, 0.0, 0.0]
    angles, ok = pk.inverse(open_robot, feet)
    assert ok[0] == reachable == reference.inverse(open_robot, feet)[1][0]
    if reachable:
        np.testing.assert_allclose(angles[0], reference.inverse(open_robot, feet)[0][0],
                                   rtol=0, atol=IK_EDGE_RAD)
    else:
        assert np.isnan(angles[0]).all()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_non_finite_feet_and_angles_on_the_vector_path(robot, bad, axis):
    rng = np.random.default_rng(25)
    q = random_angles(robot, rng, 500)
    feet = pk.forward(robot, q)
    mark = rng.uniform(size=feet.shape[:-1]) < 0.2
    feet[mark, axis] = bad
    angles, ok = pk.inverse(robot, feet)
    assert not ok[mark].any() and np.isnan(angles[mark]).all()
    np.testing.assert_array_equal(pk.in_workspace(robot, feet), ok)
    q[mark, axis] = np.nan  # inf angles: see test_forward_beyond_the_vector_range_uses_libm
    fk = pk.forward(robot, q)
    # a NaN angle makes the whole foot NaN, theta (which leaves the height alone) included
    assert np.isnan(fk[mark]).all()
    assert np.isfinite(fk[~mark]).all()


@pytest.fixture(scope="module")
def big_batch(robot):
    """Feet and angles above the parallel threshold, some feet unreachable."""
    rng = np.random.default_rng(26)
    q = random_angles(robot, rng, 3 * _parallel.PARALLEL_MIN_POSES + 17)
    feet = pk.forward(robot, q)
    feet[rng.uniform(size=feet.shape[:-1]) < 0.1] += 0.05
    return feet, q


def test_serial_parallel_and_single_pose_paths_agree_bit_for_bit(robot, big_batch):
    feet, q = (a.view() for a in big_batch)
    feet.flags.writeable = q.flags.writeable = False  # as run_batch passes them
    p = robot._params
    results = []
    for kernel in (inverse_kernel, inverse_kernel_parallel):
        angles, ok = np.empty_like(feet), np.empty(feet.shape[:-1], dtype=bool)
        kernel(feet, p, angles, ok)
        results.append((angles, ok))
    (a_ser, ok_ser), (a_par, ok_par) = results
    np.testing.assert_array_equal(a_par, a_ser)
    np.testing.assert_array_equal(ok_par, ok_ser)
    masks = [np.empty(feet.shape[:-1], dtype=bool) for _ in range(2)]
    workspace_kernel(feet, p, masks[0])
    workspace_kernel_parallel(feet, p, masks[1])
    np.testing.assert_array_equal(masks[0], ok_ser)
    np.testing.assert_array_equal(masks[1], ok_ser)
    fk = [np.empty_like(q) for _ in range(2)]
    forward_kernel(q, p, fk[0])
    forward_kernel_parallel(q, p, fk[1])
    np.testing.assert_array_equal(fk[0], fk[1])
    for k in range(0, feet.shape[0], 97):  # every lane of a group, sampled
        a1, ok1 = np.empty((robot.n_legs, 3)), np.empty(robot.n_legs, dtype=bool)
        assert inverse_pose_kernel(np.ascontiguousarray(feet[k]), p, a1, ok1)
        np.testing.assert_array_equal(a1, a_ser[k])
        np.testing.assert_array_equal(ok1, ok_ser[k])
        assert workspace_pose_kernel(np.ascontiguousarray(feet[k]), p, ok1)
        np.testing.assert_array_equal(ok1, ok_ser[k])
        assert forward_pose_kernel(np.ascontiguousarray(q[k]), p, a1)
        np.testing.assert_array_equal(a1, fk[0][k])


def test_public_calls_take_the_serial_path_while_the_lock_is_held(robot, big_batch):
    feet, q = big_batch
    expected = pk.inverse(robot, feet), pk.forward(robot, q), pk.in_workspace(robot, feet)
    with _parallel._PARALLEL_LOCK:
        got = pk.inverse(robot, feet), pk.forward(robot, q), pk.in_workspace(robot, feet)
    np.testing.assert_array_equal(got[0][0], expected[0][0])
    np.testing.assert_array_equal(got[0][1], expected[0][1])
    np.testing.assert_array_equal(got[1], expected[1])
    np.testing.assert_array_equal(got[2], expected[2])


def test_concurrent_calls_on_the_parallel_path(robot, big_batch):
    """Eight threads at once, each batch big enough for the parallel kernels."""
    feet, q = big_batch
    calls = [lambda: pk.inverse(robot, feet)[0], lambda: pk.forward(robot, q),
             lambda: pk.in_workspace(robot, feet), lambda: pk.inverse(robot, feet[0])[0]] * 2
    expected = [call() for call in calls]
    results = [None] * len(calls)
    errors = []
    barrier = threading.Barrier(len(calls))

    def work(i):
        try:
            barrier.wait()
            for _ in range(4):
                results[i] = calls[i]()
        except Exception as exc:  # reported below, not lost in the thread
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(calls))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for got, want in zip(results, expected, strict=True):
        np.testing.assert_array_equal(got, want)


_WORKQUEUE_SCRIPT = """
import threading
import numpy as np
import numba
import pentapod_kin as pk
robot = pk.Robot()
feet = np.repeat(robot.neutral_feet[None], 20_000, axis=0)
def work():
    for _ in range(20):
        assert pk.inverse(robot, feet)[1].all() and pk.in_workspace(robot, feet).all()
        pk.forward(robot, pk.inverse(robot, feet)[0])
threads = [threading.Thread(target=work) for _ in range(4)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(numba.threading_layer())
"""


def test_parallel_path_is_safe_on_the_workqueue_layer():
    """The layer that aborts the process on concurrent parallel launches."""
    env = {**os.environ, "NUMBA_THREADING_LAYER": "workqueue"}
    done = subprocess.run([sys.executable, "-c", _WORKQUEUE_SCRIPT], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "workqueue"
