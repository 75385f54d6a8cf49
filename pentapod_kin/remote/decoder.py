"""The stream decoder of command frames: bytes in, valid commands out, every drop counted."""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, fields

from .._scalars import positive
from .frame import (
    _HEADER,
    _LEN,
    _MODE_VALUES,
    _PAYLOAD,
    COMMAND_FRAME_SIZE,
    COMMAND_SYNC,
    Command,
    Mode,
    _crc_ok,
    _framing_problem,
    _session_seq_problem,
    _velocity_problem,
)

__all__ = ["Decoder", "DecoderCounts"]


@dataclass
class DecoderCounts:
    """What a :class:`Decoder` has seen, by kind (all counts only grow).

    Attributes
    ----------
    accepted : int
        Valid frames yielded as commands.
    garbage_bytes : int
        Bytes skipped while searching for a sync pattern. After a rejected
        frame the search restarts one byte after its sync, so the rest of that
        frame counts here too.
    bad_crc : int
        Complete frames whose CRC does not match.
    truncated : int
        Frames cut short: a message shorter than a frame, a frame whose CRC
        fails and inside which another frame's sync begins (the sender broke
        off and started again), or a partial frame left at :meth:`Decoder.close`.
    oversized : int
        A LEN byte above 15, or a message longer than a frame.
    malformed : int
        A LEN byte below 15, an unknown mode, or a velocity in a non-walk mode.
    out_of_range : int
        A velocity beyond ``MAX_WIRE_SPEED`` or ``MAX_WIRE_TURN_RATE``.
    non_finite : int
        A NaN or infinite velocity.
    repeated : int
        The sequence number of the last accepted frame again.
    stale : int
        A sequence number older than the last accepted one.
    """

    accepted: int = 0
    garbage_bytes: int = 0
    bad_crc: int = 0
    truncated: int = 0
    oversized: int = 0
    malformed: int = 0
    out_of_range: int = 0
    non_finite: int = 0
    repeated: int = 0
    stale: int = 0

    @property
    def rejected(self) -> int:
        """Frames rejected for any reason (garbage bytes not included)."""
        return sum(getattr(self, f.name) for f in fields(self)
                   if f.name not in ("accepted", "garbage_bytes"))

    def as_dict(self) -> dict[str, int]:
        """Return the counts by name, ``rejected`` included."""
        counts = {f.name: getattr(self, f.name) for f in fields(self)}
        counts["rejected"] = self.rejected
        return counts


