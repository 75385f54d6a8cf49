"""Scalar leg equations shared by the kernels (inlined into each caller).

``p`` is ``Robot._params``; the column indices come from :mod:`pentapod_kin._core._params`.
The inverse solve takes the tuple of :func:`ik_constants` instead, so a loop
over many feet of one leg keeps every constant in a register.
"""

import math

from numba import njit

from ._config import ACOS_CLAMP, JIT
from ._params import (
    PARAM_A,
    PARAM_B,
    PARAM_C,
    PARAM_COS,
    PARAM_HIP_X,
    PARAM_HIP_Y,
    PARAM_HIP_Z,
    PARAM_LIMITS,
    PARAM_SIN,
)
from ._vmath import ATAN2_CONSTANTS, SINCOS_MAX_ARG, atan2_with, sincos

_PI_4 = 0.25 * math.pi
_3PI_4 = 0.75 * math.pi
_3PI_2 = 1.5 * math.pi
_2PI = 2.0 * math.pi


#: How many numbers :func:`ik_constants` gives for a leg.
N_IK_CONSTANTS = 18


@njit(inline="always", **JIT)
def ik_constants(p, leg):
    """Per-leg constants of :func:`solve_leg`, derived once per leg.

    ``float()`` is free in compiled code; without the JIT (coverage runs) it
    keeps the arithmetic in Python floats, which do not warn on inf - inf.
    """
    b = float(p[leg, PARAM_B])
    c = float(p[leg, PARAM_C])
    lim = PARAM_LIMITS
    return (
        float(p[leg, PARAM_HIP_X]),
        float(p[leg, PARAM_HIP_Y]),
        float(p[leg, PARAM_HIP_Z]),
        float(p[leg, PARAM_COS]),
        float(p[leg, PARAM_SIN]),
        float(p[leg, PARAM_A]),
        b * b + c * c,
        b * b - c * c,
        (b - c) * (b - c),
        (b + c) * (b + c),
        # |cos| <= 1 + ACOS_CLAMP of eq. 3 and of eq. 10 (squared, times D**2)
        (1.0 + ACOS_CLAMP) * 2.0 * b * c,
        (1.0 + ACOS_CLAMP) * (1.0 + ACOS_CLAMP) * 4.0 * b * b,
        float(p[leg, lim]),
        float(p[leg, lim + 1]),
        float(p[leg, lim + 2]),
        float(p[leg, lim + 3]),
        float(p[leg, lim + 4]),
        float(p[leg, lim + 5]),
    )


@njit(inline="always", **JIT)
def solve_leg(px, py, pz, k):
    """Equations 1-12 (repaired) for one foot in the body frame, branch-free.

    ``k`` is :func:`ik_constants` of the leg. Returns ``theta, phi, alpha, ok``;
    ``ok`` is False when the foot is out of reach, non-finite or needs a joint
    outside its limits (the angles are then meaningless, the callers write NaN).

    The two ``acos`` of eqs. 4 and 10 are taken as ``atan2(sin, cos)`` with the
    sine from Heron's formula, ``(2BC sin(alpha))**2 = (2BD sin(c))**2 =
    (D**2 - (B-C)**2) ((B+C)**2 - D**2)``, which needs no ``D`` and no division
    and is well conditioned at the reach boundary. ``c + e`` of eq. 12 is the
    argument of a complex product, so one ``atan2`` gives both; it is unwrapped
    with the quadrants of ``c`` and ``e``. Per leg: 3 divisions (one per
    atan2) and 2 square roots, against 6 and 4 for the equations as written
    with a vectorised ``acos(u) = atan2(sqrt(1 - u*u), u)`` (the divisions by
    ``2BC`` and ``2BD``, ``D`` itself, one atan2 more). Sharing one division
    between the atan2s was measured slower: the loop is bound by its other
    arithmetic, not by the divider.
    """
    theta, sin_both, cos_alpha, re, im, guess, reach = solve_leg_reach(px, py, pz, k,
                                                                       ATAN2_CONSTANTS)
    return solve_leg_angles(theta, sin_both, cos_alpha, re, im, guess, reach, k,
                            ATAN2_CONSTANTS)


