"""The pose frame: the body's pose offset over the link, beside the command frame.

The walk frame (:func:`~pentapod_kin.remote.encode`, 20 bytes) is unchanged;
a body pose offset (:meth:`pentapod_kin.gait.Planner.step`'s ``pose``)
travels in a frame of its own, with its own sync, sequence numbers and
decoder. Layout (all multi-byte fields little-endian)::

    byte  0      0xA5             sync
    byte  1      0x4F             sync ('O', offset)
    byte  2      26               LEN: bytes 3..28
    bytes 3-4    seq              uint16, +1 per frame, wraps 65535 -> 0
    bytes 5-16   dx, dy, dz       float32, metres, the gait's body frame
    bytes 17-28  roll, pitch, yaw float32, radians
    bytes 29-30  crc              CRC-16/CCITT-FALSE of bytes 2..28

A frame is valid when its CRC matches, every value is finite,
``|dx|, |dy|, |dz| <= MAX_WIRE_SHIFT``, ``|roll|, |pitch| <= MAX_WIRE_TILT``
and ``|yaw| <= MAX_WIRE_YAW``, and its sequence number is newer than the
last accepted pose frame's (the command frame's rule, with its own count
and session timeout). The planner clips an offset to what the robot can
reach; the wire ranges only reject nonsense. A pose frame is sent when the
pose changes (the planner keeps the last one), not at a fixed rate.
"""

from __future__ import annotations

import math
import struct
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from .._scalars import integer, positive
from .decoder import DecoderCounts
from .frame import (
    _CRC,
    _SEQ_MOD,
    _framing_problem,
    _session_seq_problem,
    crc16_ccitt_false,
)

__all__ = ["MAX_WIRE_SHIFT", "MAX_WIRE_TILT", "MAX_WIRE_YAW", "POSE_FRAME_SIZE", "POSE_SYNC",
           "PoseCommand", "PoseDecoder", "encode_pose"]

#: First two bytes of a pose frame.
POSE_SYNC = b"\xa5\x4f"

_PAYLOAD = struct.Struct("<H6f")  # seq, dx, dy, dz, roll, pitch, yaw
_LEN = _PAYLOAD.size  # 26
_HEADER = len(POSE_SYNC) + 1

#: Bytes in one pose frame: sync, LEN, payload, CRC.
POSE_FRAME_SIZE = _HEADER + _LEN + _CRC.size

#: Largest ``|dx|``, ``|dy|``, ``|dz|`` a frame may carry, metres.
MAX_WIRE_SHIFT = 0.5
#: Largest ``|roll|`` and ``|pitch|``, radians (about 57 degrees).
MAX_WIRE_TILT = 1.0
#: Largest ``|yaw|``, radians.
MAX_WIRE_YAW = math.pi


@dataclass(frozen=True)
class PoseCommand:
    """One decoded pose frame.

    Attributes
    ----------
    seq : int
        Sequence number, 0..65535.
    offset : tuple of float
        ``(dx, dy, dz, roll, pitch, yaw)``, metres and radians.
    received : float
        Clock time at which the decoder accepted it, seconds.
    """

    seq: int
    offset: tuple[float, float, float, float, float, float]
    received: float = 0.0


def _offset_problem(values: Iterable[float]) -> str | None:
    """Why an offset is invalid on the wire (``"non_finite"``, ``"out_of_range"``), or None."""
    v = tuple(values)
    if not all(math.isfinite(x) for x in v):
        return "non_finite"
    limits = (MAX_WIRE_SHIFT,) * 3 + (MAX_WIRE_TILT,) * 2 + (MAX_WIRE_YAW,)
    if any(abs(x) > lim for x, lim in zip(v, limits, strict=True)):
        return "out_of_range"
    return None


