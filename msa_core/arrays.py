"""A structure as arrays: what assembly reads.

A structure records its connections as typed runs (:class:`BeamRun`,
:class:`LinkRun`, :class:`JointRun`, :class:`SupportRun`). Labels map to
indices once, in :func:`from_runs` (through :meth:`msa_core.Structure.arrays`);
from here on nodes and connections are integers. A support is a joint whose
second node is ``GROUND_INDEX``; joints and supports alike are a frame, the
motions they leave free in it and the springs on those (:class:`JointArrays`).
"""

from __future__ import annotations

import functools
from collections.abc import Hashable, Iterator, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar, TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constraints import FREE_MOTION
from .elements import orthonormal_frames
from .errors import MechanismError, ModelError
from .graphs import components
from .sections import Material, Section
from .vocabulary import (
    DIRECTIONS,
    SUPPORT_KINDS,
    ConnectionKind,
    Direction,
    JointKind,
    SupportKind,
)

__all__ = [
    "refuse_releases",
    "released_beam",
    "GROUND",
    "GROUND_INDEX",
    "from_runs",
    "read_only",
    "Run",
    "BeamRun",
    "LinkRun",
    "JointRun",
    "SupportRun",
    "MassArrays",
    "MassRecord",
    "NO_MASSES",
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
    """Flexible links: ``ends`` (m, 2) node indices, properties (m,), ``orientation`` (m, 3).

    ``releases`` (m, 12) marks the local end DOFs ``[u v w θx θy θz]`` of end i
    then end j that transmit no force (end releases). ``properties`` holds the
    distinct (Section, Material) pairs and ``property_of`` (m,) each beam's index
    into them: the sections' shapes, densities and yield strengths, which
    stresses and self-weight need.
    """

    conn: NDArray[np.intp]
    ends: NDArray[np.intp]
    E: NDArray[np.float64]
    G: NDArray[np.float64]
    A: NDArray[np.float64]
    Iy: NDArray[np.float64]
    Iz: NDArray[np.float64]
    J: NDArray[np.float64]
    orientation: NDArray[np.float64]
    releases: NDArray[np.bool_]
    properties: tuple[tuple[Section, Material], ...] = ()
    property_of: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, np.intp))


@dataclass(frozen=True)
class LinkArrays:
    """Rigid links: ``ends`` (m, 2) node indices."""

    conn: NDArray[np.intp]
    ends: NDArray[np.intp]


@dataclass(frozen=True)
class JointArrays:
    """Joints and supports: ``ends`` (m, 2), ``frame`` (m, 3, 3), ``free`` (m, 6), ``stiffness``.

    ``frame[e]`` has the joint's axes ``a b c`` as columns (global axes);
    ``free[e]`` marks the motions it leaves free, in the DOF order [along a,
    along b, along c, about a, about b, about c]; ``stiffness[e]`` (m, 6) is the
    spring on each free motion (N/m, N·m/rad; 0 where passive or constrained).
    A support has ``ends[:, 1] == GROUND_INDEX``.
    """

    conn: NDArray[np.intp]
    ends: NDArray[np.intp]
    frame: NDArray[np.float64]
    free: NDArray[np.bool_]
    stiffness: NDArray[np.float64]


@dataclass(frozen=True)
class MassArrays:
    """Point masses: ``node`` (k,) indices, ``mass`` (k,) in kg, ``inertia`` (k, 3, 3) in kg·m²
    (global axes, about the node). A node may carry several; they add up."""

    node: NDArray[np.intp]
    mass: NDArray[np.float64]
    inertia: NDArray[np.float64]


NO_MASSES = MassArrays(np.zeros(0, np.intp), np.zeros(0), np.zeros((0, 3, 3)))


@dataclass(frozen=True)
class MassRecord:
    """One point mass as a structure records it: its node, mass (kg), inertia (3, 3) (kg·m²)."""

    node: Hashable
    mass: float
    inertia: NDArray[np.float64]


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
    masses: MassArrays = NO_MASSES

    @property
    def n_nodes(self) -> int:
        return len(self.node_labels)

    @property
    def n_dof(self) -> int:
        return 6 * len(self.node_labels)


