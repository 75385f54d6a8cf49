"""Servo ratings for the design analysis: the library's one servo catalogue.

A design's peak joint torque (:func:`pentapod_kin.design.design_metrics`)
is read against these stall torques. The table itself lives in
:mod:`pentapod_kin.servo.catalogue`; ``design.SERVOS`` and ``design.Servo``
are the same objects.
"""

from __future__ import annotations

from ..servo.catalogue import SERVOS, Servo

__all__ = ["SERVOS", "Servo"]
