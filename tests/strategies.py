"""Shared random data: joint angles inside the limits, on the IK's branch."""

import numpy as np

#: Distance of each acos argument from +-1 beyond which the problem is well
#: conditioned (docs/design.md, "Accuracy").
WELL_CONDITIONED = 1e-4


def random_angles(robot, rng, n_poses):
    """Angles (n_poses, n_legs, 3) drawn uniformly inside the joint limits."""
    lim = robot.joint_limits
    u = rng.uniform(size=(n_poses, robot.n_legs, 3))
    return lim[..., 0] + u * (lim[..., 1] - lim[..., 0])


def acos_arguments(robot, angles):
    """The two acos arguments of the IK (eqs. 3 and 10) for given angles."""
    b, c = robot.femur, robot.tibia
    alpha = angles[..., 2]
    d2 = b * b + c * c - 2 * b * c * np.cos(alpha)
    cos_c = (b * b + d2 - c * c) / (2 * b * np.sqrt(d2))
    return np.cos(alpha), cos_c


def on_branch(robot, angles):
    """Mask of angles whose foot is ahead of the hip along the coxa, with
    well-conditioned acos arguments (so inverse(forward(q)) == q to 1e-9)."""
    phi, alpha = angles[..., 1], angles[..., 2]
    radial = robot.coxa - robot.femur * np.cos(phi) + robot.tibia * np.cos(alpha - phi)
    radial_ok = radial > 1e-3
    ca, cc = acos_arguments(robot, angles)
    return radial_ok & (np.abs(ca) < 1 - WELL_CONDITIONED) & (np.abs(cc) < 1 - WELL_CONDITIONED)