@dataclass(frozen=True, eq=False)
class Run:
    """Connections of one family added in one call, in order: labels and end nodes.

    A structure records its connections as runs (:attr:`msa_core.Structure.runs`);
    each family's record adds its parameters, its arrays copied from the caller's
    and read-only. Runs compare by identity (they hold arrays).
    """

    labels: tuple[str, ...]
    i: tuple[Hashable, ...]
    j: tuple[Hashable, ...]
    kind: ClassVar[ConnectionKind]

    def __len__(self) -> int:
        return len(self.labels)

    def parameters(self) -> Iterator[dict[str, Any]]:
        """Each connection's parameters, as the edge attributes of the structure graph."""
        return ({} for _ in self.labels)


@dataclass(frozen=True, eq=False)
class BeamRun(Run):
    """Beams of one section and material; ``orientation`` (m, 3), one vector per beam.

    ``releases`` (12,) marks the local end DOFs ``[u v w θx θy θz]`` of end i
    then end j that every beam of the run releases (transmits no force on).
    """

    section: Section
    material: Material
    orientation: NDArray[np.float64]
    releases: NDArray[np.bool_]
    kind: ClassVar[ConnectionKind] = "beam"

    @property
    def released(self) -> dict[str, tuple[Direction, ...]]:
        """The releases by end, ``{"i": (...), "j": (...)}``, local directions (ends with none
        left out)."""
        named = {
            end: tuple(
                d for d, r in zip(DIRECTIONS, self.releases[6 * k : 6 * k + 6], strict=True) if r
            )
            for k, end in enumerate(("i", "j"))
        }
        return {end: dirs for end, dirs in named.items() if dirs}

    def parameters(self) -> Iterator[dict[str, Any]]:
        orientation = read_only(self.orientation)
        released = MappingProxyType(self.released)
        return (
            {
                "section": self.section,
                "material": self.material,
                "orientation": v,
                "releases": released,
            }
            for v in orientation
        )


@dataclass(frozen=True, eq=False)
class LinkRun(Run):
    """Rigid links: each second node moves with its first as one rigid body."""

    kind: ClassVar[ConnectionKind] = "rigid_link"


@dataclass(frozen=True, eq=False)
class JointRun(Run):
    """Joints of one kind, unit ``axis`` (3,) and ``stiffness`` (0 for a passive joint)."""

    joint: JointKind
    axis: NDArray[np.float64]
    stiffness: float
    kind: ClassVar[ConnectionKind] = "joint"

    def parameters(self) -> Iterator[dict[str, Any]]:
        shared = {"joint": self.joint, "axis": read_only(self.axis), "stiffness": self.stiffness}
        return (shared for _ in self.labels)

    def motions(self) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
        """The joints' frame ``[a b c]`` (3, 3; columns), free motions (6,) and springs (6,)."""
        free = FREE_MOTION[self.joint]
        frame = _frame(tuple(self.axis.tolist()))
        springs: NDArray[np.float64] = np.where(free, self.stiffness, 0.0)
        return frame, free, springs


