"""Compliance feed-forward: servo targets that hold the planned angles under load.

A position servo is a spring about its target: within its proportional band
it pushes ``kp (q_ref - q)``, so a joint that carries a torque ``tau`` stands
``tau / kp`` short of its target. A stance leg carries its share of the
robot's weight, so its foot stands off the plan: on the default robot with
DS3218-class servos 0.7 mm lower on five legs, 1.0-1.6 mm on three. With
foot switches each touchdown is then recorded that much off, and the
planner's height drifts from the body's step by step (walking forward at
0.1 m/s the simulated body stands a median 17.5 mm below the planner's).
Legged robots with compliant joints feed the expected deflection forward:
each stance joint is commanded ``tau / kp`` past its
planned angle, ``tau`` the quasi-static torque of its leg's share of the
weight (:func:`pentapod_kin.design.stance_torques`, about the centre of mass
of the legs' pose, :class:`~pentapod_kin.gait.centre_of_mass.MassPoints`),
so the loaded servo settles on the plan. Swing legs get nothing.
"""

from __future__ import annotations

import numpy as np

from ..design import joint_torques, support_forces
from ..gait.centre_of_mass import MassPoints
from ..kinematics import forward
from ..robot import Robot
from .servo_model import ServoModel

__all__ = ["Compliance"]


class Compliance:
    """The static deflection of each stance servo, to add to its target.

    Parameters
    ----------
    robot : Robot
    servo : ServoModel
        The servo at every joint (its ``kp`` is the joint's stiffness).
    """

    def __init__(self, robot: Robot, servo: ServoModel) -> None:
        self._robot = robot
        self._mass = MassPoints(robot)
        self._stiffness = servo.kp

    def offsets(self, angles: np.ndarray, contact: np.ndarray) -> np.ndarray:
        """Return the target offsets ``(n_legs, 3)``, radians, for a planned pose.

        Parameters
        ----------
        angles : ndarray, shape (n_legs, 3)
            The planned joint angles.
        contact : ndarray of bool, shape (n_legs,)
            The planned stance legs.

        Returns
        -------
        ndarray, shape (n_legs, 3)
            ``tau / kp`` per joint; zero for swing legs, and for every leg
            while fewer than three feet stand (no static share of the weight);
            never past a joint limit from ``angles`` (a target the servo is
            not allowed is not asked of it).

        Raises
        ------
        ValueError, TypeError
            As :func:`pentapod_kin.forward` for ``angles``, and
            :func:`pentapod_kin.design.support_forces` for ``contact``.
        """
        feet = forward(self._robot, angles) - self._mass.com_body(angles)
        reaction = support_forces(self._robot, feet, contact)
        if not np.isfinite(reaction).all():
            return np.zeros_like(angles)
        push = np.zeros_like(feet)
        # a foot the statics would pull on (the centre of mass outside the
        # support) is taken as unloaded: the servos cannot pull the ground
        push[:, 2] = -np.maximum(reaction, 0.0)
        offsets = joint_torques(self._robot, angles, push) / self._stiffness
        limits = self._robot.joint_limits
        return np.clip(offsets, limits[..., 0] - angles, limits[..., 1] - angles)
