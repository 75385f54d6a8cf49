"""Print the kinematics benchmark table from a pytest-benchmark JSON file.

Usage (from the repository root)::

    python -m pytest bench/bench_kinematics.py --benchmark-only \
        --benchmark-json=bench-kinematics.json -p no:cacheprovider
    python bench/report.py bench-kinematics.json [--startup] [--asm]

Times are the best (minimum) round of each benchmark; ratios are baseline time
over ``pentapod_kin`` time from the same run, so they survive a noisy machine
better than the absolute figures. ``--startup`` also times fresh processes
doing ``import pentapod_kin; Robot(); inverse(...)`` with an empty Numba cache
directory (cold) and again with the cache it left (warm). ``--asm`` compiles
the batch kernels afresh and counts their packed (SIMD) divisions, square roots
and FMAs: the evidence that the loop vectorised.
"""

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time

STARTUP = (
    "import pentapod_kin as pk; r = pk.Robot(); pk.inverse(r, r.neutral_feet)"
)


def _rows(benchmarks):
    best = {}
    for bench in benchmarks:
        info = bench["extra_info"]
        best[(info["op"], info["poses"], info["impl"])] = bench["stats"]["min"]
    keys = sorted({(op, poses) for op, poses, _ in best}, key=lambda k: (k[0], k[1]))
    for op, poses in keys:
        impls = {impl: t for (o, p, impl), t in best.items() if (o, p) == (op, poses)}
        for impl in sorted(i for i in impls if i.startswith("pentapod_kin")):
            t = impls[impl]
            ratios = [impls[base] / t if base in impls else float("nan")
                      for base in ("numpy", "python", "c")]
            yield op, poses, impl, t, ratios


def _table(benchmarks):
    lines = [
        "| call | poses | pentapod_kin | poses/s | ns per pose | vs NumPy | vs plain Python "
        "| vs C loop |",
        "|---|---:|---|---:|---:|---:|---:|---:|",
    ]
    for op, poses, impl, t, (vs_numpy, vs_python, vs_c) in _rows(benchmarks):
        variant = impl.removeprefix("pentapod_kin").strip() or "-"
        lines.append(
            f"| {op} | {poses:,} | {variant} | {poses / t:,.0f} | {t / poses * 1e9:,.1f} | "
            f"{vs_numpy:.1f}x | {vs_python:.1f}x | "
            + ("-" if vs_c != vs_c else f"{vs_c:.2f}x") + " |"
        )
    return "\n".join(lines)


def _startup_seconds(env, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", STARTUP], env=env, check=True)
        times.append(time.perf_counter() - start)
    return min(times)


def _vector_ops():
    import numpy as np
    from numba import njit

    import pentapod_kin as pk
    from pentapod_kin._core import _kernels

    robot = pk.Robot()
    feet = np.ascontiguousarray(pk.forward(robot, np.zeros((300, robot.n_legs, 3))))
    mask = np.empty(feet.shape[:-1], dtype=bool)
    calls = {
        "inverse_kernel": (feet, robot._params, np.empty_like(feet), mask),
        "workspace_kernel": (feet, robot._params, mask),
        "forward_kernel": (feet, robot._params, np.empty_like(feet)),
    }
    patterns = {
        "packed div": r"vdivpd\s+[^\n]*%[yz]mm",
        "packed sqrt": r"vsqrtpd\s+[^\n]*%[yz]mm",
        "packed fma": r"vfmadd\w*pd\s+[^\n]*%[yz]mm",
        "zmm/ymm instructions": r"^\s+v\w+\s+[^\n]*%[yz]mm",
    }
    for name, args in calls.items():
        kernel = getattr(_kernels, name)
        # cached code cannot be inspected: compile a copy without the cache
        options = {k: v for k, v in kernel.targetoptions.items() if k != "nopython"}
        fresh = njit(**{**options, "cache": False})(kernel.py_func)
        fresh(*args)
        asm = fresh.inspect_asm(fresh.signatures[0])
        counts = ", ".join(f"{label} {len(re.findall(p, asm, re.M))}"
                           for label, p in patterns.items())
        print(f"{name}: {counts}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json_file")
    parser.add_argument("--startup", action="store_true",
                        help="also time fresh processes, cold and warm Numba cache")
    parser.add_argument("--asm", action="store_true",
                        help="also count the SIMD instructions of the batch kernels")
    args = parser.parse_args(argv)
    with open(args.json_file) as fh:
        data = json.load(fh)
    machine = data.get("machine_info", {})
    print(f"machine: {machine.get('cpu', {}).get('brand_raw', platform.processor())}, "
          f"{os.cpu_count()} logical CPUs, Python {platform.python_version()}; "
          f"run {data.get('datetime', '?')}")
    print(_table(data["benchmarks"]))
    if args.startup:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            cold = _startup_seconds(env, 1)
            warm = _startup_seconds(env, 5)
        print(f"\nfresh process, import + Robot() + inverse once: cold cache {cold:.2f} s, "
              f"warm cache {warm:.2f} s (best of 5)")
    if args.asm:
        print()
        _vector_ops()


if __name__ == "__main__":
    main()
