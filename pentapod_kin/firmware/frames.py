"""The foot frame: body-frame foot positions for the firmware to solve."""

from __future__ import annotations

import struct
from typing import Any

import numpy as np

from .._scalars import integer
from ..remote.frame import _CRC, _SEQ_MOD, crc16_ccitt_false

__all__ = ["FOOT_SYNC", "encode_foot_frame"]

#: First two bytes of a foot frame.
FOOT_SYNC = b"\xa5\x46"

_FOOT_HEAD = struct.Struct("<BH")  # leg count, seq


def encode_foot_frame(seq: int, feet: Any) -> bytes:
    """Pack body-frame foot positions into a foot frame.

    Layout (little-endian)::

        byte  0           0xA5      sync
        byte  1           0x46      sync ('F')
        byte  2           L         leg count, 1..21
        bytes 3-4         seq       uint16, the pulse frame's sequence rule
        bytes 5..4+12L    feet      float32 (x, y, z) per leg, metres, body frame
        last 2 bytes      crc       CRC-16/CCITT-FALSE of bytes 2..4+12L

    Parameters
    ----------
    seq : int
        Sequence number, 0..65535, shared with pulse frames.
    feet : array-like, shape (n_legs, 3)
        Foot positions, metres, finite and within float32 range.

    Returns
    -------
    bytes
        ``7 + 12 * n_legs`` bytes.

    Raises
    ------
    ValueError
        If ``seq`` is out of range or ``feet`` is not ``(n_legs, 3)`` finite
        values with 1..21 legs.
    """
    seq = integer(seq, "seq", low=0, high=_SEQ_MOD - 1)
    try:
        f = np.asarray(feet, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"feet must be real numbers, got {feet!r:.80}") from exc
    if f.ndim != 2 or f.shape[1] != 3 or not 1 <= f.shape[0] <= 21:
        raise ValueError(f"feet must have shape (n_legs, 3) with 1..21 legs, got shape {f.shape}")
    if not (np.isfinite(f).all() and (np.abs(f) < 3e38).all()):
        raise ValueError(f"feet must be finite float32 values, got {f.tolist()}")
    body = _FOOT_HEAD.pack(f.shape[0], seq) + f.astype("<f4").tobytes()
    return FOOT_SYNC + body + _CRC.pack(crc16_ccitt_false(body))
