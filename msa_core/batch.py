"""Many poses of one topology at once: constraint elimination, batched dense algebra.

For a structure whose constraint connections (joints, supports, rigid links)
form a forest, every node's deflection is an exact linear function of a few
reduced coordinates: the six of each tree's root and one per free motion of a
joint, ``t = T q``. The beams' stiffness then condenses to ``K_r = Tᵀ K T``, a
small symmetric positive definite matrix per pose. Chains of constraints
compose exactly along the tree (the failure mode of some FE codes'
transformation handlers).

The reduced coordinates are numbered so that those the loaded node depends on
come last; with ``K_r = L Lᵀ`` (Cholesky) the trailing block ``L₂₂`` gives the
Schur complement ``S = L₂₂ L₂₂ᵀ`` on them, and the compliance at the node is
``T_s S⁻¹ T_sᵀ``: one factorisation and a triangular system of a few columns
per pose, no inverse of ``K_r``.

This path serves sweeps of small structures over many poses and many sets of
properties; a single large structure is solved by the sparse saddle-point path
(:mod:`msa_core.analysis`). Build a :class:`BatchPlan` once per topology with
:func:`batch_plan` and call it for each batch of poses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.sparse.csgraph import breadth_first_order, connected_components

from .arrays import GROUND_INDEX, StructureArrays
from .constraints import FREE_MOTION, spring_blocks
from .elements import beam_rotations, rigid_transfer

__all__ = [
    "Elimination",
    "BatchPlan",
    "elimination",
    "batch_plan",
    "batch_compliance",
    "tree_depths",
    "PIVOT_RATIO",
]

PIVOT_RATIO = 1e-12
"""Smallest Cholesky pivot² over the matching diagonal entry accepted as positive definite."""


@dataclass(frozen=True)
class Elimination:
    """How each node's deflection follows from the reduced coordinates.

    ``roots[k]`` owns reduced coordinates ``6k … 6k + 5``. Every other node is
    the ``child`` of one step from its ``parent`` (a node index, or
    ``GROUND_INDEX``), steps ordered parent-first: over a rigid link
    (``rigid``: ``t_child = D(p_child − p_parent) t_parent``) or a joint, whose
    free motion (``direction``, zero for a weld) is reduced coordinate ``q``
    (−1 if none). ``free_q[f]`` is the reduced coordinate of the free motion of
    joint row ``free_row[f]`` (its spring, if it has a stiffness). ``depth``
    counts the steps from the child's root (1 for the root's own children);
    ``conn`` is the connection each step crosses.
    """

    arrays: StructureArrays
    roots: NDArray[np.intp]
    parent: NDArray[np.intp]
    child: NDArray[np.intp]
    depth: NDArray[np.intp]
    rigid: NDArray[np.bool_]
    direction: NDArray[np.float64]
    q: NDArray[np.intp]
    n_reduced: int
    free_q: NDArray[np.intp]
    free_row: NDArray[np.intp]
    conn: NDArray[np.intp]


def elimination(arrays: StructureArrays) -> Elimination | None:
    """The elimination of a structure's constraints, or None if they close a loop.

    Each tree of joints, supports and rigid links is searched breadth-first
    from the ground, or else from its lowest-numbered node.
    """
    n = arrays.n_nodes
    jt = arrays.joints
    ground = n  # the ground's vertex in the search
    ends = np.concatenate([arrays.links.ends, jt.ends]).reshape(-1, 2)
    ends = np.where(ends == GROUND_INDEX, ground, ends)
    n_edges = len(ends)
    graph = sp.coo_array((np.ones(n_edges), (ends[:, 0], ends[:, 1])), shape=(n + 1, n + 1)).tocsr()
    n_parts, part = connected_components(graph, directed=False)
    # A forest has as many edges as nodes less components; more edges close a loop.
    if n_edges != n + 1 - n_parts:
        return None
    first = np.full(n_parts, ground)
    np.minimum.at(first, part, np.arange(n + 1))
    first[part[ground]] = ground
    top = n + 1  # one vertex above every tree's root: one search visits all trees
    trees = sp.coo_array(
        (
            np.ones(n_edges + n_parts),
            (
                np.concatenate([ends[:, 0], first]),
                np.concatenate([ends[:, 1], np.full(n_parts, top)]),
            ),
        ),
        shape=(n + 2, n + 2),
    ).tocsr()
    order, predecessor = breadth_first_order(trees, top, directed=False, return_predecessors=True)
    order, predecessor = order.astype(np.intp), predecessor.astype(np.intp)  # int32 keys overflow
    child = order[1:][predecessor[order[1:]] != top]
    parent = predecessor[child]
    level = tree_depths(predecessor)
    # Which edge each step crosses: edges keyed by their sorted ends.
    key = ends.min(axis=1) * (n + 1) + ends.max(axis=1)
    by_key = np.argsort(key)
    edge = by_key[
        np.searchsorted(
            key[by_key], np.minimum(parent, child) * (n + 1) + np.maximum(parent, child)
        )
    ]
    n_links = len(arrays.links.conn)
    rigid = edge < n_links
    row = np.where(rigid, 0, edge - n_links)
    direction = np.zeros((len(jt.conn), 6))  # each joint's free motion, if it has one
    for kind, free_motion in FREE_MOTION.items():
        of_kind = jt.kind == kind
        if free_motion.any() and of_kind.any():
            direction[of_kind] = spring_blocks(kind, jt.axis[of_kind])
    step_direction = np.zeros((len(child), 6))
    step_direction[~rigid] = direction[row[~rigid]]
    moves = step_direction.any(axis=1)
    conn = np.empty(len(child), np.intp)
    conn[rigid] = arrays.links.conn[edge[rigid]]
    conn[~rigid] = jt.conn[row[~rigid]]
    roots = np.sort(first[first != ground])
    offset = 6 * len(roots)
    q = np.full(len(child), -1, np.intp)
    q[moves] = offset + np.arange(moves.sum())
    return Elimination(
        arrays,
        roots,
        np.where(parent == ground, GROUND_INDEX, parent),
        child,
        level[child] - 1,
        rigid,
        step_direction,
        q,
        offset + int(moves.sum()),
        q[moves],
        row[moves],
        conn,
    )


def tree_depths(predecessor: NDArray[np.intp]) -> NDArray[np.intp]:
    """Each vertex's number of steps from the root of a search tree (0 if it has no parent).

    ``predecessor`` as scipy's ``csgraph`` searches return it (negative: no
    parent); found by pointer jumping, in log₂(depth) passes over the arrays.
    """
    vertex = np.arange(len(predecessor))
    up = np.where(predecessor >= 0, predecessor, vertex)
    depth = (up != vertex).astype(np.intp)
    while np.any(up[up] != up):
        depth += np.where(up != vertex, depth[up], 0)
        up = up[up]
    return depth


def natural_deformations(
    R: NDArray[np.float64],
    L: NDArray[np.float64],
    E: NDArray[np.float64],
    G: NDArray[np.float64],
    A: NDArray[np.float64],
    Iy: NDArray[np.float64],
    Iz: NDArray[np.float64],
    J: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Beams' six natural deformations, scaled by √stiffness, from their end deflections.

    The Euler–Bernoulli beam stiffness of :func:`msa_core.elements.beam_local_stiffness`
    is ``Gᵀ G`` with the six rows of ``G`` the beam's deformations free of rigid
    motion (Argyris' natural modes; Przemieniecki 1968, section 5.6): elongation
    (``EA/L``), twist (``GJ/L``), and in each bending plane the symmetric and
    antisymmetric end rotations relative to the chord, ``φi + φj`` (``3EI/L``)
    and ``φi − φj`` (``EI/L``), since ``EI/L [[4, 2], [2, 4]]`` has eigenvalues
    6 and 2 on them. In global axes the stiffness is ``Hᵀ H`` with
    ``H = [H_i H_j]`` returned here.

    Parameters
    ----------
    R : ndarray, shape (..., 3, 3)
        Local-to-global rotations, columns ``ex ey ez`` (:func:`~msa_core.elements.beam_rotations`).
    L, E, G, A, Iy, Iz, J : ndarray, shape (...)
        Lengths (m) and properties (Pa, m², m⁴).

    Returns
    -------
    H : ndarray, shape (..., 2, 6, 6)
        ``H[..., e]`` maps end e's global deflection ``[u, θ]`` (m, rad) to its
        share of the deformations (√(N·m)): elongation, twist, bending about
        local z (symmetric, antisymmetric), bending about local y (same).
    """
    ex, ey, ez = (R[..., None, :, k] for k in range(3))  # (..., 1, 3)
    sign = np.array([-1.0, 1.0])[:, None]  # end i counts negative in a difference
    lever = (2 / L)[..., None, None]
    root = np.sqrt(np.stack([E * A, G * J, 3 * E * Iz, E * Iz, 3 * E * Iy, E * Iy]) / L)
    a0, a1, a2, a3, a4, a5 = root[..., None, None]  # each (..., 1, 1)
    H = np.zeros((*L.shape, 2, 6, 6))
    H[..., 0, :3] = sign * a0 * ex
    H[..., 1, 3:] = sign * a1 * ex
    H[..., 2, :3] = -sign * (a2 * lever) * ey  # v = ey·u: the chord's rotation about ez
    H[..., 2, 3:] = a2 * ez
    H[..., 3, 3:] = -sign * a3 * ez
    H[..., 4, :3] = sign * (a4 * lever) * ez  # w = ez·u: the chord's rotation about −ey
    H[..., 4, 3:] = a4 * ey
    H[..., 5, 3:] = -sign * a5 * ey
    return H


