"""Touchdowns placed by the measured tilt: foot switches and an IMU together.

A foot switch says when a foot meets the ground, not where: the planner puts
the foot where its own body pose puts it. When the real body is tilted off
the planned attitude (servos sag under load, the body rocks as a foot lifts)
that is off by the tilt times the foot's reach, several millimetres, and the
error stays: the planner, levelling its body over feet it believes at uneven
heights, commands the very tilt it landed in. Step after step the tilts add
up (the four-legged crawl drifted to 4.5-8.5 deg of tilt on flat ground).

With the measured roll and pitch, a foot that touches down is placed at the
height the measured attitude puts it at, from the same body position: on
flat ground every foot then lands on one level plane. The foot is eased
there at ``settle_speed`` (its joints do not jump), the body settling over it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..frames import pose_rotation
from .inputs import as_numbers
from .posing import MAX_TILT
from .walk import Walk

__all__ = ["as_tilt", "ease_heights", "place_by_tilt"]


def as_tilt(value: Any) -> np.ndarray:
    """``value`` as a float64 ``(roll, pitch)``, else ValueError naming it.

    Two finite numbers, radians, each of magnitude below pi/2.
    """
    tilt = as_numbers(value, "tilt", "roll, pitch")
    if np.abs(tilt).max() > MAX_TILT:
        raise ValueError(f"tilt must have |roll| and |pitch| below pi/2, got {tilt.tolist()}")
    return tilt


def place_by_tilt(walk: Walk, landed: np.ndarray, body: np.ndarray, tilt: np.ndarray) -> None:
    """Set the height each ``landed`` foot is still to move: to where ``tilt`` puts it.

    ``body`` is the planned (posed) body pose (6,) whose roll and pitch the
    measured ``tilt`` replaces; the foot keeps its place relative to the body.
    """
    if not any(landed.tolist()):
        return
    planned = pose_rotation(body)
    measured = body.copy()
    measured[3:5] = tilt
    arm = (walk.feet[landed] - body[:3]) @ planned  # body frame, row by row
    walk.height_error[landed] = arm @ pose_rotation(measured)[2] - arm @ planned[2]


def ease_heights(walk: Walk, limit: float) -> None:
    """Move the stance feet at most ``limit`` towards their heights; swing feet have none."""
    error = walk.height_error
    error[~walk.contact] = 0.0
    if not any(error.tolist()):
        return
    step = np.clip(error, -limit, limit)
    walk.feet[:, 2] += step
    error -= step
