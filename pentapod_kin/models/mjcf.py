"""MJCF (MuJoCo) export of a :class:`~pentapod_kin.Robot` (standard-library XML)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from .._arrays import check_robot
from ..kinematics import inverse
from ..robot import Robot
from ._xml import COLOURS, element, num, resolve_servo, to_text, vec
from .joints import JOINT_AXES, LINK_NAMES, joint_limits, to_joint_positions
from .mass import Inertial, geometry, mass_model

__all__ = ["to_mjcf"]

#: Sites at the first three points of :func:`pentapod_kin.leg_points`, each at
#: the origin of the coxa, femur and tibia body (the foot's at the tibia's end).
_SITES = ("hip", "femur", "knee")


def _inertial(body: ET.Element, inertial: Inertial) -> None:
    i = inertial.inertia
    element(body, "inertial", pos=vec(inertial.com), mass=num(inertial.mass),
            fullinertia=vec((i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2])))


def _world(root: ET.Element) -> ET.Element:
    """Assets, the floor and a light; returns the worldbody."""
    asset = element(root, "asset")
    element(asset, "texture", name="grid", type="2d", builtin="checker", width="256",
            height="256", rgb1="0.55 0.6 0.65", rgb2="0.45 0.5 0.55")
    element(asset, "material", name="floor", texture="grid", texrepeat="8 8")
    for material, rgba in COLOURS.items():
        element(asset, "material", name=material, rgba=rgba)
    world = element(root, "worldbody")
    element(world, "light", name="sun", pos="0 0 3", dir="0 0 -1", directional="true")
    element(world, "geom", name="floor", type="plane", size="0 0 0.05", material="floor")
    return world


def to_mjcf(robot: Robot, *, servo: Any = None) -> str:
    """Write the robot as an MJCF document for MuJoCo.

    The same tree as :func:`~pentapod_kin.models.to_urdf`, with MuJoCo's
    names for it: a body ``base_link`` on a free joint ``floating_base``,
    bodies ``leg{i}_coxa``, ``leg{i}_femur``, ``leg{i}_tibia`` on hinge
    joints named as the URDF's, with the same axes, zero pose and position
    limits (radians), the same inertials and shapes (capsule links, a sphere
    foot on the tibia). Sites ``leg{i}_hip``, ``leg{i}_femur``,
    ``leg{i}_knee`` and ``leg{i}_foot`` sit at the four points of
    :func:`pentapod_kin.leg_points`. A floor plane at ``z = 0``; a keyframe
    ``stand`` puts the body at ``stand_height`` plus the foot radius (the
    foot point is its sphere's centre) with the legs at the neutral stance.
    ``qpos`` is the free joint's 7 values, then the joint vector of
    :func:`~pentapod_kin.models.to_joint_positions`. With a servo, each hinge's
    ``actuatorfrcrange`` is its stall torque; MuJoCo has no velocity limit on
    a joint. Actuators and contact options are left to the simulation.

    Parameters
    ----------
    robot : Robot
    servo : Servo or str, optional
        A catalogue servo or its name, at every joint (mass model, torque range).

    Returns
    -------
    str
        The MJCF document.

    Raises
    ------
    TypeError, ValueError
        As :func:`~pentapod_kin.models.to_urdf`.
    """
    check_robot(robot)
    rating = resolve_servo(servo)
    inertials = mass_model(robot, rating)
    shape = geometry(robot)
    limits = joint_limits(robot).reshape(robot.n_legs, 3, 2)
    root = ET.Element("mujoco", model=f"pentapod_kin_{robot.n_legs}_legs")
    element(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    world = _world(root)
    base = element(world, "body", name="base_link", pos=f"0 0 {num(robot.stand_height)}")
    element(base, "freejoint", name="floating_base")
    _inertial(base, inertials["base_link"])
    element(base, "geom", name="base_link", type="cylinder", material="body",
            size=vec((shape.body_radius, shape.body_height / 2)))
    lengths = (robot.coxa, robot.femur, robot.tibia)
    for i in range(robot.n_legs):
        half = robot.mount_angles[i] / 2
        parent = element(base, "body", name=f"leg{i}_coxa", pos=vec(robot.hip_positions[i]),
                         quat=vec((math.cos(half), 0.0, 0.0, math.sin(half))))
        for k, (link, length) in enumerate(zip(LINK_NAMES, lengths, strict=True)):
            body = parent if k == 0 else element(parent, "body", name=f"leg{i}_{link}",
                                                 pos=f"{num(lengths[k - 1])} 0 0")
            joint = element(body, "joint", name=f"leg{i}_{link}_joint", type="hinge",
                            axis=vec(JOINT_AXES[k]), range=vec(limits[i, k]))
            if rating is not None:
                joint.set("actuatorfrcrange", vec((-rating.stall_torque, rating.stall_torque)))
            _inertial(body, inertials[f"leg{i}_{link}"])
            element(body, "geom", name=f"leg{i}_{link}", type="capsule", material="leg",
                    fromto=f"0 0 0 {num(length)} 0 0", size=num(shape.link_radius))
            element(body, "site", name=f"leg{i}_{_SITES[k]}", pos="0 0 0")
            parent = body
        foot = f"{num(robot.tibia)} 0 0"
        element(parent, "geom", name=f"leg{i}_foot", type="sphere", material="foot", pos=foot,
                size=num(shape.foot_radius))
        element(parent, "site", name=f"leg{i}_foot", pos=foot)
    stand, _ = inverse(robot, robot.neutral_feet)
    qpos = np.concatenate([[0.0, 0.0, robot.stand_height + shape.foot_radius, 1.0, 0.0, 0.0, 0.0],
                           to_joint_positions(robot, stand)])
    element(element(root, "keyframe"), "key", name="stand", qpos=vec(qpos))
    return to_text(root)
