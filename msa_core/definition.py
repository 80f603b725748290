"""How a structure is defined: nodes and connections, checked as they are added.

Nodes carry coordinates; every connection (beam, rigid link, joint, support)
is an edge of :attr:`Definition.graph` keyed by its label, and a support is an
edge to the node :data:`GROUND`. A definition records them as columns, in the
order they were added (so that large structures build fast, one call for many
items), and makes the networkx graph when it is first asked for.
:class:`msa_core.Structure` adds the analysis.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from typing import Any

import networkx as nx
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .arrays import GROUND, Run
from .constraints import FREE_MOTION
from .errors import ModelError
from .sections import Material, Section

__all__ = ["Definition", "GROUND", "SUPPORT_KINDS", "JOINT_KINDS"]

JOINT_KINDS: tuple[str, ...] = tuple(FREE_MOTION)
SUPPORT_KINDS: dict[str, str] = {"fixed": "weld", "revolute": "revolute", "prismatic": "prismatic"}
"""Support kind → the joint to ground it is."""

_AXIS_TOL = 1e-9
_COINCIDENT_TOL = 1e-9


def as_vector(value: ArrayLike, what: str, size: int = 3) -> NDArray[np.float64]:
    """``value`` as ``size`` finite numbers; else a ModelError that starts with ``what``."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as err:
        raise ModelError(f"{what}: expected {size} finite numbers, got {value!r}") from err
    if v.shape != (size,):
        raise ModelError(f"{what}: expected shape ({size},), got shape {v.shape}")
    if not np.isfinite(v).all():
        raise ModelError(f"{what}: must be finite, got {v.tolist()}")
    return v


def _norm(v: NDArray[np.float64]) -> float:
    """Euclidean norm of a 3-vector (np.linalg.norm costs more than the check it serves)."""
    return math.sqrt(float(v @ v))


def _unit(value: ArrayLike, what: str) -> NDArray[np.float64]:
    v = as_vector(value, what)
    norm = _norm(v)
    if abs(norm - 1) > _AXIS_TOL:
        raise ModelError(f"{what}: must be a unit vector, got {v.tolist()} (norm {norm:.6g})")
    return v


def _stiffness(value: float | None, what: str) -> float:
    if value is None:
        return 0.0
    try:
        k = float(value)
    except (TypeError, ValueError, OverflowError) as err:
        raise ModelError(f"{what}: must be a number > 0, got {value!r}") from err
    if not (math.isfinite(k) and k > 0):
        raise ModelError(f"{what}: must be a finite number > 0, got {value!r}")
    return k


