"""The packed parameter layout every kernel reads: ``Robot._params``.

One row per leg, the constants every kernel needs, so a kernel call passes
one array instead of a dozen. The layout lives here, beside the kernels,
because Numba's on-disk cache watches only a kernel's own file and the files
it imports from ``_core``: a column moved here is seen by every kernel.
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
