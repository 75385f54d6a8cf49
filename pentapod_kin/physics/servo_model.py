"""The position-servo model the physics drives every joint with (no MuJoCo import here).

A hobby position servo is a DC motor behind a gearbox with a position loop.
Modelled, per joint, as

``torque = clip(kp (q_ref - q) - kv qdot, -stall, stall) - b qdot``

- ``stall`` is the catalogue's stall torque;
- ``b = stall / speed`` (``speed`` the catalogue's no-load speed) is the
  motor's back-EMF seen at the output: a servo driven flat out at its stall
  torque reaches exactly its rated no-load speed, and goes slower under load
  (MuJoCo joint ``damping``);
- ``kp = stall / band``: the loop saturates outside ``band`` of error (by
  default 0.05 rad, 2.9 deg), so a servo's torque rises to stall over a few
  degrees, as a hobby servo's proportional band does;
- ``kv = kv_ratio * b`` (default 0.4) damps the approach: with these values a
  20 deg step of the unloaded servo settles (within 2 % of the step) in about
  1.15 times its rated time ``20 deg / speed`` and overshoots by under 1 %
  (``tests/test_physics.py`` checks both);
- ``armature``, the rotor's inertia reflected through the gearbox
  (``J_rotor N^2``), from a motor mechanical time constant
  ``motor_time = armature * speed / stall`` of 4 ms by default (small
  brushed motors: about 2-10 ms; a 3e-8 kg m^2 rotor behind a 200:1 gearbox
  gives 1.2e-3 kg m^2, the DS3218 value here). It adds to every link's
  inertia about its joint: doubling it slows a loaded 20 deg step by about
  10 %, see :doc:`/physics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._scalars import positive
from ..servo import Servo, get_servo

__all__ = ["ServoModel", "rated_step_time", "servo_model"]

#: Default proportional band, radians: the error at which the loop reaches stall torque.
DEFAULT_BAND = 0.05

#: Default ratio of the loop's velocity gain to the back-EMF damping.
DEFAULT_KV_RATIO = 0.4

#: Default motor mechanical time constant, seconds (sets the reflected rotor inertia).
DEFAULT_MOTOR_TIME = 0.004


@dataclass(frozen=True)
class ServoModel:
    """A catalogue servo as the simulator drives it (SI units).

    Attributes
    ----------
    servo : Servo
        The catalogue entry.
    kp : float
        Position gain, N m / rad.
    kv : float
        Velocity gain of the loop, N m s / rad.
    damping : float
        Back-EMF damping ``b = stall / speed``, N m s / rad.
    armature : float
        Reflected rotor inertia, kg m^2.
    """

    servo: Servo
    kp: float
    kv: float
    damping: float
    armature: float

    @property
    def stall(self) -> float:
        """Stall torque, N m."""
        return self.servo.stall_torque

    @property
    def speed(self) -> float:
        """Rated no-load speed, rad/s."""
        return self.servo.speed

    def torque(self, q_ref: Any, q: Any, qdot: Any) -> np.ndarray:
        """Joint torque of the model (loop clipped at stall, minus back-EMF), N m.

        Examples
        --------
        >>> from pentapod_kin.physics import servo_model
        >>> m = servo_model("DS3218")
        >>> round(float(m.torque(1.0, 0.0, m.speed)), 6)  # flat out at rated speed: no torque
        0.0
        """
        loop = self.kp * (np.asarray(q_ref) - q) - self.kv * np.asarray(qdot)
        return np.clip(loop, -self.stall, self.stall) - self.damping * np.asarray(qdot)


def servo_model(servo: Any = "DS3218", *, band: float = DEFAULT_BAND,
                kv_ratio: float = DEFAULT_KV_RATIO,
                motor_time: float = DEFAULT_MOTOR_TIME) -> ServoModel:
    """Build the :class:`ServoModel` of a catalogue servo.

    Parameters
    ----------
    servo : Servo or str, default "DS3218"
        A catalogue entry or its name (:func:`pentapod_kin.servo.get_servo`).
    band : float, default 0.05
        Proportional band, radians: ``kp = stall / band``.
    kv_ratio : float, default 0.4
        ``kv = kv_ratio * stall / speed``.
    motor_time : float, default 0.004
        Motor mechanical time constant, seconds: ``armature = stall * motor_time / speed``.

    Returns
    -------
    ServoModel

    Raises
    ------
    ValueError, TypeError
        If ``servo`` is unknown or not a servo, or an option is not positive.

    Examples
    --------
    >>> from pentapod_kin.physics import servo_model
    >>> m = servo_model("DS3218")
    >>> round(m.kp, 1), round(m.damping, 3), round(m.armature, 5)
    (37.3, 0.285, 0.00114)
    """
    rating = get_servo(servo)
    band = positive(band, "band")
    kv_ratio = positive(kv_ratio, "kv_ratio")
    motor_time = positive(motor_time, "motor_time")
    b = rating.stall_torque / rating.speed
    return ServoModel(rating, rating.stall_torque / band, kv_ratio * b, b,
                      rating.stall_torque * motor_time / rating.speed)


def rated_step_time(model: ServoModel, step: float = math.radians(20.0)) -> float:
    """Time of a step at the rated no-load speed, seconds."""
    return step / model.speed