class Decoder:
    """Stream decoder of command frames: fed bytes, yields valid commands.

    Never raises on its input: every bad frame is dropped and counted in
    :attr:`counts`. At most one frame's worth of bytes is buffered between
    calls.

    Parameters
    ----------
    session_timeout : float, default 1.0
        Seconds without an accepted frame after which any sequence number is
        accepted (the sender restarted or the link came back).
    rate_window : float, default 1.0
        Length of the window over which :meth:`rate_hz` counts frames, seconds.
    clock : callable, default time.monotonic
        Returns the current time in seconds; used when ``now`` is not given.

    Raises
    ------
    ValueError
        If ``session_timeout`` or ``rate_window`` is not a positive finite number.

    Examples
    --------
    >>> from pentapod_kin.remote import encode
    >>> decoder = Decoder()
    >>> frame = encode(7, (0.1, 0.0, 0.2))
    >>> [c.seq for c in decoder.feed(b"noise" + frame[:9])], decoder.feed(frame[9:])[0].seq
    ([], 7)
    >>> decoder.counts.garbage_bytes
    5
    """

    def __init__(self, *, session_timeout: float = 1.0, rate_window: float = 1.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.session_timeout = positive(session_timeout, "session_timeout")
        self.rate_window = positive(rate_window, "rate_window")
        self.clock = clock
        self.counts = DecoderCounts()
        self.last: Command | None = None
        self._buffer = bytearray()
        self._times: deque[float] = deque()
        self._new_session = True

    @property
    def pending(self) -> int:
        """Bytes held back as the possible start of a frame."""
        return len(self._buffer)

    def new_session(self) -> None:
        """Accept any sequence number next (a new sender took over the link)."""
        self._new_session = True

    def feed(self, data: bytes, now: float | None = None) -> list[Command]:
        """Decode the commands completed by one chunk of a byte stream.

        Parameters
        ----------
        data : bytes-like
            The next bytes of the stream, split anywhere.
        now : float, optional
            Arrival time, seconds on the decoder's clock; default ``clock()``.

        Returns
        -------
        list of Command
            The valid commands whose last byte is in ``data``, in order.
        """
        now = self.clock() if now is None else now
        buf = self._buffer
        buf += data
        accepted: list[Command] = []
        i = 0
        while True:
            j = buf.find(COMMAND_SYNC, i)
            if j < 0:
                keep = 1 if buf[-1:] == COMMAND_SYNC[:1] else 0
                self.counts.garbage_bytes += max(len(buf) - i - keep, 0)
                i = max(len(buf) - keep, i)
                break
            self.counts.garbage_bytes += j - i
            i = j
            if len(buf) - i < _HEADER:
                break
            length = buf[i + 2]
            if length != _LEN:
                self._count("oversized" if length > _LEN else "malformed")
                i += 1
                continue
            if len(buf) - i < COMMAND_FRAME_SIZE:
                break
            end = i + COMMAND_FRAME_SIZE
            if not _crc_ok(buf, i):
                inner = buf.find(COMMAND_SYNC, i + 1, end)
                self._count("bad_crc" if inner < 0 else "truncated")
                i += 1
                continue
            command = self._accept(buf, i, now)
            if command is not None:
                accepted.append(command)
            i = end
        del buf[:i]
        return accepted

    def feed_frame(self, message: bytes, now: float | None = None) -> Command | None:
        """Decode a message that should hold exactly one frame (a WebSocket message).

        Parameters
        ----------
        message : bytes-like
        now : float, optional
            Arrival time; default ``clock()``.

        Returns
        -------
        Command or None
            The command, or None if the message is not one valid frame (counted).
        """
        now = self.clock() if now is None else now
        problem = _framing_problem(message, COMMAND_SYNC, _LEN)
        if problem is not None:
            self._count(problem)
            return None
        return self._accept(message, 0, now)

    def close(self) -> None:
        """End of the stream: a partial frame still buffered counts as truncated."""
        if self._buffer[:2] == COMMAND_SYNC:
            self._count("truncated")
        else:
            self.counts.garbage_bytes += len(self._buffer)
        self._buffer.clear()

    def rate_hz(self, now: float | None = None) -> float:
        """Return the accepted frames per second over the last ``rate_window`` seconds."""
        now = self.clock() if now is None else now
        self._forget_before(now - self.rate_window)
        return len(self._times) / self.rate_window

    def age_s(self, now: float | None = None) -> float:
        """Return the seconds since the last accepted frame (inf before the first)."""
        if self.last is None:
            return math.inf
        return (self.clock() if now is None else now) - self.last.received

    def _count(self, kind: str) -> None:
        setattr(self.counts, kind, getattr(self.counts, kind) + 1)

    def _accept(self, buf: bytes | bytearray, i: int, now: float) -> Command | None:
        """Validate a frame whose CRC matched; the command, or None (counted)."""
        mode, seq, vx, vy, wz = _PAYLOAD.unpack_from(buf, i + _HEADER)
        if mode not in _MODE_VALUES:
            self._count("malformed")
            return None
        problem = _velocity_problem(mode, vx, vy, wz)
        if problem is not None:
            self._count(problem)
            return None
        problem = _session_seq_problem(seq, self.last, self._new_session, now,
                                       self.session_timeout)
        if problem is not None:
            self._count(problem)
            return None
        self._new_session = False
        command = Command(Mode(mode), seq, vx, vy, wz, now)
        self.last = command
        self.counts.accepted += 1
        self._times.append(now)
        self._forget_before(now - self.rate_window)
        return command

    def _forget_before(self, t: float) -> None:
        while self._times and self._times[0] <= t:
            self._times.popleft()
