"""Many poses of one topology at once: constraint elimination, batched dense algebra.

For a structure whose constraint connections (joints, supports, rigid links)
form a forest, every node's deflection is an exact linear function of a few
reduced coordinates: the six of each tree's root and one per free motion of a
joint, ``t = T q``. The beams' stiffness then condenses to ``K_r = Tᵀ K T``, a
small symmetric positive definite matrix per pose, and the compliance at a
node is ``T_n K_r⁻¹ T_nᵀ``. Chains of constraints compose exactly along the
tree (the failure mode of some FE codes' transformation handlers).

This path serves sweeps of small structures over many poses; a single large
structure is solved by the sparse saddle-point path (:mod:`msa_core.analysis`).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .arrays import GROUND_INDEX, StructureArrays
from .constraints import FREE_MOTION, spring_blocks
from .elements import beam_local_stiffness, beam_rotations, rigid_transfer, to_global

__all__ = ["Elimination", "elimination", "batch_compliance", "PIVOT_RATIO"]

PIVOT_RATIO = 1e-12
"""Smallest Cholesky pivot² over the matching diagonal entry accepted as positive definite."""


@dataclass(frozen=True)
class _Step:
    parent: int  # node index, GROUND_INDEX for the ground
    child: int
    rigid: bool  # a rigid link: t_child = D(p_child − p_parent) t_parent
    free: NDArray[np.float64] | None  # (6,) direction of the free motion, if any
    q: int  # reduced coordinate of the free motion (−1 if none)


@dataclass(frozen=True)
class Elimination:
    """How each node's deflection follows from the reduced coordinates.

    ``roots[k]`` owns reduced coordinates ``6k … 6k + 5``; ``steps`` visit the
    other nodes parent-first; ``spring_q``/``spring_k`` are the elastic free motions.
    """

    arrays: StructureArrays
    roots: tuple[int, ...]
    steps: tuple[_Step, ...]
    n_reduced: int
    spring_q: NDArray[np.intp]
    spring_k: NDArray[np.float64]


def elimination(arrays: StructureArrays) -> Elimination | None:
    """The elimination of a structure's constraints, or None if they close a loop."""
    n = arrays.n_nodes
    graph = nx.MultiGraph()
    graph.add_nodes_from(range(n))
    graph.add_node(GROUND_INDEX)
    for c, (i, j) in zip(arrays.links.conn, arrays.links.ends, strict=True):
        graph.add_edge(int(i), int(j), key=int(c), kind="link")
    jt = arrays.joints
    for row, (c, (i, j)) in enumerate(zip(jt.conn, jt.ends, strict=True)):
        graph.add_edge(int(i), int(j), key=int(c), kind="joint", row=row)
    # A forest has as many edges as nodes less components; more edges close a loop.
    if graph.number_of_edges() != n + 1 - nx.number_connected_components(graph):
        return None

    roots: list[int] = []
    steps: list[_Step] = []
    n_q = 0
    springs: list[tuple[int, float]] = []
    seen: set[int] = set()
    order = [GROUND_INDEX] + list(range(n))
    for start in order:
        if start in seen:
            continue
        seen.add(start)
        if start != GROUND_INDEX:
            roots.append(start)
        queue = deque([start])
        while queue:
            parent = queue.popleft()
            for _, child, data in graph.edges(parent, data=True):
                if child in seen:
                    continue
                seen.add(child)
                queue.append(child)
                if data["kind"] == "link":
                    steps.append(_Step(parent, child, True, None, -1))
                    continue
                row = data["row"]
                kind = str(jt.kind[row])
                free = None
                q = -1
                if FREE_MOTION[kind].any():
                    free = spring_blocks(kind, jt.axis[row : row + 1])[0]
                    q = n_q
                    n_q += 1
                    if jt.stiffness[row] > 0:
                        springs.append((q, float(jt.stiffness[row])))
                steps.append(_Step(parent, child, False, free, q))
    offset = 6 * len(roots)
    steps = [
        _Step(s.parent, s.child, s.rigid, s.free, s.q + offset if s.q >= 0 else -1)
        for s in steps
    ]
    spring_q = np.array([q + offset for q, _ in springs], np.intp)
    spring_k = np.array([k for _, k in springs])
    return Elimination(arrays, tuple(roots), tuple(steps), offset + n_q, spring_q, spring_k)


