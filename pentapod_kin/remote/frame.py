"""The 20-byte command frame of one :class:`Command` (layout: :mod:`pentapod_kin.remote`).

:func:`encode` packs a command; the stream decoder
(:class:`~pentapod_kin.remote.Decoder`) reads frames back with the helpers
below, which are private to :mod:`pentapod_kin.remote`: the layout
(``_PAYLOAD``, ``_LEN``, ``_HEADER``, ``_CRC``), the CRC check of a frame in a
buffer (:func:`_crc_ok`), what makes a velocity invalid
(:func:`_velocity_problem`) and the sequence rule (:func:`_seq_problem`).
"""

from __future__ import annotations

import binascii
import math
import struct
from collections.abc import Iterable
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import numpy as np

from .._scalars import integer

__all__ = [
    "COMMAND_FRAME_SIZE",
    "COMMAND_SYNC",
    "MAX_WIRE_SPEED",
    "MAX_WIRE_TURN_RATE",
    "Command",
    "Mode",
    "crc16_ccitt_false",
    "encode",
]

#: First two bytes of a command frame.
COMMAND_SYNC = b"\xa5\x5a"

_PAYLOAD = struct.Struct("<BHfff")  # mode, seq, vx, vy, wz
_LEN = _PAYLOAD.size  # 15
_HEADER = len(COMMAND_SYNC) + 1
#: The CRC that ends every frame (command and pulse): little-endian uint16.
_CRC = struct.Struct("<H")

#: Bytes in one command frame: sync, LEN, payload, CRC.
COMMAND_FRAME_SIZE = _HEADER + _LEN + _CRC.size

#: Largest ``|vx|`` and ``|vy|`` a frame may carry, m/s: far above any walking
#: robot of this size, so it only rejects nonsense; the controller clips to
#: what the robot can really do.
MAX_WIRE_SPEED = 2.0

#: Largest ``|wz|`` a frame may carry, rad/s (one turn a second).
MAX_WIRE_TURN_RATE = 2.0 * math.pi

#: Sequence numbers are uint16; a newer one is ahead of the last by less than half of them.
_SEQ_MOD = 1 << 16
_SEQ_HALF = 1 << 15


class Mode(IntEnum):
    """What the robot is asked to do (the frame's mode byte)."""

    #: Halt at once and stay halted, ignoring walk frames, until a stand frame.
    STOP = 0
    #: Stand still with every foot down; also releases a stop, stands up from sitting.
    STAND = 1
    #: Stop, then sit down (body resting on the ground) until a stand frame.
    SIT = 2
    #: Walk at ``(vx, vy, wz)``.
    WALK = 3


_MODE_VALUES = frozenset(int(m) for m in Mode)


@dataclass(frozen=True)
class Command:
    """One decoded command frame.

    Attributes
    ----------
    mode : Mode
    seq : int
        Sequence number, 0..65535.
    vx, vy : float
        Body-frame translation, m/s (x forward, y left).
    wz : float
        Rotation rate, rad/s, > 0 counter-clockwise.
    received : float
        Clock time at which the decoder accepted it, seconds.
    """

    mode: Mode
    seq: int
    vx: float
    vy: float
    wz: float
    received: float = 0.0

    @property
    def velocity(self) -> np.ndarray:
        """``(vx, vy, wz)`` as a float64 array of shape (3,)."""
        return np.array([self.vx, self.vy, self.wz])


def crc16_ccitt_false(data: bytes | bytearray) -> int:
    """CRC-16/CCITT-FALSE of ``data`` (poly 0x1021, init 0xFFFF, no reflection, no xor).

    Parameters
    ----------
    data : bytes-like

    Returns
    -------
    int
        The CRC, 0..65535 (0x29B1 for ``b"123456789"``).
    """
    return binascii.crc_hqx(data, 0xFFFF)


def _crc_ok(buf: bytes | bytearray, i: int) -> bool:
    """Whether the command frame starting at ``buf[i]`` carries a matching CRC."""
    body = buf[i + 2 : i + _HEADER + _LEN]
    (crc,) = _CRC.unpack_from(buf, i + _HEADER + _LEN)
    return crc16_ccitt_false(body) == crc


