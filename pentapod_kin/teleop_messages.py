"""What the teleop server tells its clients: the hello and the state stream.

Both are JSON objects with lengths in metres and angles in radians.

``{"type": "hello", ...}``, sent once to each client as it connects: its
``role`` (``control`` or ``watch``), the control period ``dt``, the
controller's ``max_speed``, ``max_turn_rate`` and ``command_timeout``, and the
``robot`` (``n_legs``, ``body_radius``, ``stand_height``) for the page's view.

``{"type": "state", ...}``, streamed at the server's ``state_hz``: ``body`` (6,),
``feet`` (n_legs, 3) world frame, ``legs`` (n_legs, 4, 2) the hip, femur joint,
knee and foot in the body frame seen from above, ``contact``, ``margin`` (None
while no foot bears weight), ``velocity`` (3,) achieved, ``pose_offset`` (6,)
the body's pose offset reached (the page's height and tilt sliders send pose
frames, :mod:`pentapod_kin.remote.pose_frame`), ``command`` (3,) sent to the
planner, ``rate_hz`` and ``age_s`` of the commands, the mode, the ``posture``
(standing, sitting_down, sitting, standing_up), whether the robot is
``controlled`` and how many ``watchers`` there are, the ``fault`` (None unless
a control tick failed), the drop counts (with the controller's
``ignored_walks`` and ``sit_refusals``) and ``pose_counts`` of the pose frames.
Numbers are rounded to :data:`DECIMALS` places.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .kinematics import leg_points

__all__ = ["DECIMALS", "hello_message", "state_message"]

#: Decimals kept in the state stream: 10 um and 10 urad, below what the view shows.
DECIMALS = 5


def _rounded(values: np.ndarray) -> list[Any]:
    return np.round(values, DECIMALS).tolist()


def hello_message(robot: Any, controller: Any, role: str, dt: float) -> dict[str, Any]:
    """Build the message that greets a new client in ``role``."""
    return {
        "type": "hello",
        "role": role,
        "dt": dt,
        "max_speed": controller.max_speed,
        "max_turn_rate": controller.max_turn_rate,
        "command_timeout": controller.command_timeout,
        "robot": {"n_legs": robot.n_legs, "body_radius": robot.body_radius,
                  "stand_height": robot.stand_height},
    }


def state_message(robot: Any, state: Any, controller: Any, decoders: tuple[Any, Any],
                  clients: Any, drops: Mapping[str, int], fault: str | None) -> dict[str, Any]:
    """Build one state stream message.

    Parameters
    ----------
    robot : Robot
    state : GaitState
        The planner's state this tick.
    controller : remote.Controller
    decoders : (remote.Decoder, remote.PoseDecoder)
        The command and pose frame decoders (rates and counts).
    clients : teleop_clients.Clients
    drops : mapping of str to int
        The server's drop counts.
    fault : str or None
        Why the control loop stopped trusting its ticks, if it did.
    """
    commands, poses = decoders
    age = commands.age_s()
    return {
        "type": "state",
        "t": round(float(state.t), 3),
        "body": _rounded(state.body),
        "feet": _rounded(state.feet),
        "legs": _rounded(leg_points(robot, state.angles)[..., :2]),
        "contact": state.contact.tolist(),
        "margin": round(float(state.margin), DECIMALS) if math.isfinite(state.margin) else None,
        "velocity": _rounded(state.velocity),
        "pose_offset": _rounded(state.pose_offset),
        "command": _rounded(controller.target),
        "mode": controller.mode.name.lower(),
        "posture": controller.posture.name.lower(),
        "latched": controller.latched,
        "timed_out": controller.timed_out,
        "rate_hz": commands.rate_hz(),
        "age_s": round(age, 3) if math.isfinite(age) else None,
        "controlled": clients.controlling is not None,
        "watchers": clients.watchers,
        "fault": fault,
        "counts": {**commands.counts.as_dict(), **drops,
                   "ignored_walks": controller.ignored_walks,
                   "sit_refusals": controller.sit_refusals},
        "pose_counts": poses.counts.as_dict(),
    }
