"""The gap interrupt as the generated firmware runs it: an opt-in timing model.

Without a model, :func:`~pentapod_kin.servo.two_timer_schedule` describes an
ideal interrupt that lowers its pins the instant its timer fires. The
firmware of :mod:`pentapod_kin.firmware` does not rely on that: each gap
interrupt is armed ``lead_ticks`` before its first event, waits on the timer
count and writes both ports at every event's own tick, and an event less than
``group_gap_ticks`` after the one before is played by the same interrupt
(the interrupt could not return and be entered again in time). Widths are
played in whole microseconds, so distinct events are at least two 0.5 us ticks
apart, more than the ``step_cycles`` the wait loop needs between two events.
The rise at the frame start is itself the event of a gap interrupt (the
schedule's times count from it), played by the same wait loop as every fall,
so the loop's latency cancels in each high time; what is left is where in its
``poll_cycles`` period the loop saw the tick, for the rise and for the fall.
The loop compares the counter's low byte, so ``lead_ticks`` and
``group_gap_ticks`` stay under 128.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._scalars import integer, positive

__all__ = ["ATMEGA2560_INTERRUPT", "InterruptModel"]


@dataclass(frozen=True)
class InterruptModel:
    """What the firmware's gap interrupt costs and how it plays events.

    Attributes
    ----------
    clock_hz : float
        CPU clock, Hz.
    resolution_us : float
        Widths are played rounded to a multiple of this, microseconds.
    lead_ticks : int
        Timer ticks between an interrupt's compare match and its first event.
    group_gap_ticks : int
        An event at least this many ticks after the one before opens a new
        interrupt; closer ones are played inside the same interrupt.
    step_cycles : int
        CPU cycles the wait loop needs from one event to the next.
    poll_cycles : int
        Period of the wait loop on the timer count, CPU cycles: an edge lands
        ``0 .. poll_cycles - 1`` cycles after its tick.
    isr_cycles : int
        Measured length of a one-event gap interrupt, compare match to
        return, CPU cycles (``lead_ticks`` of waiting included).
    exit_cycles : int
        Measured cycles from a gap interrupt's last port write to its return.

    Raises
    ------
    ValueError
        If a field is out of range (names it and the value received).
    """

    clock_hz: float
    resolution_us: float
    lead_ticks: int
    group_gap_ticks: int
    step_cycles: int
    poll_cycles: int
    isr_cycles: int
    exit_cycles: int

    def __post_init__(self) -> None:
        positive(self.clock_hz, "clock_hz")
        positive(self.resolution_us, "resolution_us")
        integer(self.lead_ticks, "lead_ticks", low=1, high=127)
        integer(self.group_gap_ticks, "group_gap_ticks", low=self.lead_ticks + 1, high=127)
        integer(self.step_cycles, "step_cycles", low=1)
        integer(self.poll_cycles, "poll_cycles", low=1)
        integer(self.isr_cycles, "isr_cycles", low=1)
        integer(self.exit_cycles, "exit_cycles", low=1)

    @property
    def jitter_us(self) -> float:
        """Worst error of a high time from where the loop sees the rise and the fall, us."""
        return (self.poll_cycles - 1) * 1e6 / self.clock_hz

    def check_tick(self, tick_us: float) -> float:
        """Return ``tick_us`` if the model can play on it, else raise ValueError.

        Parameters
        ----------
        tick_us : float
            Timer tick, microseconds.

        Returns
        -------
        float

        Raises
        ------
        ValueError
            If ``resolution_us`` is not a whole number of ticks, or two events
            one resolution apart are closer than the loop's ``step_cycles``.
        """
        tick = positive(tick_us, "tick_us")
        per = self.resolution_us / tick
        if abs(per - round(per)) > 1e-9:
            raise ValueError(f"tick_us must divide resolution_us = {self.resolution_us:g}, "
                             f"got {tick_us!r}")
        if self.resolution_us * self.clock_hz / 1e6 < self.step_cycles:
            raise ValueError(
                f"events {self.resolution_us:g} us apart are closer than the loop's "
                f"{self.step_cycles} cycles at {self.clock_hz:g} Hz"
            )
        return tick


#: The generated ATmega2560 firmware at 16 MHz with 0.5 us ticks, measured in
#: the simavr emulator (``tests/test_firmware.py``, ``bench/bench_firmware.py``).
#: The lead covers the interrupt's entry (about 70 cycles to its wait loop),
#: a USART receive interrupt it may have to wait for (62) and the instruction
#: under way (up to 5): 137 of its 192 cycles. The group gap leaves the
#: interrupt 8 ticks (64 cycles) from its last event to the next compare: it
#: arms that compare 20 cycles after its last event and returns after 63. It
#: also bounds a gap interrupt to 14 x 31 ticks (217 us), under the 3 bytes
#: (255 us) that USART0 can hold before it overruns.
ATMEGA2560_INTERRUPT = InterruptModel(
    clock_hz=16e6,
    resolution_us=1.0,
    lead_ticks=24,
    group_gap_ticks=32,
    step_cycles=14,
    poll_cycles=5,
    isr_cycles=253,
    exit_cycles=63,
)
