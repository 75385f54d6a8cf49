"""Ball feet on blocks: the edge test for a ball, and a touchdown point mended off an edge.

(``pentapod_kin.gait.ground``, ``Footholds.mend_touchdowns``.)
"""

import numpy as np
import pytest

import pentapod_kin as pk
from pentapod_kin import terrain
from pentapod_kin.gait import GaitParams, Planner
from pentapod_kin.gait.footholds import MEND_OFFSETS
from pentapod_kin.gait.ground import Ground

ROBOT = pk.Robot()
RADIUS = 0.0135
#: One 20 mm block, 50 mm square, its cell spanning x and y in [0, 0.05], on level ground.
HEIGHTS = np.zeros((6, 6))
HEIGHTS[3, 3] = 0.02
BLOCK = terrain.heightfield(HEIGHTS, 0.05, (-0.15, -0.15))


def _ground(radius, ground=BLOCK):
    return Ground(ground, GaitParams(foot_radius=radius).for_robot(ROBOT))


def _level(ground, x, y):
    z = ground.height(np.array([x]), np.array([y]))
    return bool(ground.level(np.array([[x, y, z[0]]]))[0])


@pytest.mark.parametrize(("x", "point", "ball"), [
    (-0.030, True, True),    # 30 mm from the block: clear of any foot
    (-0.015, True, False),   # 15 mm: a point clears it, a 13.5 mm ball rests on its edge
    (-0.005, False, False),  # 5 mm: against its side
    (0.025, True, True),     # the middle of its top
    (0.045, True, False),    # on top, 5 mm from the drop: a ball landing off by 10 mm falls off
])
def test_the_edge_test_knows_the_balls_reach(x, point, ball):
    assert _level(_ground(None), x, 0.025) is point
    assert _level(_ground(RADIUS), x, 0.025) is ball


def test_a_ball_on_an_incline_keeps_the_point_feet_test():
    """A 10% plane rises 2.35 mm over a ball's 23.5 mm: more than the tolerance, no edge."""
    slope = terrain.incline(0.10)
    assert _level(_ground(RADIUS, slope), 0.3, -0.2)
    assert _level(_ground(None, slope), 0.3, -0.2)


def _lowering(planner, leg, target):
    """Make ``leg`` a swing just starting to be lowered over world point ``target``."""
    w = planner._walk
    w.contact[leg], w.phase[leg] = False, 0.95
    w.target_world[leg] = target
    w.lowered[:] = False


def test_a_touchdown_point_on_an_edge_moves_to_the_nearest_good_ground():
    planner = Planner(ROBOT, 0.01, terrain=BLOCK, params=GaitParams(foot_radius=RADIUS))
    w, footholds, leg = planner._walk, planner._footholds, 0
    foot = w.feet[leg]
    # the block beside leg 0's foot, 15 mm off its side: a ball there rests on its edge
    ground = terrain.heightfield(HEIGHTS, 0.05, (foot[0] - 0.135, foot[1] - 0.175))
    assert ground(foot[:1] + [0.016, 0.064], foot[1:2] + [0.0, 0.0]).tolist() == [0.02, 0.02]
    assert ground(foot[:1] + [0.014], foot[1:2]).tolist() == [0.0]
    footholds.ground = planner._ground = Ground(ground, planner._params)
    target = np.array([foot[0], foot[1], 0.0])
    assert not footholds.ground.level(target[None])[0]
    _lowering(planner, leg, target)
    footholds.mend_touchdowns(w)
    moved = w.target_world[leg]
    distance = np.hypot(*(moved[:2] - target[:2]))
    assert 0.0 < distance <= np.hypot(*MEND_OFFSETS[-1]) + 1e-12
    assert footholds.ground.level(moved[None])[0]
    # nothing nearer passes: it took the first good offset
    nearer = MEND_OFFSETS[np.hypot(*MEND_OFFSETS.T) < distance - 1e-9]
    around = np.column_stack([target[:2] + nearer, np.zeros(len(nearer))])
    around[:, 2] = ground(around[:, 0], around[:, 1])
    assert not footholds.ground.level(around).any()
    np.testing.assert_allclose(w.target_body[leg], pk.frames.pose_to_body(w.pose, moved[None])[0])
    assert w.lowered[leg]
    # fixed once: a second call leaves it where it is, even if moved back onto the edge
    w.target_world[leg] = target
    footholds.mend_touchdowns(w)
    np.testing.assert_array_equal(w.target_world[leg], target)


def test_a_good_touchdown_point_stays():
    planner = Planner(ROBOT, 0.01, terrain=BLOCK, params=GaitParams(foot_radius=RADIUS))
    w, leg = planner._walk, 2
    target = w.feet[leg].copy()
    _lowering(planner, leg, target)
    planner._footholds.mend_touchdowns(w)
    np.testing.assert_array_equal(w.target_world[leg], target)
