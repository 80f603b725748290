"""Undirected graphs of a structure (its constraints, its beams) for scipy's ``csgraph``.

scipy's undirected searches convert their input and add its transpose on
every call, which dominates on the small graphs of one structure. Here the
graph is built once in CSR form with both directions of every edge, and
searched as a directed graph: the same components, orders and predecessors.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
from numpy.typing import NDArray

__all__ = ["undirected", "components", "breadth_first"]


def undirected(ends: NDArray[np.intp], n: int) -> sp.csr_array:
    """The graph of ``n`` vertices with the undirected edges ``ends`` (m, 2), both directions.

    In canonical form (sorted, no repeated edge): scipy's strongly connected
    components are wrong on repeated entries (scipy 1.17: one component
    counted, every vertex labelled apart).
    """
    key = np.sort(np.concatenate([ends[:, 0] * n + ends[:, 1], ends[:, 1] * n + ends[:, 0]]))
    key = key[np.concatenate([key[:1] == key[:1], key[1:] != key[:-1]])]  # np.unique: 60x slower
    tail, head = np.divmod(key, n)
    indptr = np.zeros(n + 1, np.int32)
    np.cumsum(np.bincount(tail, minlength=n), out=indptr[1:])
    return sp.csr_array((np.ones(len(key)), head.astype(np.int32), indptr), shape=(n, n))


def components(ends: NDArray[np.intp], n: int) -> tuple[int, NDArray[np.int32]]:
    """The number of connected components of the graph (``ends``, ``n``) and each vertex's."""
    count, label = csgraph.connected_components(
        undirected(ends, n), directed=True, connection="strong"
    )
    return int(count), label


def breadth_first(
    ends: NDArray[np.intp], n: int, start: int
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The vertices reached from ``start`` breadth-first, and each vertex's predecessor
    (negative: not reached, or ``start``)."""
    order, predecessor = csgraph.breadth_first_order(
        undirected(ends, n), start, return_predecessors=True
    )
    return order.astype(np.intp), predecessor.astype(np.intp)
