"""The native C baseline compiles, agrees with inverse, and skips cleanly without a compiler."""

import io

import numpy as np
import pytest

import pentapod_kin as pk
from pentapod_kin import native

ROBOT = pk.Robot()


@pytest.fixture(scope="module")
def c_loop():
    loop = native.compile_native(ROBOT)
    if loop is None:
        pytest.skip(f"C baseline unavailable: {native.unavailable_reason()}")
    return loop


def test_the_c_loop_gives_the_angles_of_inverse(c_loop):
    rng = np.random.default_rng(3)
    feet = ROBOT.neutral_feet + rng.normal(0, 0.01, (50, ROBOT.n_legs, 3))
    angles, ok = pk.inverse(ROBOT, feet)
    got = c_loop(np.ascontiguousarray(feet))
    assert got.shape == feet.shape
    # -ffast-math may reassociate: well inside the kernels' own 1e-12 rad, never loose
    np.testing.assert_allclose(got[ok], angles[ok], rtol=0, atol=1e-9)


def test_loading_it_keeps_subnormal_floats(c_loop):
    # a library linked with -ffast-math would switch on flush-to-zero for the whole process
    tiny = np.float64(2.2250738585072014e-308)  # the smallest normal float64
    assert tiny / 2 > 0 and float(tiny) / 4 > 0


def test_compare_prints_all_three_rows(c_loop):
    out = io.StringIO()
    result = native.compare(ROBOT, poses=200, round_s=0.001, file=out)
    text = out.getvalue()
    assert "pentapod_kin.inverse" in text and "NumPy + limits" in text and "x the C loop" in text
    assert result.native_s is not None and result.masks_equal
    assert result.native_diff < 1e-9


def test_without_a_compiler_it_says_so_and_skips(monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler-anywhere")
    assert native.find_compiler() is None
    out = io.StringIO()
    result = native.compare(ROBOT, poses=20, round_s=0.001, file=out)
    assert result.native_s is None and "no C compiler found" in result.skipped
    assert "C loop skipped: no C compiler found" in out.getvalue()
