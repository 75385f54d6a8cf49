"""Private Numba kernels. Nothing outside the package imports them.

Every kernel takes the robot's packed constants ``params`` (``Robot._params``,
shape ``(n_legs, N_PARAMS)``), a 3-D batch ``(M, n_legs, 3)`` and preallocated
outputs; the public wrappers in :mod:`pentapod_kin.kinematics` check and shape
the input.
"""

from ._notice import notify_if_cold

notify_if_cold()  # before the kernel modules compile on import
