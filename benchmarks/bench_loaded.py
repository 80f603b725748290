"""Loaded-mode benchmarks (pytest-benchmark): the double pantograph under its payload.

Issue 17's targets: the equilibrium at 0.5 of the critical payload with the
tangent there under 10 ms; the critical payload under 50 ms; a loaded sweep
of the 30 paper heights under 0.2 s; a 1000-stage lift's equilibrium under
3 s. CI runs the ``tiny`` cases (``-k tiny``). Measured figures are in
benchmarks/README.md.
"""

import numpy as np
import pytest

import models

DOWN = {"ee": [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]}


@pytest.mark.parametrize("n_stages", [pytest.param(2, id="tiny"), pytest.param(10, id="10")])
def test_equilibrium_at_half_the_critical_payload(benchmark, n_stages):
    height = 0.25 * n_stages
    payload = 0.5 * models.scissor_lift(n_stages, height).critical_load(DOWN).factor

    def run():
        s = models.scissor_lift(n_stages, height)
        state = s.equilibrium({"ee": [0.0, 0.0, -payload, 0.0, 0.0, 0.0]}).final
        return state.stiffness("ee")

    assert np.all(np.isfinite(benchmark(run)))


@pytest.mark.parametrize("height", [pytest.param(0.5, id="tiny"), pytest.param(0.1, id="0.1")])
def test_critical_payload(benchmark, height):
    def run():
        return models.scissor_lift(height=height).critical_load(DOWN).factor

    assert benchmark(run) > 0


@pytest.mark.parametrize("n_heights", [pytest.param(2, id="tiny"), pytest.param(30, id="30")])
def test_loaded_sweep(benchmark, n_heights):
    """``models.loaded_sweep`` under 40 N (below every height's critical payload, so that each
    height traces its critical payload, its linear buckling and the equilibrium)."""
    heights = models.PAPER_HEIGHTS if n_heights == 30 else np.array([0.3, 0.6])
    result = benchmark.pedantic(
        models.loaded_sweep, args=(40.0,), kwargs={"heights": heights}, rounds=3, iterations=1
    )
    assert not result.beyond.any()


def test_long_lift_equilibrium(benchmark):
    """A 1000-stage lift (H = 250 m, h/l = 0.5) under 0.01 N at ee, built and solved: about
    0.18 of its critical payload (5.31 N at 100 stages, falling as n^-1.97 from 20 stages:
    ~0.057 N), a sag of 19.8 m."""

    def run():
        s = models.scissor_lift(1000, 250.0)
        return s.equilibrium({"ee": [0.0, 0.0, -0.01, 0.0, 0.0, 0.0]}).final.deflection("ee")

    assert benchmark.pedantic(run, rounds=3, iterations=1)[2] < 0