@njit(inline="always", **JIT)
def solve_leg_reach(px, py, pz, k, atan2_k):
    """First half of :func:`solve_leg`: eq. 1, the reach and the atan2 arguments.

    Returns ``theta``, the sine (times 2BC) and cosine of ``alpha``, the real
    and imaginary parts of the complex product whose argument is ``c + e``,
    the quadrant guess that unwraps it, and whether the foot is in reach. The
    batch kernels run the halves as two loops (a shorter loop body keeps more
    iterations in flight). ``atan2_k`` is :data:`._vmath.ATAN2_CONSTANTS`, or
    :func:`._vmath.opaque` of them in a loop.
    """
    x, y, sin_both, cos_alpha, re, im, guess, reach = leg_geometry(px, py, pz, k)
    theta = atan2_with(x, y, atan2_k)  # eq. 1
    return theta, sin_both, cos_alpha, re, im, guess, reach


@njit(inline="always", **JIT)
def leg_geometry(px, py, pz, k):
    """Everything of :func:`solve_leg` before its three ``atan2``.

    Returns the foot ``x, y`` in the leg frame (``theta = atan2(x, y)``), the
    sine (times 2BC) and cosine of ``alpha``, the real and imaginary parts of
    the complex product whose argument is ``c + e``, the quadrant guess that
    unwraps it, and whether the foot is in reach. Also the start of
    :func:`._inside.leg_inside`, which decides the joint limits without the
    ``atan2``: the same floats in both.
    """
    hx, hy, hz, cg, sg, a, bc_sum, bc_diff, bmc2, bpc2, lim_cos_alpha, lim_cos_c2 = k[:12]
    dx = float(px) - hx
    dy = float(py) - hy
    # body frame -> leg frame (eq. 13 with -gamma)
    x = cg * dx + sg * dy
    y = cg * dy - sg * dx
    ex = math.sqrt(x * x + y * y) - a  # eqs. 2, 5-7, signed
    ey = hz - float(pz)
    d2 = ex * ex + ey * ey
    cos_alpha = bc_sum - d2  # times 2BC, eq. 3
    cos_c = bc_diff + d2  # times 2BD, eq. 10 by cosines
    heron = (d2 - bmc2) * (bpc2 - d2)
    sin_both = math.sqrt(heron if heron > 0.0 else 0.0)  # clamped on the boundary
    reach = abs(cos_alpha) <= lim_cos_alpha and cos_c * cos_c <= lim_cos_c2 * d2 and d2 > 0.0
    # c + e = arg((cos_c + i sin_c) (E_y + i E_x)), eqs. 10-11
    re = cos_c * ey - sin_both * ex
    im = cos_c * ex + sin_both * ey
    # c is in [0, pi] and e in (-pi, pi]: their quadrants put the sum within
    # pi/2 of this guess, which picks the 2 pi branch of the atan2
    guess = (_PI_4 if cos_c >= 0.0 else _3PI_4) + math.copysign(
        _PI_4 if ey >= 0.0 else _3PI_4, ex
    )
    return x, y, sin_both, cos_alpha, re, im, guess, reach


@njit(inline="always", **JIT)
def solve_leg_angles(theta, sin_both, cos_alpha, re, im, guess, reach, k, atan2_k):
    """Second half of :func:`solve_leg`: eqs. 4, 10-12 and the joint limits.

    ``atan2_k`` is as for :func:`solve_leg_reach`.
    """
    alpha = atan2_with(sin_both, cos_alpha, atan2_k)  # eq. 4
    c_plus_e = atan2_with(im, re, atan2_k)
    c_plus_e += _2PI if guess - c_plus_e > math.pi else 0.0
    c_plus_e -= _2PI if guess - c_plus_e < -math.pi else 0.0
    phi = _3PI_2 - c_plus_e  # eq. 12
    th_lo, th_hi, ph_lo, ph_hi, al_lo, al_hi = k[12:]
    ok = (
        reach
        and th_lo <= theta <= th_hi
        and ph_lo <= phi <= ph_hi
        and al_lo <= alpha <= al_hi
    )
    return theta, phi, alpha, ok


