"""The packed parameter layout every kernel reads: ``Robot._params``.

One row per leg, the constants every kernel needs, so a kernel call passes
one array instead of a dozen. The layout lives here, beside the kernels.
Numba's on-disk cache watches only a kernel's own file, and a kernel holds
these indices as constants: after moving a column, clear every
``__pycache__/*.nb[ic]`` (a kernel in an unchanged file would still read the
old layout).
"""

import numpy as np

#: Columns of the packed parameters, one row per leg.
PARAM_HIP_X, PARAM_HIP_Y, PARAM_HIP_Z = 0, 1, 2
PARAM_COS, PARAM_SIN = 3, 4
PARAM_A, PARAM_B, PARAM_C = 5, 6, 7
PARAM_LIMITS = 8  # 8..13: theta lo, hi, phi lo, hi, alpha lo, hi
N_PARAMS = 14

#: A posed parameter array (the gait's body posing) has 12 columns more: the
#: rows of the rotation ``R`` (9) and the translation ``t`` (3) of the posed
#: body in the frame the kernels are given points in, so that
#: ``_boundary.solve_foot`` solves ``R.T @ (point - t)``.
PARAM_POSE = N_PARAMS
N_POSED_PARAMS = N_PARAMS + 12


def pack_params(hip_positions: np.ndarray, mount_angles: np.ndarray, coxa: float,
                femur: float, tibia: float, joint_limits: np.ndarray) -> np.ndarray:
    """Pack one robot's geometry into its ``(n_legs, N_PARAMS)`` parameter array."""
    n_legs = hip_positions.shape[0]
    p = np.empty((n_legs, N_PARAMS))
    p[:, PARAM_HIP_X : PARAM_HIP_Z + 1] = hip_positions
    p[:, PARAM_COS] = np.cos(mount_angles)
    p[:, PARAM_SIN] = np.sin(mount_angles)
    p[:, PARAM_A] = coxa
    p[:, PARAM_B] = femur
    p[:, PARAM_C] = tibia
    p[:, PARAM_LIMITS:] = joint_limits.reshape(n_legs, 6)
    return p


#: Columns of the workspace-boundary table (``Robot._boundary_params``), one row
#: per leg: the constants of the boundary curves that :mod:`._exit` meets a
#: ray with, derived once from the geometry rather than on every ray. Radii of
#: the reach circles ``|B - C|`` and ``B + C``, of the knee-limit circles at
#: alpha lo and hi; the knee ``(x, y)`` at phi lo and at phi hi; ``(sin, cos)``
#: of theta lo and of theta hi. A table of its own, so ``N_PARAMS`` (which
#: every kernel's on-disk cache holds as a constant) stays as it is.
BOUNDARY_REACH = 0  # 0, 1
BOUNDARY_KNEE_REACH = 2  # 2, 3
BOUNDARY_KNEES = 4  # 4..7
BOUNDARY_COXA = 8  # 8..11
#: The constants of :func:`._inside.leg_inside`, which decides the joint limits
#: without ``atan2``: ``(sin, cos)`` of alpha lo and of alpha hi; the limits of
#: ``c + e = 3 pi / 2 - phi`` (phi hi's, then phi lo's) with their ``(sin, cos)``;
#: 1.0 where the test applies to the leg (every limit finite, theta's and
#: alpha's within [-pi, pi]), else 0.0.
BOUNDARY_ALPHA = 12  # 12..15
BOUNDARY_SUM = 16  # 16..21: limit, sin, cos; twice
BOUNDARY_QUICK = 22
N_BOUNDARY = 23


def pack_boundary_params(femur: float, tibia: float, joint_limits: np.ndarray) -> np.ndarray:
    """Pack one robot's workspace-boundary table, ``(n_legs, N_BOUNDARY)``."""
    limits = joint_limits.reshape(-1, 6)
    b, c = femur, tibia
    q = np.empty((limits.shape[0], N_BOUNDARY))
    q[:, BOUNDARY_REACH] = abs(b - c)
    q[:, BOUNDARY_REACH + 1] = b + c
    q[:, BOUNDARY_KNEE_REACH : BOUNDARY_KNEE_REACH + 2] = np.sqrt(
        np.maximum(b * b + c * c - 2.0 * b * c * np.cos(limits[:, 4:6]), 0.0))
    for i in range(2):  # the knee of femur angle phi: B (sin psi, cos psi), psi = 3 pi / 2 - phi
        q[:, BOUNDARY_KNEES + 2 * i] = -b * np.cos(limits[:, 2 + i])
        q[:, BOUNDARY_KNEES + 2 * i + 1] = -b * np.sin(limits[:, 2 + i])
        q[:, BOUNDARY_COXA + 2 * i] = np.sin(limits[:, i])
        q[:, BOUNDARY_COXA + 2 * i + 1] = np.cos(limits[:, i])
        q[:, BOUNDARY_ALPHA + 2 * i] = np.sin(limits[:, 4 + i])
        q[:, BOUNDARY_ALPHA + 2 * i + 1] = np.cos(limits[:, 4 + i])
        c_plus_e = 1.5 * np.pi - limits[:, 3 - i]  # phi hi gives the lower limit
        q[:, BOUNDARY_SUM + 3 * i] = c_plus_e
        q[:, BOUNDARY_SUM + 3 * i + 1] = np.sin(c_plus_e)
        q[:, BOUNDARY_SUM + 3 * i + 2] = np.cos(c_plus_e)
    circle = np.abs(limits[:, [0, 1, 4, 5]]) <= np.pi
    q[:, BOUNDARY_QUICK] = np.all(np.isfinite(limits), axis=1) & np.all(circle, axis=1)
    return q
