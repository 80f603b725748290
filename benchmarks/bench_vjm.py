"""Benchmarks of the VJM comparators (pytest-benchmark).

Targets: classic VJM for the paper's 30 heights in under 10 ms (median); the
loop-closed VJM within 3x of msa_core's stiffness on the same structure. The
``size`` parameters let CI run a tiny case (``-k tiny``) so they cannot rot.
"""

import numpy as np
import pytest

import models
import vjm

HEIGHTS = {"tiny": 2, "paper": 30}
LIFT_STAGES = {"tiny": 1, "paper": 2}


@pytest.mark.parametrize("size", HEIGHTS)
def test_classic_vjm_heights(benchmark, size):
    heights = np.linspace(0.1, 0.9, HEIGHTS[size])
    kc = benchmark(vjm.paper_stiffness, heights)
    assert kc.shape == (len(heights), 6, 6)


def _fresh(n_stages):
    # msa_core caches its factorisation in the structure: time every round from a new one.
    return (models.scissor_lift(n_stages, 0.25 * n_stages, top="pinned"),), {}


@pytest.mark.parametrize("size", LIFT_STAGES)
@pytest.mark.parametrize("method", ["loop_vjm", "msa"])
def test_lift_stiffness(benchmark, size, method):
    compute = {
        "loop_vjm": lambda s: vjm.loop_stiffness(s, "ee"),
        "msa": lambda s: s.stiffness("ee"),
    }[method]
    benchmark.group = f"lift stiffness, {LIFT_STAGES[size]} stage(s)"
    k = benchmark.pedantic(compute, setup=lambda: _fresh(LIFT_STAGES[size]), rounds=50)
    assert k.shape == (6, 6)
