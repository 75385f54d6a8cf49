"""URDF export of a :class:`~pentapod_kin.Robot` (URDF 1.0, standard-library XML)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

from .._arrays import check_robot
from ..robot import Robot
from ._xml import COLOURS, element, num, resolve_servo, to_text, vec
from .joints import JOINT_AXES, LINK_NAMES, joint_limits
from .mass import Inertial, geometry, mass_model

__all__ = ["to_urdf"]

# a URDF cylinder's axis is its frame's z; the rods lie along x
_ALONG_X = f"0 {num(math.pi / 2)} 0"


def _inertial(link: ET.Element, inertial: Inertial) -> None:
    block = element(link, "inertial")
    element(block, "origin", xyz=vec(inertial.com), rpy="0 0 0")
    element(block, "mass", value=num(inertial.mass))
    i = inertial.inertia
    element(block, "inertia", ixx=num(i[0, 0]), ixy=num(i[0, 1]), ixz=num(i[0, 2]),
            iyy=num(i[1, 1]), iyz=num(i[1, 2]), izz=num(i[2, 2]))


def _shape(link: ET.Element, xyz: str, rpy: str, material: str, tag: str,
           **size: str) -> None:
    """Add the same shape as the link's visual (with ``material``) and collision."""
    for kind in ("visual", "collision"):
        block = element(link, kind)
        element(block, "origin", xyz=xyz, rpy=rpy)
        element(element(block, "geometry"), tag, **size)
        if kind == "visual":
            element(block, "material", name=material)


def _joint(root: ET.Element, name: str, kind: str, parent: str, child: str,
           xyz: str, rpy: str = "0 0 0") -> ET.Element:
    joint = element(root, "joint", name=name, type=kind)
    element(joint, "parent", link=parent)
    element(joint, "child", link=child)
    element(joint, "origin", xyz=xyz, rpy=rpy)
    return joint


def to_urdf(robot: Robot, *, servo: Any = None) -> str:
    """Write the robot as a URDF document.

    Links: ``base_link`` (the body: origin at the body centre in the hip
    plane, x forward, y left, z up, as REP-103 and the library's body frame),
    and per leg ``i`` (from 0) ``leg{i}_coxa``, ``leg{i}_femur``,
    ``leg{i}_tibia`` on revolute joints ``leg{i}_coxa_joint``,
    ``leg{i}_femur_joint``, ``leg{i}_tibia_joint`` and ``leg{i}_foot`` (the
    foot point) on the fixed joint ``leg{i}_foot_joint``. Each link's frame
    has its origin at the joint that moves it and x along the link; joint
    positions, axes and the zero pose are those of
    :mod:`pentapod_kin.models.joints` (map the library's angles with
    :func:`~pentapod_kin.models.to_joint_positions`). Limits: position from
    ``robot.joint_limits``, velocity ``robot.servo_speed``, effort the
    servo's stall torque (0, no rating, without a servo). Inertials from
    :func:`~pentapod_kin.models.mass_model`; a cylinder body, cylinder links
    and a sphere foot as visual and collision shapes.

    Parameters
    ----------
    robot : Robot
    servo : Servo or str, optional
        A catalogue servo (:data:`pentapod_kin.servo.SERVOS`) or its name, at
        every joint: its stall torque is the effort limit and its mass enters
        the mass model.

    Returns
    -------
    str
        The URDF document.

    Raises
    ------
    TypeError
        If ``robot`` is not a Robot or ``servo`` not a Servo or a name.
    ValueError
        If ``servo`` names no catalogue servo, or the servos outweigh the robot.
    """
    check_robot(robot)
    rating = resolve_servo(servo)
    inertials = mass_model(robot, rating)
    shape = geometry(robot)
    limits = joint_limits(robot).reshape(robot.n_legs, 3, 2)
    effort = num(0.0 if rating is None else rating.stall_torque)
    root = ET.Element("robot", name=f"pentapod_kin_{robot.n_legs}_legs")
    for material, rgba in COLOURS.items():
        element(element(root, "material", name=material), "color", rgba=rgba)
    base = element(root, "link", name="base_link")
    _inertial(base, inertials["base_link"])
    _shape(base, "0 0 0", "0 0 0", "body", "cylinder", radius=num(shape.body_radius),
           length=num(shape.body_height))
    lengths = (robot.coxa, robot.femur, robot.tibia)
    for i in range(robot.n_legs):
        parent = "base_link"
        origin = (vec(robot.hip_positions[i]), f"0 0 {num(robot.mount_angles[i])}")
        for k, (link, length) in enumerate(zip(LINK_NAMES, lengths, strict=True)):
            name = f"leg{i}_{link}"
            body = element(root, "link", name=name)
            _inertial(body, inertials[name])
            _shape(body, f"{num(length / 2)} 0 0", _ALONG_X, "leg", "cylinder",
                   radius=num(shape.link_radius), length=num(length))
            joint = _joint(root, f"{name}_joint", "revolute", parent, name, *origin)
            element(joint, "axis", xyz=vec(JOINT_AXES[k]))
            element(joint, "limit", lower=num(limits[i, k, 0]), upper=num(limits[i, k, 1]),
                    effort=effort, velocity=num(robot.servo_speed))
            parent, origin = name, (f"{num(length)} 0 0", "0 0 0")
        foot = element(root, "link", name=f"leg{i}_foot")
        _shape(foot, "0 0 0", "0 0 0", "foot", "sphere", radius=num(shape.foot_radius))
        _joint(root, f"leg{i}_foot_joint", "fixed", parent, f"leg{i}_foot", *origin)
    return to_text(root)
