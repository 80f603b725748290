"""Sweeps and tolerance studies on executors: a process pool and a Dask LocalCluster."""

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from distributed import Client, LocalCluster
from numpy.testing import assert_allclose
from scipy import stats

import models
from models.study import tolerance_study

HEIGHTS = np.linspace(0.1, 0.9, 50)


@pytest.fixture(scope="module")
def dask_executor():
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client.get_executor()


@pytest.mark.parametrize("pool", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_executor_sweep_equals_serial(pool):
    ref = models.sweep(HEIGHTS, top="pinned")
    with pool(2) as executor:
        other = models.sweep(HEIGHTS, executor=executor, chunk_size=7, top="pinned")
    assert_allclose(other.deflections, ref.deflections, rtol=1e-12, atol=0)


def test_dask_sweep_equals_serial(dask_executor):
    ref = models.sweep(1.5 * HEIGHTS, n_stages=3)
    other = models.sweep(1.5 * HEIGHTS, executor=dask_executor, chunk_size=9, n_stages=3)
    assert_allclose(other.deflections, ref.deflections, rtol=1e-12, atol=0)


def test_dask_tolerance_study_equals_serial(dask_executor):
    scatter = {"E": stats.norm(70e9, 3e9), "joint_scatter": stats.norm(0, 1e-4)}
    ref = tolerance_study(scatter, 10, seed=3, heights=[0.3, 0.6], chunk_size=10)
    other = tolerance_study(
        scatter, 10, seed=3, heights=[0.3, 0.6], chunk_size=3, executor=dask_executor
    )
    assert_allclose(other.deflections, ref.deflections, rtol=1e-12, atol=0)
    assert_allclose(other.quantiles, ref.quantiles, rtol=1e-12, atol=0)


def test_chunked_serial_sweep_equals_one_batch():
    ref = models.sweep(HEIGHTS)
    assert_allclose(models.sweep(HEIGHTS, chunk_size=8).deflections, ref.deflections, rtol=1e-12)


@pytest.mark.parametrize("show", [True, False])
def test_progress_bar_goes_to_stderr_only_when_asked(capsys, show):
    models.sweep(HEIGHTS, chunk_size=10, progress=show)
    out, err = capsys.readouterr()
    assert out == ""
    assert ("5/5" in err) is show
    assert (err == "") is not show


def test_progress_auto_is_silent_off_a_terminal(capsys):
    models.sweep(HEIGHTS, chunk_size=10)
    assert capsys.readouterr().err == ""
