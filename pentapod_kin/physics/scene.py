"""The MuJoCo scene: the exported MJCF, the servos, the contact settings and the ground.

The robot is :func:`pentapod_kin.models.to_mjcf` unchanged (its mass model,
shapes, joint axes and limits), so URDF, MJCF and physics agree. Added here:

- at every hinge a ``position`` actuator of the :class:`ServoModel`
  (``kp``, ``kv``, force range the stall torque) and the joint's ``damping``
  (back-EMF) and ``armature`` (reflected rotor inertia);
- the contact settings, pinned: an elliptic friction cone with ``impratio``
  10 (MuJoCo's default pyramidal cone lets feet creep under tangential load;
  the elliptic cone with impratio about 10 roughly halves the slip), one
  sliding ``friction`` coefficient on every geom, a contact time constant
  ``contact_time`` of 10 ms (``solref``; MuJoCo's default 20 ms lets a
  standing foot sink 0.67 mm and creep: 10 ms gives 0.27 mm, a rubber foot
  tip's 11 kN/m under a fifth of the robot's weight, and about half the
  slip; see :doc:`/physics`), the ``implicitfast`` integrator at a 1 ms step;
- the ground from :mod:`pentapod_kin.terrain`: :func:`~pentapod_kin.terrain.flat`
  and :func:`~pentapod_kin.terrain.incline` as a plane, a
  :func:`~pentapod_kin.terrain.heightfield` (and so
  :func:`~pentapod_kin.terrain.random_blocks`) as one box per raised cell on a
  plane at its lowest height (beyond the grid, that plane).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._arrays import check_robot
from .._scalars import positive, real
from ..models import mass, to_mjcf
from ..robot import Robot
from ..terrain import Terrain, _Flat, _Heightfield, _Incline
from .servo_model import ServoModel, servo_model

__all__ = ["CONTACT", "CONTACT_TIME", "Scene", "build_scene"]

#: The pinned contact settings (MuJoCo ``<option>`` attributes).
CONTACT = {"cone": "elliptic", "impratio": "10", "integrator": "implicitfast"}

#: Contact time constant (MuJoCo ``solref``, critically damped), seconds.
CONTACT_TIME = 0.01

#: Physics time step, seconds.
TIMESTEP = 0.001

#: Cells this little above the heightfield's lowest are left to its base plane, metres.
_RAISED = 1e-4


@dataclass(frozen=True, eq=False)
class Scene:
    """A compiled scene and the indices a simulation reads.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    robot : Robot
    servo : ServoModel
    friction : float
        Sliding friction coefficient of every geom.
    foot_geoms : ndarray of int, shape (n_legs,)
        Geom id of each foot sphere.
    foot_radius : float
        Radius of the foot sphere, metres (the foot point is its centre).
    ground_geoms : frozenset of int
        The ground's geoms (floor plane and blocks).
    joint_qpos, joint_dofs : ndarray of int, shape (3 n_legs,)
        ``qpos`` and ``qvel`` addresses of the hinges, in the order of
        :func:`pentapod_kin.models.to_joint_positions`.
    """

    model: Any
    data: Any
    robot: Robot
    servo: ServoModel
    friction: float
    foot_geoms: np.ndarray
    foot_radius: float
    ground_geoms: frozenset[int]
    joint_qpos: np.ndarray
    joint_dofs: np.ndarray


def _plane_quat(terrain: _Incline) -> str:
    """Quaternion turning the z axis onto the incline's normal."""
    normal = np.array([-terrain.grade * math.cos(terrain.direction),
                       -terrain.grade * math.sin(terrain.direction), 1.0])
    normal /= np.linalg.norm(normal)
    axis = np.cross([0.0, 0.0, 1.0], normal)
    s = np.linalg.norm(axis)
    if s < 1e-15:
        return "1 0 0 0"
    angle = math.atan2(s, normal[2])
    q = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis / s])
    return " ".join(f"{v:.17g}" for v in q)