def _blocks(A: NDArray[np.float64]) -> list[tuple[NDArray[np.intp], NDArray[np.intp]]]:
    """Independent blocks of ``Aᵀ A`` over all poses (``A``: shape (rows, r, P)).

    Returns the (rows, sorted columns) of each block.

    Columns that no row of any pose couples are exactly uncoupled in ``K_r``
    (e.g. in-plane and out-of-plane motion of a planar structure), so each
    block is factorised on its own: a fraction of the dense cost.
    """
    pattern: NDArray[np.bool_] = np.asarray(A.any(axis=2))  # (rows, r)
    coupled = pattern.T.astype(np.int64) @ pattern.astype(np.int64)  # (r, r), small
    _, label = connected_components(coupled, directed=False)
    used = pattern.any(axis=1)
    out = []
    for b in range(label.max() + 1):
        cols = np.flatnonzero(label == b)
        rows = np.flatnonzero(used & pattern[:, cols].any(axis=1))
        out.append((rows, cols))
    return out


@dataclass(frozen=True)
class BatchPlan:
    """Everything about one topology and loaded node that does not change between poses.

    Reduced coordinates are renumbered so that the ``n_node`` the loaded node
    depends on are the last ones. Index arrays (``r`` = number of reduced
    coordinates, which also pads; ``s`` = most coordinates one node depends on):

    Attributes
    ----------
    elimination : Elimination
    node : int
        The node whose compliance is computed.
    node_cols : ndarray, shape (n + 1, s)
        Reduced coordinates of each node's deflection (last row: the ground).
    scatter : ndarray, shape (2, m * 6 * s)
        Flat index in the ``(6 m, r + 1)`` deformation matrix of each entry of
        end i's and end j's share (row ``6 e + k``: deformation k of beam e).
    free_q : ndarray, shape (f,)
        Reduced coordinate of each joint's free motion.
    n_node : int
    """

    elimination: Elimination
    node: int
    node_cols: NDArray[np.intp]
    scatter: NDArray[np.intp]
    free_q: NDArray[np.intp]
    n_node: int

    def compliance(
        self,
        coords: NDArray[np.float64],
        *,
        E: ArrayLike | None = None,
        G: ArrayLike | None = None,
        A: ArrayLike | None = None,
        Iy: ArrayLike | None = None,
        Iz: ArrayLike | None = None,
        J: ArrayLike | None = None,
        joint_stiffness: ArrayLike | None = None,
    ) -> NDArray[np.float64] | None:
        """6x6 compliance at :attr:`node` for each pose; see :func:`batch_compliance`."""
        arrays = self.elimination.arrays
        b = arrays.beams
        P, m = coords.shape[0], len(b.conn)
        r = self.elimination.n_reduced
        props = [
            np.broadcast_to(np.asarray(getattr(b, name) if x is None else x, float), (P, m))
            for name, x in zip(("E", "G", "A", "Iy", "Iz", "J"), (E, G, A, Iy, Iz, J), strict=True)
        ]
        springs = np.broadcast_to(
            np.asarray(arrays.joints.stiffness if joint_stiffness is None else joint_stiffness),
            (P, len(arrays.joints.conn)),
        )[:, self.elimination.free_row]

        T = self._node_transformations(coords)  # (P, n + 1, 6, s)
        pi = coords[:, b.ends[:, 0]].reshape(-1, 3)
        pj = coords[:, b.ends[:, 1]].reshape(-1, 3)
        R, L = beam_rotations(pi, pj, np.broadcast_to(b.orientation, (P, m, 3)).reshape(-1, 3))
        H = natural_deformations(R.reshape(P, m, 3, 3), L.reshape(P, m), *props)
        deform = H @ T[:, b.ends]  # (P, m, 2, 6, s): each end's share, on its own columns
        # Rows of all beams' deformations against all reduced coordinates: K_r = Aᵀ A.
        # Built pose-last, so that each scattered entry is a contiguous run over poses.
        A_t = np.zeros((6 * m * (r + 1), P))
        A_t[self.scatter[0]] = deform[:, :, 0].reshape(P, -1).T
        A_t[self.scatter[1]] += deform[:, :, 1].reshape(P, -1).T
        A_3 = A_t.reshape(6 * m, r + 1, P)
        c = self.n_node
        Tn = T[:, self.node, :, :c]  # its columns are the last c reduced coordinates, in order
        compliance = np.zeros((P, 6, 6))
        for rows, cols in _blocks(A_3[:, :r]):
            A_b = np.ascontiguousarray(A_3[rows[:, None], cols].transpose(2, 0, 1))
            K = A_b.transpose(0, 2, 1) @ A_b
            spring = np.isin(self.free_q, cols)
            at = np.searchsorted(cols, self.free_q[spring])
            K[:, at, at] += springs[:, spring]
            diag = np.einsum("prr->pr", K)
            if np.any(diag <= 0):
                return None
            try:
                chol = np.linalg.cholesky(K)
            except np.linalg.LinAlgError:
                return None
            if np.any(np.einsum("prr->pr", chol) ** 2 < PIVOT_RATIO * diag):
                return None
            mine = cols[cols >= r - c]  # the node's coordinates in this block, last
            if mine.size:
                k = mine.size
                Y = np.linalg.solve(chol[:, -k:, -k:], Tn[:, :, mine - (r - c)].transpose(0, 2, 1))
                compliance += Y.transpose(0, 2, 1) @ Y
        return compliance if np.all(np.isfinite(compliance)) else None

    def _node_transformations(self, coords: NDArray[np.float64]) -> NDArray[np.float64]:
        """``T`` per pose and node on its own columns ``node_cols``, shape (P, n + 1, 6, s)."""
        e = self.elimination
        P = coords.shape[0]
        T = np.zeros((P, e.arrays.n_nodes + 1, 6, self.node_cols.shape[1]))  # last: ground
        T[:, e.roots, :, :6] = np.eye(6)
        width = np.zeros(e.arrays.n_nodes + 1, np.intp)
        width[e.roots] = 6
        for parent, child, rigid, direction, q in zip(
            e.parent, e.child, e.rigid, e.direction, e.q, strict=True
        ):
            s = width[parent]
            if rigid:
                lever = coords[:, child] - coords[:, parent]
                T[:, child, :, :s] = rigid_transfer(lever) @ T[:, parent, :, :s]
            else:
                T[:, child, :, :s] = T[:, parent, :, :s]
            if q >= 0:
                T[:, child, :, s] = direction
                s += 1
            width[child] = s
        return T


