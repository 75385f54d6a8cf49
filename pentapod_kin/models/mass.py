"""Mass model and simple geometry of the exported robot models.

The library's :class:`~pentapod_kin.Robot` knows only its total mass; the
exported models need one inertial block per link. The model:

- **Servos** (when a catalogue servo is given): each of the ``3 * n_legs``
  servos is a point mass ``servo.mass`` on the link proximal to the joint it
  drives, at that joint: the coxa servo on the body at the hip, the femur
  servo on the coxa at the femur joint, the knee servo on the femur at the
  knee. Without a servo there are no servo masses.
- **Structure**: the rest, ``robot.mass - 3 * n_legs * servo.mass`` (which must
  be positive), is shared :data:`LEG_MASS_FRACTION` to the legs and the rest to
  the body. Each leg's share is split over its coxa, femur and tibia in
  proportion to their lengths.
- **Shapes**: the body is a solid cylinder about z, centred at the body
  origin, of radius :func:`geometry`'s ``body_radius`` (the nearest hip's
  distance from the body's z axis, so that no leg's links reach into it, but
  at least twice the rods' radius) and height ``body_height``
  (:data:`BODY_HEIGHT_RATIO` of the radius); each link a solid rod of
  radius ``link_radius`` from its joint along its x axis. The foot is a point
  (its sphere, :data:`FOOT_RADIUS_RATIO` times the rods' radius, is drawn and
  collides, but carries no mass).

So the masses sum to ``robot.mass``, and every link's inertia (about its
centre of mass) is positive definite: the rods and the cylinder have volume,
and point masses only add to them by the parallel-axis theorem.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import check_robot
from ..robot import Robot
from ..servo.catalogue import Servo
from .joints import LINK_NAMES

__all__ = [
    "BODY_HEIGHT_RATIO",
    "FOOT_RADIUS_RATIO",
    "LEG_MASS_FRACTION",
    "LINK_RADIUS_RATIO",
    "Geometry",
    "Inertial",
    "geometry",
    "mass_model",
]

#: Share of the structural mass (all but the servos) in the legs.
LEG_MASS_FRACTION = 0.3

#: Height of the body cylinder as a fraction of its radius.
BODY_HEIGHT_RATIO = 0.4

#: Radius of the link rods as a fraction of the shortest of coxa, femur and tibia.
LINK_RADIUS_RATIO = 0.2

#: Radius of the foot sphere over that of the rods: larger, so that the foot,
#: not the tibia's end, is what meets the ground.
FOOT_RADIUS_RATIO = 1.5


@dataclass(frozen=True)
class Geometry:
    """Sizes of the exported shapes, metres.

    Attributes
    ----------
    body_radius, body_height : float
        The body cylinder (axis z, centred at the body origin).
    link_radius : float
        Radius of the coxa, femur and tibia rods.
    foot_radius : float
        Radius of the foot sphere, centred at the foot point.
    """

    body_radius: float
    body_height: float
    link_radius: float
    foot_radius: float


@dataclass(frozen=True)
class Inertial:
    """Inertial block of one link, in the link's frame.

    Attributes
    ----------
    mass : float
        kg.
    com : ndarray, shape (3,)
        Centre of mass, metres.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of mass, kg m**2, symmetric positive
        definite.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def geometry(robot: Robot) -> Geometry:
    """Return the sizes of the body cylinder, the link rods and the foot spheres of ``robot``.

    Parameters
    ----------
    robot : Robot

    Returns
    -------
    Geometry
    """
    check_robot(robot)
    link = LINK_RADIUS_RATIO * min(robot.coxa, robot.femur, robot.tibia)
    nearest = float(np.hypot(robot.hip_positions[:, 0], robot.hip_positions[:, 1]).min())
    radius = max(nearest, 2.0 * link)
    return Geometry(radius, BODY_HEIGHT_RATIO * radius, link, FOOT_RADIUS_RATIO * link)


def _combine(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> Inertial:
    """Combine ``(mass, com, inertia about com)`` parts into one (parallel-axis theorem)."""
    mass = sum(m for m, _, _ in parts)
    com = np.sum([m * c for m, c, _ in parts], axis=0) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    return Inertial(mass, com, inertia)


def _rod(mass: float, length: float, radius: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Return a solid rod along x from the origin as a part."""
    side = mass * (3.0 * radius**2 + length**2) / 12.0
    return mass, np.array([length / 2.0, 0.0, 0.0]), np.diag([mass * radius**2 / 2.0, side, side])


def _point(mass: float, at: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    return mass, np.asarray(at, dtype=float), np.zeros((3, 3))


def mass_model(robot: Robot, servo: Servo | None = None) -> dict[str, Inertial]:
    """Return the inertial blocks of every massive link, by link name (see the module's model).

    Parameters
    ----------
    robot : Robot
    servo : Servo, optional
        The catalogue servo at every joint; None for no servo masses.

    Returns
    -------
    dict of str to Inertial
        ``base_link``, then ``leg{i}_coxa``, ``leg{i}_femur``, ``leg{i}_tibia`` per
        leg, each in its link's frame (the URDF's); the masses sum to
        ``robot.mass``.

    Raises
    ------
    ValueError
        If the servos alone weigh as much as the robot or more.
    """
    check_robot(robot)
    n = robot.n_legs
    servo_mass = 0.0 if servo is None else servo.mass
    structure = robot.mass - 3 * n * servo_mass
    if structure <= 0.0:
        raise ValueError(f"servo: {3 * n} {servo.name if servo else ''} servos weigh "
                         f"{3 * n * servo_mass:g} kg, not less than robot.mass {robot.mass:g} kg")
    shape = geometry(robot)
    lengths = (robot.coxa, robot.femur, robot.tibia)
    per_length = LEG_MASS_FRACTION * structure / n / sum(lengths)
    body_mass = structure - per_length * sum(lengths) * n
    r, h = shape.body_radius, shape.body_height
    side = body_mass * (3.0 * r**2 + h**2) / 12.0
    body = [(body_mass, np.zeros(3), np.diag([side, side, body_mass * r**2 / 2.0]))]
    if servo_mass:
        body += [_point(servo_mass, hip) for hip in robot.hip_positions]
    model = {"base_link": _combine(body)}
    for i in range(n):
        for k, (link, length) in enumerate(zip(LINK_NAMES, lengths, strict=True)):
            parts = [_rod(per_length * length, length, shape.link_radius)]
            if servo_mass and k < 2:  # the femur and knee servos sit at the link's far end
                parts.append(_point(servo_mass, np.array([length, 0.0, 0.0])))
            model[f"leg{i}_{link}"] = _combine(parts)
    return model
