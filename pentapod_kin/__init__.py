"""Batch kinematics, gait planning and servo timing for legged robots.

The default :class:`Robot` is the five-legged holonomic walker of the design
report; any robot with three or more 3-DOF legs can be described.
"""

from . import design, gait, models, servo, terrain, workspace
from .gait import Planner, simulate, sit_down, stand_up
from .kinematics import forward, in_workspace, inverse, leg_points
from .posed import forward_posed, inverse_posed
from .robot import Robot
from .servo import ServoMap, two_timer_schedule

__all__ = [
    "Robot",
    "inverse",
    "forward",
    "in_workspace",
    "leg_points",
    "inverse_posed",
    "forward_posed",
    "Planner",
    "simulate",
    "stand_up",
    "sit_down",
    "ServoMap",
    "two_timer_schedule",
    "design",
    "gait",
    "models",
    "servo",
    "terrain",
    "workspace",
]
__version__ = "0.1.0"
