"""A structure as arrays: what assembly reads.

Labels map to indices once, in :meth:`msa_core.Structure.arrays`; from here on
nodes and connections are integers. A support is a joint whose second node is
``GROUND_INDEX``.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["GROUND_INDEX", "StructureArrays", "BeamArrays", "LinkArrays", "JointArrays"]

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
