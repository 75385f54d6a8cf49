"""Analytic leg Jacobian: d(foot in body frame) / d(theta, phi, alpha).

``p`` is ``Robot._params``; the column indices come from :mod:`pentapod_kin._core._params`.
The foot of leg ``i`` is (the forward kinematics of docs/design.md)::

    r = A - B cos(phi) + C cos(alpha - phi)       radial distance from the hip
    z = hip_z + B sin(phi) + C sin(alpha - phi)   height
    (lx, ly) = (r sin(theta), r cos(theta))       leg frame
    (x, y) = hip_xy + R(gamma) (lx, ly)           body frame

so each column of the Jacobian is a closed form of the same sines and cosines.
"""

import math

from numba import njit

from ._config import JIT
from ._params import PARAM_A, PARAM_B, PARAM_C, PARAM_COS, PARAM_SIN


@njit(**JIT)
def jacobian_kernel(angles, p, jac):
    """Jacobians ``(M, n, 3, 3)`` for angles ``(M, n, 3)``; ``jac[k, i, row, joint]``."""
    for k in range(angles.shape[0]):
        for leg in range(angles.shape[1]):
            theta = angles[k, leg, 0]
            phi = angles[k, leg, 1]
            alpha = angles[k, leg, 2]
            b = p[leg, PARAM_B]
            c = p[leg, PARAM_C]
            cg = p[leg, PARAM_COS]
            sg = p[leg, PARAM_SIN]
            st = math.sin(theta)
            ct = math.cos(theta)
            sp = math.sin(phi)
            cp = math.cos(phi)
            s_tib = math.sin(alpha - phi)
            c_tib = math.cos(alpha - phi)
            radial = p[leg, PARAM_A] - b * cp + c * c_tib
            # d(radial, z) / d(phi, alpha) in the leg's vertical plane
            dr_dphi = b * sp + c * s_tib
            dr_dalpha = -c * s_tib
            dz_dphi = b * cp - c * c_tib
            dz_dalpha = c * c_tib
            # theta turns the foot about the hip's vertical axis: (dlx, dly) = r (cos, -sin)
            dlx = radial * ct
            dly = -radial * st
            jac[k, leg, 0, 0] = cg * dlx - sg * dly
            jac[k, leg, 1, 0] = sg * dlx + cg * dly
            jac[k, leg, 2, 0] = 0.0
            # phi and alpha move the foot along the coxa direction (sin, cos)(theta)
            ux = cg * st - sg * ct
            uy = sg * st + cg * ct
            jac[k, leg, 0, 1] = ux * dr_dphi
            jac[k, leg, 1, 1] = uy * dr_dphi
            jac[k, leg, 2, 1] = dz_dphi
            jac[k, leg, 0, 2] = ux * dr_dalpha
            jac[k, leg, 1, 2] = uy * dr_dalpha
            jac[k, leg, 2, 2] = dz_dalpha
