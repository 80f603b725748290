"""A structure as arrays: what assembly reads.

Labels map to indices once, in :func:`from_graph` (through
:meth:`msa_core.Structure.arrays`); from here on nodes and connections are
integers. A support is a joint whose second node is ``GROUND_INDEX``.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.csgraph import connected_components

from .errors import MechanismError, ModelError

__all__ = [
    "GROUND",
    "GROUND_INDEX",
    "from_graph",
    "StructureArrays",
    "BeamArrays",
    "LinkArrays",
    "JointArrays",
]

GROUND = "ground"
"""Reserved node name of the ground, the far side of every support."""
GROUND_INDEX = -1


@dataclass(frozen=True)
class BeamArrays:
    """Flexible links: ``ends`` (m, 2) node indices, properties (m,), ``orientation`` (m, 3)."""

    conn: NDArray[np.intp]
    ends: NDArray[np.intp]
    E: NDArray[np.float64]
    G: NDArray[np.float64]
    A: NDArray[np.float64]
    Iy: NDArray[np.float64]
    Iz: NDArray[np.float64]
    J: NDArray[np.float64]
    orientation: NDArray[np.float64]


@dataclass(frozen=True)
class LinkArrays:
    """Rigid links: ``ends`` (m, 2) node indices."""

    conn: NDArray[np.intp]
    ends: NDArray[np.intp]


@dataclass(frozen=True)
class JointArrays:
    """Joints and supports: ``ends`` (m, 2), ``kind`` (m,), unit ``axis`` (m, 3).

    ``stiffness`` (m,) is the spring on the free motion; 0 for a passive joint.
    A support has ``ends[:, 1] == GROUND_INDEX``.
    """

    conn: NDArray[np.intp]
    ends: NDArray[np.intp]
    kind: NDArray[np.str_]
    axis: NDArray[np.float64]
    stiffness: NDArray[np.float64]


@dataclass(frozen=True)
class StructureArrays:
    """Everything assembly needs, as arrays; ``coords`` is (n, 3) in metres."""

    node_labels: tuple[Hashable, ...]
    coords: NDArray[np.float64]
    connection_labels: tuple[str, ...]
    connection_kinds: tuple[str, ...]
    beams: BeamArrays
    links: LinkArrays
    joints: JointArrays

    @property
    def n_nodes(self) -> int:
        return len(self.node_labels)

    @property
    def n_dof(self) -> int:
        return 6 * len(self.node_labels)


def from_graph(g: nx.MultiGraph, labels: tuple[Hashable, ...]) -> StructureArrays:
    """The arrays of a structure graph: the one conversion from labels to indices.

    Parameters
    ----------
    g : networkx.MultiGraph
        Nodes with ``pos``; edges keyed by connection label with ``kind``,
        ``order``, ``ends`` and the connection's parameters (see
        :attr:`msa_core.Structure.graph`).
    labels : tuple
        The node labels in index order (the ground excluded).

    Raises
    ------
    ModelError
        No nodes.
    MechanismError
        A part of the structure is connected to no support.
    """
    if not labels:
        raise ModelError("the structure has no nodes")
    index = {n: k for k, n in enumerate(labels)}
    index[GROUND] = GROUND_INDEX
    edges = sorted(g.edges(keys=True, data=True), key=lambda e: e[3]["order"])
    conn_labels = tuple(e[2] for e in edges)
    kinds = tuple(e[3]["kind"] for e in edges)
    family: dict[str, list[int]] = {"beam": [], "rigid_link": [], "joint": []}
    for c, kind in enumerate(kinds):
        family["joint" if kind == "support" else kind].append(c)
    ends = np.array([[index[n] for n in e[3]["ends"]] for e in edges], np.intp).reshape(-1, 2)
    _check_supported(labels, ends)

    def data(kind: str) -> tuple[NDArray[np.intp], NDArray[np.intp], list[dict]]:
        conn = np.array(family[kind], np.intp)
        return conn, ends[conn], [edges[c][3] for c in family[kind]]

    conn, beam_ends, attrs = data("beam")
    sections = [d["section"] for d in attrs]
    materials = [d["material"] for d in attrs]
    beams = BeamArrays(
        conn=conn,
        ends=beam_ends,
        E=np.array([m.E for m in materials]),
        G=np.array([m.G for m in materials]),
        A=np.array([p.A for p in sections]),
        Iy=np.array([p.Iy for p in sections]),
        Iz=np.array([p.Iz for p in sections]),
        J=np.array([p.J for p in sections]),
        orientation=np.array([d["orientation"] for d in attrs]).reshape(-1, 3),
    )
    conn, link_ends, _ = data("rigid_link")
    links = LinkArrays(conn=conn, ends=link_ends)
    conn, joint_ends, attrs = data("joint")
    joints = JointArrays(
        conn=conn,
        ends=joint_ends,
        kind=np.array([d["joint"] for d in attrs], dtype=str),
        axis=np.array([d["axis"] for d in attrs]).reshape(-1, 3),
        stiffness=np.array([d["stiffness"] for d in attrs]),
    )
    coords = np.array([g.nodes[n]["pos"] for n in labels])
    return StructureArrays(labels, coords, conn_labels, kinds, beams, links, joints)


def _check_supported(labels: tuple[Hashable, ...], ends: NDArray[np.intp]) -> None:
    """Raise MechanismError naming the nodes of a part connected to no support."""
    n = len(labels)
    vertex = np.where(ends == GROUND_INDEX, n, ends)  # the ground is vertex n
    graph = sp.coo_array((np.ones(len(vertex)), (vertex[:, 0], vertex[:, 1])), shape=(n + 1, n + 1))
    _, part = connected_components(graph, directed=False)
    loose = np.flatnonzero(part[:n] != part[n])
    if loose.size:
        nodes = [labels[k] for k in np.flatnonzero(part[:n] == part[loose[0]])]
        raise MechanismError(
            "nodes "
            + ", ".join(map(repr, nodes[:8]))
            + (f" (+{len(nodes) - 8} more)" if len(nodes) > 8 else "")
            + " are connected to no support: they move freely as a rigid body",
            [[(node, d) for node in nodes for d in ("ux", "uy", "uz", "rx", "ry", "rz")]],
        )
