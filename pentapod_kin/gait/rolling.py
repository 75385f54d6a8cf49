"""Ball feet roll: a stance foot's centre moves with the rotation of its shank.

The planner's foot point is the centre of the foot. A point foot can turn on
its spot, but a ball of radius ``R`` fixed to the shank cannot: as the body
moves over a stance foot its shank (tibia) turns, by 20-40 deg over a stance
on the default robot, and a ball turned by a small rotation ``w`` while its
centre is held still rubs its point on the ground through ``R (w x n)``
(``n`` the ground's normal): 5-9 mm a stance for the simulated 13.5 mm foot.
That is slip, and the friction that resists it loads the servos, whose
forces then push other stance feet off their places (the slip of
:doc:`/physics` halved once the feet rolled). A ball that rolls has its
point on the ground still: its centre moves by ``R (w x n)`` each tick.

With :attr:`GaitParams.foot_radius <pentapod_kin.gait.GaitParams>` above zero
the planner rolls each foot that stood through the tick by the rotation its
shank turned in the world over the tick (:func:`roll_feet`), so the feet it
commands are where rolling balls would be. The shank's rotation comes from
the planned body poses and joint angles at the start and end of the tick:
``w`` is read off ``F1 F0^T``, ``F`` the shank's frame (its axis, the normal
of the leg's plane and their cross product) in the world.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._config import JIT
from .._core._frames import rotation_rows
from .._core._params import PARAM_COS, PARAM_SIN

__all__ = ["roll_feet", "shank_frame"]

_F = NDArray[np.float64]
_B = NDArray[np.bool_]


@njit(inline="always", **JIT)
def shank_frame(r: tuple[float, ...], theta: float, phi: float, alpha: float, p: _F,
                leg: int) -> tuple[float, ...]:
    """World frame of a leg's shank: the rows ``(axis, leg-plane normal, axis x normal)``, flat.

    ``r`` are the rotation rows of the body (:func:`rotation_rows`). In the
    body frame the leg's plane holds the vertical and the coxa's direction
    ``u`` (eq. 13: ``R(gamma) (sin theta, cos theta, 0)``); the shank, from
    knee to foot, points along ``cos(t) u + sin(t) z`` with ``t = alpha -
    phi`` its elevation (:func:`pentapod_kin._core._leg.leg_plane`); the
    plane's normal is ``z x u``. Each body vector ``v`` is returned as ``R v``.
    """
    cg, sg = p[leg, PARAM_COS], p[leg, PARAM_SIN]
    st, ct = math.sin(theta), math.cos(theta)
    ux, uy = cg * st - sg * ct, sg * st + cg * ct
    ce, se = math.cos(alpha - phi), math.sin(alpha - phi)
    ax = _rotate(r, ce * ux, ce * uy, se)
    nx = _rotate(r, -uy, ux, 0.0)
    cx = _rotate(r, -se * ux, -se * uy, ce)
    return (ax[0], ax[1], ax[2], nx[0], nx[1], nx[2], cx[0], cx[1], cx[2])


@njit(inline="always", **JIT)
def _rotate(r: tuple[float, ...], x: float, y: float, z: float) -> tuple[float, float, float]:
    return (r[0] * x + r[1] * y + r[2] * z, r[3] * x + r[4] * y + r[5] * z,
            r[6] * x + r[7] * y + r[8] * z)


@njit(**JIT)
def roll_feet(p: _F, pose0: _F, angles0: _F, pose1: _F, angles1: _F, rolling: _B,
              radius: float, normal: _F, feet: _F) -> None:  # pragma: no cover
    """Move each ``rolling`` foot (world, ``feet`` ``(n, 3)``) by ``radius (w x normal)``.

    ``w`` is the rotation of the leg's shank from body pose ``pose0`` and
    joint angles ``angles0`` to ``pose1``, ``angles1`` (world frame): the
    axial part of ``M = F1 F0^T`` for the shank frames ``F``
    (:func:`shank_frame`, whose rows are the frame's vectors, so
    ``M[i, j] = sum_k f1[k][i] f0[k][j]``), ``sin|w|`` along the axis, exact
    to first order.
    """
    r0 = rotation_rows(pose0[3], pose0[4], pose0[5])
    r1 = rotation_rows(pose1[3], pose1[4], pose1[5])
    nx, ny, nz = normal[0], normal[1], normal[2]
    for leg in range(feet.shape[0]):
        if not rolling[leg]:
            continue
        f0 = shank_frame(r0, angles0[leg, 0], angles0[leg, 1], angles0[leg, 2], p, leg)
        f1 = shank_frame(r1, angles1[leg, 0], angles1[leg, 1], angles1[leg, 2], p, leg)
        wx = 0.5 * (_entry(f1, f0, 2, 1) - _entry(f1, f0, 1, 2))
        wy = 0.5 * (_entry(f1, f0, 0, 2) - _entry(f1, f0, 2, 0))
        wz = 0.5 * (_entry(f1, f0, 1, 0) - _entry(f1, f0, 0, 1))
        feet[leg, 0] += radius * (wy * nz - wz * ny)
        feet[leg, 1] += radius * (wz * nx - wx * nz)
        feet[leg, 2] += radius * (wx * ny - wy * nx)


@njit(inline="always", **JIT)
def _entry(f1: tuple[float, ...], f0: tuple[float, ...], i: int, j: int) -> float:
    """``M[i, j]`` of ``M = F1 F0^T`` from the flat row frames."""
    return f1[i] * f0[j] + f1[3 + i] * f0[3 + j] + f1[6 + i] * f0[6 + j]
