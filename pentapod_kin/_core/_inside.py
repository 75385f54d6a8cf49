"""Whether a foot is in its leg's workspace: the ``ok`` of the IK, mostly without its atan2.

:func:`._leg.solve_leg` takes three ``atan2`` (a division and a polynomial
each) and compares the angles with the joint limits. The workspace searches
(:mod:`._exit`) only need the ``ok``, and away from a limit each comparison
can be read off signs instead. For a vector ``(cos_part, sin_part)`` of angle
``t`` and a limit ``L``, ``s = sin_part cos L - cos_part sin L = |v| sin(t - L)``
(two products) has the sign of ``t - L`` wherever ``|t - L| < pi``:

- ``theta = atan2(x, y)`` and ``alpha = atan2(sin_both, cos_alpha)`` lie in
  ``[-pi, pi]``, so ``t >= L`` means ``t`` is on the arc from ``L`` to the
  cut at ``pi``. That arc is narrower than pi when ``L >= 0``: ``t >= L`` is
  ``s >= 0 and sin_part >= 0``; wider when ``L < 0``: it is the complement of
  a narrower one, ``s >= 0 or sin_part >= 0``.
- ``c + e`` (``phi = 3 pi / 2 - (c + e)``) is unwrapped to within ``pi / 2``
  of the quadrant guess of :func:`._leg.leg_geometry`. A limit more than
  ``pi / 2`` from the guess decides alone; a nearer one by the sign of ``s``.

Each sign is trusted only where it has room: where ``|sin|`` of the angle
from a limit (or from the cut, at ``pi``) is under :data:`QUICK_MARGIN`, the
full solve decides instead. The solve's angles are within about 1e-15 rad of
the true ones, so no decision taken here could come out otherwise in it: the
answer is the solve's, bit for bit, wherever it is taken. A foot a search
puts ``1e-8`` m inside the boundary (:data:`pentapod_kin.workspace.TOLERANCE`)
is about 1e-7 rad from the limit it nears, far above the margin.

The constants come from the robot's boundary table (``BOUNDARY_ALPHA``,
``BOUNDARY_SUM``, ``BOUNDARY_QUICK`` of :mod:`._params`); a leg whose limits
are not finite, or whose theta or alpha limits lie outside ``[-pi, pi]``, is
always solved.
"""

import math

from numba import njit

from ._config import JIT, LLVM_INLINE_JIT
from ._leg import leg_geometry, solve_leg_angles
from ._params import BOUNDARY_ALPHA, BOUNDARY_COXA, BOUNDARY_QUICK, BOUNDARY_SUM
from ._vmath import ATAN2_CONSTANTS, atan2_with

#: ``|sin|`` of an angle's distance from a limit (or from the cut) under which
#: the full solve decides: far above the angles' rounding, far below the
#: searches' tolerance.
QUICK_MARGIN = 2.0**-36

#: How far beyond ``pi / 2`` from the guess a limit of ``c + e`` must be to
#: decide alone: above the rounding of the unwrapped sum, under the margin.
_WINDOW_SLACK = 2.0**-37

_PI_2 = 0.5 * math.pi


@njit(inline="always", **JIT)
def _at_least(sin_part, cos_part, lim_sin, lim_cos, lim_nonneg, norm):
    """``atan2(sin_part, cos_part) >= L`` for ``L`` in ``[-pi, pi]``, and whether unsure.

    ``norm`` bounds the vector's length (``|sin_part| + |cos_part|``). Unsure
    near ``L``, near its opposite, and near the cut where a negative
    ``cos_part`` meets a vanishing ``sin_part`` (``not >`` also catches NaN).
    Bitwise ``&`` and ``|``: no branch on the geometry, which no predictor
    guesses.
    """
    s = sin_part * lim_cos - cos_part * lim_sin  # |v| sin(t - L)
    room = QUICK_MARGIN * norm
    unsure = (not abs(s) > room) | ((cos_part < 0.0) & (not abs(sin_part) > room))
    up = s >= 0.0
    upper_half = sin_part >= 0.0
    at_least = (up & upper_half) if lim_nonneg else (up | upper_half)
    return at_least, unsure


@njit(inline="always", **JIT)
def _sum_at_least(re, im, lim, lim_sin, lim_cos, guess, norm):
    """Return whether the unwrapped ``c + e = arg(re + i im)`` is ``>= lim``, and if unsure.

    ``c + e`` lies within ``pi / 2`` of ``guess`` (the quadrants of ``c`` and
    ``e``, :func:`._leg.leg_geometry`), so a limit farther than that from it
    decides alone.
    """
    offset = lim - guess
    below = offset <= -_PI_2 - _WINDOW_SLACK
    beyond = offset >= _PI_2 + _WINDOW_SLACK
    s = im * lim_cos - re * lim_sin  # |v| sin(c + e - lim), |c + e - lim| < pi + slack
    near = (not below) & (not beyond)
    return below | (near & (s >= 0.0)), near & (not abs(s) > QUICK_MARGIN * norm)


#: Where :func:`inside_constants` puts the coxa, alpha and ``c + e`` limits
#: and the flag that signs may decide, and how many numbers it gives a leg.
_LIM_COXA, _LIM_ALPHA, _LIM_SUM, _LIM_QUICK = 0, 4, 8, 14
N_INSIDE_CONSTANTS = 15


