"""Stepping a :class:`~pentapod_kin.physics.scene.Scene` one control tick at a time, recording.

Each control tick the servo targets are set from the joint angles asked
(through :func:`pentapod_kin.models.to_joint_positions`) and the physics runs
``dt / TIMESTEP`` steps. Per tick the recorder keeps the achieved body pose,
the measured joint angles, the foot contacts, each joint's peak servo torque
and time at its stall limit, each foot's slip, whether anything but a foot
touched the ground, and ``qpos`` (for rendering).

Slip is the tangential speed of the foot's material point at the contact
(the sphere's centre velocity plus its spin crossed with the centre-to-contact
arm), integrated over the physics steps in contact: a ball foot rolling over
the ground does not slip, one sliding or spinning on it does.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._core._config import JIT
from ..models import from_joint_positions, to_joint_positions
from .scene import TIMESTEP, Scene

__all__ = ["Recorder"]

#: A servo this close to its stall torque (fraction) is at its stall limit.
STALL_FRACTION = 0.999


def pose_from_qpos(qpos: np.ndarray, foot_radius: float) -> np.ndarray:
    """Body pose ``(x, y, z, roll, pitch, yaw)`` of the free joint, ``z`` at the foot points."""
    w, x, y, z = qpos[3:7]
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.array([qpos[0], qpos[1], qpos[2] - foot_radius, roll, pitch, yaw])


def _quat(pose: np.ndarray) -> np.ndarray:
    r, p, y = pose[3] / 2, pose[4] / 2, pose[5] / 2
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


@njit(**JIT)
def _servo_load(force: np.ndarray, stall: float, step: float, peak: np.ndarray,
                at_stall: np.ndarray) -> None:  # pragma: no cover
    """Keep each servo's peak ``|torque|`` and add ``step`` to its time at ``stall``."""
    for j in range(force.size):
        f = abs(force[j])
        peak[j] = max(peak[j], f)
        if f >= stall:
            at_stall[j] += step


@njit(**JIT)
def _foot_contacts(g1: np.ndarray, g2: np.ndarray, frame: np.ndarray, geom_xpos: np.ndarray,
                   cvel: np.ndarray, subtree_com: np.ndarray, is_ground: np.ndarray,
                   leg_of_geom: np.ndarray, foot_geoms: np.ndarray, foot_body: np.ndarray,
                   root: np.ndarray, radius: float, step: float, slip: np.ndarray,
                   seen: np.ndarray) -> bool:  # pragma: no cover
    """Mark the feet touching the ground, add their slip; True if anything else touches it.

    Per foot (its first contact): the sphere's point at the contact, ``centre -
    radius * normal`` (normal from the ground to the foot), its velocity from
    the body's spatial velocity (``cvel``, about the subtree's centre of mass),
    the part along the ground times ``step`` added to ``slip``.
    """
    fell = False
    for c in range(g1.size):
        ground1, ground2 = is_ground[g1[c]], is_ground[g2[c]]
        if ground1 == ground2:
            continue
        other = g2[c] if ground1 else g1[c]
        leg = leg_of_geom[other]
        if leg < 0:
            fell = True
            continue
        if seen[leg]:
            continue
        seen[leg] = True
        sign = 1.0 if ground1 else -1.0
        n0, n1, n2 = sign * frame[c, 0], sign * frame[c, 1], sign * frame[c, 2]
        b = foot_body[leg]
        centre = geom_xpos[foot_geoms[leg]]
        com = subtree_com[root[b]]
        r0 = centre[0] - radius * n0 - com[0]
        r1 = centre[1] - radius * n1 - com[1]
        r2 = centre[2] - radius * n2 - com[2]
        w0, w1, w2 = cvel[b, 0], cvel[b, 1], cvel[b, 2]
        v0 = cvel[b, 3] + w1 * r2 - w2 * r1
        v1 = cvel[b, 4] + w2 * r0 - w0 * r2
        v2 = cvel[b, 5] + w0 * r1 - w1 * r0
        along = v0 * n0 + v1 * n1 + v2 * n2
        t0, t1, t2 = v0 - along * n0, v1 - along * n1, v2 - along * n2
        slip[leg] += math.sqrt(t0 * t0 + t1 * t1 + t2 * t2) * step
    return fell


