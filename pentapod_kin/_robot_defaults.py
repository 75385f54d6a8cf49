"""The default robot's derived values: joint limits, standing height, neutral stance.

:class:`~pentapod_kin.robot.Robot` takes these when a field is not given. The
coxa limits share each gap between neighbouring legs so that coxas cannot
meet; the standing height and neutral feet are searched for the stance with
the most room to step (see :func:`default_stance`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._scalars import leg_indices

__all__ = ["DEFAULT_SERVO", "SPEED_ROOM", "default_joint_limits", "default_stance",
           "neutral_reach_at"]

#: The default robot's servo: the catalogue's DS3218, the class the design analysis shows
#: can carry it (its peak joint torque of 1.12 N m is 60% of the DS3218's stall torque and
#: above the MG996R's).
DEFAULT_SERVO = "DS3218"

#: The default ``servo_speed`` as a share of the servo's rated no-load speed. A servo's
#: speed falls with its load along the back-EMF line ``speed (1 - torque / stall)``. The
#: joints that move fastest are a swinging leg's, whose load is its own weight and inertia:
#: on the default robot with DS3218s the femur of a leg held straight out carries 0.074 N m,
#: 4% of stall, so planning at 90% of the rated speed leaves 10% of stall (2.5 times that
#: weight) for the swing's acceleration. Stance joints carry more (up to 60% of stall) but
#: move at the body's pace; the physics qualification's tracking and stall-time checks are
#: what show they keep up (docs/physics.md).
SPEED_ROOM = 0.9

#: Femur (phi) and knee (alpha) limits of the default robot, radians. phi = pi
#: is the femur in line with the coxa; phi = pi/2 is the femur straight up.
#: alpha is the interior knee angle; below 25 degrees the tibia hits the femur.
_DEFAULT_PHI_LIMITS = (math.radians(90.0), math.radians(240.0))
_DEFAULT_ALPHA_LIMITS = (math.radians(25.0), math.radians(170.0))

#: Each default coxa sweeps this fraction of the angle to its nearer neighbour
#: to each side (0.5 would let two neighbouring coxas meet on the bisector).
_COXA_SPAN_FRACTION = 0.45

#: Heights the neutral stance must keep reachable around the standing height:
#: a 30 mm swing lift above the ground and a 20 mm step down into a hole.
_LIFT_CLEARANCE = 0.03
_STEP_DOWN = 0.02



def default_joint_limits(mount_angles: np.ndarray, disabled_legs: Any = ()) -> np.ndarray:
    """Joint limits of the default robot for the given mount angles.

    Parameters
    ----------
    mount_angles : array-like, shape (n_legs,)
        Mount angle of each leg, radians.
    disabled_legs : sequence of int, default ()
        Legs out of use (held tucked up against the body, see
        :class:`~pentapod_kin.gait.Planner`): a working leg beside one may
        turn further towards it.

    Returns
    -------
    limits : ndarray, shape (n_legs, 3, 2)
        ``[low, high]`` for ``(theta, phi, alpha)`` of each leg. Each coxa is
        centred on ``theta = pi/2`` (straight out) and sweeps 45% of the angle to
        its nearer neighbour on each side, so neighbouring coxas cannot meet; on
        the side of a disabled neighbour, 45% of the angle to the next working
        leg (the two legs that share that gap). Each side is capped at 90
        degrees (one servo's travel). ``theta`` above ``pi/2`` turns the leg
        clockwise seen from above.

    Raises
    ------
    ValueError
        If ``disabled_legs`` are not distinct leg indices.
    """
    gamma = np.mod(np.asarray(mount_angles, dtype=float), 2 * math.pi)
    n = gamma.size
    order = np.argsort(gamma)
    sorted_gamma = gamma[order]
    gap_next = np.diff(np.append(sorted_gamma, sorted_gamma[0] + 2 * math.pi))
    gap_prev = np.roll(gap_next, 1)
    # counter-clockwise side (theta below pi/2) and clockwise side, per leg
    ccw = np.empty(n)
    cw = np.empty(n)
    ccw[order] = cw[order] = np.minimum(gap_next, gap_prev)
    disabled = np.zeros(n, dtype=np.bool_)
    disabled[list(leg_indices(disabled_legs, n))] = True
    for rank, leg in enumerate(order):
        if disabled[leg]:
            continue
        for side, step, gaps in ((ccw, 1, gap_next), (cw, -1, gap_prev)):
            neighbour = order[(rank + step) % n]
            if not disabled[neighbour]:
                continue
            span, k = 0.0, rank
            while True:
                span += gaps[k % n]
                k += step
                if not disabled[order[k % n]] or order[k % n] == leg:
                    break
            side[leg] = span
    limits = np.empty((n, 3, 2))
    limits[:, 0, 0] = math.pi / 2 - np.minimum(_COXA_SPAN_FRACTION * ccw, math.pi / 2)
    limits[:, 0, 1] = math.pi / 2 + np.minimum(_COXA_SPAN_FRACTION * cw, math.pi / 2)
    limits[:, 1] = _DEFAULT_PHI_LIMITS
    limits[:, 2] = _DEFAULT_ALPHA_LIMITS
    return limits


def _planar_reachable(reach: Any, drop: Any, coxa: float, femur: float, tibia: float,
                      phi_limits: NDArray[np.float64],
                      alpha_limits: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Mask of feet inside the phi/alpha limits, in the leg's vertical plane.

    ``reach`` is the foot's horizontal distance from the hip, ``drop`` its depth
    below it (eqs. 2-12 with the law of cosines).
    """
    ex = reach - coxa
    d2 = ex * ex + drop * drop
    d = np.sqrt(d2)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_alpha = (femur * femur + tibia * tibia - d2) / (2 * femur * tibia)
        cos_c = (femur * femur + d2 - tibia * tibia) / (2 * femur * d)
        alpha = np.arccos(cos_alpha)
        phi = 1.5 * math.pi - np.arccos(cos_c) - np.arctan2(ex, drop)
    return (
        (alpha >= alpha_limits[..., :1])
        & (alpha <= alpha_limits[..., 1:])
        & (phi >= phi_limits[..., :1])
        & (phi <= phi_limits[..., 1:])
    )


def default_stance(coxa: float, femur: float, tibia: float,
                   joint_limits: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    """Standing height and neutral reach that give each foot the largest room.

    For each candidate height (5 mm grid) the radial interval of reach that is
    reachable at the ground, with the foot lifted by ``_LIFT_CLEARANCE`` and
    lowered by ``_STEP_DOWN``, is intersected; the neutral reach (1 mm grid) is
    the centre of the largest circle that fits in that interval and inside the
    coxa's wedge. The height maximising the worst leg's circle wins.
    """
    total = coxa + femur + tibia
    reach = np.arange(0.0, total + 1e-3, 1e-3)
    heights = np.arange(0.005, femur + tibia, 0.005)
    if heights.size == 0:
        raise ValueError(f"femur + tibia must reach below 5 mm to stand, got {femur + tibia:g} m")
    half_wedge = np.minimum((joint_limits[:, 0, 1] - joint_limits[:, 0, 0]) / 2, math.pi / 2)
    phi_lim, alpha_lim = joint_limits[:, 1], joint_limits[:, 2]
    best = (-1.0, float(heights[0]), np.full(joint_limits.shape[0], coxa + femur))
    for h in heights:
        ok = np.ones((joint_limits.shape[0], reach.size), dtype=bool)
        for drop in (h, h - _LIFT_CLEARANCE, h + _STEP_DOWN):
            ok &= _planar_reachable(reach, drop, coxa, femur, tibia, phi_lim, alpha_lim)
        radii = np.zeros(joint_limits.shape[0])
        centres = np.zeros(joint_limits.shape[0])
        for leg in range(ok.shape[0]):
            idx = np.flatnonzero(ok[leg])
            if idx.size == 0:
                break
            for run in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1):
                r_lo, r_hi = reach[run[0]], reach[run[-1]]
                r0 = reach[run]
                room = np.minimum(np.minimum(r0 - r_lo, r_hi - r0), r0 * np.sin(half_wedge[leg]))
                j = int(np.argmax(room))
                if room[j] > radii[leg]:
                    radii[leg], centres[leg] = room[j], r0[j]
        else:
            if radii.min() > best[0] + 1e-12:
                best = (float(radii.min()), float(h), centres.copy())
    if best[0] <= 0:
        raise ValueError(
            "no standing height keeps the feet reachable with these segment lengths "
            "and joint limits; give stand_height and neutral_feet explicitly"
        )
    return round(best[1], 6), np.round(best[2], 6)


def neutral_reach_at(height: float, coxa: float, femur: float, tibia: float,
                     limits: NDArray[np.float64]) -> NDArray[np.float64]:
    """Neutral reach of each leg at ``height``: the middle of its reachable interval."""
    reach = np.arange(0.0, coxa + femur + tibia + 1e-3, 1e-3)
    ok = _planar_reachable(reach, height, coxa, femur, tibia, limits[:, 1], limits[:, 2])
    if not ok.any(axis=1).all():
        raise ValueError(
            f"stand_height={height} leaves some foot unreachable on the ground; "
            "give neutral_feet explicitly or choose another height"
        )
    # middle of the reachable interval of each leg
    return np.array([reach[np.flatnonzero(row)].mean() for row in ok])