def batch_plan(arrays: StructureArrays, node: int) -> BatchPlan | None:
    """The per-topology part of :func:`batch_compliance`, or None if constraints close a loop.

    Parameters
    ----------
    arrays : StructureArrays
        Topology, properties and joint axes.
    node : int
        Index of the node whose compliance is wanted.
    """
    e = elimination(arrays)
    if e is None:
        return None
    n, r = arrays.n_nodes, e.n_reduced
    cols: dict[int, list[int]] = {GROUND_INDEX: []}
    for k, root in enumerate(e.roots.tolist()):
        cols[root] = list(range(6 * k, 6 * k + 6))
    for parent, child, q in zip(e.parent.tolist(), e.child.tolist(), e.q.tolist(), strict=True):
        cols[child] = cols[parent] + ([q] if q >= 0 else [])
    # Renumber: the loaded node's coordinates last, in the order of its columns.
    last = cols[node]
    order = [q for q in range(r) if q not in set(last)] + last
    new = np.empty(r + 1, np.intp)
    new[order] = np.arange(r)
    new[r] = r
    width = max(len(c) for c in cols.values())
    node_cols = np.full((n + 1, width), r, np.intp)
    for i, c in cols.items():
        node_cols[i, : len(c)] = new[c]

    ends = arrays.beams.ends
    m = len(ends)
    rows = (6 * np.arange(m))[:, None, None, None] + np.arange(6)[:, None]  # (m, 1, 6, 1)
    scatter = (rows * (r + 1) + node_cols[ends][:, :, None, :]).transpose(1, 0, 2, 3)
    scatter = np.ascontiguousarray(scatter).reshape(2, -1)
    return BatchPlan(e, node, node_cols, scatter, new[e.free_q], len(last))


