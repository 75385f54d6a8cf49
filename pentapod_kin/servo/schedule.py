"""The two-timer PWM schedule of one frame and the interrupt table that plays it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._scalars import integer, non_negative, positive, real
from ._checks import finite, readonly, real_array
from ._kernels import schedule_kernel
from .interrupt import InterruptModel

__all__ = ["InterruptTable", "Schedule", "timer_tick_us", "two_timer_schedule"]

#: How close a period must be to a whole number of timer ticks, in ticks.
_TICK_SLACK = 1e-9

#: Pin masks are uint64: at most this many channels in an interrupt table.
_MAX_MASK_CHANNELS = 64


def timer_tick_us(timer_hz: float = 16e6, prescaler: int = 8) -> float:
    """Length of one timer tick, microseconds: ``prescaler / timer_hz``.

    Parameters
    ----------
    timer_hz : float, default 16e6
        Timer clock, Hz.
    prescaler : int, default 8
        Clock divider in front of the counter.

    Returns
    -------
    float
        Tick, microseconds (0.5 for 16 MHz with prescaler 8).

    Raises
    ------
    ValueError
        If ``timer_hz`` is not a positive finite number or ``prescaler`` not
        a positive integer (bools are refused).
    """
    hz = positive(timer_hz, "timer_hz")
    return integer(prescaler, "prescaler", low=1) * 1e6 / hz


@dataclass(frozen=True)
class InterruptTable:
    """What a microcontroller loads to play one :class:`Schedule`.

    Firmware: the timer-1 interrupt (every ``frame_ticks``) sets every pin
    high, loads ``periods_ticks[0]`` into timer 2 and sets ``k = 0``; each
    timer-2 interrupt lowers the pins in ``pin_masks[k]``, increments ``k`` and
    loads ``periods_ticks[k]``, or stops timer 2 after the last event. A
    counter that runs ``0..TOP`` has ``TOP = period - 1``.

    Attributes
    ----------
    tick_us : float
        One timer tick, microseconds.
    frame_ticks : int
        Timer-1 period in ticks.
    periods_ticks : ndarray of int64, shape (n_events,)
        Timer-2 period before each event: the first from the timer-1
        interrupt, then the gaps.
    pin_masks : ndarray of uint64, shape (n_events,)
        Bit ``c`` is set where channel ``c`` falls at that event.
    compare_ticks : ndarray of int64, shape (n_interrupts,), or None
        With ``interrupts=True``: the count, in ticks from the frame start,
        at which each gap interrupt is armed (its first event less the
        model's ``lead_ticks``).
    events_per_interrupt : ndarray of int64, shape (n_interrupts,), or None
        With ``interrupts=True``: how many events each gap interrupt plays,
        in order.
    """

    tick_us: float
    frame_ticks: int
    periods_ticks: np.ndarray
    pin_masks: np.ndarray
    compare_ticks: np.ndarray | None = None
    events_per_interrupt: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Schedule:
    """One 20 ms frame of the two-timer PWM scheme; build it with :func:`two_timer_schedule`.

    Attributes
    ----------
    pulses_us : ndarray, shape (n_channels,)
        The requested pulse widths, microseconds.
    fall_us : ndarray, shape (n_channels,)
        When each channel actually falls, microseconds after the frame start.
    event_of_channel : ndarray of intp, shape (n_channels,)
        Index of the timer-2 event at which each channel falls.
    times_us : ndarray, shape (n_events,)
        Timer-2 event times from the frame start, strictly increasing, on the tick.
    periods_us : ndarray, shape (n_events,)
        Timer-2 periods: the first from the frame start, then the gaps; their
        running sum is ``times_us``.
    idle_us : float
        Time from the last event to the frame's end (timer 2 off).
    frame_us, tick_us, min_gap_us : float
        The frame (timer-1 period), the timer tick and the shortest gap
        allowed between events, microseconds.
    interrupt : InterruptModel or None
        The interrupt model it was built for (None: an ideal interrupt).
    interrupt_of_event : ndarray of intp, shape (n_events,), or None
        With a model: which gap interrupt plays each event, from 0.
    """

    pulses_us: np.ndarray
    fall_us: np.ndarray
    event_of_channel: np.ndarray
    times_us: np.ndarray
    periods_us: np.ndarray
    idle_us: float
    frame_us: float
    tick_us: float
    min_gap_us: float
    interrupt: InterruptModel | None = None
    interrupt_of_event: np.ndarray | None = None

    @property
    def max_error_us(self) -> float:
        """Worst ``|fall_us - pulses_us|``: quantisation to the tick plus merging."""
        return float(abs(self.fall_us - self.pulses_us).max())

    @property
    def merge_error_us(self) -> float:
        """What merging adds: the worst distance of a fall from its own tick."""
        own_tick = np.rint(self.pulses_us / self.tick_us) * self.tick_us
        return float(abs(self.fall_us - own_tick).max())

    @property
    def n_events(self) -> int:
        """Number of timer-2 interrupts in the frame."""
        return self.times_us.size

    @property
    def pins(self) -> tuple[tuple[int, ...], ...]:
        """Channels lowered at each event, ascending within an event."""
        order = np.argsort(self.event_of_channel, kind="stable")
        counts = np.bincount(self.event_of_channel, minlength=self.n_events)
        return tuple(tuple(g.tolist()) for g in np.split(order, np.cumsum(counts)[:-1]))

    def waveform(self, t_us: ArrayLike) -> np.ndarray:
        """Level of every channel at given times; the frame repeats every ``frame_us``.

        Parameters
        ----------
        t_us : array-like
            Times, microseconds from a frame start.

        Returns
        -------
        high : ndarray of bool, shape (*t_us.shape, n_channels)
            True while a channel is high: from the frame start (inclusive)
            until its fall (exclusive).

        Raises
        ------
        TypeError, ValueError
            If ``t_us`` is not real numbers or not finite.
        """
        t = finite(real_array(t_us, "t_us"), "t_us")
        return np.mod(t, self.frame_us)[..., None] < self.fall_us

    def interrupt_table(
        self, timer_hz: float = 16e6, prescaler: int = 8, counter_bits: int = 16,
        *, interrupts: bool = False,
    ) -> InterruptTable:
        """Periods in timer ticks and pin bitmasks, as a microcontroller loads them.

        Parameters
        ----------
        timer_hz : float, default 16e6
            Clock of both timers, Hz.
        prescaler : int, default 8
            Clock divider of both timers.
        counter_bits : int, default 16
            Width of the timer counters; every period must fit.
        interrupts : bool, default False
            Also give when each gap interrupt is armed and how many events it
            plays (``compare_ticks``, ``events_per_interrupt``), as the
            schedule's interrupt model runs them.

        Returns
        -------
        InterruptTable

        Raises
        ------
        ValueError
            If a period is not a whole number of this timer's ticks (build the
            schedule with ``tick_us=timer_tick_us(timer_hz, prescaler)``), a
            period does not fit the counter, there are more than 64 channels,
            or an option is out of range (as :func:`timer_tick_us`;
            ``counter_bits`` an integer in 1..62), or ``interrupts`` is
            asked of a schedule built without an interrupt model.
        """
        tick = timer_tick_us(timer_hz, prescaler)
        counter_bits = integer(counter_bits, "counter_bits", low=1, high=62)
        n = self.fall_us.size
        if n > _MAX_MASK_CHANNELS:
            raise ValueError(f"pin masks hold at most {_MAX_MASK_CHANNELS} channels, got {n}")
        ticks = np.append(self.periods_us, self.frame_us) / tick
        whole = np.rint(ticks)
        if np.any(np.abs(ticks - whole) > _TICK_SLACK):
            raise ValueError(
                f"the schedule's times are not whole ticks of a {timer_hz:g} Hz timer with "
                f"prescaler {prescaler} (tick {tick:g} us, schedule tick {self.tick_us:g} us); "
                f"build it with tick_us=timer_tick_us({timer_hz:g}, {prescaler})"
            )
        whole = whole.astype(np.int64)
        if whole.max() > 2**counter_bits:
            raise ValueError(
                f"a period of {int(whole.max())} ticks does not fit a {counter_bits}-bit counter "
                f"(at most {2**counter_bits}); use a larger prescaler"
            )
        bits = np.left_shift(np.uint64(1), np.arange(n, dtype=np.uint64))
        masks = np.zeros(self.n_events, dtype=np.uint64)
        np.bitwise_or.at(masks, self.event_of_channel, bits)
        compare = per_interrupt = None
        if interrupts is not False:
            if interrupts is not True:
                raise ValueError(f"interrupts must be True or False, got {interrupts!r}")
            if self.interrupt is None or self.interrupt_of_event is None:
                raise ValueError("interrupts=True needs a schedule built with an interrupt "
                                 "model (two_timer_schedule(..., interrupt=...)), got none")
            starts = np.flatnonzero(np.diff(self.interrupt_of_event, prepend=-1))
            event_ticks = np.cumsum(whole[:-1])
            compare = readonly(event_ticks[starts] - self.interrupt.lead_ticks)
            per_interrupt = readonly(np.diff(starts, append=self.n_events).astype(np.int64))
        return InterruptTable(
            tick_us=tick,
            frame_ticks=int(whole[-1]),
            periods_ticks=readonly(whole[:-1]),
            pin_masks=readonly(masks),
            compare_ticks=compare,
            events_per_interrupt=per_interrupt,
        )


def _valid_range(valid_us: Any, frame: float, tick: float, gap: float) -> tuple[float, float]:
    """``valid_us`` as ``(low, high)``, inside what the frame and tick allow."""
    try:
        lo_value, hi_value = valid_us
    except (TypeError, ValueError) as exc:
        raise ValueError(f"valid_us must be two numbers (low, high), got {valid_us!r}") from exc
    lo = real(lo_value, "valid_us[0]")
    hi = real(hi_value, "valid_us[1]")
    if not (tick <= lo < hi <= frame - max(tick, gap)):
        raise ValueError(
            f"valid_us must satisfy tick_us <= low < high <= frame_us - max(tick_us, "
            f"min_gap_us) = {frame - max(tick, gap):g}, got {valid_us!r} with tick_us={tick:g}"
        )
    return lo, hi


def two_timer_schedule(
    pulses_us: ArrayLike,
    frame_us: float = 20000.0,
    tick_us: float = 0.5,
    min_gap_us: float = 0.0,
    valid_us: tuple[float, float] = (500.0, 2500.0),
    interrupt: InterruptModel | None = None,
) -> Schedule:
    """Build the timer-2 events of one frame that lower every channel at its pulse width.

    Each pulse is rounded to the nearest tick; channels are sorted by it and
    those on the same tick share an event. With ``min_gap_us > 0`` (the
    interrupt's own run time) consecutive events closer than it are merged,
    in chains, into one event at the middle of the group (rounded down to the
    tick), so every gap between events is at least ``min_gap_us``.

    Parameters
    ----------
    pulses_us : array-like, shape (n_channels,)
        Pulse width of each channel (0-based), microseconds.
    frame_us : float, default 20000.0
        Timer-1 period (50 Hz), microseconds.
    tick_us : float, default 0.5
        Timer tick, microseconds: 16 MHz with prescaler 8 (see :func:`timer_tick_us`).
    min_gap_us : float, default 0.0
        Shortest time allowed between two timer-2 events, microseconds.
    valid_us : (float, float), default (500.0, 2500.0)
        Inclusive range a pulse must be in, microseconds; ``tick_us <= low``
        and ``high <= frame_us - max(tick_us, min_gap_us)``.
    interrupt : InterruptModel, optional
        Describe the firmware of :mod:`pentapod_kin.firmware` instead of an
        ideal interrupt (see :mod:`pentapod_kin.servo.interrupt`): pulses are
        rounded to the model's ``resolution_us``, only equal ticks share an
        event (``min_gap_us`` must be 0), every channel falls at its own tick,
        and events closer than ``group_gap_ticks`` are played by one gap
        interrupt (:attr:`Schedule.interrupt_of_event`).

    Returns
    -------
    Schedule

    Raises
    ------
    ValueError
        If ``pulses_us`` is not a non-empty 1-D array of finite values inside
        ``valid_us``, or a timing option is not a finite number in its range
        (bools are refused).
    TypeError
        If ``pulses_us`` is not real numbers.

    Examples
    --------
    The report's worked example (Tables 5 and 6), servos 1..5 on channels 0..4:

    >>> s = two_timer_schedule([1250.0, 1500.0, 2000.0, 1000.0, 1500.0])
    >>> s.times_us.tolist(), s.pins, s.periods_us.tolist()
    ([1000.0, 1250.0, 1500.0, 2000.0], ((3,), (0,), (1, 4), (2,)), [1000.0, 250.0, 250.0, 500.0])
    """
    frame = positive(frame_us, "frame_us")
    tick = positive(tick_us, "tick_us")
    gap = non_negative(min_gap_us, "min_gap_us")
    if interrupt is not None:
        if not isinstance(interrupt, InterruptModel):
            raise TypeError(f"interrupt must be an InterruptModel, got "
                            f"{type(interrupt).__name__}")
        interrupt.check_tick(tick)
        if gap != 0.0:
            raise ValueError(f"min_gap_us must be 0 with an interrupt model (each channel "
                             f"falls at its own tick), got {min_gap_us!r}")
    lo, hi = _valid_range(valid_us, frame, tick, gap)
    p = real_array(pulses_us, "pulses_us")
    if p.ndim != 1 or p.size == 0:
        raise ValueError(f"pulses_us must be a non-empty 1-D array (n_channels,), got shape "
                         f"{p.shape}")
    p = readonly(p.copy())

    played = p if interrupt is None else readonly(np.rint(p / interrupt.resolution_us) * (
        interrupt.resolution_us))
    n = p.size
    ticks, event_ticks, times, periods, fall = (np.empty(n) for _ in range(5))
    order, event_of_channel = np.empty(n, dtype=np.intp), np.empty(n, dtype=np.intp)
    n_events = schedule_kernel(p, played, tick, gap, lo, hi, ticks, order, event_of_channel,
                               event_ticks, times, periods, fall)
    if n_events == 0:
        # NaN sorts last and fails both comparisons: the kernel checked every pulse
        bad = int(np.flatnonzero(~((p >= lo) & (p <= hi)))[0])
        raise ValueError(
            f"pulses_us[{bad}] = {float(p[bad])!r} us is not finite or outside valid_us "
            f"[{lo:g}, {hi:g}] us"
        )
    event_ticks, times, periods = event_ticks[:n_events], times[:n_events], periods[:n_events]
    groups = None
    if interrupt is not None:
        opens = np.diff(event_ticks, prepend=-np.inf) >= interrupt.group_gap_ticks
        groups = readonly(np.cumsum(opens) - 1)
    return Schedule(
        pulses_us=p,
        fall_us=readonly(fall),
        event_of_channel=readonly(event_of_channel),
        times_us=readonly(times),
        periods_us=readonly(periods),
        idle_us=frame - float(times[-1]),
        frame_us=frame,
        tick_us=tick,
        min_gap_us=gap,
        interrupt=interrupt,
        interrupt_of_event=groups,
    )