def _framing_problem(message: bytes | bytearray, sync: bytes, length: int) -> str | None:
    """Why ``message`` is not exactly one frame (a count's name), or None.

    A frame is ``sync``, a LEN byte equal to ``length``, ``length`` payload
    bytes and the CRC of LEN and payload; command and pose frames share it.
    """
    header = len(sync) + 1
    size, expected = len(message), header + length + _CRC.size
    if size < expected:
        return "truncated"
    if size > expected:
        return "oversized"
    if message[:len(sync)] != sync or message[len(sync)] != length:
        return "malformed"
    (crc,) = _CRC.unpack_from(message, header + length)
    if crc16_ccitt_false(bytes(message[len(sync):header + length])) != crc:
        return "bad_crc"
    return None


def _session_seq_problem(seq: int, last: Any, new_session: bool, now: float,
                         session_timeout: float) -> str | None:
    """Why ``seq`` breaks the sequence rule (:func:`_seq_problem`) against ``last``, or None.

    ``last`` is the previous accepted frame (``seq``, ``received``); the first
    frame of a session (a new sender, or after ``session_timeout`` s of
    silence) is not checked.
    """
    if new_session or last is None or now - last.received > session_timeout:
        return None
    return _seq_problem(seq, last.seq)


def _velocity_problem(mode: int, vx: float, vy: float, wz: float) -> str | None:
    """Why a decoded or requested velocity is invalid for ``mode``, or None."""
    if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(wz)):
        return "non_finite"
    if abs(vx) > MAX_WIRE_SPEED or abs(vy) > MAX_WIRE_SPEED or abs(wz) > MAX_WIRE_TURN_RATE:
        return "out_of_range"
    if mode != Mode.WALK and (vx or vy or wz):
        return "malformed"
    return None


def _seq_problem(seq: int, last: int) -> str | None:
    """Why ``seq`` is not newer than ``last`` (``"repeated"``, ``"stale"``), or None.

    Newer means ``(seq - last) mod 65536`` in ``1 .. 32767``.
    """
    ahead = (seq - last) % _SEQ_MOD
    if ahead == 0:
        return "repeated"
    if ahead >= _SEQ_HALF:
        return "stale"
    return None


def encode(seq: int, velocity: Iterable[float] = (0.0, 0.0, 0.0),
           mode: Mode | int = Mode.WALK) -> bytes:
    """Pack one command into a frame (layout: :mod:`pentapod_kin.remote`).

    Parameters
    ----------
    seq : int
        Sequence number, 0..65535; the sender adds 1 per frame, wrapping to 0.
    velocity : array-like, shape (3,), default (0, 0, 0)
        ``(vx, vy, wz)`` in the body frame: m/s, m/s, rad/s, ``wz > 0``
        counter-clockwise (a phone app with the report's clockwise-positive
        rotation negates it). Must be zero unless ``mode`` is walk.
    mode : Mode, default Mode.WALK

    Returns
    -------
    bytes
        ``COMMAND_FRAME_SIZE`` (20) bytes.

    Raises
    ------
    ValueError
        If ``seq``, ``mode`` or ``velocity`` is outside what a valid frame
        carries (the message names the value), so no invalid frame is sent.
    """
    seq = integer(seq, "seq", low=0, high=_SEQ_MOD - 1)
    try:
        mode = Mode(mode)
    except ValueError:
        raise ValueError(f"mode must be one of {[m.name for m in Mode]}, got {mode!r}") from None
    try:
        v = np.asarray(velocity, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"velocity must be (vx, vy, wz) real numbers, "
                         f"got {velocity!r:.80}") from exc
    if v.shape != (3,):
        raise ValueError(f"velocity must have shape (3,) = (vx, vy, wz), got shape {v.shape}")
    problem = _velocity_problem(mode, *(float(c) for c in v))
    if problem is not None:
        raise ValueError(f"velocity {v.tolist()} is {problem.replace('_', ' ')} for mode "
                         f"{mode.name} (|vx|, |vy| <= {MAX_WIRE_SPEED} m/s, "
                         f"|wz| <= {MAX_WIRE_TURN_RATE:.4f} rad/s, zero unless WALK)")
    body = bytes([_LEN]) + _PAYLOAD.pack(mode, seq, *v)
    return COMMAND_SYNC + body + _CRC.pack(crc16_ccitt_false(body))
