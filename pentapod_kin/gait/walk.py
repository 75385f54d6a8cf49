"""The planner's working state: one record of arrays that every part of a tick reads and writes.

Feet and body pose are in the world frame; swing targets and swing feet in
the body frame (they are carried by the body while in the air). Nothing here
computes beyond a mask test: it is the shared memory of
:class:`~pentapod_kin.gait.Planner`, its stepping strategy, its footholds and
its swings.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._config import JIT
from .._core._frames import rotation_rows, to_world
from ..frames import pose_to_body

__all__ = ["BODY_ORIGIN", "Walk", "all_down", "com_world"]


@njit(**JIT)
def all_down(contact: NDArray[np.bool_], active: NDArray[np.bool_]) -> bool:
    """Whether every working foot is in contact (a few NumPy calls' work, one call)."""
    for leg in range(contact.size):
        if active[leg] and not contact[leg]:
            return False
    return True


#: The centre of mass of a walk, in the body frame: the body origin.
BODY_ORIGIN = np.zeros(3)


@njit(**JIT)
def com_world(pose: NDArray[np.float64], offset: NDArray[np.float64],
              com_body: NDArray[np.float64]) -> tuple[float, float]:
    """World ``x, y`` of ``com_body`` (body frame) on the body ``pose`` posed by ``offset``.

    One call, not the few small NumPy products it is: the crawl asks for it
    several times a tick.
    """
    bx, by, bz = to_world(rotation_rows(offset[3], offset[4], offset[5]), offset, com_body[0],
                          com_body[1], com_body[2])
    x, y, _ = to_world(rotation_rows(pose[3], pose[4], pose[5]), pose, bx, by, bz)
    return x, y


class Walk:
    """Arrays of one walking robot, ``n`` legs.

    Attributes
    ----------
    pose : ndarray, shape (6,)
        Body pose in the world.
    feet : ndarray, shape (n, 3)
        Feet in the world.
    contact, active : ndarray of bool, shape (n,)
        Stance feet; working (not disabled) legs.
    angles : ndarray, shape (n, 3)
        Joint angles.
    phase : ndarray, shape (n,)
        Swing phase, 0 in stance.
    neutral : ndarray, shape (n, 3)
        Neutral feet, body frame, on flat ground at the standing height.
    target_body, swing_body : ndarray, shape (n, 3)
        Each swing's target and the swing foot, body frame.
    target_world : ndarray, shape (n, 3)
        Each swing's target in the world (held there while lowered).
    start_z, swing_lift : ndarray, shape (n,)
        Lift-off height (body frame) and swing height of each swing.
    command, velocity, settle : ndarray, shape (3,)
        The command followed, the twist achieved, the height/roll/pitch change asked.
    scale : float
        Fraction of the twist achieved last tick.
    margin : float
        Stability margin now.
    leg_params : ndarray
        The parameters of every leg solve: the robot's, or a posed copy
        carrying ``offset`` (:mod:`~pentapod_kin.gait.posing`).
    offset : ndarray, shape (6,)
        Pose offset of the body over ``pose`` (zeros unless posed).
    posed : bool
        Whether the body has been posed (the centre of mass is then taken
        from the posed body's origin).
    height_error : ndarray, shape (n,)
        Height (world z) each stance foot is still to be moved to where the
        measured tilt put it at touchdown (:mod:`~pentapod_kin.gait.tilt`).
    lowered : ndarray of bool, shape (n,)
        Swings whose touchdown point was fixed in the world by the last
        :meth:`Footholds.mend_touchdowns <.footholds.Footholds.mend_touchdowns>`.
    com_body : ndarray, shape (3,)
        The centre of mass in the body frame: :data:`BODY_ORIGIN`, or another
        array the crawl puts in its place (from its legs,
        :mod:`~pentapod_kin.gait.centre_of_mass`); never written in place.
    """

    def __init__(self, pose: np.ndarray, feet: np.ndarray, neutral: np.ndarray,
                 active: np.ndarray, leg_params: np.ndarray) -> None:
        n = feet.shape[0]
        self.pose = pose
        self.feet = feet
        self.neutral = neutral
        self.active = active
        self.contact = active.copy()
        self.angles = np.zeros((n, 3))
        self.phase = np.zeros(n)
        self.target_body = neutral.copy()
        self.swing_body = neutral.copy()
        self.target_world = feet.copy()
        self.start_z = np.zeros(n)
        self.swing_lift = np.zeros(n)
        self.command = np.zeros(3)
        self.velocity = np.zeros(3)
        self.settle = np.zeros(3)
        self.scale = 1.0
        self.margin = 0.0
        self.leg_params = leg_params
        self.offset = np.zeros(6)
        self.posed = False
        self.com_body = BODY_ORIGIN
        self.height_error = np.zeros(n)
        self.lowered = np.zeros(n, dtype=np.bool_)

    def feet_body(self) -> np.ndarray:
        """Feet in the body frame."""
        return pose_to_body(self.pose, self.feet)

    def com(self) -> tuple[float, float]:
        """World ``x, y`` of the centre of mass: ``com_body`` from the (posed) body origin."""
        if not self.posed and self.com_body is BODY_ORIGIN:  # the walk's, at no cost
            return self.pose[0], self.pose[1]
        return com_world(self.pose, self.offset, self.com_body)

    def all_down(self) -> bool:
        """Whether every working foot is on the ground."""
        return bool(all_down(self.contact, self.active))

    def swing_start(self, leg: int) -> np.ndarray:
        """Where a swing of ``leg`` starts from: the swing foot, or the stance foot (body frame)."""
        return self.swing_body[leg] if not self.contact[leg] else self.feet_body()[leg]

    def reanchor(self, x: float, y: float, yaw: float) -> tuple[np.ndarray, np.ndarray]:
        """Move the body onto ``x, y, yaw`` and the world points with it, rigidly.

        The feet and swing targets (world frame) move by the one planar map
        ``p -> turn @ p + shift`` that puts the body's ``x, y, yaw`` there;
        returns ``turn`` (2, 2) and ``shift`` (2,) for the world points a
        stepping strategy keeps of its own.
        """
        turn_by = yaw - self.pose[5]
        c, s = math.cos(turn_by), math.sin(turn_by)
        turn = np.array([[c, -s], [s, c]])
        shift = np.array([x, y]) - turn @ self.pose[:2]
        self.pose[:2] = x, y
        self.pose[5] = yaw
        self.feet[:, :2] = self.feet[:, :2] @ turn.T + shift
        self.target_world[:, :2] = self.target_world[:, :2] @ turn.T + shift
        return turn, shift
