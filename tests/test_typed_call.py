"""TypedCall: a call site bound to one compiled function, and the planner's types staying put.

A bound call converts each argument to the type it was bound to without
looking: an array of another dtype or dimension would be misread. So the
planner's call sites are run here through every path a planner takes, each
call checked against the types its site was bound to.
"""

import math

import numpy as np
import pytest
from numba import njit, typeof

import pentapod_kin as pk
from pentapod_kin import terrain
from pentapod_kin._core._typed_call import TypedCall
from pentapod_kin.gait import GaitParams, Planner

ROBOT = pk.Robot()
DT = 0.01


@njit(cache=True)
def _scaled_sum(values, scale):
    return scale * values.sum()


def test_a_typed_call_binds_the_first_calls_types_and_calls_the_same_function():
    site = TypedCall(_scaled_sum)
    values = np.arange(4.0)
    assert site.signature is None
    assert site.call(values, 2.0) == 12.0
    assert site.signature == (typeof(values), typeof(2.0))
    assert site.call is _scaled_sum.overloads[site.signature].entry_point
    assert site.call(np.ones(3), 0.5) == 1.5


def test_a_typed_call_keeps_the_dispatcher_where_it_chose_another_types_function():
    kernel = njit("float64(float64[:], float64)")(_scaled_sum.py_func)
    site = TypedCall(kernel)
    assert site.call(np.arange(4.0), 2) == 12.0  # the int converts: no function of its types
    assert site.signature is None and site.call is kernel


class _Mismatch(AssertionError):
    pass


def _checking_first(self, *args):
    """:meth:`TypedCall._first`, then a check of every later call's types."""
    result = _unchecked_first(self, *args)
    bound, signature = self.call, self.signature

    def checked(*later):
        types = tuple(typeof(a) for a in later)
        if signature is not None and types != signature:
            raise _Mismatch(f"{self.kernel.__name__}: bound to {signature}, called with {types}")
        return bound(*later)

    self.call = checked
    return result


_unchecked_first = TypedCall._first


@pytest.fixture
def checked_calls(monkeypatch):
    monkeypatch.setattr(TypedCall, "_first", _checking_first)


def test_the_check_finds_a_call_of_other_types(checked_calls):
    site = TypedCall(_scaled_sum)
    site.call(np.arange(4.0), 2.0)
    with pytest.raises(_Mismatch, match="_scaled_sum: bound to"):
        site.call(np.arange(4, dtype=np.int64), 2.0)


def _joystick(i):
    return (0.15 * math.cos(i / 50), 0.1 * math.sin(i / 70), 0.3 * math.sin(i / 90))


def _walk(planner, ticks, **inputs):
    for i in range(ticks):
        planner.step(_joystick(i), **{k: v(i) for k, v in inputs.items()})


@pytest.mark.parametrize("case", ["walk", "posed", "sensed", "crawl", "blocks", "limited"])
def test_every_planner_call_site_keeps_its_types(checked_calls, case):
    rng = np.random.default_rng(3)
    if case == "walk":
        _walk(Planner(ROBOT, DT), 400)
    elif case == "posed":
        planner = Planner(ROBOT, DT)
        _walk(planner, 100)  # bound unposed, then posed: the parameters change arrays
        _walk(planner, 300, pose=lambda i: (0.0, 0.0, 0.01 * math.sin(i / 40), 0.0,
                                            0.05 * math.sin(i / 60), 0.0))
    elif case == "sensed":
        _walk(Planner(ROBOT, DT), 400, contacts=lambda i: rng.random(5) < 0.7,
              tilt=lambda i: (0.02 * math.sin(i / 30), 0.0))
    elif case == "crawl":
        _walk(Planner(ROBOT, DT, disabled_legs=(2,)), 400)
    elif case == "blocks":
        blocks = terrain.random_blocks(max_height=0.02, seed=1)
        _walk(Planner(ROBOT, DT, terrain=blocks), 400)
    else:
        _walk(Planner(ROBOT, DT, params=GaitParams(max_acceleration=1.0)), 400)


def test_a_servo_frames_kernel_keeps_its_types_for_writeable_and_read_only_angles(checked_calls):
    from pentapod_kin.servo import ServoFrame, ServoMap

    frame = ServoFrame(ServoMap(ROBOT))
    planner = Planner(ROBOT, DT)
    for i in range(200):
        angles = planner.step(_joystick(i)).angles
        if i % 2:
            angles.flags.writeable = False
        frame.update(angles)
        frame.update(np.asfortranarray(angles))  # copied to C order by update's checks