def _ground(world: ET.Element, terrain: Terrain | None) -> None:
    """Replace the export's floor plane with the terrain's geoms."""
    floor = world.find("geom[@name='floor']")
    assert floor is not None  # to_mjcf writes it
    if terrain is None or isinstance(terrain, _Flat):
        floor.set("pos", f"0 0 {0.0 if terrain is None else terrain.height:.17g}")
    elif isinstance(terrain, _Incline):
        floor.set("pos", f"0 0 {terrain.height:.17g}")
        floor.set("quat", _plane_quat(terrain))
    elif isinstance(terrain, _Heightfield):
        h, cell, (ox, oy) = terrain.heights, terrain.cell, terrain.origin
        base = float(h.min())
        floor.set("pos", f"0 0 {base:.17g}")
        for i, j in zip(*np.nonzero(h > base + _RAISED), strict=True):
            half = (h[i, j] - base) / 2
            ET.SubElement(world, "geom", name=f"block_{i}_{j}", type="box", material="floor",
                          pos=f"{ox + (i + 0.5) * cell:.17g} {oy + (j + 0.5) * cell:.17g} "
                              f"{base + half:.17g}",
                          size=f"{cell / 2:.17g} {cell / 2:.17g} {half:.17g}")
    else:
        raise ValueError(f"terrain must be one of pentapod_kin.terrain's flat, incline, "
                         f"heightfield or random_blocks for the physics, got {terrain!r:.80}")


def _scene_xml(robot: Robot, model: ServoModel, terrain: Terrain | None,
               friction: float, contact_time: float) -> str:
    root = ET.fromstring(to_mjcf(robot, servo=model.servo))
    root.insert(1, ET.Element("option", {"timestep": str(TIMESTEP), **CONTACT}))
    world = root.find("worldbody")
    assert world is not None  # to_mjcf writes it
    _ground(world, terrain)
    for geom in root.iter("geom"):
        geom.set("friction", f"{friction:.17g} 0.005 0.0001")
        geom.set("solref", f"{contact_time:.17g} 1")
    actuators = ET.SubElement(root, "actuator")
    for joint in root.iter("joint"):
        joint.set("damping", f"{model.damping:.17g}")
        joint.set("armature", f"{model.armature:.17g}")
        ET.SubElement(actuators, "position", name=joint.get("name", ""),
                      joint=joint.get("name", ""), kp=f"{model.kp:.17g}",
                      kv=f"{model.kv:.17g}",
                      forcerange=f"{-model.stall:.17g} {model.stall:.17g}")
    return ET.tostring(root, encoding="unicode")


def build_scene(robot: Robot, servo: Any = None, *, terrain: Terrain | None = None,
                friction: float = 0.9, contact_time: float = CONTACT_TIME) -> Scene:
    """Compile the robot, its servos and the ground into a MuJoCo scene.

    Parameters
    ----------
    robot : Robot
    servo : Servo, str or ServoModel, optional
        At every joint: a :class:`ServoModel`, or a catalogue servo (its
        default model, :func:`servo_model`); by default ``robot.servo``.
    terrain : callable, optional
        Flat ground at ``z = 0`` by default; else a terrain of
        :mod:`pentapod_kin.terrain` (flat, incline, heightfield, random_blocks).
    friction : float, default 0.9
        Sliding friction coefficient of every geom (feet and ground alike).
    contact_time : float, default 0.01
        Contact time constant, seconds (at least two physics steps).

    Returns
    -------
    Scene

    Raises
    ------
    ValueError
        If ``friction`` is not positive, ``contact_time`` under two physics
        steps, or ``terrain`` not one the physics can build.
    TypeError
        If ``robot`` is not a Robot or ``servo`` not a servo.
    """
    import mujoco

    robot = check_robot(robot)
    if servo is None:
        servo = robot.servo
    model = servo if isinstance(servo, ServoModel) else servo_model(servo)
    friction = positive(friction, "friction")
    contact_time = real(contact_time, "contact_time", low=2 * TIMESTEP)
    mj = mujoco.MjModel.from_xml_string(_scene_xml(robot, model, terrain, friction,
                                                   contact_time))
    feet = np.array([mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_GEOM, f"leg{i}_foot")
                     for i in range(robot.n_legs)])
    ground = frozenset(g for g in range(mj.ngeom)
                       if mj.geom_bodyid[g] == 0)
    hinges = [j for j in range(mj.njnt) if mj.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    return Scene(mj, mujoco.MjData(mj), robot, model, friction, feet,
                 mass.geometry(robot).foot_radius, ground,
                 mj.jnt_qposadr[hinges].copy(), mj.jnt_dofadr[hinges].copy())
