"""The pulse frame: servo pulse widths forwarded to a robot's microcontroller."""

from __future__ import annotations

import struct
from typing import Any

import numpy as np

from .._scalars import integer
from .frame import _CRC, _SEQ_MOD, crc16_ccitt_false

__all__ = ["PULSE_SYNC", "decode_pulse_frame", "encode_pulse_frame"]

#: First two bytes of a servo pulse frame.
PULSE_SYNC = b"\xa5\x50"

#: Channels of a pulse frame: one byte of count, at least one channel.
_MAX_PULSE_CHANNELS = 255
_PULSE_HEAD = struct.Struct("<BH")  # channel count, seq


def encode_pulse_frame(seq: int, pulses_us: Any) -> bytes:
    """Pack servo pulse widths into a pulse frame for a robot's microcontroller.

    Layout (little-endian)::

        byte  0          0xA5      sync
        byte  1          0x50      sync ('P')
        byte  2          N         channel count, 1..255
        bytes 3-4        seq       uint16, +1 per frame, wraps
        bytes 5..4+2N    pulse[c]  uint16 microseconds, channel c = 0..N-1
        last 2 bytes     crc       CRC-16/CCITT-FALSE of bytes 2..4+2N

    Parameters
    ----------
    seq : int
        Sequence number, 0..65535.
    pulses_us : array-like, shape (n_channels,)
        Pulse width of each channel, microseconds, rounded to the nearest one
        (as :meth:`pentapod_kin.servo.ServoMap.channel_pulses_us` gives them).

    Returns
    -------
    bytes
        ``7 + 2 * n_channels`` bytes.

    Raises
    ------
    ValueError
        If ``seq`` is out of range, or ``pulses_us`` is not 1 to 255 finite
        widths within 0..65535 us.
    """
    seq = integer(seq, "seq", low=0, high=_SEQ_MOD - 1)
    try:
        p = np.asarray(pulses_us, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"pulses_us must be real numbers, got {pulses_us!r:.80}") from exc
    if p.ndim != 1 or not 1 <= p.size <= _MAX_PULSE_CHANNELS:
        raise ValueError(f"pulses_us must have shape (n_channels,) with 1..255 channels, "
                         f"got shape {p.shape}")
    if not (np.isfinite(p).all() and (p >= 0).all() and (p <= 0xFFFF).all()):
        raise ValueError(f"pulses_us must be finite widths in 0..65535 us, got {p.tolist()}")
    body = _PULSE_HEAD.pack(p.size, seq) + np.rint(p).astype("<u2").tobytes()
    return PULSE_SYNC + body + _CRC.pack(crc16_ccitt_false(body))


def decode_pulse_frame(frame: bytes) -> tuple[int, np.ndarray]:
    """Unpack one pulse frame (the reference for firmware that receives them).

    Parameters
    ----------
    frame : bytes-like
        Exactly one frame from :func:`encode_pulse_frame`.

    Returns
    -------
    seq : int
    pulses_us : ndarray of float64, shape (n_channels,)

    Raises
    ------
    ValueError
        If ``frame`` is not one whole frame with a matching CRC.
    """
    frame = bytes(frame)
    if len(frame) < 7 or frame[:2] != PULSE_SYNC:
        raise ValueError(f"not a pulse frame: {frame[:8]!r}... ({len(frame)} bytes)")
    n, seq = _PULSE_HEAD.unpack_from(frame, 2)
    if len(frame) != 7 + 2 * n:
        raise ValueError(f"pulse frame for {n} channels must be {7 + 2 * n} bytes, "
                         f"got {len(frame)}")
    (crc,) = _CRC.unpack_from(frame, 5 + 2 * n)
    if crc16_ccitt_false(frame[2 : 5 + 2 * n]) != crc:
        raise ValueError(f"pulse frame CRC mismatch (seq {seq})")
    return seq, np.frombuffer(frame, dtype="<u2", count=n, offset=5).astype(np.float64)
