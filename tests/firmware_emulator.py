"""Build the generated firmware and run it in simavr through tests/firmware_harness.c.

Shared by ``tests/test_firmware.py`` and ``bench/bench_firmware.py``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import pentapod_kin as pk
from pentapod_kin.firmware import write_project

#: CPU cycles per second of the emulated ATmega2560.
CLOCK_HZ = 16_000_000
#: Cycles of one 20 ms servo frame.
FRAME_CYCLES = 320_000
#: Cycles of one 0.5 us timer tick.
TICK_CYCLES = 8
#: Cycles per byte as the harness feeds them (simavr's UART pace).
BYTE_CYCLES = 1496
#: The harness's C source.
HARNESS_SOURCE = Path(__file__).with_name("firmware_harness.c")
#: Maximum flash and RAM of the ATmega2560, bytes.
FLASH_BYTES = 256 * 1024
RAM_BYTES = 8 * 1024

_TOOLS = ("avr-gcc", "avr-size", "avr-nm", "make", "gcc", "pkg-config")


def tools_missing() -> str | None:
    """Why the firmware cannot be built and emulated here, or None."""
    missing = [tool for tool in _TOOLS if shutil.which(tool) is None]
    if missing:
        return f"missing {', '.join(missing)}"
    probe = subprocess.run(["pkg-config", "--exists", "simavr"], check=False)
    if probe.returncode != 0:
        return "pkg-config does not find simavr (libsimavr-dev)"
    return None


@dataclass
class Build:
    """A built firmware project and the harness that runs it."""

    folder: Path
    elf: Path
    ikbench: Path
    harness: Path
    size: dict[str, int]
    robot: pk.Robot
    servo_map: pk.servo.ServoMap

    @property
    def flash_bytes(self) -> int:
        """Flash used: code and initialised data."""
        return self.size["text"] + self.size["data"]

    @property
    def ram_bytes(self) -> int:
        """Static RAM used: initialised and zeroed data (the stack comes on top)."""
        return self.size["data"] + self.size["bss"]

    def symbol(self, name: str, elf: Path | None = None) -> int:
        """Data-space address of a variable in the ELF."""
        out = subprocess.run(["avr-nm", str(elf or self.elf)], check=True,
                             capture_output=True, text=True).stdout
        for line in out.splitlines():
            parts = line.split()
            if parts[-1] == name:
                return int(parts[0], 16) & 0xFFFF
        raise KeyError(name)


def build(folder: Path, robot: pk.Robot | None = None,
          servo_map: pk.servo.ServoMap | None = None) -> Build:
    """Generate, make and measure the firmware in ``folder``; compile the harness."""
    robot = robot or pk.Robot()
    servo_map = servo_map or pk.servo.ServoMap(robot)
    write_project(robot, servo_map, folder)
    env = {**os.environ, "MAKEFLAGS": ""}
    subprocess.run(["make", "-s", "-C", str(folder), "firmware.elf", "ikbench.elf"],
                   check=True, capture_output=True, env=env)
    text = subprocess.run(["avr-size", str(folder / "firmware.elf")], check=True,
                          capture_output=True, text=True).stdout.splitlines()
    size = dict(zip(text[0].split()[:3], map(int, text[1].split()[:3]), strict=True))
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "simavr"], check=True,
                           capture_output=True, text=True).stdout.split()
    harness = folder / "harness"
    subprocess.run(["gcc", "-O2", "-o", str(harness), str(HARNESS_SOURCE), *flags, "-lelf"],
                   check=True, capture_output=True)
    return Build(folder, folder / "firmware.elf", folder / "ikbench.elf", harness, size,
                 robot, servo_map)


@dataclass
class Run:
    """What one emulator run printed, parsed."""

    edges: list[list[tuple[int, int]]] = field(default_factory=lambda: [[] for _ in range(15)])
    marks: list[tuple[int, int]] = field(default_factory=list)
    interrupts: list[tuple[int, int, str, int]] = field(default_factory=list)
    ik: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))

    def pulses(self, channel: int) -> list[tuple[int, int]]:
        """``(rise cycle, high cycles)`` of every whole pulse on ``channel``."""
        e = self.edges[channel]
        return [(e[i][0], e[i + 1][0] - e[i][0]) for i in range(len(e) - 1)
                if e[i][1] == 1 and e[i + 1][1] == 0]

    def periods(self, n_channels: int) -> dict[int, np.ndarray]:
        """High time in microseconds of each channel (NaN: no pulse) by frame index."""
        out: dict[int, np.ndarray] = {}
        for ch in range(n_channels):
            for rise, high in self.pulses(ch):
                k = rise // FRAME_CYCLES
                out.setdefault(k, np.full(n_channels, np.nan))[ch] = high / TICK_CYCLES / 2
        return dict(sorted(out.items()))


def run(b: Build, cycles: int, chunks: list[tuple[int, bytes]] = (),
        elf: Path | None = None, poses: Path | None = None) -> Run:
    """Run ``elf`` (the firmware) for ``cycles``, feeding ``(start cycle, bytes)`` chunks."""
    args = [str(b.harness), str(elf or b.elf), str(cycles)]
    if chunks:
        feed = b.folder / "bytes.txt"
        feed.write_text("".join(f"{start} {data.hex()}\n" for start, data in chunks if data))
        args.append(str(feed))
    else:
        args.append("-")
    if poses is not None:
        names = ("bench_in", "bench_out", "bench_leg", "bench_ok", "bench_go")
        args += [str(poses), *(hex(b.symbol(n, b.ikbench)) for n in names)]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    result = Run()
    ik = []
    for line in out.splitlines():
        kind, *rest = line.split()
        if kind == "E":
            result.edges[int(rest[1])].append((int(rest[0]), int(rest[2])))
        elif kind == "G":
            result.marks.append((int(rest[0]), int(rest[1])))
        elif kind == "I":
            result.interrupts.append((int(rest[0]), int(rest[1]), rest[2], int(rest[3])))
        elif kind == "K":
            ik.append([float(v) for v in rest])
    result.ik = np.array(ik).reshape(-1, 6)
    return result


def solve_on_mcu(b: Build, legs: np.ndarray, feet: np.ndarray) -> np.ndarray:
    """The IK bench's ``(leg, ok, theta, phi, alpha, cycles)`` for each float32 foot."""
    poses = b.folder / "poses.txt"
    poses.write_text("".join(f"{int(leg)} {float(p[0])!r} {float(p[1])!r} {float(p[2])!r}\n"
                             for leg, p in zip(legs, feet, strict=True)))
    return run(b, 2_000_000_000, elf=b.ikbench, poses=poses).ik
