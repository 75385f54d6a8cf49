"""Small helpers shared by the URDF and MJCF writers (standard-library XML)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable
from typing import Any

from ..servo.catalogue import Servo, get_servo

__all__ = ["COLOURS", "element", "num", "resolve_servo", "to_text", "vec"]

#: RGBA colours of the body, the leg links and the feet in both formats.
COLOURS = {"body": "0.25 0.3 0.4 1", "leg": "0.85 0.55 0.15 1", "foot": "0.15 0.15 0.15 1"}


def num(x: Any) -> str:
    """``x`` as the shortest decimal that reads back as the same float64."""
    return repr(float(x))


def vec(values: Iterable[Any]) -> str:
    """Numbers separated by spaces, each as :func:`num`."""
    return " ".join(num(v) for v in values)


def element(parent: ET.Element, tag: str, **attributes: str) -> ET.Element:
    """Add a child element with string attributes to ``parent``."""
    return ET.SubElement(parent, tag, attributes)


def to_text(root: ET.Element) -> str:
    """Return the document as indented text with an XML declaration."""
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def resolve_servo(servo: Any) -> Servo | None:
    """None, or the catalogue entry ``servo`` is or names (see ``get_servo``)."""
    return None if servo is None else get_servo(servo)
