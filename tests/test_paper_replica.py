"""The paper's literal MSA system (benchmarks/paper_replica.py) against its published table.

Dense pinv on that system is round-off at the low heights: the system has
condition ~1e10 and is inconsistent, so its least-squares answer moves with
the BLAS kernel. Measured with numpy 2.4 / OpenBLAS 0.3.31, the count of
heights within 3 % of the table is 26 (SkylakeX kernel, the default here),
27 (Nehalem, SandyBridge) or 28 (Prescott, Haswell, Zen), and every miss is at
H < 0.29 m (indices 0, 4, 5, 6). The tests assert what holds on all of them.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
replica = importlib.import_module("benchmarks.paper_replica")

HEIGHTS = np.linspace(0.1, 0.9, 30)
Y_LOAD = np.array([0.0, 100.0, 0.0, 0.0, 0.0, 0.0])
RTOL = 0.03
MIN_MATCHING = 26
"""Heights within RTOL of the table, of 30; the worst BLAS kernel measured gives 26."""
STABLE_FROM = 0.29
"""From this height (m) up, every kernel measured matches the table within RTOL."""


@pytest.fixture(scope="module")
def relative_error():
    table = np.loadtxt(Path(__file__).parent / "data" / "paper_msa_deflection_y.txt")
    ours = np.array([replica.paper_deflection(h, Y_LOAD) for h in HEIGHTS])
    return np.abs(ours - table) / table


def test_matches_the_published_table(relative_error, record_property):
    matching = int(np.count_nonzero(relative_error <= RTOL))
    record_property("heights_within_3_percent", matching)
    print(f"paper replica: {matching} of {len(HEIGHTS)} heights within 3 % of the table")
    assert matching >= MIN_MATCHING, relative_error.round(3).tolist()
    stable = HEIGHTS >= STABLE_FROM
    assert relative_error[stable].max() <= RTOL, relative_error[stable].round(3).tolist()


def test_shape_and_rank():
    """288 x 252, rank 250: the y-rotations of nodes 19 and e appear in no row."""
    matrix, rhs = replica.paper_system(0.5, Y_LOAD)
    assert matrix.shape == (288, 252) and rhs.shape == (288,)
    assert np.linalg.matrix_rank(matrix) == 250
    t = 6 * replica.N_NODES
    assert np.flatnonzero(~matrix.any(axis=0)).tolist() == [t + 6 * 19 + 4, t + 6 * 20 + 4]


@pytest.mark.parametrize("axis", range(3), ids=["x", "y", "z"])
def test_inconsistent(axis):
    """The least-squares residual exceeds 30 % of the load at every height."""
    wrench = 100.0 * np.eye(6)[axis]
    residuals = np.array([replica.least_squares_residual(h, wrench) for h in HEIGHTS])
    assert residuals.min() > 0.30, residuals.round(3).tolist()


def test_rejects_bad_input():
    with pytest.raises(ValueError, match="wrench"):
        replica.paper_system(0.5, [0.0, 100.0])
    with pytest.raises(ValueError):
        replica.paper_system(0.95, Y_LOAD)
