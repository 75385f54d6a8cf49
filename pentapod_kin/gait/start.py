"""Where a walk starts: the body and feet put down, and the start pose solved.

:class:`~pentapod_kin.gait.Planner` calls these once, when it is made: by
default the robot stands at the world origin at ``robot.stand_height`` with
every foot at its neutral point (on uneven ground, the feet put on the ground
below those points and the body at its standing pose over them); a
``start_pose`` (and ``start_feet``) starts it anywhere, settling to the
standing pose in the first ticks if it is not there.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..frames import pose_rotation
from ..robot import Robot
from .ground import SETTLED, Ground
from .inputs import as_pose
from .stability import margin
from .stepping import Stepping
from .swing import solve_one
from .walk import Walk

__all__ = ["place", "stand_on_working_legs"]


def place(walk: Walk, ground: Ground, stand_height: float, attitude: str, start_pose: Any,
          start_feet: Any) -> bool:
    """Put the body and feet where the robot starts; True if the body must settle.

    ``stand_height`` and ``attitude`` are the robot's and the gait's (the
    standing pose over the feet, :meth:`Ground.stance_pose`).

    Raises
    ------
    ValueError
        If ``start_pose`` is not a pose or ``start_feet`` not finite
        ``(n_legs, 3)``.
    """
    w = walk
    if start_pose is None:
        w.feet = w.neutral + [0.0, 0.0, stand_height]
        if not ground.flat:
            # stand on the terrain: feet on the ground below their neutral
            # points, the body at its standing pose over them
            for _ in range(2):
                w.feet = ground.world(w.pose, w.neutral)
                w.pose[2:5] = ground.stance_pose(w, stand_height, attitude)
            w.feet = ground.world(w.pose, w.neutral)
        return not ground.flat
    w.pose = as_pose(start_pose, "start_pose")
    n_legs = w.neutral.shape[0]
    if start_feet is None:
        w.feet = ground.world(w.pose, w.neutral)
    else:
        feet = np.array(start_feet, dtype=np.float64)
        if feet.shape != (n_legs, 3) or not np.isfinite(feet).all():
            raise ValueError(f"start_feet must be finite of shape ({n_legs}, 3), got "
                             f"{start_feet!r:.80}")
        w.feet = feet
    error = ground.stance_pose(w, stand_height, attitude) - w.pose[2:5]
    return not ground.flat or bool(np.abs(error).max() > SETTLED)


def stand_on_working_legs(walk: Walk, stepping: Stepping, robot: Robot,
                          lift_height: float) -> None:
    """Solve the start pose; disabled legs tucked up and carried by the body.

    Raises
    ------
    ValueError
        If a foot is outside its workspace (naming the leg and the foot).
    """
    w = walk
    feet_body = stepping.tucked_feet(w.neutral, w.feet_body())
    w.contact &= w.active
    w.feet[~w.active] = w.pose[:3] + feet_body[~w.active] @ pose_rotation(w.pose).T
    w.angles = np.empty_like(feet_body)
    for leg in range(robot.n_legs):
        theta, phi, alpha, ok = solve_one(*feet_body[leg], robot._params, leg)
        if not ok:
            raise ValueError(f"foot of leg {leg} at {feet_body[leg].tolist()} (body frame) "
                             "is outside its workspace")
        w.angles[leg] = theta, phi, alpha
    w.target_body = feet_body.copy()
    w.swing_body = feet_body.copy()
    w.swing_lift[:] = lift_height
    w.target_world = w.feet.copy()
    w.margin = float(margin(w.feet, w.contact, *w.com()))