class Recorder:
    """Runs a scene tick by tick and keeps what each tick measured.

    Parameters
    ----------
    scene : Scene
    ticks : int
        Control ticks to be run (rows: ``ticks + 1``, the start first).
    dt : float
        Control period, seconds, a whole number of physics steps.
    """

    def __init__(self, scene: Scene, ticks: int, dt: float) -> None:
        import mujoco

        self._mujoco = mujoco
        self.scene = s = scene
        self.substeps = int(round(dt / TIMESTEP))
        if self.substeps < 1 or abs(self.substeps * TIMESTEP - dt) > 1e-9:
            raise ValueError(f"dt must be a whole number of {TIMESTEP} s physics steps, got {dt!r}")
        self.dt = dt
        n, rows, m = s.robot.n_legs, ticks + 1, s.model
        self.body = np.zeros((rows, 6))
        self.angles = np.zeros((rows, n, 3))
        self.contact = np.zeros((rows, n), dtype=np.bool_)
        self.slip = np.zeros((rows, n))
        self.peak_torque = np.zeros((rows, n, 3))
        self.stall_time = np.zeros((rows, n, 3))
        self.fell = np.zeros(rows, dtype=np.bool_)
        self.qpos = np.zeros((rows, m.nq))
        self._leg_of_geom = np.full(m.ngeom, -1)
        self._leg_of_geom[s.foot_geoms] = np.arange(n)
        self._is_ground = np.zeros(m.ngeom, dtype=np.bool_)
        self._is_ground[list(s.ground_geoms)] = True
        self._foot_body = m.geom_bodyid[s.foot_geoms]
        self._root = m.body_rootid
        self.row = 0

    def place(self, pose: np.ndarray, angles: np.ndarray, settle: float) -> None:
        """Put the robot at a planned pose and joint angles and let it settle for ``settle`` s."""
        s, d = self.scene, self.scene.data
        d.qpos[:3] = pose[:3] + [0.0, 0.0, s.foot_radius]
        d.qpos[3:7] = _quat(pose)
        q = to_joint_positions(s.robot, angles)
        d.qpos[s.joint_qpos] = q
        d.qvel[:] = 0.0
        d.ctrl[:] = q
        self._mujoco.mj_forward(s.model, d)
        for _ in range(int(round(settle / TIMESTEP))):
            self._mujoco.mj_step(s.model, d)
        self._record(0)

    def measured_pose(self) -> np.ndarray:
        """Return the body pose now (as :attr:`GaitState.body` reports the planned one)."""
        return pose_from_qpos(self.scene.data.qpos, self.scene.foot_radius)

    def measured_contacts(self) -> np.ndarray:
        """Which feet touch the ground now (the foot switches)."""
        return self.contact[self.row].copy()

    def tick(self, angles: np.ndarray) -> None:
        """Drive the servos towards ``angles`` (n_legs, 3) for one control tick."""
        s, d, mj = self.scene, self.scene.data, self._mujoco
        k = self.row + 1
        d.ctrl[:] = to_joint_positions(s.robot, angles)
        stall = STALL_FRACTION * s.servo.stall
        peak, at_stall = self.peak_torque[k].reshape(-1), self.stall_time[k].reshape(-1)
        for _ in range(self.substeps):
            mj.mj_step(s.model, d)
            _servo_load(d.actuator_force, stall, TIMESTEP, peak, at_stall)
            self.contact[k] = self._contacts(k)
        self._record(k)

    def _contacts(self, k: int) -> np.ndarray:
        """Feet on the ground now; adds their slip this physics step and notes any other touch.

        MuJoCo's contacts, ``geom_xpos`` and ``cvel`` after a step all hold the
        state the step started from, so they agree with each other.
        """
        s, d = self.scene, self.scene.data
        seen = np.zeros(s.robot.n_legs, dtype=np.bool_)
        if d.ncon == 0:
            return seen
        contact = d.contact
        if _foot_contacts(contact.geom1, contact.geom2, contact.frame, d.geom_xpos, d.cvel,
                          d.subtree_com, self._is_ground, self._leg_of_geom, s.foot_geoms,
                          self._foot_body, self._root, s.foot_radius, TIMESTEP, self.slip[k],
                          seen):
            self.fell[k] = True
        return seen

    def _record(self, k: int) -> None:
        s, d = self.scene, self.scene.data
        self.row = k
        self.qpos[k] = d.qpos
        self.body[k] = self.measured_pose()
        self.angles[k] = from_joint_positions(s.robot, d.qpos[s.joint_qpos])
        if k == 0:
            self.contact[0] = self._contacts(0)

