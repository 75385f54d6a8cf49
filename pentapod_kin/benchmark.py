"""Timings of the hot path beside slow baselines, for ``pentapod-kin bench``.

Every figure is measured in the same run as its baselines
(:mod:`pentapod_kin.baselines`: the same equations vectorised with NumPy, and a
plain-Python per-leg loop), so the ratios hold on a noisy shared machine better
than the absolute times; :mod:`pentapod_kin.native` adds a C loop of the same
equations where a C compiler is present. Each timing is the best of several rounds, each round
long enough to average out the timer. ``bench/`` holds the pytest-benchmark
suites that guard the same figures.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any, TextIO

import numpy as np

from ._core import _bound, _kernels
from ._core._config import VECTOR_BITS
from .baselines import NumpyKinematics, PythonKinematics
from .kinematics import forward, in_workspace, inverse
from .robot import Robot

__all__ = [
    "Machine",
    "Timing",
    "benchmark_angles",
    "best_time",
    "kinematics_timings",
    "single_pose_timings",
    "BOUNDS",
    "bound_calls",
    "bound_timings",
    "bound_table",
    "control_cycle_time",
    "machine",
    "report",
]

#: The servo frame of the report: 50 Hz.
SERVO_FRAME_S = 0.020


@dataclass(frozen=True)
class Timing:
    """Best time of one call of ``impl`` doing ``op`` on ``poses`` poses."""

    op: str
    poses: int
    impl: str
    seconds: float

    @property
    def ns_per_pose(self) -> float:
        """Nanoseconds per pose."""
        return self.seconds / self.poses * 1e9

    @property
    def poses_per_second(self) -> float:
        """Poses per second."""
        return self.poses / self.seconds


@dataclass(frozen=True)
class Machine:
    """The CPU a timing was taken on, as a benchmark report names it.

    Two machines with the same model name can differ 2-3x on one kernel: the
    development VMs all call themselves "AMD EPYC", and only the family and
    model numbers tell a Zen 4 (family 25) from a Zen 5 (family 26), whose
    512-bit divider does twice the work a cycle. So a report gives those
    numbers and the vector instructions the CPU has beside the model name.

    Attributes
    ----------
    model_name : str
        The CPU's model name (``lscpu``'s "Model name").
    vendor : str
        ``vendor_id`` (``"AuthenticAMD"``, ``"GenuineIntel"``), or ``""``.
    family, model, stepping : int or None
        The CPU's family, model and stepping numbers (None where unknown).
    logical_cpus : int
    simd : str
        The widest vector extension it has: ``"AVX-512"``, ``"AVX2"``,
        ``"AVX"``, ``"SSE2"`` or ``"unknown"``.
    vector_bits : int or None
        The vector width the batch kernels get there: the widest the CPU has,
        at most the 512 bits they ask LLVM for (``bench/asm_check.py`` shows
        the width the compiled loops really use).
    """

    model_name: str
    vendor: str
    family: int | None
    model: int | None
    stepping: int | None
    logical_cpus: int
    simd: str
    vector_bits: int | None

    def __str__(self) -> str:
        numbers = " ".join(f"{name} {value}" for name, value in (
            ("family", self.family), ("model", self.model), ("stepping", self.stepping))
            if value is not None)
        ident = " ".join(part for part in (self.vendor, numbers) if part)
        width = "" if self.vector_bits is None else f", {self.vector_bits}-bit kernel vectors"
        return (f"{self.model_name}{f' ({ident})' if ident else ''}, "
                f"{self.logical_cpus} logical CPUs, {self.simd}{width}")


#: Vector extensions by the ``/proc/cpuinfo`` flag that shows them, widest first,
#: with the vector width each gives double-precision code.
_SIMD_FLAGS = (("avx512f", "AVX-512", 512), ("avx2", "AVX2", 256), ("avx", "AVX", 256),
               ("sse2", "SSE2", 128))

#: Read at most this much of ``/proc/cpuinfo`` (its first processor comes first).
_CPUINFO_BYTES = 1 << 16


def _cpuinfo() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            return fh.read(_CPUINFO_BYTES)
    except OSError:
        return ""


def machine(cpuinfo: str | None = None) -> Machine:
    r"""Return the :class:`Machine` this process runs on.

    Parameters
    ----------
    cpuinfo : str, optional
        Text in the format of Linux's ``/proc/cpuinfo``; by default that file
        is read (elsewhere, or where it cannot be read, the fields it would
        give are ``platform.processor()`` and None).

    Returns
    -------
    Machine

    Raises
    ------
    TypeError
        If ``cpuinfo`` is neither a str nor None.

    Examples
    --------
    >>> from pentapod_kin.benchmark import machine
    >>> m = machine("vendor_id : AuthenticAMD\ncpu family : 26\nmodel : 2\n"
    ...             "model name : AMD EPYC\nflags : sse2 avx2 avx512f\n")
    >>> (m.family, m.simd, m.vector_bits)
    (26, 'AVX-512', 512)
    """
    if cpuinfo is not None and not isinstance(cpuinfo, str):
        raise TypeError(f"cpuinfo must be a str (the text of /proc/cpuinfo) or None, got "
                        f"{type(cpuinfo).__name__}")
    text = _cpuinfo() if cpuinfo is None else cpuinfo
    fields: dict[str, str] = {}
    for line in text.splitlines():
        if not line.strip():
            if fields:
                break  # the first processor's block is enough
            continue
        key, sep, value = line.partition(":")
        if sep:
            fields.setdefault(key.strip(), value.strip())

    def number(key: str) -> int | None:
        value = fields.get(key, "")
        return int(value) if value.isdigit() and len(value) < 6 else None

    flags = set(fields.get("flags", "").split())
    simd, bits = next(((name, width) for flag, name, width in _SIMD_FLAGS if flag in flags),
                      ("unknown", None))
    return Machine(
        model_name=fields.get("model name") or platform.processor() or "unknown CPU",
        vendor=fields.get("vendor_id", ""),
        family=number("cpu family"),
        model=number("model"),
        stepping=number("stepping"),
        logical_cpus=os.cpu_count() or 1,
        simd=simd,
        vector_bits=None if bits is None else min(bits, VECTOR_BITS),
    )


def best_time(fn: Callable[[], object], round_s: float = 0.05, rounds: int = 5) -> float:
    """Best mean time of ``fn()`` over ``rounds`` rounds of about ``round_s`` each, seconds."""
    fn()  # warm up (compilation, caches)
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-9)
    calls = max(1, int(round_s / once))
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def benchmark_angles(robot: Robot, poses: int, seed: int = 0) -> np.ndarray:
    """Joint angles of the benchmarks, shape ``(poses, n_legs, 3)``.

    Drawn uniformly in the inner 90% of every joint range, as
    :mod:`pentapod_kin.native` does; their feet are mostly reachable,
    some not (so the ``ok`` mask matters).
    """
    lim = robot.joint_limits
    rng = np.random.default_rng(seed)
    u = 0.05 + 0.9 * rng.uniform(size=(poses, robot.n_legs, 3))
    return lim[..., 0] + u * (lim[..., 1] - lim[..., 0])


def kinematics_timings(robot: Robot, sizes: tuple[int, ...], python_max: int,
                       round_s: float) -> list[Timing]:
    """Time inverse, forward and in_workspace against both baselines at each batch size."""
    numpy_k, python_k = NumpyKinematics(robot), PythonKinematics(robot)
    out: list[Timing] = []
    for poses in sizes:
        feet = forward(robot, benchmark_angles(robot, poses))
        angles = np.nan_to_num(inverse(robot, feet)[0])
        calls: dict[str, tuple[Callable[[], object], Callable[[Any], object],
                                Callable[[Any], object], np.ndarray]] = {
            "inverse": (partial(inverse, robot, feet), numpy_k.inverse, python_k.inverse, feet),
            "forward": (partial(forward, robot, angles), numpy_k.forward, python_k.forward,
                        angles),
            "in_workspace": (partial(in_workspace, robot, feet), numpy_k.in_workspace,
                             python_k.in_workspace, feet),
        }
        for op, (ours, numpy_fn, python_fn, data) in calls.items():
            out.append(Timing(op, poses, "pentapod_kin", best_time(ours, round_s)))
            out.append(Timing(op, poses, "numpy", best_time(partial(numpy_fn, data), round_s)))
            if poses <= python_max:
                out.append(Timing(op, poses, "python", best_time(
                    partial(python_fn, data), round_s, rounds=3)))
    return out


def bound_calls(robot: Robot, poses: int) -> dict[tuple[str, str], dict[str, Callable[[], None]]]:
    """Each batch kernel and its bound kernels on the same arrays, 1 thread and all threads.

    Keys are ``(op, threads)`` with ``threads`` ``"1"`` or ``"all"``; values map
    ``"kernel"``, ``"div+sqrt bound"`` (inverse and in_workspace only),
    ``"arith bound"`` and ``"stream bound"`` to calls without arguments. The kernels are called
    directly (no wrapper), the bounds on the flat views of the same arrays
    (:mod:`pentapod_kin._core._bound`).
    """
    k, b, p = _kernels, _bound, robot._params
    angles = np.nan_to_num(benchmark_angles(robot, poses))
    feet = forward(robot, angles)
    out, ok = np.empty_like(feet), np.empty(feet.shape[:-1], dtype=np.bool_)
    angles.flags.writeable = feet.flags.writeable = False  # as the wrappers pass input
    src, dst, mask = feet.reshape(-1), out.reshape(-1), ok.reshape(-1)
    calls = {}
    for threads, par in (("1", ""), ("all", "_parallel")):
        def run(module: Any, name: str, *args: Any, par: str = par) -> Callable[[], Any]:
            return partial(getattr(module, name + par), *args)
        calls["inverse", threads] = {
            "kernel": run(k, "inverse_kernel", feet, p, out, ok),
            "div+sqrt bound": run(b, "divsqrt_angles", src, dst, mask),
            "arith bound": run(b, "arith_angles", src, dst, mask),
            "stream bound": run(b, "stream_angles", src, dst, mask),
        }
        calls["in_workspace", threads] = {
            "kernel": run(k, "workspace_kernel", feet, p, ok),
            "div+sqrt bound": run(b, "divsqrt_mask", src, mask),
            "arith bound": run(b, "arith_mask", src, mask),
            "stream bound": run(b, "stream_mask", src, mask),
        }
        calls["forward", threads] = {
            "kernel": run(k, "forward_kernel", angles, p, out),
            "arith bound": run(b, "arith_feet", src, dst),
            "stream bound": run(b, "stream_feet", src, dst),
        }
    return calls


#: The bounds of :func:`bound_calls`, in the columns of the bound tables.
BOUNDS = ("div+sqrt bound", "arith bound", "stream bound")
_BOUND_HEADER = "| kernel | threads | ns per pose | " + " | ".join(
    f"{b}, ns | x the {b}" for b in BOUNDS) + " |"


def bound_timings(robot: Robot, poses: int, round_s: float) -> list[Timing]:
    """Time every call of :func:`bound_calls`; ``impl`` is ``"<name>, <threads> thread(s)"``."""
    out = []
    for (op, threads), calls in bound_calls(robot, poses).items():
        for name, fn in calls.items():
            out.append(Timing(op, poses, f"{name}, {threads} threads",
                              best_time(fn, round_s, rounds=7)))
    return out


def bound_table(timings: list[Timing]) -> list[str]:
    """Markdown rows: each kernel's ns per pose and its multiple of each bound.

    ``timings`` are those of :func:`bound_timings`.
    """
    best = {(t.op, t.impl): t for t in timings}
    lines = [_BOUND_HEADER, "|---|---|---:|" + "---:|" * 2 * len(BOUNDS)]
    for t in timings:
        name, threads = t.impl.split(", ")
        if name != "kernel":
            continue
        cells = []
        for bound in BOUNDS:
            b = best.get((t.op, f"{bound}, {threads}"))
            cells += ["", ""] if b is None else [f"{b.ns_per_pose:.1f}",
                                                 f"{t.seconds / b.seconds:.2f}x"]
        lines.append(f"| {t.op} | {threads.removesuffix(' threads')} | {t.ns_per_pose:.1f} | "
                     + " | ".join(cells) + " |")
    return lines


def single_pose_timings(robot: Robot, round_s: float) -> list[Timing]:
    """One ``(n_legs, 3)`` pose through the public inverse, with and without ``out=``."""
    pose = np.ascontiguousarray(robot.neutral_feet)
    angles = np.empty_like(pose)
    ok = np.empty(robot.n_legs, dtype=bool)
    python_k = PythonKinematics(robot)
    pose_list = pose.tolist()
    return [
        Timing("single pose", 1, "pentapod_kin", best_time(lambda: inverse(robot, pose),
                                                           round_s)),
        Timing("single pose", 1, "pentapod_kin out=", best_time(
            lambda: inverse(robot, pose, out=(angles, ok)), round_s)),
        Timing("single pose", 1, "python", best_time(lambda: python_k.solve_pose(pose_list),
                                                     round_s)),
    ]


def control_cycle_time(robot: Robot, round_s: float, dt: float = 0.02) -> float:
    """Seconds of one control tick: planner step, servo pulses, two-timer schedule."""
    from .gait import Planner
    from .servo import ServoMap, two_timer_schedule

    planner = Planner(robot, dt)
    servos = ServoMap(robot)
    command = (0.1, 0.0, 0.2)
    for _ in range(50):  # get past the first steps into a steady walk
        planner.step(command)

    def tick() -> None:
        state = planner.step(command)
        two_timer_schedule(servos.channel_pulses_us(state.angles))

    return best_time(tick, round_s)


def report(robot: Robot | None = None, quick: bool = False, file: TextIO = sys.stdout) -> None:
    """Print the benchmark table.

    Parameters
    ----------
    robot : Robot, optional
        Default: the report's robot.
    quick : bool, default False
        Smaller batches and shorter rounds (well under 30 s).
    file : text stream, default stdout
    """
    robot = Robot() if robot is None else robot
    print(f"machine: {machine()}", file=file)
    sizes = (1, 100, 10_000) if quick else (1, 100, 10_000, 200_000)
    round_s = 0.01 if quick else 0.1
    timings = kinematics_timings(robot, sizes, python_max=100 if quick else 10_000,
                                 round_s=round_s)
    timings += single_pose_timings(robot, round_s)
    best = {(t.op, t.poses, t.impl): t for t in timings}
    print("| call | poses | implementation | poses/s | ns per pose | vs NumPy | vs plain Python |",
          file=file)
    print("|---|---:|---|---:|---:|---:|---:|", file=file)
    for t in timings:
        ratios = []
        for base in ("numpy", "python"):
            b = best.get((t.op, t.poses, base))
            ratios.append("" if b is None or t.impl in ("numpy", "python")
                          else f"{b.seconds / t.seconds:.1f}x")
        print(f"| {t.op} | {t.poses:,} | {t.impl} | {t.poses_per_second:,.0f} | "
              f"{t.ns_per_pose:,.0f} | {ratios[0]} | {ratios[1]} |", file=file)
    print("\nsingle pose: one (n_legs, 3) pose per call, as a control loop makes; "
          "'pentapod_kin' allocates its outputs each call, 'pentapod_kin out=' writes into "
          "arrays allocated once (inverse(robot, feet, out=(angles, ok))), 'python' is the "
          "plain-Python per-leg loop.", file=file)
    from .native import compare

    print(f"\nagainst a C loop of the same equations ({sizes[-1]:,} poses):", file=file)
    compare(robot, poses=sizes[-1], round_s=round_s, file=file)
    poses = 10_000 if quick else 200_000
    print(f"\nbatch kernels against their bounds ({poses:,} poses, best of 7 rounds; a bound "
          "does the kernel's divisions and square roots, or those and its multiplies and adds "
          "(arith), or only moves its bytes):", file=file)
    for line in bound_table(bound_timings(robot, poses, round_s)):
        print(line, file=file)
    cycle = control_cycle_time(robot, round_s)
    print(f"\ncontrol cycle (planner step + servo pulses + two-timer schedule): "
          f"{cycle * 1e6:.1f} us; servo update-rate ceiling {1 / cycle:,.0f} Hz, "
          f"{SERVO_FRAME_S / cycle:.0f} cycles per 20 ms servo frame", file=file)