@njit(inline="always", **JIT)
def _limits_by_sign(x, y, sin_both, cos_alpha, re, im, guess, k, limits):
    """Whether the three angles are surely out of their limits, and whether unsure.

    Surely out as soon as one comparison surely fails: the solve's ``ok`` is
    their conjunction. ``limits`` is :func:`inside_constants`.
    """
    th_lo, th_hi, _, _, al_lo, al_hi = k[12:]
    c, a, u = _LIM_COXA, _LIM_ALPHA, _LIM_SUM
    norm = abs(x) + abs(y)
    th_lo_in, th_lo_unsure = _at_least(x, y, limits[c], limits[c + 1], th_lo >= 0.0, norm)
    th_hi_out, th_hi_unsure = _at_least(x, y, limits[c + 2], limits[c + 3], th_hi >= 0.0,
                                        norm)
    norm = sin_both + abs(cos_alpha)
    al_lo_in, al_lo_unsure = _at_least(sin_both, cos_alpha, limits[a], limits[a + 1],
                                       al_lo >= 0.0, norm)
    al_hi_out, al_hi_unsure = _at_least(sin_both, cos_alpha, limits[a + 2], limits[a + 3],
                                        al_hi >= 0.0, norm)
    norm = abs(re) + abs(im)
    sum_lo_in, sum_lo_unsure = _sum_at_least(re, im, limits[u], limits[u + 1], limits[u + 2],
                                             guess, norm)
    sum_hi_out, sum_hi_unsure = _sum_at_least(re, im, limits[u + 3], limits[u + 4],
                                              limits[u + 5], guess, norm)
    out = (((not th_lo_in) & (not th_lo_unsure)) | (th_hi_out & (not th_hi_unsure))
           | ((not al_lo_in) & (not al_lo_unsure)) | (al_hi_out & (not al_hi_unsure))
           | ((not sum_lo_in) & (not sum_lo_unsure)) | (sum_hi_out & (not sum_hi_unsure)))
    unsure = (th_lo_unsure | th_hi_unsure | al_lo_unsure | al_hi_unsure | sum_lo_unsure
              | sum_hi_unsure)
    return out, unsure


@njit(inline="always", **JIT)
def inside_constants(q, leg):
    """Return the leg's boundary-table entries that :func:`inside_by_sign` reads, a tuple.

    The sines and cosines of the theta and alpha limits, the ``c + e``
    limits with their sines and cosines, and whether signs may decide (1.0).
    """
    c, a, u = BOUNDARY_COXA, BOUNDARY_ALPHA, BOUNDARY_SUM
    return (q[leg, c], q[leg, c + 1], q[leg, c + 2], q[leg, c + 3],
            q[leg, a], q[leg, a + 1], q[leg, a + 2], q[leg, a + 3],
            q[leg, u], q[leg, u + 1], q[leg, u + 2], q[leg, u + 3], q[leg, u + 4],
            q[leg, u + 5], q[leg, BOUNDARY_QUICK])


@njit(**LLVM_INLINE_JIT)
def inside_by_sign(px, py, pz, k, limits):
    """Return ``decided, inside``: the ``ok`` of :func:`leg_inside` where signs decide it.

    ``k`` is :func:`._leg.ik_constants`, ``limits`` :func:`inside_constants`.
    Decided for a foot surely out of reach or of a limit, or surely inside;
    otherwise (a limit too near, or a leg whose limits signs cannot read)
    :func:`leg_inside` solves the angles. Arithmetic and selects alone, so a
    loop over feet of it vectorises (:mod:`._exit_lanes`).
    """
    x, y, sin_both, cos_alpha, re, im, guess, reach = leg_geometry(px, py, pz, k)
    out, unsure = _limits_by_sign(x, y, sin_both, cos_alpha, re, im, guess, k, limits)
    quick = limits[_LIM_QUICK] != 0.0
    return (not reach) | (quick & (out | (not unsure))), reach & (not out)


@njit(inline="always", **JIT)
def leg_inside(px, py, pz, k, q, leg):
    """Return the ``ok`` of :func:`._leg.solve_leg` ``(px, py, pz, k)``, bit for bit.

    ``k`` is :func:`._leg.ik_constants` of ``leg``, ``q`` the robot's
    boundary table. The ``atan2`` are taken only where a limit is too near
    to read off signs (see the module's notes).
    """
    decided, inside = inside_by_sign(px, py, pz, k, inside_constants(q, leg))
    # one branch, taken rarely
    return inside if decided else solve_inside(px, py, pz, k)


@njit(inline="always", **JIT)
def solve_inside(px, py, pz, k):
    """Return the ``ok`` of :func:`._leg.solve_leg`, its three ``atan2`` taken."""
    x, y, sin_both, cos_alpha, re, im, guess, reach = leg_geometry(px, py, pz, k)
    theta = atan2_with(x, y, ATAN2_CONSTANTS)
    return solve_leg_angles(theta, sin_both, cos_alpha, re, im, guess, reach, k,
                            ATAN2_CONSTANTS)[3]
