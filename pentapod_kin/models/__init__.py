"""Robot models for other tools: URDF and MJCF export of a :class:`~pentapod_kin.Robot`.

``to_urdf(robot)`` writes a URDF for ROS (robot_state_publisher, RViz),
Pinocchio, PyBullet and URDF viewers; ``to_mjcf(robot)`` an MJCF for MuJoCo.
Both are plain text from the standard library's XML; nothing here imports
those tools. Any robot the library describes can be exported (any leg count,
``hip_positions``, ``mount_angles``).

Names: the body link ``base_link`` (the library's body frame: origin at the
body centre in the hip plane, x forward, y left, z up, as REP-103), per leg
``i = 0 .. n_legs - 1`` the links ``leg{i}_coxa``, ``leg{i}_femur``,
``leg{i}_tibia`` on revolute joints ``leg{i}_coxa_joint``,
``leg{i}_femur_joint``, ``leg{i}_tibia_joint``, and the link ``leg{i}_foot``
at the foot point on the fixed joint ``leg{i}_foot_joint``.

The exported joints are zero with every leg stretched straight out; map the
library's ``(theta, phi, alpha)`` angles to joint vectors with
:func:`to_joint_positions` and back with :func:`from_joint_positions`
(:mod:`~pentapod_kin.models.joints`). The inertials come from the documented
mass model of :mod:`~pentapod_kin.models.mass`.

>>> import pentapod_kin as pk
>>> from pentapod_kin import models
>>> urdf = models.to_urdf(pk.Robot(), servo="MG996R")
>>> urdf.count("<joint "), models.joint_names(pk.Robot())[:2]
(20, ['leg0_coxa_joint', 'leg0_femur_joint'])
"""

from __future__ import annotations

from .joints import (
    JOINT_AXES,
    LINK_NAMES,
    REFERENCE_ANGLES,
    from_joint_positions,
    joint_limits,
    joint_names,
    to_joint_positions,
)
from .mass import Geometry, Inertial, geometry, mass_model
from .mjcf import to_mjcf
from .urdf import to_urdf

__all__ = [
    "JOINT_AXES",
    "LINK_NAMES",
    "REFERENCE_ANGLES",
    "Geometry",
    "Inertial",
    "from_joint_positions",
    "geometry",
    "joint_limits",
    "joint_names",
    "mass_model",
    "to_joint_positions",
    "to_mjcf",
    "to_urdf",
]
