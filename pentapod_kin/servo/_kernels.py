"""Compiled kernels of the servo layer: pulse widths and the two-timer events of one frame.

Each kernel does the arithmetic of its NumPy original in the same order
(``angle * gain + bias`` clamped to the pulse range; ``rint(pulse / tick)``, a
stable sort, events grouped as :func:`~pentapod_kin.servo.two_timer_schedule`
documents), so the results are bit for bit those of the array code. They check
nothing they cannot report: a kernel returns a status and the checked callers
(:class:`~pentapod_kin.servo.ServoMap`,
:func:`~pentapod_kin.servo.two_timer_schedule`,
:class:`~pentapod_kin.servo.ServoFrame`) raise the messages.

No ``fastmath`` flags: ``arcp`` would let LLVM turn ``pulse / tick`` into
``pulse * (1 / tick)``, which rounds differently for most ticks. They
allocate nothing (their callers pass every output and scratch), so they are
compiled without Numba's reference counting: a call converts its arrays
without a counted wrapper each (``ServoFrame.update`` makes one a tick).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["frame_kernel", "pulses_kernel", "schedule_kernel"]

_JIT: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy", "_nrt": False}

_F = NDArray[np.float64]
_I = NDArray[np.intp]


@njit(**_JIT)
def pulses_kernel(angles: _F, gain: _F, bias: _F, lo: _F, hi: _F, pulse_lo: _F, pulse_hi: _F,
                  channels: NDArray[np.int64], out: _F) -> int:
    """Pulse widths of poses ``angles`` ``(M, n_legs, 3)`` into flat ``out`` ``(M * 3 * n_legs,)``.

    Pose ``k``'s joint ``(leg, j)`` goes to ``out[k * 3 * n_legs + c]``, ``c``
    its channel ``channels[leg, j]``, or ``3 * leg + j`` with ``channels``
    empty.
    Returns -1, or the flat index into ``angles`` of the first angle outside
    its limits ``[lo, hi]`` (or NaN), with ``out`` then partly written.
    """
    n_legs = angles.shape[1]
    for k in range(angles.shape[0]):
        for leg in range(n_legs):
            for j in range(3):
                a = angles[k, leg, j]
                if not (a >= lo[leg, j] and a <= hi[leg, j]):
                    return (k * n_legs + leg) * 3 + j
                p = a * gain[leg, j]
                p = p + bias[leg, j]
                p = max(p, pulse_lo[leg, j])
                p = min(p, pulse_hi[leg, j])
                c = channels[leg, j] if channels.size else leg * 3 + j
                out[k * 3 * n_legs + c] = p
    return -1


@njit(inline="always", **_JIT)
def _sorts_before(a: float, b: float) -> bool:
    """NumPy's sort order: ``a < b``, NaN after every number."""
    return a < b or (math.isnan(b) and not math.isnan(a))


@njit(inline="always", **_JIT)
def _stable_order(ticks: _F, order: _I) -> None:
    """``order`` = the stable argsort of ``ticks`` (insertion sort: a frame is a few channels)."""
    for i in range(ticks.size):
        j = i
        while j > 0 and _sorts_before(ticks[i], ticks[order[j - 1]]):
            order[j] = order[j - 1]
            j -= 1
        order[j] = i


@njit(**_JIT)
def schedule_kernel(pulses: _F, played: _F, tick: float, gap: float, lo: float, hi: float,
                    ticks: _F, order: _I, event_of_channel: _I, event_ticks: _F, times: _F,
                    periods: _F, fall: _F) -> int:
    """Timer-2 events of one frame; every output has the size of ``pulses``.

    ``played`` are the pulses as rounded for the interrupt (``pulses``
    itself for an ideal one). Ticks ``rint(played / tick)`` sorted stably;
    distinct ticks closer than ``max(1, gap / tick)`` merge in chains, a
    merged group falling at its middle rounded down when ``gap > tick``.
    Writes each channel's event and fall time and the first ``n_events``
    entries of ``event_ticks``, ``times`` and ``periods``, and returns
    ``n_events``; returns 0, having checked as the array code does (the
    smallest and largest by tick), if a pulse is outside ``[lo, hi]`` or NaN.
    """
    n = pulses.size
    for c in range(n):
        ticks[c] = np.rint(played[c] / tick)
    _stable_order(ticks, order)
    if not (lo <= pulses[order[0]] and pulses[order[n - 1]] <= hi):
        return 0
    least = max(1.0, gap / tick)
    event = 0
    first = ticks[order[0]]
    for i in range(n):
        t = ticks[order[i]]
        if i and t - ticks[order[i - 1]] >= least:
            event_ticks[event] = first if gap <= tick else math.floor(
                0.5 * (first + ticks[order[i - 1]]))
            event += 1
            first = t
        event_of_channel[order[i]] = event
    last = ticks[order[n - 1]]
    event_ticks[event] = first if gap <= tick else math.floor(0.5 * (first + last))
    n_events = event + 1
    for e in range(n_events):
        times[e] = event_ticks[e] * tick
        periods[e] = times[0] if e == 0 else (event_ticks[e] - event_ticks[e - 1]) * tick
    for c in range(n):
        fall[c] = times[event_of_channel[c]]
    return n_events


@njit(**_JIT)
def frame_kernel(angles: _F, servos: _F, channels: NDArray[np.int64], tick: float, gap: float,
                 lo: float, hi: float, floats: _F, ints: _I) -> int:
    """:func:`pulses_kernel` then :func:`schedule_kernel` for one pose, in one call.

    ``angles`` ``(1, n_legs, 3)``; ``servos`` ``(6, n_legs, 3)`` stacks gain,
    bias, joint limits low and high, pulse range low and high; ``floats``
    ``(6, n_channels)`` holds pulses, fall times, ticks, event ticks, event
    times and periods, ``ints`` ``(2, n_channels)`` the order by tick and
    each channel's event. Returns ``n_events``, -1 for an angle outside its
    limits, 0 for a pulse outside ``[lo, hi]``.
    """
    if pulses_kernel(angles, servos[0], servos[1], servos[2], servos[3], servos[4], servos[5],
                     channels, floats[0]) >= 0:
        return -1
    return schedule_kernel(floats[0], floats[0], tick, gap, lo, hi, floats[2], ints[0], ints[1],
                           floats[3], floats[4], floats[5], floats[1])