def _beam_columns(e: Elimination) -> NDArray[np.intp]:
    """Reduced coordinates each beam's two nodes depend on, shape (m, w), padded with r."""
    support: dict[int, set[int]] = {GROUND_INDEX: set()}
    for k, root in enumerate(e.roots):
        support[root] = set(range(6 * k, 6 * k + 6))
    for s in e.steps:
        support[s.child] = support[s.parent] | ({s.q} if s.q >= 0 else set())
    sets = [sorted(support[int(i)] | support[int(j)]) for i, j in e.arrays.beams.ends]
    width = max((len(c) for c in sets), default=0)
    return np.array([c + [e.n_reduced] * (width - len(c)) for c in sets], np.intp).reshape(
        -1, width
    )


def _transformation(e: Elimination, coords: NDArray[np.float64]) -> NDArray[np.float64]:
    """``T`` per pose, shape (P, n, 6, r): node deflections from reduced coordinates."""
    P = coords.shape[0]
    T = np.zeros((P, e.arrays.n_nodes + 1, 6, e.n_reduced))  # last row: the ground
    for k, root in enumerate(e.roots):
        T[:, root, :, 6 * k : 6 * k + 6] = np.eye(6)
    for s in e.steps:
        parent = T[:, s.parent]
        if s.rigid:
            r = coords[:, s.child] - coords[:, s.parent]
            T[:, s.child] = np.einsum("pab,pbr->par", rigid_transfer(r), parent)
        else:
            T[:, s.child] = parent
            if s.free is not None:
                T[:, s.child, :, s.q] += s.free
    return T[:, :-1]


def batch_compliance(
    arrays: StructureArrays, coords: NDArray[np.float64], node: int
) -> NDArray[np.float64] | None:
    """6x6 compliance at node index ``node`` for each pose's coordinates.

    Parameters
    ----------
    arrays : StructureArrays
        Topology, properties and joint axes (shared by all poses).
    coords : ndarray, shape (P, n, 3)
        Node coordinates of each pose (m).
    node : int

    Returns
    -------
    ndarray, shape (P, 6, 6), or None
        None where the constraints close a loop or some pose's reduced stiffness
        is not safely positive definite (a mechanism, or too ill-conditioned to
        tell): the caller then solves those poses by the diagnosing path.
    """
    e = elimination(arrays)
    if e is None:
        return None
    P, n = coords.shape[0], arrays.n_nodes
    b = arrays.beams
    m = len(b.conn)
    pi = coords[:, b.ends[:, 0]].reshape(-1, 3)
    pj = coords[:, b.ends[:, 1]].reshape(-1, 3)
    R, L = beam_rotations(pi, pj, np.tile(b.orientation, (P, 1)))
    props = (np.tile(x, P) for x in (b.E, b.G, b.A, b.Iy, b.Iz, b.J))
    k = to_global(beam_local_stiffness(*props, L), R).reshape(P, m, 12, 12)

    r = e.n_reduced
    T = _transformation(e, coords).reshape(P, 6 * n, r)
    T = np.concatenate([T, np.zeros((P, 6 * n, 1))], axis=2)  # column r: padding
    # Each beam touches only the reduced coordinates its two nodes depend on.
    cols = _beam_columns(e)  # (m, w), padded with r
    dofs = (6 * b.ends[:, :, None] + np.arange(6)).reshape(m, 12)
    Te = T[:, dofs[:, :, None], cols[:, None, :]]  # (P, m, 12, w)
    ke = Te.transpose(0, 1, 3, 2) @ k @ Te  # (P, m, w, w)
    w = cols.shape[1]
    scatter = sp.csr_array(
        (
            np.ones(m * w * w),
            (np.arange(m * w * w), (cols[:, :, None] * (r + 1) + cols[:, None, :]).ravel()),
        ),
        shape=(m * w * w, (r + 1) ** 2),
    )
    Kr = (scatter.T @ ke.reshape(P, -1).T).T.reshape(P, r + 1, r + 1)[:, :r, :r].copy()
    Kr[:, e.spring_q, e.spring_q] += e.spring_k

    diag = np.einsum("prr->pr", Kr)
    if np.any(diag <= 0):
        return None
    try:
        chol = np.linalg.cholesky(Kr)
    except np.linalg.LinAlgError:
        return None
    if np.any(np.einsum("prr->pr", chol) ** 2 < PIVOT_RATIO * diag):
        return None
    Tn = T[:, 6 * node : 6 * node + 6, :r]  # (P, 6, r)
    X = np.linalg.solve(Kr, Tn.transpose(0, 2, 1))
    return Tn @ X
