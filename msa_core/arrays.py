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
from numpy.typing import NDArray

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
    for part in nx.connected_components(g):
        if GROUND not in part:
            nodes = sorted(part, key=index.__getitem__)
            raise MechanismError(
                "nodes "
                + ", ".join(map(repr, nodes[:8]))
                + (f" (+{len(nodes) - 8} more)" if len(nodes) > 8 else "")
                + " are connected to no support: they move freely as a rigid body",
                [[(n, d) for n in nodes for d in ("ux", "uy", "uz", "rx", "ry", "rz")]],
            )
    index[GROUND] = GROUND_INDEX
    edges = sorted(g.edges(keys=True, data=True), key=lambda e: e[3]["order"])
    conn_labels = tuple(e[2] for e in edges)
    kinds = tuple(e[3]["kind"] for e in edges)

    def family(*kind: str) -> tuple[NDArray[np.intp], NDArray[np.intp], list[dict]]:
        chosen = [(c, e[3]) for c, e in enumerate(edges) if e[3]["kind"] in kind]
        conn = np.array([c for c, _ in chosen], np.intp)
        ends = np.array([[index[n] for n in d["ends"]] for _, d in chosen], np.intp)
        return conn, ends.reshape(-1, 2), [d for _, d in chosen]

    conn, ends, data = family("beam")
    beams = BeamArrays(
        conn=conn,
        ends=ends,
        E=np.array([d["material"].E for d in data]),
        G=np.array([d["material"].G for d in data]),
        A=np.array([d["section"].A for d in data]),
        Iy=np.array([d["section"].Iy for d in data]),
        Iz=np.array([d["section"].Iz for d in data]),
        J=np.array([d["section"].J for d in data]),
        orientation=np.array([d["orientation"] for d in data]).reshape(-1, 3),
    )
    conn, ends, _ = family("rigid_link")
    links = LinkArrays(conn=conn, ends=ends)
    conn, ends, data = family("joint", "support")
    joints = JointArrays(
        conn=conn,
        ends=ends,
        kind=np.array([d["joint"] for d in data], dtype=str),
        axis=np.array([d["axis"] for d in data]).reshape(-1, 3),
        stiffness=np.array([d["stiffness"] for d in data]),
    )
    coords = np.array([g.nodes[n]["pos"] for n in labels])
    return StructureArrays(labels, coords, conn_labels, kinds, beams, links, joints)