def _rows(value: ArrayLike, m: int, what: str) -> NDArray[np.float64]:
    """``value`` as m finite 3-vectors: one vector for all, or one per row."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as err:
        raise ModelError(
            f"{what}: expected 3 finite numbers or {m} rows of them, got {value!r}"
        ) from err
    if v.shape not in ((3,), (m, 3)):
        raise ModelError(f"{what}: expected shape (3,) or ({m}, 3), got shape {v.shape}")
    if not np.isfinite(v).all():
        raise ModelError(f"{what}: must be finite, got {v.tolist()}")
    return np.array(np.broadcast_to(v, (m, 3)))


class Definition:
    """Nodes, beams, rigid links, joints and supports: what a :class:`msa_core.Structure` is."""

    def __init__(self) -> None:
        self._names: list[Hashable] = []  # nodes in order, their index, their coordinates
        self._where: dict[Hashable, int] = {}
        self._coords = np.zeros((16, 3))  # rows beyond len(self._names) are spare capacity
        self._runs: list[Run] = []  # connections in order, as columns
        self._counts: dict[str, int] = {}
        self._labels: set[str] = set()
        self._cache: dict[Any, Any] = {}

    @property
    def graph(self) -> nx.MultiGraph:
        """The structure graph (read-only view): node attribute ``pos``; edge attribute
        ``kind`` (``beam``, ``rigid_link``, ``joint``, ``support``) and its parameters,
        keyed by the connection label. Made when first asked for."""
        return self._cached("graph", self._make_graph).copy(as_view=True)

    @property
    def nodes(self) -> list[Hashable]:
        """Node labels in the order they were added (the ground excluded)."""
        return list(self._names)

    @property
    def connections(self) -> list[str]:
        """Connection labels in the order they were added."""
        return [label for run in self._runs for label in run.labels]

    def position(self, node: Hashable) -> NDArray[np.float64]:
        """Coordinates of ``node`` (m), shape (3,)."""
        return self._xyz()[self._where[self._known(node, "node")]].copy()

    def add_node(self, name: Hashable, xyz: ArrayLike) -> None:
        """Add a node at ``xyz`` (m, global frame)."""
        self.add_nodes([name], [xyz])

    def add_nodes(self, names: Sequence[Hashable], xyz: ArrayLike | Sequence[ArrayLike]) -> None:
        """Add nodes ``names[k]`` at ``xyz[k]`` (m, global frame), all or none.

        Each is checked as by :meth:`add_node`; the checks run over arrays, so
        large structures build fast.
        """
        names = list(names)
        try:
            coords = np.asarray(xyz, dtype=float)
            fresh = set(names)
            fine = (
                coords.shape == (len(names), 3)
                and bool(np.isfinite(coords).all())
                and len(fresh) == len(names)
                and all(type(n) is str or type(n) is int for n in names)
                and GROUND not in fresh
                and not any(n in self._where for n in fresh)
            )
        except (TypeError, ValueError, OverflowError):
            fine = False
        if not fine:
            coords = self._checked_nodes(names, xyz)
        self._where.update((n, len(self._names) + k) for k, n in enumerate(names))
        self._names.extend(names)
        count = len(self._names)
        if count > len(self._coords):
            grown = np.zeros((max(count, 2 * len(self._coords)), 3))
            grown[: len(self._coords)] = self._coords
            self._coords = grown
        self._coords[count - len(names) : count] = coords
        self._changed()

    def _checked_nodes(self, names: list[Hashable], xyz: Any) -> NDArray[np.float64]:
        """The coordinates of new nodes, checked one by one: the first bad one raises."""
        try:
            points = list(xyz)
        except TypeError:
            points = []
        if len(points) != len(names):
            raise ModelError(f"{len(names)} nodes need {len(names)} coordinates, got {xyz!r}")
        seen: set[Hashable] = set()
        for name in names:
            if name == GROUND:
                raise ModelError(f"node name {GROUND!r} is reserved for the ground")
            if not isinstance(name, (str, int)) or isinstance(name, bool):
                raise ModelError(f"node names must be str or int, got {name!r}")
            if name in self._where or name in seen:
                raise ModelError(f"duplicate node {name!r}")
            seen.add(name)
        rows = zip(names, points, strict=True)
        return np.array([as_vector(p, f"node {n!r} coordinates") for n, p in rows]).reshape(-1, 3)

    def add_beam(
        self,
        i: Hashable,
        j: Hashable,
        *,
        section: Section,
        material: Material,
        orientation: ArrayLike = (0.0, 1.0, 0.0),
        name: str | None = None,
    ) -> str:
        """Add a flexible link (Euler–Bernoulli beam) from node ``i`` to node ``j``.

        Parameters
        ----------
        section : Section
        material : Material
        orientation : array_like, shape (3,)
            Vector in the beam's local x-z plane (OpenSees' ``vecxz``); default global y.
        name : str, optional
            Connection label; default ``beam<k>``.

        Returns
        -------
        str
            The connection label.
        """
        return self.add_beams(
            [i],
            [j],
            section=section,
            material=material,
            orientation=orientation,
            names=None if name is None else [name],
        )[0]

    def add_beams(
        self,
        i: Sequence[Hashable],
        j: Sequence[Hashable],
        *,
        section: Section,
        material: Material,
        orientation: ArrayLike = (0.0, 1.0, 0.0),
        names: Sequence[str] | None = None,
    ) -> list[str]:
        """Add beams from ``i[k]`` to ``j[k]``, all or none, each as :meth:`add_beam` would.

        ``orientation`` is one vector for all, or one per beam (shape (m, 3));
        ``names`` default to ``beam<k>``. The checks run over arrays, so large
        structures build fast. Returns the connection labels.
        """
        i, j = list(i), list(j)
        labels = self._labels_for("beam", names, len(i))
        what = f"beam {labels[0]!r}" if labels else "beams"
        if not isinstance(section, Section):
            raise ModelError(f"{what}: section must be a msa_core.Section, got {section!r}")
        if not isinstance(material, Material):
            raise ModelError(f"{what}: material must be a msa_core.Material, got {material!r}")
        pi, pj = self._end_positions(i, j, labels, "beam")
        rows = _rows(orientation, len(i), f"{what} orientation" if len(i) == 1 else "orientation")
        chord = pj - pi
        length = np.sqrt(np.einsum("mk,mk->m", chord, chord))
        ex = chord / np.where(length > 0, length, 1.0)[:, None]
        across = rows - np.einsum("mk,mk->m", rows, ex)[:, None] * ex
        fine = (length > _COINCIDENT_TOL * (1 + np.abs(pi).max(axis=1, initial=0))) & (
            np.linalg.norm(across, axis=1) > 1e-9 * np.linalg.norm(rows, axis=1)
        )
        for k in np.flatnonzero(~fine)[:1]:
            self._check_beam(labels[k], i[k], j[k], pi[k], pj[k], rows[k])
        return self._connect_many(
            i,
            j,
            labels,
            {"orientation": rows},
            kind="beam",
            section=section,
            material=material,
        )

    @staticmethod
    def _check_beam(
        label: str, i: Hashable, j: Hashable, pi: NDArray, pj: NDArray, orientation: ArrayLike
    ) -> None:
        """Raise what is wrong with one beam's geometry (see :meth:`add_beam`)."""
        what = f"beam {label!r}"
        length = _norm(pj - pi)
        if length <= _COINCIDENT_TOL * (1 + np.abs(pi).max()):
            raise ModelError(f"{what}: zero length between nodes {i!r} and {j!r}")
        v = as_vector(orientation, f"{what} orientation")
        ex = (pj - pi) / length
        if _norm(v - (v @ ex) * ex) <= 1e-9 * _norm(v):
            raise ModelError(
                f"{what}: orientation {v.tolist()} is parallel to the beam (or zero); "
                "pass another orientation"
            )

    def add_rigid_link(self, i: Hashable, j: Hashable, *, name: str | None = None) -> str:
        """Add a rigid link: node ``j`` moves with node ``i`` as one rigid body."""
        label = self._label("link", name)
        pi, pj = self._ends(i, j, f"rigid link {label!r}")
        return self._connect(i, j, label, kind="rigid_link")

    def add_joint(
        self,
        i: Hashable,
        j: Hashable,
        *,
        kind: str = "revolute",
        axis: ArrayLike | None = (0.0, 1.0, 0.0),
        stiffness: float | None = None,
        name: str | None = None,
    ) -> str:
        """Add a joint between two coincident nodes.

        Parameters
        ----------
        kind : {"weld", "revolute", "prismatic"}
            A weld ties all six motions; a revolute joint leaves the rotation
            about ``axis`` free, a prismatic joint the translation along it.
        axis : array_like, shape (3,)
            Unit axis, global frame; default global y (the scissor pin axis).
        stiffness : float, optional
            Makes the joint elastic: spring on the free motion (N/m or N·m/rad).
        """
        return self.add_joints(
            [i],
            [j],
            kind=kind,
            axis=axis,
            stiffness=stiffness,
            names=None if name is None else [name],
        )[0]

    def add_joints(
        self,
        i: Sequence[Hashable],
        j: Sequence[Hashable],
        *,
        kind: str = "revolute",
        axis: ArrayLike | None = (0.0, 1.0, 0.0),
        stiffness: float | None = None,
        names: Sequence[str] | None = None,
    ) -> list[str]:
        """Add joints of one kind between ``i[k]`` and ``j[k]``, all or none, as :meth:`add_joint`.

        ``names`` default to ``joint<k>``. Returns the connection labels.
        """
        i, j = list(i), list(j)
        labels = self._labels_for("joint", names, len(i))
        params = self._joint_params(
            kind, JOINT_KINDS, axis, stiffness, f"joint {labels[0]!r}" if labels else "joints"
        )
        pi, pj = self._end_positions(i, j, labels, "joint")
        gap = np.linalg.norm(pj - pi, axis=1)
        for k in np.flatnonzero(gap > _COINCIDENT_TOL * (1 + np.abs(pi).max(axis=1, initial=0)))[
            :1
        ]:
            raise ModelError(
                f"joint {labels[k]!r}: nodes {i[k]!r} at {pi[k].tolist()} and {j[k]!r} at "
                f"{pj[k].tolist()} are not coincident; a joint connects coincident nodes "
                "(use a rigid link or a beam)"
            )
        return self._connect_many(i, j, labels, {}, kind="joint", **params)

    def add_support(
        self,
        node: Hashable,
        *,
        kind: str = "fixed",
        axis: ArrayLike | None = (0.0, 1.0, 0.0),
        stiffness: float | None = None,
        name: str | None = None,
    ) -> str:
        """Add a support: a joint from ``node`` to the ground.

        Parameters
        ----------
        kind : {"fixed", "revolute", "prismatic"}
            ``fixed`` holds all six motions; the others leave one free, as joints do.
        axis, stiffness
            As for :meth:`add_joint` (ignored by ``fixed``, which takes no stiffness).
        """
        label = self._label("support", name)
        what = f"support {label!r}"
        self._known(node, "node", what)
        if kind not in SUPPORT_KINDS:
            raise ModelError(
                f"{what}: kind must be one of {', '.join(SUPPORT_KINDS)}; got {kind!r}"
            )
        params = self._joint_params(SUPPORT_KINDS[kind], JOINT_KINDS, axis, stiffness, what)
        return self._connect(node, GROUND, label, kind="support", **params)

    def _changed(self) -> None:
        self._cache.clear()

    def _cached(self, key: Any, make: Any) -> Any:
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def _xyz(self) -> NDArray[np.float64]:
        """All node coordinates in index order, shape (n, 3) (m): a view, not to be kept."""
        return self._coords[: len(self._names)]

    def _make_graph(self) -> nx.MultiGraph:
        graph = nx.MultiGraph()
        graph.add_nodes_from(
            (n, {"pos": p}) for n, p in zip(self._names, self._xyz().copy(), strict=True)
        )
        if any(run.kind == "support" for run in self._runs):
            graph.add_node(GROUND)
        order = 0
        for run in self._runs:
            each = {name: np.array(values) for name, values in run.each.items()}
            graph.add_edges_from(
                (
                    a,
                    b,
                    label,
                    {"kind": run.kind, "order": order + k, "ends": (a, b), **run.common}
                    | {name: values[k] for name, values in each.items()},
                )
                for k, (a, b, label) in enumerate(zip(run.i, run.j, run.labels, strict=True))
            )
            order += len(run.labels)
        return graph

    def _known(self, node: Hashable, what: str = "node", where: str = "") -> Hashable:
        try:
            known = node in self._where
        except TypeError:
            known = False
        if not known:
            prefix = f"{where}: " if where else ""
            raise ModelError(f"{prefix}unknown {what} {node!r}")
        return node

    def _index(self, node: Hashable, what: str = "") -> int:
        return self._where[self._known(node, "node", what)]

    def _ends(self, i: Hashable, j: Hashable, what: str) -> tuple[NDArray, NDArray]:
        self._known(i, "node", what)
        self._known(j, "node", what)
        if i == j:
            raise ModelError(f"{what}: both ends are node {i!r}")
        xyz = self._xyz()
        return xyz[self._where[i]], xyz[self._where[j]]

    def _label(self, prefix: str, name: str | None) -> str:
        if name is None:
            count = self._counts.get(prefix, 0)
            name = f"{prefix}{count}"
            while self._has_connection(name):
                count += 1
                name = f"{prefix}{count}"
            self._counts[prefix] = count + 1
        elif not isinstance(name, str) or not name:
            raise ModelError(f"connection names must be non-empty strings, got {name!r}")
        if self._has_connection(name):
            raise ModelError(f"duplicate connection {name!r}")
        return name

    def _has_connection(self, name: str) -> bool:
        return name in self._labels

    def _connect(self, i: Hashable, j: Hashable, label: str, **attrs: Any) -> str:
        return self._connect_many([i], [j], [label], {}, **attrs)[0]

    def _connect_many(
        self,
        i: list[Hashable],
        j: list[Hashable],
        labels: list[str],
        each: dict[str, Any],
        *,
        kind: str,
        **common: Any,
    ) -> list[str]:
        """Record connections i[k]–j[k] labelled labels[k], attributes common and each[name][k]."""
        self._changed()
        self._runs.append(Run(kind, labels, i, j, common, each))
        self._labels.update(labels)
        return labels

    def _labels_for(self, prefix: str, names: Sequence[str] | None, count: int) -> list[str]:
        """Labels of ``count`` new connections (see :meth:`_label`), distinct among themselves."""
        if names is None:
            return [self._label(prefix, None) for _ in range(count)]
        names = list(names)
        if len(names) != count:
            raise ModelError(f"{count} connections need {count} names, got {len(names)}")
        labels = [self._label(prefix, name) for name in names]
        if len(set(labels)) != len(labels):
            seen: set[str] = set()
            for label in labels:
                if label in seen:
                    raise ModelError(f"duplicate connection {label!r}")
                seen.add(label)
        return labels

    def _end_positions(
        self, i: list[Hashable], j: list[Hashable], labels: list[str], kind: str
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Coordinates of the connections' ends, shape (m, 3) each; unknown or equal ends raise."""
        if not len(i) == len(j) == len(labels):
            raise ModelError(f"{kind}s: {len(i)} first ends for {len(j)} second ends")
        where = self._where
        try:
            fine = all(a != b and a in where and b in where for a, b in zip(i, j, strict=True))
        except TypeError:
            fine = False
        if not fine:
            for a, b, label in zip(i, j, labels, strict=True):
                self._ends(a, b, f"{kind} {label!r}")
        xyz = self._xyz()
        pi = xyz[np.array([where[a] for a in i], np.intp)]
        pj = xyz[np.array([where[b] for b in j], np.intp)]
        return pi, pj

    @staticmethod
    def _joint_params(
        kind: str,
        allowed: tuple[str, ...],
        axis: ArrayLike | None,
        stiffness: float | None,
        what: str,
    ) -> dict[str, Any]:
        if kind not in allowed:
            raise ModelError(f"{what}: kind must be one of {', '.join(allowed)}; got {kind!r}")
        k = _stiffness(stiffness, f"{what} stiffness")
        if kind == "weld":
            if k:
                raise ModelError(f"{what}: a weld has no free motion to give a stiffness")
            return {"joint": kind, "axis": np.array([1.0, 0.0, 0.0]), "stiffness": 0.0}
        if axis is None:
            raise ModelError(f"{what}: a {kind} joint needs an axis")
        return {"joint": kind, "axis": _unit(axis, f"{what} axis"), "stiffness": k}
