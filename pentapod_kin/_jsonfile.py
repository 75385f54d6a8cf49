"""Reading a JSON description file (a robot, a servo map) within the package's limits.

A file is refused, with one line naming what is wrong, when it is larger than
:data:`~pentapod_kin.limits.MAX_JSON_BYTES`, not UTF-8, nested deeper than
:data:`~pentapod_kin.limits.MAX_JSON_DEPTH`, holds an integer of more than
:data:`~pentapod_kin.limits.MAX_JSON_INT_DIGITS` digits, or is not valid JSON.
Every check runs before the text is parsed, so no file can make the parser
recurse without bound or build a huge number.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import stat
from typing import Any

from .limits import MAX_JSON_BYTES, MAX_JSON_DEPTH, MAX_JSON_INT_DIGITS

__all__ = ["parse_json", "read_json"]

#: A JSON string literal: brackets inside one do not nest.
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_DEPTH_STEP = {"[": 1, "{": 1, "]": -1, "}": -1}
_BRACKETS = re.compile(r"[\[\]{}]")


def _depth(text: str) -> int:
    """Deepest nesting of ``[`` and ``{`` in ``text``, outside string literals."""
    brackets = _BRACKETS.findall(_STRING.sub("", text))
    return max(itertools.accumulate(_DEPTH_STEP[b] for b in brackets), default=0)


def _parse_int(digits: str) -> int:
    if len(digits.lstrip("-")) > MAX_JSON_INT_DIGITS:
        raise ValueError(f"an integer of {len(digits.lstrip('-'))} digits is out of range "
                         f"(at most {MAX_JSON_INT_DIGITS} digits)")
    return int(digits)


def parse_json(text: str) -> Any:
    """Parse JSON ``text`` within the depth and integer limits.

    Raises
    ------
    ValueError
        One line: too deep, an integer too long, or not valid JSON.
    """
    depth = _depth(text)
    if depth > MAX_JSON_DEPTH:
        raise ValueError(f"nested {depth} deep; at most {MAX_JSON_DEPTH} levels are accepted")
    try:
        return json.loads(text, parse_int=_parse_int)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not valid JSON: {exc}") from None


def read_json(path: str) -> Any:
    """Read and parse the JSON file ``path`` within the package's limits.

    Parameters
    ----------
    path : str

    Returns
    -------
    object
        The parsed document.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        One line saying why the content is refused (not a regular file, size,
        encoding, depth, integer length, syntax).
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO must not block
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ValueError("not a regular file")
        data = fh.read(MAX_JSON_BYTES + 1)
    if len(data) > MAX_JSON_BYTES:
        raise ValueError(f"larger than {MAX_JSON_BYTES} bytes, the most accepted")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"not UTF-8 text (byte {exc.start}: {data[exc.start:exc.start + 1]!r})"
                         ) from None
    return parse_json(text)
