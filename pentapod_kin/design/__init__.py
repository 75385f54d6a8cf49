"""Design analysis: leg Jacobian, static joint torques, design metrics and sweeps.

Shape rule: leading axes are the batch. Joint angles and feet (body frame) are
``(..., n_legs, 3)``, stance masks and vertical foot forces ``(..., n_legs)``,
Jacobians ``(..., n_legs, 3, 3)`` with ``jac[..., i, row, joint]`` the
derivative of foot coordinate ``row`` (x, y, z) by joint ``joint``
(theta, phi, alpha). Units are SI: metres, radians, newtons, newton-metres.

The statics are quasi-static on flat ground with the body level: the robot's
whole weight acts at the body centre (the origin of the body frame), the legs'
own masses and the body's accelerations are neglected. A design's metrics
(:func:`design_metrics`) and a grid of designs (:func:`sweep`) build on the
batch kinematics, :func:`pentapod_kin.workspace.boundary_distance` and the
planner of :mod:`pentapod_kin.gait`.

One concept per module: :mod:`~pentapod_kin.design.units` (gravity, kgf cm),
:mod:`~pentapod_kin.design.servos` (servo ratings),
:mod:`~pentapod_kin.design.statics` (Jacobian, foot forces, torques),
:mod:`~pentapod_kin.design.metrics` (workspace, stride, speed, one design's
record), :mod:`~pentapod_kin.design.sweeps` (grids of designs, Pareto front)
and :mod:`~pentapod_kin.design.results` (result fields and CSV files).
"""

from __future__ import annotations

# The metrics' defaults stay reachable as design.DEFAULT_HEADINGS etc. (outside __all__, as
# they always were): ``X as X`` marks them as re-exports.
from .metrics import AREA_STEP as AREA_STEP
from .metrics import DEFAULT_DT as DEFAULT_DT
from .metrics import DEFAULT_DURATION as DEFAULT_DURATION
from .metrics import DEFAULT_HEADINGS as DEFAULT_HEADINGS
from .metrics import DEFAULT_SPEEDS as DEFAULT_SPEEDS
from .metrics import RAMP_GAIN as RAMP_GAIN
from .metrics import RAMP_PATIENCE as RAMP_PATIENCE
from .metrics import SUSTAINED_FRACTION as SUSTAINED_FRACTION
from .metrics import (
    design_metrics,
    max_sustained_speed,
    stride_per_heading,
    sustained_speed,
    walk,
    workspace_area,
)
from .results import METRIC_FIELDS, SWEEP_FIELDS, load_csv, save_csv
from .servos import SERVOS, Servo
from .statics import joint_torques, leg_jacobian, stance_torques, support_forces
from .sweeps import pareto_front, sweep
from .units import GRAVITY, KGF_CM

__all__ = [
    "GRAVITY",
    "KGF_CM",
    "SERVOS",
    "SWEEP_FIELDS",
    "METRIC_FIELDS",
    "Servo",
    "leg_jacobian",
    "support_forces",
    "joint_torques",
    "stance_torques",
    "workspace_area",
    "stride_per_heading",
    "walk",
    "sustained_speed",
    "max_sustained_speed",
    "design_metrics",
    "sweep",
    "pareto_front",
    "save_csv",
    "load_csv",
]
