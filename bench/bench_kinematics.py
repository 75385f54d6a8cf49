"""Kinematics benchmarks: each kernel beside its NumPy and plain-Python baselines,
its bound kernels, and one pose through every public call beside Pinocchio.

Every timing here is paired with the baselines of :mod:`pentapod_kin.baselines`
on the same data in the same run (and, for ``inverse``, the C loop of
:mod:`pentapod_kin.native`, skipped without a C compiler); ``bench/report.py``
turns the JSON into the benchmark table of the docs (poses/s, ns per pose, ratio
to each baseline), each batch kernel as a multiple of its bounds
(:func:`pentapod_kin.benchmark.bound_calls`, 1 thread and all threads) and the
one-pose calls as a multiple of Pinocchio's ``forwardKinematics`` +
``updateFramePlacements`` on the model built from the robot's exported URDF
(15 joints), called from Python (skipped when Pinocchio, ``pip install pin``,
is absent). Run from the
repository root::

    python -m pytest bench/bench_kinematics.py --benchmark-only \
        --benchmark-json=bench-kinematics.json -p no:cacheprovider
    python bench/report.py bench-kinematics.json

Each benchmark records ``op``, ``impl`` and ``poses`` in ``extra_info``.
"""

import numpy as np
import pytest
from conftest import BATCH_SIZES
from one_pose_ab import one_pose_calls

import pentapod_kin as pk
from pentapod_kin import native
from pentapod_kin.benchmark import bound_calls

#: Poses of the kernel-against-bound benchmarks.
BOUND_POSES = 200_000

#: Slow cases (one call of a second or more) run this many rounds.
SLOW_ROUNDS = 3
IMPLS = ("pentapod_kin", "numpy", "python")
OPS = ("inverse", "forward", "in_workspace")


def _tag(benchmark, op, impl, poses):
    benchmark.group = f"{op} x{poses}"
    benchmark.extra_info.update(op=op, impl=impl, poses=poses)


def _run(benchmark, fn, arg, impl, poses):
    if impl == "python" and poses >= 10_000:
        return benchmark.pedantic(fn, args=(arg,), rounds=SLOW_ROUNDS, iterations=1)
    return benchmark(fn, arg)


@pytest.mark.parametrize("poses", BATCH_SIZES)
@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("op", OPS)
def test_batch(benchmark, bench_robot, baselines, bench_feet, bench_angles, op, impl, poses):
    data = (bench_angles if op == "forward" else bench_feet)[:poses]
    if impl == "pentapod_kin":
        call = {"inverse": pk.inverse, "forward": pk.forward, "in_workspace": pk.in_workspace}[op]
        fn = lambda x: call(bench_robot, x)  # noqa: E731
    else:
        fn = getattr(baselines[impl], op)
    _tag(benchmark, op, impl, poses)
    result = _run(benchmark, fn, data, impl, poses)
    expected = getattr(baselines["numpy"], op)(data)
    got, want = (result[1], expected[1]) if op == "inverse" else (result, expected)
    if op == "forward":
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    else:
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("poses", BATCH_SIZES)
def test_inverse_c_loop(benchmark, bench_robot, baselines, bench_feet, poses):
    """The C loop of :mod:`pentapod_kin.native` (no limit check, no NaN marks), same feet."""
    loop = native.compile_native(bench_robot)
    if loop is None:
        pytest.skip(f"C baseline unavailable: {native.unavailable_reason()}")
    feet = np.ascontiguousarray(bench_feet[:poses])
    out = np.empty_like(feet)
    _tag(benchmark, "inverse", "c", poses)
    benchmark(loop, feet, out)
    ok = baselines["numpy"].inverse(feet)[1]
    np.testing.assert_allclose(out[ok], baselines["numpy"].inverse(feet)[0][ok], rtol=0,
                               atol=1e-9)


