"""msa_core and sweep benchmarks (pytest-benchmark).

Run all: ``python -m pytest benchmarks --benchmark-only``; CI runs the ``tiny``
sizes only (``-k tiny``) so that the benchmarks cannot rot.
"""

import numpy as np
import pytest

from msa_core import Material, Section, Structure


def chain_of_beams(n_nodes: int) -> Structure:
    """A cantilever of ``n_nodes − 1`` beams along a helix, fixed at node 0."""
    s = Structure()
    t = np.linspace(0, 4 * np.pi, n_nodes)
    for k, (x, y, z) in enumerate(np.c_[np.cos(t), np.sin(t), 0.1 * t]):
        s.add_node(k, (x, y, z))
    section, material = Section.circle(0.03), Material(E=70e9, G=25.5e9)
    for k in range(n_nodes - 1):
        s.add_beam(k, k + 1, section=section, material=material, orientation=(0, 0, 1))
    s.add_support(0)
    return s


@pytest.mark.parametrize("n_nodes", [pytest.param(10, id="tiny"), pytest.param(1000, id="1000")])
def test_chain_build_and_solve(benchmark, n_nodes):
    def run():
        s = chain_of_beams(n_nodes)
        return s.solve({n_nodes - 1: [0, 0, -100, 0, 0, 0]}).deflection(n_nodes - 1)

    assert np.all(np.isfinite(benchmark(run)))