def encode_pose(seq: int, offset: Iterable[float]) -> bytes:
    """Pack a body pose offset into a pose frame (layout: :mod:`.pose_frame`).

    Parameters
    ----------
    seq : int
        Sequence number, 0..65535 (the pose frames' own count).
    offset : array-like, shape (6,)
        ``(dx, dy, dz, roll, pitch, yaw)``, metres and radians.

    Returns
    -------
    bytes
        ``POSE_FRAME_SIZE`` (31) bytes.

    Raises
    ------
    ValueError
        If ``seq`` or ``offset`` is outside what a valid frame carries.

    Examples
    --------
    >>> len(encode_pose(0, (0.0, 0.0, -0.03, 0.0, 0.17, 0.0)))
    31
    """
    seq = integer(seq, "seq", low=0, high=_SEQ_MOD - 1)
    try:
        o = np.asarray(offset, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"offset must be (dx, dy, dz, roll, pitch, yaw) real numbers, got "
                         f"{offset!r:.80}") from exc
    if o.shape != (6,):
        raise ValueError(f"offset must have shape (6,), got shape {o.shape}")
    with np.errstate(over="ignore"):  # a float32 overflow is an inf: refused below
        wire = o.astype(np.float32).astype(np.float64)  # what the frame will carry
    problem = _offset_problem(wire)
    if problem is not None:
        raise ValueError(f"offset {o.tolist()} is {problem.replace('_', ' ')} (|shift| <= "
                         f"{MAX_WIRE_SHIFT} m, |roll|, |pitch| <= {MAX_WIRE_TILT} rad, "
                         f"|yaw| <= pi)")
    body = bytes([_LEN]) + _PAYLOAD.pack(seq, *o)
    return POSE_SYNC + body + _CRC.pack(crc16_ccitt_false(body))


class PoseDecoder:
    """Decoder of pose frames, one per message: never raises, counts every drop.

    Parameters
    ----------
    session_timeout : float, default 1.0
        Seconds without an accepted pose frame after which any sequence number
        is accepted.
    clock : callable, default time.monotonic
        Returns the current time in seconds; used when ``now`` is not given.

    Attributes
    ----------
    counts : DecoderCounts
        As the command decoder's (``garbage_bytes`` stays 0).
    last : PoseCommand or None
        The last accepted frame.

    Raises
    ------
    ValueError
        If ``session_timeout`` is not a positive finite number.
    """

    def __init__(self, *, session_timeout: float = 1.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.session_timeout = positive(session_timeout, "session_timeout")
        self.clock = clock
        self.counts = DecoderCounts()
        self.last: PoseCommand | None = None
        self._new_session = True

    def new_session(self) -> None:
        """Accept any sequence number next (a new sender took over the link)."""
        self._new_session = True

    def feed_frame(self, message: bytes, now: float | None = None) -> PoseCommand | None:
        """Decode a message that should hold exactly one pose frame.

        Parameters
        ----------
        message : bytes-like
        now : float, optional
            Arrival time; default ``clock()``.

        Returns
        -------
        PoseCommand or None
            The pose, or None if the message is not one valid, newer frame (counted).
        """
        now = self.clock() if now is None else now
        problem = self._problem(message, now)
        if problem is not None:
            setattr(self.counts, problem, getattr(self.counts, problem) + 1)
            return None
        seq, *values = _PAYLOAD.unpack_from(message, _HEADER)
        self._new_session = False
        self.last = PoseCommand(seq, (values[0], values[1], values[2], values[3], values[4],
                                      values[5]), now)
        self.counts.accepted += 1
        return self.last

    def _problem(self, message: bytes, now: float) -> str | None:
        """Why ``message`` is not one valid, newer pose frame (a count's name), or None."""
        problem = _framing_problem(message, POSE_SYNC, _LEN)
        if problem is not None:
            return problem
        seq, *values = _PAYLOAD.unpack_from(message, _HEADER)
        return _offset_problem(values) or _session_seq_problem(
            seq, self.last, self._new_session, now, self.session_timeout)