@pytest.mark.parametrize("impl", ["pentapod_kin", "pentapod_kin out=", "numpy", "python"])
def test_single_pose_inverse(benchmark, bench_robot, baselines, bench_feet, impl):
    """One control cycle: one ``(n_legs, 3)`` pose through the public call."""
    pose = np.ascontiguousarray(bench_feet[0])
    if impl == "pentapod_kin":
        fn = lambda: pk.inverse(bench_robot, pose)  # noqa: E731
    elif impl == "pentapod_kin out=":
        out = (np.empty_like(pose), np.empty(bench_robot.n_legs, dtype=bool))
        fn = lambda: pk.inverse(bench_robot, pose, out=out)  # noqa: E731
    elif impl == "numpy":
        fn = lambda: baselines["numpy"].inverse(pose)  # noqa: E731
    else:  # the report's simulation style: Python floats in, per-leg tuples out
        fn = lambda: baselines["python"].solve_pose(pose.tolist())  # noqa: E731
    _tag(benchmark, "inverse, one pose", impl, 1)
    benchmark(fn)


_BOUND_CALLS = bound_calls(pk.Robot(), BOUND_POSES)


@pytest.mark.parametrize(("op", "threads", "impl"), [
    (op, threads, impl) for (op, threads), calls in _BOUND_CALLS.items() for impl in calls
])
def test_kernel_and_bound(benchmark, op, threads, impl):
    """The batch kernel called directly, and its bounds on the same arrays."""
    benchmark.group = f"bound {op} {threads}"
    benchmark.extra_info.update(op=op, impl=impl, poses=BOUND_POSES, threads=threads)
    benchmark.pedantic(_BOUND_CALLS[op, threads][impl], rounds=20, iterations=1,
                       warmup_rounds=1)


def pinocchio_fk(robot, angles):
    """Pinocchio's forward kinematics of ``robot`` at one pose, and the feet it gives.

    The model is built from the exported URDF (:func:`pentapod_kin.models.to_urdf`),
    15 joints for the 5-legged robot. Returns the call that is timed
    (``forwardKinematics`` + ``updateFramePlacements``, as a Python user calls
    them) and a function reading the feet out of ``data.oMf`` after it.
    """
    import pinocchio as pin

    from pentapod_kin import models

    model = pin.buildModelFromXML(models.to_urdf(robot))
    data = model.createData()
    q = np.ascontiguousarray(models.to_joint_positions(robot, angles))
    frames = [model.getFrameId(f"leg{i}_foot") for i in range(robot.n_legs)]

    def fn():
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)

    def feet():
        return np.array([data.oMf[f].translation for f in frames])

    return fn, feet


def _one_pose_calls(robot, feet, angles):
    """Every public call on one pose, with ``out=`` where it has one."""
    directions = np.ascontiguousarray(np.tile([1.0, 0.0], (robot.n_legs, 1)))
    return one_pose_calls(pk, robot, feet, angles, directions)


@pytest.mark.parametrize("call", list(_one_pose_calls(pk.Robot(), np.zeros((5, 3)),
                                                      np.zeros((5, 3)))) + ["pinocchio"])
def test_one_pose(benchmark, bench_robot, bench_feet, bench_angles, call):
    """One C-contiguous float64 pose through each public call, and Pinocchio's FK."""
    feet = np.ascontiguousarray(bench_feet[0])
    angles = np.ascontiguousarray(bench_angles[0])
    if call == "pinocchio":
        pytest.importorskip("pinocchio")
        fn, pin_feet = pinocchio_fk(bench_robot, angles)
        fn()  # the same pose, the same feet: the same work
        np.testing.assert_allclose(pin_feet(), pk.forward(bench_robot, angles), rtol=0,
                                   atol=1e-12)
    else:
        fn = _one_pose_calls(bench_robot, feet, angles)[call]
    benchmark.group = "one pose"
    benchmark.extra_info.update(op="one pose", impl=call, poses=1)
    benchmark(fn)
