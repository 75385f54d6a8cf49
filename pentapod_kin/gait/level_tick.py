"""The body motion and the swings of one tick in one compiled call, for the common case.

Each tick :meth:`~pentapod_kin.gait.Planner.advance` runs
:func:`~.body_motion.body_kernel` (how far the body may move), then a few
steps in Python that only matter when the body is posed, the feet are
sensed or the ground is uneven, then :func:`~.swing.swing_tick` (the swings
and the margin). On level ground, unposed, without contacts or tilt and with
the centre of mass at the body origin, those steps do nothing, so
:func:`level_tick` runs the two kernels back to back in one call: one call's
arguments converted instead of two, and none of the Python between. The
results are those of the two calls, bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .._core._config import LEAF_JIT
from .body_motion import body_kernel
from .swing import swing_tick

__all__: list[str] = []

_F = NDArray[np.float64]
_B = NDArray[np.bool_]


@njit(**LEAF_JIT)
def level_tick(p: _F, pose: _F, twist: _F, settle: _F, offset: _F, step: _F, dt: float,
               feet: _F, contact: _B, prev: _F, max_step: float, min_margin: float,
               lift_margin: float, lift: float, target_body: _F, swing_body: _F, due: _B,
               phase: _F, rise: float, target_world: _F, active: _B, com_body: _F,
               brake: float, bisections: int, new_pose: _F, angles: _F, velocity: _F,
               floats: _F, bools: _B, hull: _F, read_p: _F, start_z: _F, swing_lift: _F,
               du_max: float) -> tuple[float, float]:
    """:func:`~.body_motion.body_kernel` then :func:`~.swing.swing_tick`; their results.

    The arguments are the body kernel's (``p`` the writeable parameters it
    takes, its scratch last: the margins' ``hull``, which the swing kernel
    takes too), then the swing kernel's that it does not take: ``read_p`` (the
    same parameters read-only), ``start_z``, ``swing_lift`` and ``du_max``.
    Like both kernels it
    allocates nothing, so it is compiled without reference counting, which
    makes converting its thirty-odd arguments cheaper.
    The swings move with the body at ``new_pose`` from ``prev`` into
    ``angles``, on level ground, no foot lowered by a sensed contact, the
    centre of mass at ``new_pose``'s origin. Returns the body's scale and the
    margin after the swings.
    """
    scale = body_kernel(p, pose, twist, settle, offset, step, dt, feet, contact, prev,
                        max_step, min_margin, lift_margin, lift, target_body, swing_body, due,
                        phase, rise, target_world, active, com_body, brake, bisections,
                        new_pose, angles, velocity, floats, bools, hull)
    margin = swing_tick(read_p, new_pose, feet, swing_body, contact, phase, target_body,
                        target_world, start_z, swing_lift, du_max, prev, max_step, np.inf,
                        np.inf, active, rise, bisections, True, new_pose[0], new_pose[1], angles,
                        hull)
    return scale, margin
