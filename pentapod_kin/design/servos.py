"""Published ratings of common hobby servos, converted to SI units.

A design's peak joint torque (:func:`pentapod_kin.design.design_metrics`)
is read against these stall torques.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .units import KGF_CM

__all__ = ["SERVOS", "Servo"]


@dataclass(frozen=True)
class Servo:
    """A hobby servo's published ratings, in SI units.

    Attributes
    ----------
    name : str
        Model name.
    stall_torque : float
        Stall torque, N m.
    speed : float
        No-load speed, rad/s.
    voltage : float
        Supply voltage the two figures are quoted at, volts.
    """

    name: str
    stall_torque: float
    speed: float
    voltage: float


def _servo(name: str, kgf_cm: float, s_per_60deg: float, voltage: float) -> Servo:
    return Servo(name, kgf_cm * KGF_CM, math.radians(60.0) / s_per_60deg, voltage)


#: Common hobby servos, from their manufacturers' datasheet figures as commonly
#: published (stall torque in kgf cm and seconds per 60 degrees, at the lower
#: rated voltage): TowerPro SG90 and MG90S (micro), TowerPro MG996R (standard),
#: DSSERVO DS3218 (20 kg class). Stall torque is a ceiling, not a working load.
SERVOS = {
    s.name: s
    for s in (
        _servo("SG90", 1.8, 0.10, 4.8),
        _servo("MG90S", 1.8, 0.10, 4.8),
        _servo("MG996R", 9.4, 0.17, 4.8),
        _servo("DS3218", 19.0, 0.16, 5.0),
    )
}
