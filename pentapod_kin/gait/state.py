"""What the gait reports: the state after one tick, and a whole walk.

Shape rule: a body pose is ``(x, y, z, roll, pitch, yaw)`` in the world frame
(:mod:`pentapod_kin.frames`); feet are ``(n_legs, 3)`` in the world frame,
joint angles ``(n_legs, 3)``, masks ``(n_legs,)``. A :class:`Trajectory`
stacks them over ``T + 1`` rows.

Both types hold arrays, so they compare by identity (``eq=False``): compare
their fields with :func:`numpy.array_equal` or :func:`numpy.allclose`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["GaitState", "Trajectory"]


@dataclass(frozen=True, eq=False)
class GaitState:
    """The robot after one tick of :meth:`Planner.step` (arrays are copies).

    Attributes
    ----------
    t : float
        Time since the planner started, seconds.
    body : ndarray, shape (6,)
        ``x, y, z, roll, pitch, yaw`` of the body in the world frame: the
        posed body, the pose the legs carry (its origin is the centre of mass).
    feet : ndarray, shape (n_legs, 3)
        Foot positions in the world frame, metres.
    contact : ndarray of bool, shape (n_legs,)
        True for a foot on the ground (stance).
    angles : ndarray, shape (n_legs, 3)
        Joint angles ``theta, phi, alpha``, radians.
    margin : float
        Static stability margin, metres (see :func:`support_margin`).
    velocity : ndarray, shape (3,)
        Body velocity achieved this tick, ``(vx, vy, wz)`` in the body frame.
    phase : ndarray, shape (n_legs,)
        Swing phase in [0, 1) of each foot in the air, 0 for stance feet.
    pose_offset : ndarray, shape (6,)
        The body's pose offset reached, ``(dx, dy, dz, roll, pitch, yaw)``
        over the gait's own frame (see :meth:`Planner.step`); zeros unposed.
    """

    t: float
    body: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    angles: np.ndarray
    margin: float
    velocity: np.ndarray
    phase: np.ndarray
    pose_offset: np.ndarray = field(default_factory=lambda: np.zeros(6))

    @classmethod
    def _of(cls, t: float, body: np.ndarray, feet: np.ndarray, contact: np.ndarray,
            angles: np.ndarray, margin: float, velocity: np.ndarray, phase: np.ndarray,
            pose_offset: np.ndarray) -> GaitState:
        """Return the state of these fields, made without the generated ``__init__``.

        For the planner's tick: a frozen dataclass's ``__init__`` sets each
        field through ``object.__setattr__``, about 1 us of a tick of 20-50 us.
        """
        state = object.__new__(cls)
        state.__dict__.update(t=t, body=body, feet=feet, contact=contact, angles=angles,
                              margin=margin, velocity=velocity, phase=phase,
                              pose_offset=pose_offset)
        return state


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated walk: ``T + 1`` rows, the initial standing state first.

    Attributes
    ----------
    t : ndarray, shape (T + 1,)
        Time, seconds.
    body : ndarray, shape (T + 1, 6)
        ``x, y, z, roll, pitch, yaw`` in the world frame (the posed body).
    feet : ndarray, shape (T + 1, n_legs, 3)
        Foot positions in the world frame.
    contact : ndarray of bool, shape (T + 1, n_legs)
        Stance mask.
    angles : ndarray, shape (T + 1, n_legs, 3)
        Joint angles.
    margin : ndarray, shape (T + 1,)
        Static stability margin, metres.
    velocity : ndarray, shape (T + 1, 3)
        Body velocity achieved in each tick (zeros in the first row).
    phase : ndarray, shape (T + 1, n_legs)
        Swing phase of each foot, 0 in stance.
    pose_offset : ndarray, shape (T + 1, 6)
        The body's pose offset reached (:attr:`GaitState.pose_offset`);
        zeros when not given.
    """

    t: np.ndarray
    body: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    angles: np.ndarray
    margin: np.ndarray
    velocity: np.ndarray
    phase: np.ndarray
    pose_offset: np.ndarray = None  # type: ignore[assignment]  # None: zeros, by __post_init__

    def __post_init__(self) -> None:
        if self.pose_offset is None:
            object.__setattr__(self, "pose_offset", np.zeros((self.t.shape[0], 6)))

    def row(self, k: int) -> GaitState:
        """Row ``k`` as a :class:`GaitState` (views into this trajectory's arrays)."""
        return GaitState(float(self.t[k]), self.body[k], self.feet[k], self.contact[k],
                         self.angles[k], float(self.margin[k]), self.velocity[k],
                         self.phase[k], self.pose_offset[k])
