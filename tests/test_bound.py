"""The bound kernels of the benchmarks against their plain-Python references.

They time nothing here: this checks that each computes what it claims, so
the bound the benchmarks divide by does the work it says it does.
"""

import numpy as np
import pytest

from pentapod_kin._core import _bound

from . import reference

LEGS = 1001  # not a multiple of any vector width or chunk count


@pytest.fixture(scope="module")
def src():
    return np.random.default_rng(30).uniform(0.1, 2.0, 3 * LEGS)


@pytest.mark.parametrize("parallel", [False, True])
def test_divsqrt_kernels_match_the_reference(src, parallel):
    dst, ok, mask = reference.bound_divsqrt(src)
    suffix = "_parallel" if parallel else ""
    got, got_ok, got_mask = np.empty(3 * LEGS), np.empty(LEGS, bool), np.empty(LEGS, bool)
    getattr(_bound, "divsqrt_angles" + suffix)(src, got, got_ok)
    getattr(_bound, "divsqrt_mask" + suffix)(src, got_mask)
    np.testing.assert_allclose(got, dst, rtol=1e-15)
    np.testing.assert_array_equal(got_ok, ok)
    np.testing.assert_array_equal(got_mask, mask)


@pytest.mark.parametrize("parallel", [False, True])
def test_stream_kernels_match_the_reference(src, parallel):
    dst, ok, mask = reference.bound_stream(src)
    suffix = "_parallel" if parallel else ""
    got, got_ok, got_mask = np.empty(3 * LEGS), np.empty(LEGS, bool), np.empty(LEGS, bool)
    getattr(_bound, "stream_angles" + suffix)(src, got, got_ok)
    np.testing.assert_array_equal(got, dst)
    np.testing.assert_array_equal(got_ok, ok)
    getattr(_bound, "stream_mask" + suffix)(src, got_mask)
    np.testing.assert_array_equal(got_mask, mask)
    got[:] = 0.0
    getattr(_bound, "stream_feet" + suffix)(src, got)
    np.testing.assert_array_equal(got, dst)


@pytest.mark.parametrize("parallel", [False, True])
def test_arith_kernels_do_the_divsqrt_work_and_match_serial(src, parallel):
    """The arith bounds keep the divsqrt results where the chains do not enter, and the
    parallel kernels give the serial ones bit for bit."""
    dst, ok, _ = reference.bound_divsqrt(src)
    suffix = "_parallel" if parallel else ""
    got, got_ok, got_mask = np.empty(3 * LEGS), np.empty(LEGS, bool), np.empty(LEGS, bool)
    getattr(_bound, "arith_angles" + suffix)(src, got, got_ok)
    np.testing.assert_allclose(got[LEGS:], dst[LEGS:], rtol=1e-15)
    np.testing.assert_array_equal(got_ok, ok)
    assert np.isfinite(got).all()
    serial, serial_mask = np.empty(3 * LEGS), np.empty(LEGS, bool)
    _bound.arith_angles(src, serial, got_ok)
    np.testing.assert_array_equal(got, serial)
    getattr(_bound, "arith_mask" + suffix)(src, got_mask)
    _bound.arith_mask(src, serial_mask)
    np.testing.assert_array_equal(got_mask, serial_mask)
    feet, serial_feet = np.empty(3 * LEGS), np.empty(3 * LEGS)
    getattr(_bound, "arith_feet" + suffix)(src, feet)
    _bound.arith_feet(src, serial_feet)
    np.testing.assert_array_equal(feet, serial_feet)
    assert np.isfinite(feet).all()
