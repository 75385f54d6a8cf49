"""Physical constants and units of the design analysis, SI."""

from __future__ import annotations

from ..servo.catalogue import KGF_CM as _KGF_CM

__all__ = ["GRAVITY", "KGF_CM"]

#: Standard gravity, m/s**2.
GRAVITY = 9.80665

#: One kilogram-force centimetre (the unit of hobby-servo datasheets) in N m,
#: defined beside the servo catalogue that quotes it.
KGF_CM = _KGF_CM
