"""msa_core.graphs against networkx on random multigraphs (repeated edges included)."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from msa_core.graphs import breadth_first, components


@pytest.mark.parametrize("seed", range(20))
def test_components_and_searches_agree_with_networkx(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 40))
    ends = rng.integers(0, n, size=(int(rng.integers(0, 2 * n)), 2))
    ends = ends[ends[:, 0] != ends[:, 1]]
    ends = np.concatenate([ends, ends[: len(ends) // 3]])  # repeated edges
    g = nx.MultiGraph()
    g.add_nodes_from(range(n))
    g.add_edges_from(ends.tolist())
    count, label = components(ends, n)
    assert count == nx.number_connected_components(g)
    for part in nx.connected_components(g):
        assert len({label[v] for v in part}) == 1
    order, predecessor = breadth_first(ends, n, 0)
    assert set(order.tolist()) == nx.node_connected_component(g, 0)
    depth = nx.single_source_shortest_path_length(g, 0)
    for v in order[1:]:
        assert g.has_edge(v, predecessor[v]) and depth[v] == depth[predecessor[v]] + 1


def test_repeated_edges_are_one_component():
    """scipy 1.17's strong components on a CSR graph with a repeated entry labelled every
    vertex apart while counting one component: the graph is made canonical first."""
    ends = np.array([[0, 1], [1, 4], [2, 3], [4, 3], [0, 5], [2, 5], [1, 3], [1, 4]])
    count, label = components(ends, 6)
    assert count == 1 and np.all(label == label[0])
