"""Firmware benchmark in the simavr emulator: IK cycles, interrupt lengths, free time.

Builds the firmware of :mod:`pentapod_kin.firmware` for the default robot,
runs it in simavr through ``tests/firmware_harness.c`` and reports, all from
the emulator's cycle counter (16 MHz):

- IK cycles per leg (the IK bench, interrupts off, 1,000 feet; and in the
  firmware while the servo interrupts run) and for all legs of a foot frame;
- the gap interrupt's, frame interrupt's and USART0 receive interrupt's lengths;
- the main loop's free share of a 20 ms frame while pulse frames arrive at 50 Hz;
- the update-rate ceiling: foot frames per second that the CPU can solve, and
  that the serial link can carry;
- the per-pin timing table of a random and of a clustered pulse frame: the
  width asked, the high time measured (worst of 3 frames) and the error in
  0.5 us ticks.

Not a test: run it from the repository root (needs avr-gcc, avr-libc, simavr)::

    python bench/bench_firmware.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

import pentapod_kin as pk
from pentapod_kin.firmware import encode_foot_frame
from pentapod_kin.remote import encode_pulse_frame
from tests.firmware_emulator import (
    BYTE_CYCLES,
    CLOCK_HZ,
    FRAME_CYCLES,
    build,
    run,
    solve_on_mcu,
    tools_missing,
)

START = CLOCK_HZ // 100
LINE_BYTE_S = 10 / 117_647  # one 8N1 byte on the line


def interrupt_lengths(result, vector: int) -> np.ndarray:
    """Cycles from each start of ``vector`` to its return."""
    running = [(c, level) for c, v, kind, level in result.interrupts if v == vector and kind == "R"]
    starts = [c for c, level in running if level]
    ends = [c for c, level in running if not level]
    return np.array([e - s for s, e in zip(starts, ends, strict=False)])


def feet_in_limits(robot: pk.Robot, rng: np.random.Generator, n: int) -> np.ndarray:
    lim = robot.joint_limits
    q = rng.uniform(lim[..., 0] + 1e-3, lim[..., 1] - 1e-3, (n, *lim.shape[:-1]))
    return pk.forward(robot, q).astype(np.float32)


def pin_table(b, name: str, widths: np.ndarray) -> None:
    """Print asked width, measured high time and error of every pin over 3 frames."""
    result = run(b, START + 5 * FRAME_CYCLES, [(START, encode_pulse_frame(1, widths))])
    periods = result.periods(widths.size)
    played = np.array([periods[k] for k in sorted(periods)[:3]])
    worst = played[np.abs(played - widths).argmax(axis=0), np.arange(widths.size)]
    print(f"\n{name} frame: channel, asked (us), measured (us, worst of 3 frames), "
          "error (ticks)")
    for ch, (asked, got) in enumerate(zip(widths, worst, strict=True)):
        print(f"  {ch:2d}  {asked:6.0f}  {got:9.4f}  {(got - asked) / 0.5:+.3f}")


def main() -> None:
    why = tools_missing()
    if why is not None:
        raise SystemExit(f"bench_firmware needs avr-gcc and simavr: {why}")
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as folder:
        b = build(Path(folder))
        robot = b.robot
        feet = feet_in_limits(robot, rng, 200)
        legs = np.tile(np.arange(robot.n_legs), 200)
        bench = solve_on_mcu(b, legs, feet.reshape(-1, 3))
        solved = bench[bench[:, 1] > 0, 5]

        frames = [encode_foot_frame(k + 1, f) for k, f in enumerate(feet[:8])]
        foot = run(b, START + 10 * FRAME_CYCLES,
                   [(START + k * FRAME_CYCLES, f) for k, f in enumerate(frames)])
        marks = foot.marks
        per_leg = np.array([b2[0] - a[0] for a, b2 in zip(marks, marks[1:], strict=False)
                            if a[1] == 1 and b2[1] == 2])
        n = robot.n_legs
        ones = [c for c, v in marks if v == 1]
        twos = [c for c, v in marks if v == 2]
        all_legs = np.array([twos[k + n - 1] - ones[k] for k in range(0, len(ones), n)])

        widths = rng.integers(1000, 2001, (10, 15)).astype(float)
        pulses = run(b, START + 11 * FRAME_CYCLES,
                     [(START + k * FRAME_CYCLES, encode_pulse_frame(k + 1, w))
                      for k, w in enumerate(widths)])
        gap = interrupt_lengths(pulses, 18)
        frame_isr = interrupt_lengths(pulses, 17)
        rx = interrupt_lengths(pulses, 25)
        window = (START + 2 * FRAME_CYCLES, START + 10 * FRAME_CYCLES)
        busy = 0
        for vector in (17, 18, 25):
            running = [(c, level) for c, v, kind, level in pulses.interrupts
                       if v == vector and kind == "R"]
            for (s, up), (e, _) in zip(running, running[1:], strict=False):
                if up and window[0] <= s < window[1]:
                    busy += e - s
        free = 1.0 - busy / (window[1] - window[0])
        pin_table(b, "random", rng.integers(1000, 2001, 15).astype(float))
        pin_table(b, "clustered (1 us apart)", 1500.0 + rng.permutation(15))

    frame_cycles = float(np.median(all_legs))
    cpu_hz = free * CLOCK_HZ / frame_cycles
    link_hz = 1.0 / (len(frames[0]) * LINE_BYTE_S)
    rows = [
        ("IK per leg, bench (median / max), cycles",
         f"{np.median(solved):.0f} / {solved.max():.0f}"),
        ("IK per leg in the firmware (median / max), cycles",
         f"{np.median(per_leg):.0f} / {per_leg.max():.0f}"),
        (f"IK all {n} legs of a foot frame (median), cycles",
         f"{frame_cycles:.0f} = {frame_cycles / CLOCK_HZ * 1e3:.2f} ms"),
        ("gap interrupt (min / max), cycles", f"{gap.min()} / {gap.max()}"),
        ("frame interrupt (max), cycles", f"{frame_isr.max()}"),
        ("USART0 receive interrupt (max), cycles", f"{rx.max()}"),
        ("main loop free share of a 20 ms frame (pulse frames at 50 Hz)", f"{free:.1%}"),
        ("foot frames the CPU can solve", f"{cpu_hz:.0f} Hz"),
        (f"foot frames the link carries ({len(frames[0])} B at 115200 baud)",
         f"{link_hz:.0f} Hz"),
        ("update-rate ceiling (min of the two; servos take a pulse every 20 ms)",
         f"{min(cpu_hz, link_hz):.0f} Hz"),
        ("emulator feed pace, cycles per byte", f"{BYTE_CYCLES}"),
    ]
    width = max(len(name) for name, _ in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value}")


if __name__ == "__main__":
    main()
