"""Planner benchmark: 60 s of walking at dt = 0.01 (6,000 ticks), IK included.

The budget is under 1 s for the 6,000 ticks (under 170 us a tick). The
same walk on rough ground (blocks up to 20 mm: footholds, swing clearance and
body height from the terrain each tick) and as a crawl with leg 0 disabled
(sway target and escape search each tick) are timed beside it.
The same 6,000 ticks standing, at a constant 0.15 m/s and under a phone
joystick's changing command (:func:`conftest.command_at`, as the control-cycle
benchmark) are timed too, after the baselines, and each printed as a multiple
of them. Baselines in the same run: the inverse kinematics alone for one pose per tick,
through the public call (pentapod_kin.inverse) and through the seed-style
plain-Python per-leg loop (pentapod_kin.baselines.PythonKinematics), so the
planner's cost reads as a multiple of the IK it must do anyway. Run::

    python -m pytest bench/bench_planner.py --benchmark-only -p no:cacheprovider \
        --benchmark-columns=min,median,mean,rounds -s
"""

import numpy as np
import pytest
from conftest import COMMAND_KINDS, command_at

import pentapod_kin as pk
from pentapod_kin import terrain
from pentapod_kin.baselines import PythonKinematics
from pentapod_kin.gait import simulate

TICKS = 6000
DT = 0.01

#: Best time of each benchmark of this run that ``test_ratios`` compares, seconds.
_BEST_S: dict[str, float] = {}


def _keep(benchmark, name):
    """Record the benchmark's best round under ``name`` (nothing with --benchmark-disable)."""
    if benchmark.stats is not None:
        _BEST_S[name] = benchmark.stats.stats.min


def maneuver():
    """60 s of mixed commands, changed every 2 s: walks, turns, both, stops."""
    rng = np.random.default_rng(0)
    legs = rng.uniform([-0.12, -0.12, -0.6], [0.12, 0.12, 0.6], size=(TICKS // 200, 3))
    legs[::5] = 0.0
    return np.repeat(legs, 200, axis=0)


@pytest.fixture(scope="module")
def robot():
    return pk.Robot()


def test_planner_60s(benchmark, robot):
    commands = maneuver()
    simulate(robot, commands[:10])  # compile outside the timing
    benchmark.group = "planner: 6000 ticks"
    benchmark.extra_info.update(ticks=TICKS)
    traj = benchmark.pedantic(simulate, args=(robot, commands), rounds=5, iterations=1)
    assert traj.t.shape == (TICKS + 1,)


def test_planner_60s_rough_ground(benchmark, robot):
    commands = maneuver()
    ground = terrain.random_blocks(max_height=0.02, extent=4.0, seed=1)
    simulate(robot, commands[:10], terrain=ground, min_margin=0.005)
    benchmark.group = "planner: 6000 ticks"
    benchmark.extra_info.update(ticks=TICKS)
    traj = benchmark.pedantic(simulate, args=(robot, commands),
                              kwargs={"terrain": ground, "min_margin": 0.005}, rounds=3,
                              iterations=1)
    assert traj.t.shape == (TICKS + 1,)


def test_planner_60s_crawl(benchmark, robot):
    commands = maneuver()
    crawler = robot.for_disabled_legs((0,))
    options = {"disabled_legs": (0,), "min_margin": 0.005}
    simulate(crawler, commands[:10], **options)
    benchmark.group = "planner: 6000 ticks"
    benchmark.extra_info.update(ticks=TICKS)
    traj = benchmark.pedantic(simulate, args=(crawler, commands), kwargs=options, rounds=3,
                              iterations=1)
    assert traj.t.shape == (TICKS + 1,)


def test_baseline_inverse_per_tick(benchmark, robot):
    feet = robot.neutral_feet.copy()

    def ticks():
        for _ in range(TICKS):
            pk.inverse(robot, feet)

    benchmark.group = "planner: 6000 ticks"
    benchmark.pedantic(ticks, rounds=5, iterations=1)
    _keep(benchmark, "inverse")


def test_baseline_python_ik_per_tick(benchmark, robot):
    python = PythonKinematics(robot)
    pose = robot.neutral_feet.tolist()

    def ticks():
        for _ in range(TICKS):
            python.solve_pose(pose)

    benchmark.group = "planner: 6000 ticks"
    benchmark.pedantic(ticks, rounds=5, iterations=1)
    _keep(benchmark, "python IK")


@pytest.mark.parametrize("kind", COMMAND_KINDS)
def test_planner_60s_by_command(benchmark, robot, kind):
    commands = np.array([command_at(kind, i) for i in range(TICKS)])
    simulate(robot, commands[:10])
    benchmark.group = "planner: 6000 ticks"
    benchmark.extra_info.update(ticks=TICKS, commands=kind)
    traj = benchmark.pedantic(simulate, args=(robot, commands), rounds=3, iterations=1)
    assert traj.t.shape == (TICKS + 1,)
    _keep(benchmark, kind)
    if {kind, "inverse", "python IK"} <= _BEST_S.keys():
        best = _BEST_S[kind]
        print(f"\nplanner, {kind}: {best / TICKS * 1e6:.1f} us a tick (best of 3 runs of "
              f"{TICKS} ticks, simulate's recording included) = "
              f"{best / _BEST_S['python IK']:.1f}x the plain-Python IK of one pose, "
              f"{best / _BEST_S['inverse']:.1f}x pentapod_kin.inverse of one")
