"""Benchmark of a scissor grid (pytest-benchmark): build + 6x6 compliance at the centre.

Target: median < 0.5 s for 30 x 30 units. ``-k tiny`` runs the 2 x 2 case for CI.
"""

import math

import pytest

from models.builders import grid

SIZES = {"tiny": 2, "10x10": 10, "30x30": 30}
ROUNDS = {"tiny": 20, "10x10": 5, "30x30": 3}


def build_and_solve(size):
    s = grid(size, size, math.radians(90))
    return s.compliance(f"u{size // 2},{size // 2}.a.mid")


@pytest.mark.parametrize("size", SIZES)
def test_grid_compliance(benchmark, size):
    benchmark.group = "grid build + compliance at the centre"
    c = benchmark.pedantic(build_and_solve, args=(SIZES[size],), rounds=ROUNDS[size])
    assert c.shape == (6, 6)
