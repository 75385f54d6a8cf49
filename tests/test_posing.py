"""Posed kinematics: inverse_posed and forward_posed against the reference and inverse."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pentapod_kin as pk

from . import reference
from .strategies import on_branch, random_angles

IK_RAD = 1e-9
ROUND_TRIP_M = 1e-9


def random_poses(robot, rng, shape):
    """Body poses around standing: a few cm, a quarter radian of tilt, any yaw."""
    low = [-0.03, -0.03, robot.stand_height - 0.03, -0.25, -0.25, -np.pi]
    high = [0.03, 0.03, robot.stand_height + 0.03, 0.25, 0.25, np.pi]
    return rng.uniform(low, high, size=(*shape, 6))


def random_world_feet(robot, rng, poses):
    """World feet near each pose's neutral feet, on and off the workspace."""
    body = robot.neutral_feet + rng.uniform(-0.08, 0.08, size=(*poses.shape[:-1], robot.n_legs, 3))
    return poses[..., None, :3] + np.einsum("...ij,...kj->...ki", reference.rotation(poses), body)


def test_inverse_posed_matches_reference(robot):
    rng = np.random.default_rng(11)
    poses = random_poses(robot, rng, (800,))
    feet = random_world_feet(robot, rng, poses)
    angles, ok = pk.inverse_posed(robot, poses, feet)
    ref_angles, ref_ok = reference.inverse_posed(robot, poses, feet)
    # feet within rounding of the boundary may fall either side
    agree = ok == ref_ok
    assert agree.mean() > 0.999
    both = ok & ref_ok
    assert 0.3 < ok.mean() < 1.0
    np.testing.assert_allclose(angles[both], ref_angles[both], rtol=0, atol=IK_RAD)
    assert np.isnan(angles[~ok]).all()


def test_forward_posed_matches_reference(robot):
    rng = np.random.default_rng(12)
    poses = random_poses(robot, rng, (300,))
    q = random_angles(robot, rng, 300)
    np.testing.assert_allclose(pk.forward_posed(robot, poses, q),
                               reference.forward_posed(robot, poses, q), rtol=0, atol=1e-12)


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40))
def test_forward_posed_of_inverse_posed_returns_the_feet(robot, seed, n):
    rng = np.random.default_rng(seed)
    poses = random_poses(robot, rng, (n,))
    feet = random_world_feet(robot, rng, poses)
    angles, ok = pk.inverse_posed(robot, poses, feet)
    back = pk.forward_posed(robot, poses, angles)
    np.testing.assert_allclose(back[ok], feet[ok], rtol=0, atol=ROUND_TRIP_M)


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40))
def test_inverse_posed_of_forward_posed_returns_the_angles(robot, seed, n):
    rng = np.random.default_rng(seed)
    poses = random_poses(robot, rng, (n,))
    q = random_angles(robot, rng, n)
    branch = on_branch(robot, q)
    angles, ok = pk.inverse_posed(robot, poses, pk.forward_posed(robot, poses, q))
    assert ok[branch].all()
    np.testing.assert_allclose(angles[branch], q[branch], rtol=0, atol=IK_RAD)


@given(seed=st.integers(0, 2**32 - 1),
       batch=st.lists(st.integers(1, 4), min_size=1, max_size=3).map(tuple))
def test_batch_equals_per_pose(robot, seed, batch):
    rng = np.random.default_rng(seed)
    poses = random_poses(robot, rng, batch)
    feet = random_world_feet(robot, rng, poses)
    angles, ok = pk.inverse_posed(robot, poses, feet)
    world = pk.forward_posed(robot, poses, np.nan_to_num(angles))
    for index in np.ndindex(batch):
        a1, ok1 = pk.inverse_posed(robot, poses[index], feet[index])
        np.testing.assert_array_equal(ok1, ok[index])
        np.testing.assert_array_equal(a1, angles[index])
        np.testing.assert_array_equal(
            pk.forward_posed(robot, poses[index], np.nan_to_num(a1)), world[index])


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40),
       height=st.floats(0.05, 0.2))
def test_level_pose_equals_inverse_of_lowered_feet(robot, seed, n, height):
    rng = np.random.default_rng(seed)
    feet = robot.neutral_feet + [0.0, 0.0, height] + rng.uniform(-0.05, 0.05,
                                                                 size=(n, robot.n_legs, 3))
    angles, ok = pk.inverse_posed(robot, (0.0, 0.0, height, 0.0, 0.0, 0.0), feet)
    ref_angles, ref_ok = pk.inverse(robot, feet - (0.0, 0.0, height))
    np.testing.assert_array_equal(ok, ref_ok)
    np.testing.assert_array_equal(angles, ref_angles)


def test_large_batches_take_the_parallel_kernel_and_agree(robot):
    rng = np.random.default_rng(13)
    poses = random_poses(robot, rng, (3000,))
    feet = random_world_feet(robot, rng, poses)
    angles, ok = pk.inverse_posed(robot, poses, feet)
    small = [pk.inverse_posed(robot, poses[k:k + 100], feet[k:k + 100]) for k in (0, 1700)]
    np.testing.assert_array_equal(small[0][0], angles[:100])
    np.testing.assert_array_equal(small[1][1], ok[1700:1800])