@dataclass(frozen=True, eq=False)
class SupportRun(Run):
    """Supports: the nodes ``i`` held to the ground (``j`` is all :data:`GROUND`).

    ``axes`` (3, 3) has as rows the axes in which the motions are named
    (``[ux uy uz rx ry rz]`` along and about them; the identity for global
    axes); ``held`` (6,) marks the motions held rigidly, ``springs`` (6,) the
    stiffness of the elastic ones (N/m, N·m/rad); every other motion is free.
    ``support`` is the kind it was given as (``fixed``, ``revolute``,
    ``prismatic``, about or along ``axis``), None where it was given by its
    motions.
    """

    axes: NDArray[np.float64]
    held: NDArray[np.bool_]
    springs: NDArray[np.float64]
    support: SupportKind | None = None
    axis: NDArray[np.float64] | None = None
    kind: ClassVar[ConnectionKind] = "support"

    @classmethod
    def of_kind(
        cls,
        labels: tuple[str, ...],
        nodes: tuple[Hashable, ...],
        support: SupportKind,
        axis: NDArray[np.float64],
        stiffness: float,
    ) -> SupportRun:
        """Supports of a kind: the joint :data:`~msa_core.vocabulary.SUPPORT_KINDS` names, to
        the ground."""
        free = FREE_MOTION[SUPPORT_KINDS[support]]
        frame = _frame(tuple(axis.tolist())) if free.any() else np.eye(3)  # fixed: global
        return cls(
            labels,
            nodes,
            (GROUND,) * len(nodes),
            read_only(frame.T),
            read_only(~free, bool),
            read_only(stiffness * free),
            support,
            None if support == "fixed" else read_only(axis),
        )

    @property
    def joint(self) -> JointKind | None:
        """The joint to the ground of a support given by its kind (None if by its motions)."""
        return None if self.support is None else SUPPORT_KINDS[self.support]

    @property
    def stiffness(self) -> float:
        """The spring of a support given by its kind (0 if passive); of one given by its
        motions, the stiffest of its springs (N/m or N·m/rad)."""
        return float(self.springs.max())

    @property
    def fixed(self) -> tuple[Direction, ...]:
        """The motions held rigidly, named in :attr:`axes`."""
        return tuple(d for d, h in zip(DIRECTIONS, self.held, strict=True) if h)

    @property
    def elastic(self) -> dict[Direction, float]:
        """The motions held by springs and their stiffness (N/m, N·m/rad), named in :attr:`axes`."""
        return {d: float(k) for d, k in zip(DIRECTIONS, self.springs, strict=True) if k > 0}

    def parameters(self) -> Iterator[dict[str, Any]]:
        shared = {
            "support": self.support,
            "joint": self.joint,
            "axis": self.axis,
            "stiffness": self.stiffness,
            "axes": read_only(self.axes),
            "fixed": self.fixed,
            "springs": MappingProxyType(self.elastic),
        }
        return (shared for _ in self.labels)

    def motions(self) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
        """The supports' frame (3, 3; columns), free motions (6,) and springs (6,)."""
        return self.axes.T, ~self.held, self.springs


@functools.lru_cache(maxsize=256)
def _frame(axis: tuple[float, ...]) -> NDArray[np.float64]:
    """The frame ``[a b c]`` (columns, read-only) of a unit axis, made once per axis: structures
    use a few axes many times."""
    return read_only(orthonormal_frames(np.array([axis]))[0])


def read_only(values: ArrayLike, dtype: Any = float) -> NDArray[Any]:
    """A read-only copy of ``values`` (as floats unless ``dtype`` says otherwise).

    A view of a read-only copy: its own flag cannot be set back to writeable.
    """
    owner = np.array(values, dtype=dtype)
    owner.flags.writeable = False
    return owner.view()


R = TypeVar("R", bound=Run)


