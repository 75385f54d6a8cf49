"""Design-sweep throughput: designs per second in-process and on a two-worker
local Dask cluster.

The sweep is a 3 x 2 grid of (femur, tibia) around the default robot with the
default metrics: per design the static metrics and, in each of three headings,
a ramp of about eleven 20 s planner walks (``design.max_sustained_speed``). The baseline in the same
run is the in-process sweep; the cluster figure is compared with it. Both are warmed
up outside the timing (Numba compiles or loads its cached kernels), and the
cluster (``processes=True``, one thread per worker) is started outside it, as
a long-lived cluster would be.
Two workers can at best halve the time, and only on an otherwise idle machine
with two free cores.

Run from the repository root::

    python -m pytest bench/bench_design.py -p no:cacheprovider -s
"""

import numpy as np
import pytest

from pentapod_kin import design

distributed = pytest.importorskip("distributed")

AXES = {"femur": [0.065, 0.075, 0.085], "tibia": [0.12, 0.14]}
N_DESIGNS = int(np.prod([len(v) for v in AXES.values()]))
ROUNDS = 2

#: Designs per second of each variant measured in this run.
_RATES = {}

#: The in-process sweep's results, which the cluster's must equal.
_RESULTS = {}


def _record(benchmark, name, capsys):
    if benchmark.stats is None:  # --benchmark-disable
        return
    rate = N_DESIGNS / benchmark.stats.stats.median
    _RATES[name] = rate
    benchmark.extra_info["designs_per_second"] = rate
    line = f"{name}: {rate:.2f} designs/s ({N_DESIGNS} designs, median of {ROUNDS})"
    baseline = _RATES.get("in-process")
    if baseline is not None and name != "in-process":
        line += f"; {rate / baseline:.2f}x the in-process rate"
    with capsys.disabled():
        print(f"\n{line}")


def warm_up():
    """Compile (or load) every kernel a sweep uses: one short design, one heading."""
    design.sweep(axes={"femur": [0.075]}, headings=[0.0], duration=1.0)


def test_sweep_in_process(benchmark, capsys):
    warm_up()
    _RESULTS["in-process"] = benchmark.pedantic(design.sweep, kwargs={"axes": AXES},
                                                rounds=ROUNDS)
    _record(benchmark, "in-process", capsys)


def test_sweep_on_two_workers(benchmark, capsys):
    with (distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                   dashboard_address=":0") as cluster,
          distributed.Client(cluster) as client):
        kwargs = {"axes": AXES, "client": client, "chunk_size": 1}
        client.run(warm_up)  # on every worker
        results = benchmark.pedantic(design.sweep, kwargs=kwargs, rounds=ROUNDS)
    expected = _RESULTS.get("in-process")
    if expected is None:  # this test run alone
        expected = design.sweep(axes=AXES)
    np.testing.assert_array_equal(results, expected)
    _record(benchmark, "2-worker LocalCluster", capsys)
