"""Physical constants and units of the design analysis, SI."""

from __future__ import annotations

__all__ = ["GRAVITY", "KGF_CM"]

#: Standard gravity, m/s**2.
GRAVITY = 9.80665

#: One kilogram-force centimetre (the unit of hobby-servo datasheets) in N m.
KGF_CM = GRAVITY / 100.0
