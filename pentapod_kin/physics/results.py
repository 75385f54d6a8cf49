"""What a physics run reports: per-tick arrays, and the figures and checks drawn from them.

Shape rule: ``T + 1`` rows (the start first), legs then joints on the next
axes, as a :class:`~pentapod_kin.gait.Trajectory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["LIMITS", "PhysicsRun", "stance_phases"]

#: The report's qualification limits (see :meth:`PhysicsRun.failures`).
LIMITS = {
    "max_roll_pitch_deg": 5.0,
    "slip_max_mm": 10.0,
    "slip_median_mm": 3.0,
    "stance_tracking_error_deg": 5.0,
    "stall_stance_s_per_10s": 0.2,
}

#: Below this planned displacement a heading is not defined, metres.
_NO_HEADING = 0.01


def stance_phases(contact: np.ndarray) -> list[tuple[int, int, int]]:
    """Return runs of True in a ``(rows, n_legs)`` mask: ``(leg, first, end)`` (end excluded)."""
    runs = []
    for leg in range(contact.shape[1]):
        c = np.concatenate([[False], contact[:, leg], [False]]).astype(np.int8)
        edges = np.flatnonzero(np.diff(c))
        runs += [(leg, int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return runs


def _unwrap_turn(yaw: np.ndarray) -> float:
    return float(np.unwrap(yaw)[-1] - np.unwrap(yaw)[0])


@dataclass(frozen=True, eq=False)
class PhysicsRun:
    """A walk in the simulator beside the plan it followed (arrays per control tick).

    Attributes
    ----------
    t : ndarray, shape (T + 1,)
        Time from the start of the commanded motion, seconds.
    planned_body, body : ndarray, shape (T + 1, 6)
        The planner's body pose and the simulated one, ``(x, y, z, roll,
        pitch, yaw)`` (``z`` of the foot points' plane, as the planner's).
    commanded, angles : ndarray, shape (T + 1, n_legs, 3)
        Joint angles sent to the servos, and measured at the end of the tick.
    planned_contact, contact : ndarray of bool, shape (T + 1, n_legs)
        Planned stance; feet touching the ground at the end of the tick.
    slip : ndarray, shape (T + 1, n_legs)
        Tangential travel of each foot's contact point during the tick, metres.
    peak_torque : ndarray, shape (T + 1, n_legs, 3)
        Largest servo torque (the clipped loop, before back-EMF) in the tick, N m.
    stall_time : ndarray, shape (T + 1, n_legs, 3)
        Time at the stall limit in the tick, seconds.
    fell : ndarray of bool, shape (T + 1,)
        Whether anything but a foot touched the ground in the tick.
    margin : ndarray, shape (T + 1,)
        The planner's static stability margin, metres.
    qpos : ndarray, shape (T + 1, nq)
        MuJoCo's ``qpos`` at the end of each tick (for rendering).
    stall_torque, rated_speed, dt : float
        The servo's stall torque (N m) and rated speed (rad/s); the tick (s).
    """

    t: np.ndarray
    planned_body: np.ndarray
    body: np.ndarray
    commanded: np.ndarray
    angles: np.ndarray
    planned_contact: np.ndarray
    contact: np.ndarray
    slip: np.ndarray
    peak_torque: np.ndarray
    stall_time: np.ndarray
    fell: np.ndarray
    margin: np.ndarray
    qpos: np.ndarray
    stall_torque: float
    rated_speed: float
    dt: float

    def stance_slip(self) -> np.ndarray:
        """Slip of each planned stance phase (metres), in :func:`stance_phases` order."""
        phases = stance_phases(self.planned_contact)
        return np.array([self.slip[a:b, leg].sum() for leg, a, b in phases])

    def progress(self, radius: float) -> float:
        """Return the body centre's horizontal path plus ``radius`` times its turn, metres.

        What the qualification's time rule compares between two runs of one
        maneuver in the same time (on the blocks and on flat ground): a walk
        held back covers less of it. With ``radius`` the body's
        (``robot.body_radius``) a turn counts as its rim's travel.
        """
        path = np.hypot(*np.diff(self.body[:, :2], axis=0).T).sum()
        return float(path + radius * np.abs(np.diff(np.unwrap(self.body[:, 5]))).sum())

    def tracking_error(self) -> np.ndarray:
        """``|commanded - measured|`` per tick and joint, radians."""
        return np.abs(self.commanded - self.angles)

    def overspeed(self) -> np.ndarray:
        """Per tick: whether any joint was commanded faster than the servo's rated speed."""
        speed = np.abs(np.diff(self.commanded, axis=0)) / self.dt
        return np.concatenate([[False], (speed > self.rated_speed * (1 + 1e-9)).any(axis=(1, 2))])

    def summary(self) -> dict[str, Any]:
        """Return the run's figures (SI as named; body-centre figures horizontal).

        Keys: ``planned_distance_m``, ``achieved_distance_m``,
        ``planned_turn_deg``, ``achieved_turn_deg``, ``heading_error_deg``
        (direction of the achieved displacement minus the planned one; None
        below 10 mm of planned displacement), ``lateral_drift_m`` (achieved
        displacement across the planned direction), ``max_roll_pitch_deg``,
        ``fell``, ``slip_max_mm`` and ``slip_median_mm`` (over planned stance
        phases), ``stance_tracking_error_deg`` (max over planned stance ticks
        and joints), ``stall_time_stance_s`` and ``stall_time_swing_s`` (the
        worst joint's total time at its stall limit while its leg is in
        planned stance, in swing), ``peak_torque_nm`` (and ``_stance_nm``,
        ``_swing_nm``: the legs in planned stance, in swing), ``min_margin_m`` (the
        planner's smallest stability margin), ``duration_s`` and
        ``overspeed_tick_share`` (fraction of ticks with any joint commanded
        above the rated speed).
        """
        planned = self.planned_body[-1, :2] - self.planned_body[0, :2]
        achieved = self.body[-1, :2] - self.body[0, :2]
        p_len = float(np.hypot(*planned))
        if p_len >= _NO_HEADING:
            u = planned / p_len
            error = math.atan2(u[0] * achieved[1] - u[1] * achieved[0], u @ achieved)
            heading: float | None = math.degrees(error)
            lateral = float(u[0] * achieved[1] - u[1] * achieved[0])
        else:
            heading, lateral = None, float(np.hypot(*achieved))
        slip = self.stance_slip()
        stance = self.planned_contact[:, :, None]
        track = np.where(stance, self.tracking_error(), 0.0)
        return {
            "planned_distance_m": p_len,
            "achieved_distance_m": float(np.hypot(*achieved)),
            "planned_turn_deg": math.degrees(_unwrap_turn(self.planned_body[:, 5])),
            "achieved_turn_deg": math.degrees(_unwrap_turn(self.body[:, 5])),
            "heading_error_deg": heading,
            "lateral_drift_m": lateral,
            "max_roll_pitch_deg": math.degrees(float(np.abs(self.body[:, 3:5]).max())),
            "fell": bool(self.fell.any()),
            "slip_max_mm": 1000 * float(slip.max()) if slip.size else 0.0,
            "slip_median_mm": 1000 * float(np.median(slip)) if slip.size else 0.0,
            "stance_tracking_error_deg": math.degrees(float(track.max())),
            "stall_time_stance_s": float(np.where(stance, self.stall_time, 0).sum(0).max()),
            "stall_time_swing_s": float(np.where(stance, 0, self.stall_time).sum(0).max()),
            "peak_torque_nm": float(self.peak_torque.max()),
            "peak_torque_stance_nm": float(np.where(stance, self.peak_torque, 0).max()),
            "peak_torque_swing_nm": float(np.where(stance, 0, self.peak_torque).max()),
            "min_margin_m": float(self.margin.min()),
            "duration_s": float(self.t[-1]),
            "overspeed_tick_share": float(self.overspeed()[1:].mean()),
        }

    def failures(self, limits: dict[str, float] | None = None) -> list[str]:
        """Return the qualification checks this run fails (empty if it passes).

        A run passes with no fall, roll and pitch within 5 deg, slip at most
        10 mm in any planned stance phase and 3 mm median, stance tracking
        within 5 deg (the report's FU3) and no joint at its stall limit for
        more than 0.2 s of stance per 10 s (:data:`LIMITS`).
        """
        lim = {**LIMITS, **(limits or {})}
        s = self.summary()
        out = ["fell"] if s["fell"] else []
        out += [f"{key} {s[key]:.3g} > {lim[key]:g}" for key in
                ("max_roll_pitch_deg", "slip_max_mm", "slip_median_mm",
                 "stance_tracking_error_deg") if s[key] > lim[key]]
        per_10s = s["stall_time_stance_s"] * 10.0 / s["duration_s"]
        if per_10s > lim["stall_stance_s_per_10s"]:
            out.append(f"stall {per_10s:.3g} s per 10 s of stance > "
                       f"{lim['stall_stance_s_per_10s']:g}")
        return out