def test_one_pose_broadcasts_over_many_feet_and_back(robot):
    rng = np.random.default_rng(14)
    pose = random_poses(robot, rng, ())
    feet = random_world_feet(robot, rng, np.broadcast_to(pose, (2, 3, 6)))
    angles, ok = pk.inverse_posed(robot, pose, feet)
    assert angles.shape == (2, 3, robot.n_legs, 3) and ok.shape == (2, 3, robot.n_legs)
    np.testing.assert_array_equal(angles, pk.inverse_posed(robot, np.broadcast_to(pose, (2, 3, 6)),
                                                           feet)[0])
    poses = random_poses(robot, rng, (4, 1))
    one = pk.inverse(robot, robot.neutral_feet)[0]
    world = pk.forward_posed(robot, poses, one)
    assert world.shape == (4, 1, robot.n_legs, 3)
    angles, ok = pk.inverse_posed(robot, poses, world)
    assert ok.all()
    np.testing.assert_allclose(angles, np.broadcast_to(one, angles.shape), atol=IK_RAD)


def test_float32_in_float32_out_and_mixed_gives_float64(robot):
    rng = np.random.default_rng(15)
    poses = random_poses(robot, rng, (50,))
    feet = random_world_feet(robot, rng, poses)
    a32, ok32 = pk.inverse_posed(robot, poses.astype(np.float32), feet.astype(np.float32))
    assert a32.dtype == np.float32
    a64, ok64 = pk.inverse_posed(robot, poses.astype(np.float32).astype(np.float64),
                                 feet.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(ok32, ok64)
    np.testing.assert_allclose(a32[ok32], a64[ok64], rtol=0, atol=1e-5)  # as inverse's
    assert pk.inverse_posed(robot, poses, feet.astype(np.float32))[0].dtype == np.float64
    w32 = pk.forward_posed(robot, poses.astype(np.float32), np.nan_to_num(a32))
    assert w32.dtype == np.float32


def test_out_arrays_are_written_and_returned(robot):
    pose = np.array([0.0, 0.0, robot.stand_height, 0.05, -0.05, 0.3])
    feet = pk.forward_posed(robot, pose, pk.inverse(robot, robot.neutral_feet)[0])
    out = (np.empty((robot.n_legs, 3)), np.empty(robot.n_legs, dtype=bool))
    angles, ok = pk.inverse_posed(robot, pose, feet, out=out)
    assert angles is out[0] and ok is out[1] and ok.all()
    world = np.empty((robot.n_legs, 3))
    assert pk.forward_posed(robot, pose, angles, out=world) is world
    np.testing.assert_allclose(world, feet, atol=ROUND_TRIP_M)
    with pytest.raises(ValueError, match="out\\[0\\]"):
        pk.inverse_posed(robot, pose, feet, out=(np.empty((2, 3)), out[1]))
    with pytest.raises(TypeError, match="out must be a tuple"):
        pk.inverse_posed(robot, pose, feet, out=[out[0], out[1]])


def test_non_finite_pose_or_foot_is_not_ok(robot):
    pose = np.array([0.0, 0.0, robot.stand_height, 0.0, 0.0, 0.0])
    feet = robot.neutral_feet + [0.0, 0.0, robot.stand_height]
    bad = pose.copy()
    bad[4] = np.nan
    angles, ok = pk.inverse_posed(robot, np.stack([pose, bad]), feet)
    assert ok[0].all() and not ok[1].any() and np.isnan(angles[1]).all()
    feet[2, 0] = np.inf
    ok = pk.inverse_posed(robot, pose, feet)[1]
    assert not ok[2] and ok[[0, 1, 3, 4]].all()
    assert np.isnan(pk.forward_posed(robot, pose, np.full((robot.n_legs, 3), np.nan))).all()


@pytest.mark.parametrize(("pose", "feet", "error", "match"), [
    ("level", None, TypeError, "body_pose must be a real array.*got str"),
    (None, None, TypeError, "body_pose must be a real array"),
    ([1, 2, 3], None, ValueError, r"body_pose must have shape \(\.\.\., 6\)"),
    ([True] * 6, None, TypeError, "dtype bool"),
    (np.zeros(6, dtype=np.longdouble), None, TypeError, "silently downcast"),
    (np.zeros((2, 6)), np.zeros((3, 5, 3)), ValueError, "do not broadcast"),
    (np.zeros(6), np.zeros((4, 3)), ValueError, r"feet_world must have shape \(\.\.\., 5, 3\)"),
    (np.zeros(6), "feet", TypeError, "feet_world must be a real array"),
])
def test_bad_input_is_refused_by_name(robot, pose, feet, error, match):
    feet = robot.neutral_feet if feet is None else feet
    with pytest.raises(error, match=match):
        pk.inverse_posed(robot, pose, feet)


def test_robot_must_be_a_robot(robot):
    with pytest.raises(TypeError, match="robot must be"):
        pk.forward_posed("robot", np.zeros(6), np.zeros((5, 3)))
