"""Published ratings of common hobby servos: one table for the whole library.

Each entry is a manufacturer's datasheet figures as commonly published,
converted to SI units: stall torque and no-load speed at one stated supply
voltage (the lower rated voltage of the datasheet), and the servo's mass. The
design analysis reads peak joint torques against the stall torques, and
:mod:`pentapod_kin.models` writes a servo's torque as the joints' effort limit
and its mass into the mass model.

Stall torque is a ceiling, not a working load: a servo held near it overheats.

>>> from pentapod_kin.servo import get_servo
>>> mg996r = get_servo("MG996R")
>>> round(mg996r.stall_torque, 3), mg996r.s_per_60deg, mg996r.voltage, mg996r.mass
(0.922, 0.17, 4.8, 0.055)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["KGF_CM", "SERVOS", "Servo", "get_servo"]

#: One kilogram-force centimetre (the torque unit of hobby-servo datasheets) in N m.
KGF_CM = 9.80665 / 100.0

_SIXTY_DEGREES = math.pi / 3.0


@dataclass(frozen=True)
class Servo:
    """A hobby servo's published ratings, in SI units.

    Attributes
    ----------
    name : str
        Model name, the key of :data:`SERVOS`.
    stall_torque : float
        Stall torque at ``voltage``, N m.
    speed : float
        No-load speed at ``voltage``, rad/s.
    voltage : float
        Supply voltage the torque and speed are quoted at, volts.
    mass : float
        Mass of the servo, kg.
    source : str
        The datasheet the figures come from.
    """

    name: str
    stall_torque: float
    speed: float
    voltage: float
    mass: float
    source: str

    @property
    def s_per_60deg(self) -> float:
        """No-load speed as datasheets give it, s per 60 degrees (rounded to 12 decimals)."""
        return round(_SIXTY_DEGREES / self.speed, 12)


def _servo(name: str, kgf_cm: float, s_per_60deg: float, voltage: float, grams: float,
           source: str) -> Servo:
    return Servo(name, kgf_cm * KGF_CM, _SIXTY_DEGREES / s_per_60deg, voltage, grams / 1000.0,
                 source)


#: Common hobby servos by name: TowerPro SG90 and MG90S (micro), TowerPro MG996R
#: (standard size), DSSERVO DS3218 (20 kg class). Figures at the lower rated
#: voltage of each datasheet (4.8 V; 5 V for the DS3218).
SERVOS: dict[str, Servo] = {
    s.name: s
    for s in (
        _servo("SG90", 1.8, 0.10, 4.8, 9.0,
               "TowerPro SG90 micro servo datasheet (1.8 kgf cm, 0.1 s/60 deg at 4.8 V, 9 g)"),
        _servo("MG90S", 1.8, 0.10, 4.8, 13.4,
               "TowerPro MG90S metal gear micro servo datasheet "
               "(1.8 kgf cm, 0.1 s/60 deg at 4.8 V, 13.4 g)"),
        _servo("MG996R", 9.4, 0.17, 4.8, 55.0,
               "TowerPro MG996R high torque metal gear servo datasheet "
               "(9.4 kgf cm, 0.17 s/60 deg at 4.8 V, 55 g)"),
        _servo("DS3218", 19.0, 0.16, 5.0, 60.0,
               "DSSERVO DS3218 digital servo datasheet "
               "(19 kgf cm, 0.16 s/60 deg at 5 V, 60 g)"),
    )
}


def get_servo(servo: Any) -> Servo:
    """Return a catalogue entry: ``servo`` itself if a :class:`Servo`, else by name.

    Parameters
    ----------
    servo : Servo or str
        An entry, or the name of one in :data:`SERVOS` (exact spelling).

    Returns
    -------
    Servo

    Raises
    ------
    ValueError
        If ``servo`` is a name the catalogue does not hold; the message lists
        the names it does.
    TypeError
        If ``servo`` is neither a :class:`Servo` nor a string.
    """
    if isinstance(servo, Servo):
        return servo
    if not isinstance(servo, str):
        raise TypeError(f"servo must be a Servo or the name of one, got {type(servo).__name__} "
                        f"{servo!r:.60}")
    try:
        return SERVOS[servo]
    except KeyError:
        raise ValueError(f"unknown servo {servo!r:.60}; known: {', '.join(SERVOS)}") from None