@njit(inline="always", **JIT)
def leg_plane(sin_phi, cos_phi, sin_tibia, cos_tibia, p, leg):
    """Radial distances and heights (from the hip) of femur joint, knee and foot.

    From the sines and cosines of ``phi`` and of the tibia angle ``alpha - phi``.
    """
    a = float(p[leg, PARAM_A])
    b = float(p[leg, PARAM_B])
    c = float(p[leg, PARAM_C])
    # femur elevation is pi - phi, tibia elevation alpha - phi
    knee_r = a - b * cos_phi
    knee_z = b * sin_phi
    foot_r = knee_r + c * cos_tibia
    foot_z = knee_z + c * sin_tibia
    return a, knee_r, knee_z, foot_r, foot_z


@njit(inline="always", **JIT)
def leg_to_body(sin_theta, cos_theta, radial, height, p, leg):
    """Body-frame point ``radial`` along the coxa, ``height`` above the hip.

    The coxa direction is given by the sine and cosine of ``theta``.
    ``0 * sin_theta`` carries a NaN theta into the height too, so a leg with
    any NaN angle is NaN in every coordinate (no ``nnan`` flag lets LLVM drop it).
    """
    lx = radial * sin_theta
    ly = radial * cos_theta
    cg = float(p[leg, PARAM_COS])
    sg = float(p[leg, PARAM_SIN])
    return (
        float(p[leg, PARAM_HIP_X]) + cg * lx - sg * ly,
        float(p[leg, PARAM_HIP_Y]) + sg * lx + cg * ly,
        float(p[leg, PARAM_HIP_Z]) + height + 0.0 * sin_theta,
    )


@njit(inline="always", **JIT)
def beyond_sincos(theta, phi, alpha):
    """Whether an angle of :func:`foot` is beyond the range of the vector ``sincos``."""
    return (abs(theta) > SINCOS_MAX_ARG) | (abs(phi) > SINCOS_MAX_ARG) | (
        abs(alpha - phi) > SINCOS_MAX_ARG
    )


@njit(inline="always", **JIT)
def foot(theta, phi, alpha, p, leg):
    """Foot in the body frame with the vector ``sincos`` (wrong if :func:`beyond_sincos`)."""
    tibia = alpha - phi
    sin_theta, cos_theta = sincos(theta)
    sin_phi, cos_phi = sincos(phi)
    sin_tibia, cos_tibia = sincos(tibia)
    _, _, _, foot_r, foot_z = leg_plane(sin_phi, cos_phi, sin_tibia, cos_tibia, p, leg)
    return leg_to_body(sin_theta, cos_theta, foot_r, foot_z, p, leg)


@njit(inline="always", **JIT)
def foot_libm(theta, phi, alpha, p, leg):
    """Foot in the body frame with libm's sin/cos (any argument size)."""
    _, _, _, foot_r, foot_z = leg_plane(
        math.sin(phi), math.cos(phi), math.sin(alpha - phi), math.cos(alpha - phi), p, leg
    )
    return leg_to_body(math.sin(theta), math.cos(theta), foot_r, foot_z, p, leg)


@njit(inline="always", **JIT)
def write_leg_points(points, theta, phi, alpha, p, leg):
    """Write hip, femur joint, knee and foot of ``leg`` into ``points`` ``(4, 3)`` (libm)."""
    coxa_r, knee_r, knee_z, foot_r, foot_z = leg_plane(
        math.sin(phi), math.cos(phi), math.sin(alpha - phi), math.cos(alpha - phi), p, leg
    )
    # the hip is known even when the angles are NaN
    x, y, z = leg_to_body(0.0, 1.0, 0.0, 0.0, p, leg)
    points[0, 0] = x
    points[0, 1] = y
    points[0, 2] = z
    radial = (coxa_r, knee_r, foot_r)
    height = (0.0, knee_z, foot_z)
    sin_theta, cos_theta = math.sin(theta), math.cos(theta)
    for j in range(1, 4):
        x, y, z = leg_to_body(sin_theta, cos_theta, radial[j - 1], height[j - 1], p, leg)
        points[j, 0] = x
        points[j, 1] = y
        points[j, 2] = z
