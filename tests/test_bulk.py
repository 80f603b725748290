"""Adding many nodes and connections at once: the same structure, the same checks, all or none."""

import numpy as np
import pytest
from numpy.testing import assert_array_equal
from structures import MATERIAL, RECT

from msa_core import ModelError, Structure

POINTS = {"a": (0.0, 0.0, 0.0), "b": (1.0, 0.0, 0.0), "b'": (1.0, 0.0, 0.0), "c": (1.0, 0.0, 1.0)}


def one_by_one() -> Structure:
    s = Structure()
    for name, xyz in POINTS.items():
        s.add_node(name, xyz)
    s.add_beam("a", "b", section=RECT, material=MATERIAL, orientation=(0, 0, 1))
    s.add_beam("b'", "c", section=RECT, material=MATERIAL, orientation=(0, 1, 0))
    s.add_joint("b", "b'", kind="revolute", axis=(0, 1, 0), stiffness=5.0)
    s.add_support("a")
    return s


def at_once() -> Structure:
    s = Structure()
    s.add_nodes(list(POINTS), list(POINTS.values()))
    s.add_beams(
        ["a", "b'"], ["b", "c"], section=RECT, material=MATERIAL, orientation=[(0, 0, 1), (0, 1, 0)]
    )
    s.add_joints(["b"], ["b'"], kind="revolute", axis=(0, 1, 0), stiffness=5.0)
    s.add_support("a")
    return s


def test_bulk_builds_the_same_structure():
    one, bulk = one_by_one(), at_once()
    assert bulk.nodes == one.nodes and bulk.connections == one.connections
    x, y = one.arrays(), bulk.arrays()
    assert_array_equal(y.coords, x.coords)
    for family in ("beams", "links", "joints"):
        for field, value in vars(getattr(x, family)).items():
            assert_array_equal(getattr(getattr(y, family), field), value, err_msg=field)
    assert_array_equal(bulk.compliance("c"), one.compliance("c"))


@pytest.mark.parametrize(
    ("add", "message"),
    [
        (lambda s: s.add_nodes(["p", "q", "p"], np.zeros((3, 3))), "duplicate node 'p'"),
        (lambda s: s.add_nodes(["p", "a"], np.zeros((2, 3))), "duplicate node 'a'"),
        (lambda s: s.add_nodes(["p", "ground"], np.zeros((2, 3))), "reserved for the ground"),
        (lambda s: s.add_nodes(["p", 1.5], np.zeros((2, 3))), "must be str or int, got 1.5"),
        (lambda s: s.add_nodes(["p", "q"], [(0, 0, 0), (0, np.nan, 0)]), "node 'q' coordinates"),
        (lambda s: s.add_nodes(["p", "q"], np.zeros((3, 3))), "2 nodes need 2 coordinates"),
        (lambda s: s.add_nodes(["p", "q"], np.zeros(6)), "2 nodes need 2 coordinates"),
        (
            lambda s: s.add_beams(["a", "b"], ["c", "b'"], section=RECT, material=MATERIAL),
            "beam 'beam1': zero length between nodes 'b' and \"b'\"",
        ),
        (
            lambda s: s.add_beams(
                ["a", "b"], ["b", "c"], section=RECT, material=MATERIAL, orientation=(0, 0, 1)
            ),
            r"beam 'beam1': orientation \[0.0, 0.0, 1.0\] is parallel",
        ),
        (
            lambda s: s.add_beams(
                ["a"], ["c"], section=RECT, material=MATERIAL, orientation=np.ones((2, 3))
            ),
            r"expected shape \(3,\) or \(1, 3\)",
        ),
        (
            lambda s: s.add_beams(["a", "a"], ["b", "zz"], section=RECT, material=MATERIAL),
            "beam 'beam1': unknown node 'zz'",
        ),
        (
            lambda s: s.add_beams(
                ["a", "a"], ["b", "c"], section=RECT, material=MATERIAL, names=["x", "x"]
            ),
            "duplicate connection 'x'",
        ),
        (lambda s: s.add_joints(["b", "a"], ["b'", "c"]), "joint 'joint1': nodes 'a' at"),
        (lambda s: s.add_joints(["b"], ["b'", "c"]), "1 first ends for 2 second ends"),
    ],
)
def test_bulk_checks_name_the_offending_item_and_add_nothing(add, message):
    s = Structure()
    s.add_nodes(list(POINTS), list(POINTS.values()))
    before = (s.nodes, s.connections)
    with pytest.raises(ModelError, match=message):
        add(s)
    assert (s.nodes, s.connections) == before
