"""Kinematics benchmarks: each kernel beside its NumPy and plain-Python baselines.

Every timing here is paired with the baselines of :mod:`pentapod_kin.baselines`
on the same data in the same run (and, for ``inverse``, the C loop of
:mod:`pentapod_kin.native`, skipped without a C compiler); ``bench/report.py``
turns the JSON into the benchmark table of the docs (poses/s, ns per pose, ratio
to each baseline). Run from
the repository root::

    python -m pytest bench/bench_kinematics.py --benchmark-only \
        --benchmark-json=bench-kinematics.json -p no:cacheprovider
    python bench/report.py bench-kinematics.json

Each benchmark records ``op``, ``impl`` and ``poses`` in ``extra_info``.
"""

import numpy as np
import pytest
from conftest import BATCH_SIZES

import pentapod_kin as pk
from pentapod_kin import native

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
