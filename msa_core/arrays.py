"""A structure as arrays: what assembly reads.

Labels map to indices once, in :func:`from_runs` (through
:meth:`msa_core.Structure.arrays`); from here on nodes and connections are
integers. A support is a joint whose second node is ``GROUND_INDEX``.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.csgraph import connected_components

from .errors import MechanismError, ModelError

__all__ = [
    "GROUND",
    "GROUND_INDEX",
    "from_runs",
    "Run",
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


@dataclass(frozen=True)
class Run:
    """Connections of one kind added in one call, in order (what a Structure records).

    ``common`` holds the attributes they share, ``each[name][k]`` those of the
    k-th; both as on the structure graph's edges (see :attr:`msa_core.Structure.graph`).
    """

    kind: str
    labels: list[str]
    i: list[Hashable]
    j: list[Hashable]
    common: dict[str, Any]
    each: dict[str, Any]


def from_runs(
    labels: tuple[Hashable, ...], coords: NDArray[np.float64], runs: list[Run]
) -> StructureArrays:
    """The arrays of a structure: the one conversion from labels to indices.

    Parameters
    ----------
    labels : tuple
        The node labels in index order (the ground excluded).
    coords : ndarray, shape (n, 3)
        Their coordinates (m).
    runs : list of Run
        The connections, in the order they were added.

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
    size = np.array([len(run.labels) for run in runs], np.intp)
    start = np.concatenate([[0], np.cumsum(size)])
    ends = np.column_stack(
        [
            np.array([index[a] for run in runs for a in run.i], np.intp),
            np.array([index[b] for run in runs for b in run.j], np.intp),
        ]
    ).reshape(-1, 2)
    _check_supported(labels, ends)

    def family(*kinds: str) -> tuple[list[Run], NDArray[np.intp]]:
        chosen = [k for k, run in enumerate(runs) if run.kind in kinds]
        conn = [np.arange(start[k], start[k + 1]) for k in chosen]
        return [runs[k] for k in chosen], np.concatenate([np.zeros(0, np.intp), *conn])

    def column(chosen: list[Run], value: Any, dtype: Any = float) -> NDArray:
        """A shared attribute of each run, repeated over its connections."""
        values = np.array([value(run) for run in chosen], dtype)
        return np.repeat(values, [len(run.labels) for run in chosen], axis=0)

    chosen, conn = family("beam")
    beams = BeamArrays(
        conn=conn,
        ends=ends[conn],
        E=column(chosen, lambda run: run.common["material"].E),
        G=column(chosen, lambda run: run.common["material"].G),
        A=column(chosen, lambda run: run.common["section"].A),
        Iy=column(chosen, lambda run: run.common["section"].Iy),
        Iz=column(chosen, lambda run: run.common["section"].Iz),
        J=column(chosen, lambda run: run.common["section"].J),
        orientation=np.concatenate(
            [np.zeros((0, 3)), *(run.each["orientation"] for run in chosen)]
        ),
    )
    chosen, conn = family("rigid_link")
    links = LinkArrays(conn=conn, ends=ends[conn])
    chosen, conn = family("joint", "support")
    joints = JointArrays(
        conn=conn,
        ends=ends[conn],
        kind=column(chosen, lambda run: run.common["joint"], dtype=str),
        axis=column(chosen, lambda run: run.common["axis"]).reshape(-1, 3),
        stiffness=column(chosen, lambda run: run.common["stiffness"]),
    )
    kinds = tuple(run.kind for run in runs for _ in run.labels)
    connection_labels = tuple(label for run in runs for label in run.labels)
    return StructureArrays(labels, coords, connection_labels, kinds, beams, links, joints)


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
