"""The timing error budget of the two-timer scheme against FU3's 5 degrees."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._scalars import non_negative, positive
from ._checks import readonly
from .interrupt import InterruptModel
from .servo_map import ServoMap, _check_servo_map

__all__ = ["FU3_ANGLE_TOLERANCE", "TimingBudget", "timing_error_budget"]

#: FU3 of the report: every servo within 5 degrees of its computed angle, radians.
FU3_ANGLE_TOLERANCE = math.radians(5.0)


@dataclass(frozen=True, eq=False)
class TimingBudget:
    """Worst timing error of the two-timer scheme, against FU3's 5 degrees.

    Attributes
    ----------
    quantisation_us : float
        Rounding to the tick, ``tick_us / 2`` (with an interrupt model: to its
        ``resolution_us``, half of it).
    merge_us : float
        Worst shift merging adds: a chain of every channel, each gap just
        under ``min_gap_us``, lowered at its middle.
    pulse_error_us : float
        The sum of the terms: a bound on ``Schedule.max_error_us`` that is
        reached, and with an interrupt model on every high time at the pins.
    angle_error_rad : ndarray, shape (n_legs, 3)
        ``pulse_error_us`` as a joint angle error through each servo's
        calibration, radians.
    tolerance_rad : float
        FU3's tolerance, :data:`FU3_ANGLE_TOLERANCE`.
    jitter_us : float
        With an interrupt model, its :attr:`InterruptModel.jitter_us`: where
        the wait loop sees the rise and the fall; 0 otherwise.
    """

    quantisation_us: float
    merge_us: float
    pulse_error_us: float
    angle_error_rad: np.ndarray
    tolerance_rad: float = FU3_ANGLE_TOLERANCE
    jitter_us: float = 0.0

    @property
    def worst_angle_error_rad(self) -> float:
        """Largest joint angle error over the servos, radians."""
        return float(self.angle_error_rad.max())

    @property
    def within_tolerance(self) -> bool:
        """Whether the worst angle error is inside FU3's tolerance."""
        return self.worst_angle_error_rad <= self.tolerance_rad


def timing_error_budget(
    servo_map: ServoMap, tick_us: float = 0.5, min_gap_us: float = 0.0,
    interrupt: InterruptModel | None = None,
) -> TimingBudget:
    """Worst joint angle error that timer quantisation and event merging add.

    Parameters
    ----------
    servo_map : ServoMap
        Calibration (microseconds per radian of each servo) and channel count.
    tick_us : float, default 0.5
        Timer tick, microseconds.
    min_gap_us : float, default 0.0
        As in :func:`two_timer_schedule`.
    interrupt : InterruptModel, optional
        The budget of the schedule :func:`two_timer_schedule` builds with this
        model, as the firmware plays it: half its ``resolution_us`` of
        rounding, no merging, and its ``jitter_us``.

    Returns
    -------
    TimingBudget

    Raises
    ------
    TypeError
        If ``servo_map`` is not a ServoMap or ``interrupt`` not an InterruptModel.
    ValueError
        If ``tick_us`` is not a positive finite number or ``min_gap_us`` not
        a non-negative one (bools are refused), or as :func:`two_timer_schedule`
        with ``interrupt``.

    Notes
    -----
    Distinct ticks merge while their gap is under ``g = min_gap_us / tick_us``
    ticks, so a chain of all ``n`` channels spans at most ``S = (n - 1) *
    (ceil(g) - 1)`` ticks (capped by the pulse ranges); lowered at the
    rounded-down middle, its far end is ``ceil(S / 2)`` ticks late or early,
    on top of half a tick of rounding. The chain term grows with the channel
    count: keep ``min_gap_us`` small (a few ticks) or FU3 is at risk.
    """
    _check_servo_map(servo_map)
    tick = positive(tick_us, "tick_us")
    gap = non_negative(min_gap_us, "min_gap_us")
    if interrupt is not None:
        return _interrupt_budget(servo_map, tick, gap, interrupt)
    merging_gap = max(math.ceil(gap / tick) - 1, 0)
    pulse_span = math.ceil(
        (servo_map.pulse_range_us[..., 1].max() - servo_map.pulse_range_us[..., 0].min()) / tick
    )
    span = min((servo_map.n_channels - 1) * merging_gap, pulse_span)
    merge = math.ceil(span / 2) * tick
    quantisation = tick / 2
    total = quantisation + merge
    return TimingBudget(
        quantisation_us=quantisation,
        merge_us=merge,
        pulse_error_us=total,
        angle_error_rad=readonly(total / servo_map._us_per_rad),
    )


def _interrupt_budget(servo_map: ServoMap, tick: float, gap: float,
                      interrupt: InterruptModel) -> TimingBudget:
    """:func:`timing_error_budget` of a schedule built with ``interrupt``."""
    if not isinstance(interrupt, InterruptModel):
        raise TypeError(f"interrupt must be an InterruptModel, got {type(interrupt).__name__}")
    interrupt.check_tick(tick)
    if gap != 0.0:
        raise ValueError(f"min_gap_us must be 0 with an interrupt model, got {gap!r}")
    quantisation = interrupt.resolution_us / 2
    total = quantisation + interrupt.jitter_us
    return TimingBudget(
        quantisation_us=quantisation,
        merge_us=0.0,
        pulse_error_us=total,
        angle_error_rad=readonly(total / servo_map._us_per_rad),
        jitter_us=interrupt.jitter_us,
    )
