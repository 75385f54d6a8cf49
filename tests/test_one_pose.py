"""One ``(n_legs, 3)`` pose: the untyped fast path gives the batch answer or the batch error.

The one-pose wrappers call the kernels' compiled entry points after checking
the argument types themselves; every input the checks let through must give
the answer of the batch call, and every one they turn away must reach the
checked path and its error message.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin.workspace import boundary_distance

from .strategies import random_angles

ROBOT = pk.Robot()

CALLS = {
    "inverse": lambda x, **kw: pk.inverse(ROBOT, x, **kw)[0],
    "ok": lambda x, **kw: pk.inverse(ROBOT, x, **kw)[1],
    "in_workspace": lambda x, **kw: pk.in_workspace(ROBOT, x, **kw),
    "forward": lambda x, **kw: pk.forward(ROBOT, x, **kw),
    "leg_points": lambda x: pk.leg_points(ROBOT, x),
}

class Subclass(np.ndarray):
    """An ndarray subclass: not an exact ndarray, so it takes the checked path."""


def _read_only(a):
    a.flags.writeable = False
    return a


LAYOUTS = {
    "strided": lambda a: np.repeat(a, 2, axis=1)[:, ::2],
    "fortran": np.asfortranarray,
    "broadcast": lambda a: np.broadcast_to(a[:1], a.shape),
    "read-only": _read_only,
    "int": lambda a: np.round(a * 1000).astype(np.int64),
    "float32": lambda a: a.astype(np.float32),
    "big-endian": lambda a: a.astype(">f8"),
    "subclass": lambda a: a.view(Subclass),
}


@pytest.fixture(scope="module")
def pose():
    rng = np.random.default_rng(40)
    return pk.forward(ROBOT, random_angles(ROBOT, rng, 1))[0]


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("call", CALLS)
def test_any_layout_or_dtype_gives_the_batch_answer(pose, call, layout):
    a = LAYOUTS[layout](pose.copy())
    want = CALLS[call](np.asarray(a)[None])[0]
    got = CALLS[call](a)
    assert got.shape == want.shape and got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_one_pose_equals_its_row_of_a_batch(seed):
    rng = np.random.default_rng(seed)
    q = random_angles(ROBOT, rng, 3)
    feet = pk.forward(ROBOT, q)
    for k in range(3):
        for call in CALLS:
            arg = q[k] if call in ("forward", "leg_points") else feet[k]
            batch = q if call in ("forward", "leg_points") else feet
            np.testing.assert_array_equal(CALLS[call](arg), CALLS[call](batch)[k])


def _outs():
    n = ROBOT.n_legs
    readonly = np.empty((n, 3))
    readonly.flags.writeable = False
    return {
        "read-only": (readonly, ValueError, "writeable"),
        "strided": (np.empty((n, 6))[:, ::2], ValueError, "C-contiguous"),
        "float32": (np.empty((n, 3), np.float32), ValueError, "dtype float64"),
        "3-D": (np.empty((1, n, 3)), ValueError, r"got shape \(1, 5, 3\)"),
        "wrong shape": (np.empty((n + 1, 3)), ValueError, r"got shape \(6, 3\)"),
        "list": ([[0.0] * 3] * n, TypeError, "numpy array, got list"),
    }


@pytest.mark.parametrize("case", list(_outs()))
def test_bad_out_of_one_pose_raises_as_for_a_batch(pose, case):
    out, error, match = _outs()[case]
    with pytest.raises(error, match=match):
        pk.forward(ROBOT, pose, out=out)
    mask = np.empty(ROBOT.n_legs, bool)
    with pytest.raises(error, match=match):
        pk.inverse(ROBOT, pose, out=(out, mask))


def test_bad_mask_out_of_one_pose_raises(pose):
    readonly = np.empty(ROBOT.n_legs, bool)
    readonly.flags.writeable = False
    with pytest.raises(ValueError, match="writeable"):
        pk.in_workspace(ROBOT, pose, out=readonly)
    with pytest.raises(ValueError, match=r"out\[1\].*bool"):
        pk.inverse(ROBOT, pose, out=(np.empty((ROBOT.n_legs, 3)), np.empty(ROBOT.n_legs, np.int8)))
    with pytest.raises(ValueError, match="C-contiguous"):
        pk.in_workspace(ROBOT, pose, out=np.empty(2 * ROBOT.n_legs, bool)[::2])


def test_out_of_one_pose_is_written_and_returned(pose):
    angles, ok = np.empty((ROBOT.n_legs, 3)), np.empty(ROBOT.n_legs, bool)
    got = pk.inverse(ROBOT, pose, out=(angles, ok))
    assert got[0] is angles and got[1] is ok
    np.testing.assert_array_equal(angles, pk.inverse(ROBOT, pose)[0])


def test_boundary_distance_of_one_pose_takes_any_strides(pose):
    rng = np.random.default_rng(41)
    dirs = rng.normal(size=(ROBOT.n_legs, 2))
    want = boundary_distance(ROBOT, pose[None], dirs[None])[0]
    strided = np.repeat(dirs, 2, axis=1)[:, ::2]
    np.testing.assert_array_equal(boundary_distance(ROBOT, pose, strided), want)
    np.testing.assert_array_equal(boundary_distance(ROBOT, np.asfortranarray(pose), dirs), want)


@pytest.mark.parametrize("case", ["list", "three", "read-only mask", "2-D mask"])
def test_bad_out_pair_of_one_pose_raises_as_for_a_batch(pose, case):
    n = ROBOT.n_legs
    angles, mask = np.empty((n, 3)), np.empty(n, bool)
    if case == "list":
        out, error, match = [angles, mask], TypeError, "out must be a tuple"
    elif case == "three":
        out, error, match = (angles, mask, mask), TypeError, "out must be a tuple"
    elif case == "read-only mask":
        mask.flags.writeable = False
        out, error, match = (angles, mask), ValueError, r"out\[1\].*writeable"
    else:
        out, error, match = (angles, mask[None]), ValueError, r"out\[1\].*got shape \(1, 5\)"
    with pytest.raises(error, match=match):
        pk.inverse(ROBOT, pose, out=out)