def batch_compliance(
    arrays: StructureArrays,
    coords: NDArray[np.float64],
    node: int,
    *,
    E: ArrayLike | None = None,
    G: ArrayLike | None = None,
    A: ArrayLike | None = None,
    Iy: ArrayLike | None = None,
    Iz: ArrayLike | None = None,
    J: ArrayLike | None = None,
    joint_stiffness: ArrayLike | None = None,
) -> NDArray[np.float64] | None:
    """6x6 compliance at node index ``node`` for each pose's coordinates and properties.

    Parameters
    ----------
    arrays : StructureArrays
        Topology, joint axes and the default properties (shared by all poses).
    coords : ndarray, shape (P, n, 3)
        Node coordinates of each pose (m). Nodes joined by a joint must coincide.
    node : int
    E, G, A, Iy, Iz, J : array_like, shape (P, m) or (m,), optional
        Beam properties per pose (Pa, m², m⁴); default those of ``arrays.beams``.
    joint_stiffness : array_like, shape (P, j) or (j,), optional
        Spring on each joint's free motion per pose (N/m or N·m/rad; 0 = passive);
        default ``arrays.joints.stiffness``.

    Returns
    -------
    ndarray, shape (P, 6, 6), or None
        None where the constraints close a loop or some pose's reduced stiffness
        is not safely positive definite (a mechanism, or too ill-conditioned to
        tell): the caller then solves those poses by the diagnosing path.
    """
    plan = batch_plan(arrays, node)
    if plan is None:
        return None
    return plan.compliance(
        coords, E=E, G=G, A=A, Iy=Iy, Iz=Iz, J=J, joint_stiffness=joint_stiffness
    )
