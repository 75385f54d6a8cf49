"""Shared data of the kinematics benchmarks (bench_kinematics.py).

The data are those of :mod:`pentapod_kin.native` and of
``pentapod-kin bench`` (:func:`pentapod_kin.benchmark.benchmark_angles`): joint
angles drawn uniformly in the inner 90% of every joint range of the default
robot, and the feet they put down.
"""

import math

import pytest

import pentapod_kin as pk
from pentapod_kin.baselines import NumpyKinematics, PythonKinematics
from pentapod_kin.benchmark import benchmark_angles, machine


def pytest_benchmark_update_machine_info(config, machine_info):
    """Name the CPU in the JSON by family and model too (pytest-benchmark gives the model name)."""
    machine_info["pentapod_kin"] = str(machine())


#: Batch sizes (poses) of the batch benchmarks.
BATCH_SIZES = (1, 100, 10_000, 200_000)


@pytest.fixture(scope="session")
def bench_robot():
    return pk.Robot()


@pytest.fixture(scope="session")
def baselines(bench_robot):
    return {"numpy": NumpyKinematics(bench_robot), "python": PythonKinematics(bench_robot)}


@pytest.fixture(scope="session")
def bench_angles(bench_robot):
    return benchmark_angles(bench_robot, max(BATCH_SIZES))


@pytest.fixture(scope="session")
def bench_feet(bench_robot, bench_angles):
    return pk.forward(bench_robot, bench_angles)


#: The control-tick command kinds: standing, a constant 0.15 m/s walk, and a
#: phone joystick's changing command.
COMMAND_KINDS = ("standing", "constant", "changing")


def command_at(kind, tick):
    """``(vx, vy, yaw_rate)`` of command ``kind`` at tick ``tick``."""
    if kind == "standing":
        return (0.0, 0.0, 0.0)
    if kind == "constant":
        return (0.15, 0.0, 0.0)
    return (0.15 * math.cos(tick / 50), 0.1 * math.sin(tick / 70), 0.3 * math.sin(tick / 90))
