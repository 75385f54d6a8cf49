"""A user's script, type-checked with ``mypy --strict`` by tests/test_types.py.

It uses the package the way a user's own typed code does: robot fields,
inverse results, planner state fields, servo pulses. The checker must accept it
as written; nothing here runs at import.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

import pentapod_kin as pk
from pentapod_kin.gait import GaitState, Planner
from pentapod_kin.servo import ServoMap, two_timer_schedule


def leg_count(robot: pk.Robot) -> int:
    return robot.n_legs


def neutral_angles(robot: pk.Robot) -> tuple[NDArray[np.floating[Any]], NDArray[np.bool_]]:
    angles, ok = pk.inverse(robot, robot.neutral_feet)
    return angles, ok


def lowest_foot(robot: pk.Robot) -> float:
    return float(robot.neutral_feet[:, 2].min()) - robot.stand_height


def walk_one_tick(robot: pk.Robot) -> float:
    planner = Planner(robot, dt=0.01)
    state: GaitState = planner.step((0.1, 0.0, 0.2))
    body: NDArray[np.float64] = state.body
    feet: NDArray[np.float64] = state.feet
    contact: NDArray[np.bool_] = state.contact
    angles: NDArray[np.float64] = state.angles
    if not contact.any() or not np.isfinite(angles).all():
        raise RuntimeError("no foot down")
    return float(body[0]) + float(feet.sum()) * 0 + state.margin + state.t


def pulse_periods(robot: pk.Robot) -> list[float]:
    angles, _ = pk.inverse(robot, robot.neutral_feet)
    pulses = ServoMap(robot).channel_pulses_us(angles)
    return [float(p) for p in two_timer_schedule(pulses).periods_us]


def main() -> None:
    robot = pk.Robot()
    print(leg_count(robot), neutral_angles(robot)[1].all(), lowest_foot(robot),
          walk_one_tick(robot), pulse_periods(robot))


if __name__ == "__main__":
    main()