def from_runs(
    labels: tuple[Hashable, ...],
    coords: NDArray[np.float64],
    runs: Sequence[Run],
    masses: Sequence[MassRecord] = (),
) -> StructureArrays:
    """The arrays of a structure: the one conversion from labels to indices.

    Parameters
    ----------
    labels : tuple
        The node labels in index order (the ground excluded).
    coords : ndarray, shape (n, 3)
        Their coordinates (m).
    runs : sequence of Run
        The connections, in the order they were added.
    masses : sequence of MassRecord
        The point masses.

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
    start = np.concatenate([[0], np.cumsum([len(run) for run in runs], dtype=np.intp)])
    ends = np.column_stack(
        [
            np.array([index[a] for run in runs for a in run.i], np.intp),
            np.array([index[b] for run in runs for b in run.j], np.intp),
        ]
    ).reshape(-1, 2)
    _check_supported(labels, ends)

    def family(kind: type[R] | tuple[type[R], ...]) -> tuple[list[R], NDArray[np.intp]]:
        chosen = [k for k, run in enumerate(runs) if isinstance(run, kind)]
        conn = [np.arange(start[k], start[k + 1]) for k in chosen]
        return [cast(R, runs[k]) for k in chosen], np.concatenate([np.zeros(0, np.intp), *conn])

    def column(chosen: Sequence[Run], values: list[Any], dtype: Any = float) -> NDArray[Any]:
        """One value per run, repeated over its connections."""
        return np.repeat(np.array(values, dtype), [len(run) for run in chosen], axis=0)

    beam_runs, conn = family(BeamRun)
    pairs = {(run.section, run.material): None for run in beam_runs}
    pair_index = {pair: k for k, pair in enumerate(pairs)}
    beams = BeamArrays(
        conn=conn,
        ends=ends[conn],
        E=column(beam_runs, [run.material.E for run in beam_runs]),
        G=column(beam_runs, [run.material.G for run in beam_runs]),
        A=column(beam_runs, [run.section.A for run in beam_runs]),
        Iy=column(beam_runs, [run.section.Iy for run in beam_runs]),
        Iz=column(beam_runs, [run.section.Iz for run in beam_runs]),
        J=column(beam_runs, [run.section.J for run in beam_runs]),
        orientation=np.concatenate([np.zeros((0, 3)), *(run.orientation for run in beam_runs)]),
        releases=column(beam_runs, [run.releases for run in beam_runs], dtype=bool).reshape(-1, 12),
        properties=tuple(pairs),
        property_of=column(
            beam_runs, [pair_index[run.section, run.material] for run in beam_runs], np.intp
        ),
    )
    _, conn = family(LinkRun)
    links = LinkArrays(conn=conn, ends=ends[conn])
    joint_runs, conn = family((JointRun, SupportRun))
    motions = [cast(JointRun | SupportRun, run).motions() for run in joint_runs]
    joints = JointArrays(
        conn=conn,
        ends=ends[conn],
        frame=column(joint_runs, [m[0] for m in motions]).reshape(-1, 3, 3),
        free=column(joint_runs, [m[1] for m in motions], dtype=bool).reshape(-1, 6),
        stiffness=column(joint_runs, [m[2] for m in motions]).reshape(-1, 6),
    )
    kinds = tuple(run.kind for run in runs for _ in run.labels)
    connection_labels = tuple(label for run in runs for label in run.labels)
    point = MassArrays(
        np.array([index[m.node] for m in masses], np.intp),
        np.array([m.mass for m in masses], float),
        np.array([m.inertia for m in masses], float).reshape(-1, 3, 3),
    )
    return StructureArrays(labels, coords, connection_labels, kinds, beams, links, joints, point)


def refuse_releases(arrays: StructureArrays, analysis: str) -> None:
    """Refuse, naming the first such beam, an ``analysis`` of beams with end releases, where
    its element matrices (mass, geometric stiffness, corotational forces) are not condensed.

    Raises
    ------
    ModelError
    """
    label = released_beam(arrays)
    if label is not None:
        raise ModelError(
            f"beam {label!r} has end releases: {analysis} of released beams is not supported "
            "yet (its element matrices are not condensed for the releases)"
        )


def released_beam(arrays: StructureArrays) -> str | None:
    """The label of the first beam with end releases, or None."""
    released = np.flatnonzero(arrays.beams.releases.any(axis=1))
    return arrays.connection_labels[arrays.beams.conn[released[0]]] if released.size else None


def _check_supported(labels: tuple[Hashable, ...], ends: NDArray[np.intp]) -> None:
    """Raise MechanismError naming the nodes of a part connected to no support."""
    n = len(labels)
    vertex = np.where(ends == GROUND_INDEX, n, ends)  # the ground is vertex n
    _, part = components(vertex, n + 1)
    loose = np.flatnonzero(part[:n] != part[n])
    if loose.size:
        nodes = [labels[k] for k in np.flatnonzero(part[:n] == part[loose[0]])]
        raise MechanismError(
            "nodes "
            + ", ".join(map(repr, nodes[:8]))
            + (f" (+{len(nodes) - 8} more)" if len(nodes) > 8 else "")
            + " are connected to no support: they move freely as a rigid body",
            [[(node, d) for node in nodes for d in DIRECTIONS]],
        )
