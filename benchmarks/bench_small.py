"""Small structures built and solved one at a time (issue 15), beside OpenSeesPy.

What a topology search or an optimisation loop pays per design: the build
and the 6x6 compliance with every check the README promises (mechanism,
conditioning, residual, reciprocity). The OpenSeesPy figure is the same
lift in the same run: the OpenSeesPy calls that ``msa_core.opensees`` issues
for it (one model, six load patterns), recorded once and replayed, so that
only OpenSeesPy's own cost is timed. CI runs the ``tiny`` cases
(``-k tiny``); figures in benchmarks/README.md.
"""

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import models
from msa_core import Material, Section, Structure

SECTION, MATERIAL = Section.circle(0.03), Material(E=70e9, G=25.5e9)


def cantilever() -> Structure:
    s = Structure()
    s.add_node("a", (0.0, 0.0, 0.0))
    s.add_node("b", (1.0, 0.0, 0.0))
    s.add_beam("a", "b", section=SECTION, material=MATERIAL)
    s.add_support("a")
    return s


@pytest.mark.parametrize(
    "build, node",
    [
        pytest.param(cantilever, "b", id="tiny-cantilever"),
        pytest.param(lambda: models.double_pantograph(0.5), "ee", id="tiny-double-pantograph"),
    ],
)
def test_build_and_compliance(benchmark, build, node):
    compliance = benchmark(lambda: build().compliance(node))
    assert np.all(np.isfinite(compliance))


def recorded_opensees_calls(structure: Structure, node: str) -> list[tuple[Callable, tuple]]:
    """The OpenSeesPy calls ``opensees_compliance(structure, node)`` makes, with arguments."""
    import msa_core.opensees as bridge

    ops = bridge.import_opensees()
    calls: list[tuple[Callable, tuple]] = []

    class Recorder:
        def __getattr__(self, name: str) -> Callable:
            call = getattr(ops, name)

            def record(*args: Any) -> Any:
                calls.append((call, args))
                return call(*args)

            return record

    real = bridge.import_opensees
    bridge.import_opensees = lambda: Recorder()
    try:
        expected = bridge.opensees_compliance(structure, node)
    finally:
        bridge.import_opensees = real
    ours = structure.compliance(node)
    np.testing.assert_allclose(expected, ours, rtol=0, atol=1e-9 * np.abs(ours).max())
    return calls


@pytest.mark.opensees
@pytest.mark.parametrize("case", [pytest.param("double-pantograph", id="tiny-double-pantograph")])
def test_opensees_build_and_six_loads(benchmark, case):
    pytest.importorskip("openseespy")
    calls = recorded_opensees_calls(models.double_pantograph(0.5), "ee")

    def replay():
        for call, args in calls:
            call(*args)

    benchmark(replay)
    benchmark.extra_info["opensees_calls"] = len(calls)
