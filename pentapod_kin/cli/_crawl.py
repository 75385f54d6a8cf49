"""The crawl on the legs left when ``--disabled-legs`` are given (simulate, teleop)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..robot import Robot

__all__ = ["CRAWL_MARGIN", "crawl_setup"]

#: Stability margin of a crawl on the legs left (with legs disabled), metres.
CRAWL_MARGIN = 0.005


def crawl_setup(robot: Robot, disabled_legs: Sequence[int]) -> tuple[Robot, dict[str, Any]]:
    """Return the robot and planner options for ``--disabled-legs``.

    With legs disabled, a robot with the default joint limits gets the wider
    coxa range beside the gap (:meth:`Robot.for_disabled_legs`; custom limits
    are kept), and the planner crawls at a 5 mm margin (:data:`CRAWL_MARGIN`).
    """
    disabled = tuple(disabled_legs)
    if not disabled:
        return robot, {}
    if robot.has_default_joint_limits:
        robot = robot.for_disabled_legs(disabled)
    return robot, {"disabled_legs": disabled, "min_margin": CRAWL_MARGIN}
