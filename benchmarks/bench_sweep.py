"""Pose-sweep throughput, single process and on Dask LocalClusters (pytest-benchmark).

Run all: ``python -m pytest benchmarks/bench_sweep.py --benchmark-only``; CI runs
the ``tiny`` cases only (``-k tiny``). Each case records ``poses_per_s`` in
``extra_info`` (``--benchmark-json``); ``100k-dask2`` over ``100k-serial`` is
the 2-worker speed-up of issue 7.

Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which fixes
glibc's mmap threshold at 128 KiB: every batch's temporaries are then mapped
and page-faulted afresh, a third of a worker's time. The clusters here raise
both thresholds to 64 MiB (:data:`WORKER_ENV`), as a deployment should.
"""

import dask
import numpy as np
import pytest
from distributed import Client, LocalCluster

import models

CHUNK = 1000  # heights per task: ~50 ms of work against ~1 ms of scheduling
WORKER_ENV = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": 2**26,
    "distributed.nanny.pre-spawn-environ.MALLOC_MMAP_THRESHOLD_": 2**26,
}


def start_cluster(n_workers):
    with dask.config.set(WORKER_ENV):
        cluster = LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        )
    client = Client(cluster)
    client.run(models.sweep, [0.5])  # import and plan the lift on every worker
    return cluster, client


@pytest.fixture(scope="session")
def dask1():
    cluster, client = start_cluster(1)
    yield client.get_executor(pure=False)  # pure=False: no result reuse between rounds
    client.close()
    cluster.close()


@pytest.fixture(scope="session")
def dask2():
    cluster, client = start_cluster(2)
    yield client.get_executor(pure=False)
    client.close()
    cluster.close()


def _record_rate(benchmark, count: int) -> None:
    """Poses per second in the benchmark's report (no stats with --benchmark-disable)."""
    if benchmark.stats is not None:
        benchmark.extra_info["poses_per_s"] = count / benchmark.stats.stats.median


@pytest.mark.parametrize("count", [pytest.param(30, id="tiny-30"), pytest.param(1000, id="1000")])
def test_sweep_heights(benchmark, count):
    heights = np.linspace(0.1, 0.9, count)
    result = benchmark(models.sweep, heights=heights)
    _record_rate(benchmark, count)
    assert result.deflections.shape == (count, 3, 6)


@pytest.mark.parametrize(
    ("count", "where"),
    [
        pytest.param(4000, "serial", id="tiny-serial"),
        pytest.param(4000, "dask2", id="tiny-dask2"),
        pytest.param(100_000, "serial", id="100k-serial"),
        pytest.param(100_000, "dask1", id="100k-dask1"),
        pytest.param(100_000, "dask2", id="100k-dask2"),
    ],
)
def test_large_sweep(benchmark, request, count, where):
    heights = np.linspace(0.1, 0.9, count)
    executor = None if where == "serial" else request.getfixturevalue(where)
    result = benchmark.pedantic(
        models.sweep,
        kwargs={"heights": heights, "executor": executor, "chunk_size": CHUNK},
        rounds=5,
        iterations=1,
        warmup_rounds=1,
    )
    _record_rate(benchmark, count)
    assert result.deflections.shape == (count, 3, 6)
