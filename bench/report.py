"""Print the kinematics benchmark table from a pytest-benchmark JSON file.

Usage (from the repository root)::

    python -m pytest bench/bench_kinematics.py --benchmark-only \
        --benchmark-json=bench-kinematics.json -p no:cacheprovider
    python bench/report.py bench-kinematics.json [--startup] [--asm]

Times are the best (minimum) round of each benchmark; ratios are baseline time
over ``pentapod_kin`` time from the same run, so they survive a noisy machine
better than the absolute figures. ``--startup`` also times fresh processes
doing ``import pentapod_kin; Robot(); inverse(...)`` with an empty Numba cache
directory (cold) and again with the cache it left (warm). ``--asm`` runs
``bench/asm_check.py``: the vector width, packed divisions and square roots,
gathers and calls of each batch kernel and of its bound kernels.

Besides the table of the README it prints each batch kernel, 1 thread and all
threads, as a multiple ("x the bound") of its bound kernels of the same run
(:mod:`pentapod_kin._core._bound`), and one pose through every public call as
a multiple of Pinocchio's forward kinematics from Python.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

#: The bounds of ``pentapod_kin.benchmark.bound_calls``, one pair of columns each.
BOUNDS = ("div+sqrt bound", "arith bound", "stream bound")

STARTUP = (
    "import pentapod_kin as pk; r = pk.Robot(); pk.inverse(r, r.neutral_feet)"
)


def _rows(benchmarks):
    best = {}
    for bench in benchmarks:
        info = bench["extra_info"]
        if "threads" in info or info["op"] == "one pose":
            continue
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


def _bound_table(benchmarks):
    best = {(b["extra_info"]["op"], b["extra_info"]["threads"], b["extra_info"]["impl"]):
            b["stats"]["min"] / b["extra_info"]["poses"] * 1e9
            for b in benchmarks if "threads" in b["extra_info"]}
    header = " | ".join(f"{b}, ns | x the {b}" for b in BOUNDS)
    lines = [f"| kernel | threads | ns per pose | {header} |",
             "|---|---|---:|" + "---:|" * 2 * len(BOUNDS)]
    for (op, threads, impl), ns in sorted(best.items()):
        if impl != "kernel":
            continue
        cells = []
        for bound in BOUNDS:
            b = best.get((op, threads, bound))
            cells += ["", ""] if b is None else [f"{b:.1f}", f"{ns / b:.2f}x"]
        lines.append(f"| {op} | {threads} | {ns:.1f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _one_pose_table(benchmarks):
    best = {b["extra_info"]["impl"]: b["stats"]["min"] for b in benchmarks
            if b["extra_info"]["op"] == "one pose"}
    pin = best.get("pinocchio")
    lines = ["| one pose | us per call | x Pinocchio FK + frames |", "|---|---:|---:|"]
    for impl, t in best.items():
        ratio = f"{t / pin:.2f}x" if pin else "-"
        lines.append(f"| {impl} | {t * 1e6:.2f} | {ratio} |")
    return "\n".join(lines)


def _startup_seconds(env, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", STARTUP], env=env, check=True)
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json_file")
    parser.add_argument("--startup", action="store_true",
                        help="also time fresh processes, cold and warm Numba cache")
    parser.add_argument("--asm", action="store_true",
                        help="also inspect the machine code (bench/asm_check.py)")
    args = parser.parse_args(argv)
    with open(args.json_file) as fh:
        data = json.load(fh)
    info = data.get("machine_info", {})
    # bench/conftest.py adds the family and model numbers; older files name the model only
    cpu = info.get("pentapod_kin", info.get("cpu", {}).get("brand_raw", "unknown CPU"))
    print(f"machine: {cpu}, Python {info.get('python_version', platform.python_version())}; "
          f"run {data.get('datetime', '?')}")
    print(_table(data["benchmarks"]))
    print("\nbatch kernels against their bounds (best of 20 rounds each, same run):")
    print(_bound_table(data["benchmarks"]))
    print("\none pose, best round:")
    print(_one_pose_table(data["benchmarks"]))
    if args.startup:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            cold = _startup_seconds(env, 1)
            warm = _startup_seconds(env, 5)
        print(f"\nfresh process, import + Robot() + inverse once: cold cache {cold:.2f} s, "
              f"warm cache {warm:.2f} s (best of 5)")
    if args.asm:
        print()
        subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "asm_check.py")],
                       check=True)


if __name__ == "__main__":
    main()
