"""Body posing: a pose offset of the body over the gait's own frame.

The planner plans in the gait's frame ``G`` (level on flat ground, at the
standing height, moved by the command). A pose offset ``O = (dx, dy, dz,
roll, pitch, yaw)`` puts the body at ``P = G O``: the translation in ``G``'s
frame, the rotation after ``G``'s attitude (``R_P = R_G R_O``). The legs are
solved where the body is: the planner's leg parameters carry ``O`` (the
posed parameter layout of :mod:`pentapod_kin._core._params`), so every
reachability check of the gait (look-ahead, footholds, swing paths, the body
kernel) sees the posed legs while footholds and swings stay in ``G``, where
the ground is. The centre of mass is the posed body's origin.

Each tick the offset moves towards the one asked by at most ``pose_speed``
and ``pose_rate`` (:class:`~pentapod_kin.gait.GaitParams`); the body kernel
scales that change down (with the ground settle) until every limit holds:
joint limits, servo speed, the stability margin, every stance foot liftable.
An offset the workspace does not allow is so clipped where it ends. As the
offset changes, each leg's neutral point moves (:meth:`Posing.neutral`) and
the young swings re-plan their footholds.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._config import JIT
from .._core._frames import rotation_rows
from .._core._params import N_POSED_PARAMS, PARAM_POSE
from ..frames import pose_rotation
from ..robot import Robot
from .footholds import liftable
from .inputs import as_numbers
from .params import ResolvedGaitParams

__all__ = ["Posing", "as_offset", "compose", "set_offset"]

#: Largest roll and pitch of an offset, radians (beyond, Euler angles degenerate).
MAX_TILT = 0.5 * math.pi - 1e-3


def as_offset(value: Any, name: str = "pose") -> np.ndarray:
    """``value`` as a float64 pose offset ``(6,)``, else ValueError naming it.

    Six finite numbers ``(dx, dy, dz, roll, pitch, yaw)``, metres and radians,
    with ``|roll|, |pitch| < pi/2`` and ``|yaw| <= pi``.
    """
    o = as_numbers(value, name, "dx, dy, dz, roll, pitch, yaw")
    if np.abs(o[3:5]).max() > MAX_TILT or abs(o[5]) > math.pi:
        raise ValueError(f"{name} must have |roll| and |pitch| below pi/2 and |yaw| at most "
                         f"pi, got {o.tolist()}")
    return o


def compose(gait: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """Return the posed body ``G O`` (6,) of a gait pose and an offset (both (6,))."""
    rg = pose_rotation(gait)
    out = np.empty(6)
    out[:3] = gait[:3] + rg @ offset[:3]
    if gait[3] == 0.0 and gait[4] == 0.0:
        # level gait: Rz(yaw) R_O, whose Euler angles add exactly
        out[3:5] = offset[3:5]
        out[5] = gait[5] + offset[5]
        return out
    r = rg @ pose_rotation(offset)
    out[3] = math.atan2(r[2, 1], r[2, 2])
    out[4] = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    yaw = math.atan2(r[1, 0], r[0, 0])
    near = gait[5] + offset[5]  # the yaw kept continuous with the gait's
    out[5] = yaw + 2.0 * math.pi * round((near - yaw) / (2.0 * math.pi))
    return out


@njit(**JIT)
def set_offset(p: NDArray[np.float64], offset: NDArray[np.float64],
               step: NDArray[np.float64]) -> None:
    """Write the offset ``offset + step`` into the posed columns of ``p`` (every leg)."""
    r = rotation_rows(offset[3] + step[3], offset[4] + step[4], offset[5] + step[5])
    for leg in range(p.shape[0]):
        for j in range(9):
            p[leg, PARAM_POSE + j] = r[j]
        for j in range(3):
            p[leg, PARAM_POSE + 9 + j] = offset[j] + step[j]


class Posing:
    """The pose offset of one planner: asked, achieved, and the legs' parameters.

    Parameters
    ----------
    robot : Robot
    params : GaitParams
        Resolved for the robot (:meth:`GaitParams.for_robot`).
    dt : float
        Control period, seconds.
    disabled_legs : tuple of int
        The planner's disabled legs: a crawl is not posed.

    Attributes
    ----------
    target : ndarray, shape (6,), or None
        The offset asked; None until one is.
    offset : ndarray, shape (6,)
        The offset achieved.
    step : ndarray, shape (6,)
        This tick's change of the offset (asked, then what the body kernel allowed).
    leg_params : ndarray
        The parameters every leg solve of the planner uses: the robot's
        until an offset is asked, then a posed copy carrying ``offset``;
        writeable, for the body kernel, which writes the offset into it.
    read_params : ndarray
        ``leg_params`` seen read-only, for every other kernel: read-only as
        ``Robot._params`` is, so each of them is compiled once, not twice.
    """

    def __init__(self, robot: Robot, params: ResolvedGaitParams, dt: float,
                 disabled_legs: tuple[int, ...]) -> None:
        self._robot = robot
        self._disabled = disabled_legs
        speed = params.pose_speed
        self._limit = np.array([speed] * 3 + [params.pose_rate] * 3) * dt
        self.target: np.ndarray | None = None
        self.offset = np.zeros(6)
        self.step = np.zeros(6)
        # writable (the body kernel writes the offset into posed parameters)
        self._share(robot._params.copy())

    def _share(self, leg_params: np.ndarray) -> None:
        """Take ``leg_params`` and its read-only view ``read_params``."""
        self.leg_params = leg_params
        self.read_params = leg_params.view()
        self.read_params.flags.writeable = False

    @property
    def posed(self) -> bool:
        """Whether an offset was ever asked (the legs then carry one)."""
        return self.target is not None

    def check(self, pose: Any) -> np.ndarray:
        """``pose`` checked as an offset (:func:`as_offset`) this planner can take."""
        if self._disabled:
            raise ValueError(f"pose offsets need every leg working; legs "
                             f"{list(self._disabled)} are disabled")
        return as_offset(pose)

    def ask(self, offset: np.ndarray) -> None:
        """Aim at ``offset`` (checked (6,)) from now on."""
        if self.target is None:
            p = np.empty((self._robot.n_legs, N_POSED_PARAMS))
            p[:, :PARAM_POSE] = self._robot._params
            set_offset(p, self.offset, self.step)
            self._share(p)
        self.target = offset.copy()

    def plan(self) -> None:
        """Ask this tick's change: towards the target, within the posing speeds."""
        if self.target is not None:
            np.clip(self.target - self.offset, -self._limit, self._limit, out=self.step)

    def achieve(self) -> bool:
        """Take the change the body kernel allowed (``step``, scaled in place); True if any."""
        if self.target is None or not any(self.step.tolist()):
            return False
        self.offset += self.step
        self.step[:] = 0.0
        return True

    def neutral(self, params: ResolvedGaitParams, out: np.ndarray) -> None:
        """Neutral feet (body frame, ``(n_legs, 3)``) for the posed legs, into ``out``.

        Each leg's neutral point at the standing height moves along its
        radial line (through the hip) to the middle of the longest stretch of
        it where the posed leg can stand and lift ``lift_height`` with
        ``foothold_margin`` all round (within ``support_reach`` of where it
        was, every ``lookahead_step``); a leg with no such stretch keeps its
        point.
        """
        robot = self._robot
        span = np.arange(-params.support_reach, params.support_reach + 1e-9,
                         params.lookahead_step)
        for leg in range(robot.n_legs):
            base = robot.neutral_feet[leg]
            radial = base[:2] - robot.hip_positions[leg, :2]
            radial /= math.hypot(*radial)
            points = base + span[:, None] * np.array([radial[0], radial[1], 0.0])
            fit = liftable(self.read_params, leg, points, params.lift_height,
                           params.foothold_margin)
            out[leg] = base
            if fit.any():
                # the longest run of fit points: its middle
                edges = np.diff(np.concatenate([[0], fit.astype(np.int8), [0]]))
                starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
                k = int(np.argmax(ends - starts))
                out[leg] = points[(starts[k] + ends[k] - 1) // 2]

    def body(self, gait_pose: np.ndarray) -> np.ndarray:
        """Return the posed body (6,) over the gait pose (the gait pose if never posed)."""
        return compose(gait_pose, self.offset) if self.posed else gait_pose.copy()
