"""Constraint elimination: the constraint forest, node maps and relative trees.

Where the joints, supports and rigid links of a structure form a forest (no
loop among themselves), every node's deflection is an exact linear function of
a few reduced coordinates: the six of each tree's root and one per free motion
of a joint or support (a step may free several), ``t_n = T_n q``
(:func:`node_maps`). The beams' and springs' stiffness, and any other element
matrix, then condenses to ``Tᵀ K T``. Chains of constraints compose exactly
along the tree (the failure mode of some FE codes' transformation handlers).

Slender structures (lifts, chains) are better reduced relative to their
neighbours (:class:`RelativeTree`): in absolute coordinates their soft
motions are tiny differences of huge deflections.

This module is the one place where the elimination is built; the sparse
reduction (:mod:`msa_core.reduction`) of one structure and the batched solve
of many poses (:mod:`msa_core.batch`) both use it.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .arrays import GROUND_INDEX, StructureArrays
from .constraints import free_directions
from .corotational import cross
from .graphs import breadth_first, components

__all__ = [
    "Elimination",
    "NodeMaps",
    "RelativeTree",
    "elimination",
    "node_maps",
    "node_columns",
    "NodeColumns",
    "relative_tree",
    "tree_depths",
    "MAX_CYCLE",
]


@dataclass(frozen=True)
class Elimination:
    """How each node's deflection follows from the reduced coordinates.

    ``roots[k]`` owns reduced coordinates ``6k … 6k + 5``. Every other node is
    the ``child`` of one step from its ``parent`` (a node index, or
    ``GROUND_INDEX``), steps ordered breadth-first (by ``depth``, parents first): over a rigid link
    (``rigid``: ``t_child = D(p_child − p_parent) t_parent``) or a joint or
    support, which frees ``n_free`` motions. ``depth`` counts the steps from
    the child's root (1 for the root's own children); ``conn`` is the
    connection each step crosses.

    The free motions, step by step in step order: free motion ``f`` of step
    ``free_step[f]`` moves the child relative to the parent along the unit
    ``direction[f]`` (6,) by the reduced coordinate ``free_q[f]``; it is motion
    ``free_dof[f]`` of joint row ``free_row[f]`` (its spring, if that has a
    stiffness).
    """

    arrays: StructureArrays
    roots: NDArray[np.intp]
    parent: NDArray[np.intp]
    child: NDArray[np.intp]
    depth: NDArray[np.intp]
    rigid: NDArray[np.bool_]
    n_free: NDArray[np.intp]
    conn: NDArray[np.intp]
    n_reduced: int
    direction: NDArray[np.float64]
    free_step: NDArray[np.intp]
    free_q: NDArray[np.intp]
    free_row: NDArray[np.intp]
    free_dof: NDArray[np.intp]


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
    n_parts, part = components(ends, n + 1)
    # A forest has as many edges as nodes less components; more edges close a loop.
    if n_edges != n + 1 - n_parts:
        return None
    first_node = np.full(n_parts, ground)
    np.minimum.at(first_node, part, np.arange(n + 1))
    first_node[part[ground]] = ground
    top = n + 1  # one vertex above every tree's root: one search visits all trees
    above = np.stack([first_node, np.full(n_parts, top)], axis=1)
    order, predecessor = breadth_first(np.concatenate([ends, above]), n + 2, top)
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
    # Each joint's free motions, joint by joint: those of joint row k start at first[k].
    count = jt.free.sum(axis=1)
    first = np.concatenate([[0], np.cumsum(count)[:-1]]).astype(np.intp)
    n_free = np.where(rigid, 0, count[row] if len(count) else 0).astype(np.intp)
    free_step = np.repeat(np.arange(len(child)), n_free)
    rank = np.arange(len(free_step)) - np.repeat(np.cumsum(n_free) - n_free, n_free)
    motion = first[row[free_step]] + rank  # index among all joints' free motions
    joint_row, joint_dof = np.nonzero(jt.free)
    conn = np.empty(len(child), np.intp)
    conn[rigid] = arrays.links.conn[edge[rigid]]
    conn[~rigid] = jt.conn[row[~rigid]]
    roots = np.sort(first_node[first_node != ground])
    offset = 6 * len(roots)
    return Elimination(
        arrays,
        roots,
        np.where(parent == ground, GROUND_INDEX, parent),
        child,
        level[child] - 1,
        rigid,
        n_free,
        conn,
        offset + len(free_step),
        free_directions(jt.frame, jt.free)[motion],
        free_step,
        offset + np.arange(len(free_step)),
        joint_row[motion].astype(np.intp),
        joint_dof[motion].astype(np.intp),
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


@dataclass(frozen=True)
class NodeMaps:
    """Each node's deflection as ``t_n = T[..., n, :, :] @ q[cols[n]]``.

    Attributes
    ----------
    cols : ndarray, shape (n + 1, w)
        Reduced coordinates each node depends on, its tree's six first (if it
        has a tree root) then the free motions along its path; the value
        ``r`` pads. The last row is the ground (no coordinates).
    T : ndarray, shape (..., n + 1, 6, w)
        The maps, one set per pose (leading axes as the coordinates').
    """

    cols: NDArray[np.intp]
    T: NDArray[np.float64]


def node_maps(
    e: Elimination,
    coords: NDArray[np.float64],
    directions: NDArray[np.float64] | None = None,
    columns: NodeColumns | None = None,
) -> NodeMaps:
    """The node maps of elimination ``e`` for node coordinates ``coords`` (..., n, 3) (m).

    In closed form, all poses at once: each reduced coordinate a node depends on is a
    root's unit motion or a free motion ``d`` (``directions`` (f, 6), default
    ``e.direction``) about its origin ``o`` (the root, or the free motion's child node),
    and moves the node by ``D(x_n − x_o) d``, ``D(r) = [[I, −[r]ₓ], [0, I]]``: the
    levers of the steps between them compose to the one from ``o`` to the node (joints
    join coincident nodes). The loaded mode passes the joints' axes where they are turned,
    and ``columns`` (:func:`node_columns` of ``e``), made once for all its poses.
    """
    columns = node_columns(e) if columns is None else columns
    n, width = e.arrays.n_nodes, columns.cols.shape[1]
    poses = coords.shape[:-2]
    x = np.zeros((*poses, n + 1, 3))  # the last row: the ground, at the origin
    x[..., :n, :] = coords
    moves = np.concatenate([np.eye(6), e.direction if directions is None else directions])
    moves = np.concatenate([moves, np.zeros((1, 6))])  # the padding's: none
    T = np.empty((*poses, n + 1, 6, width))
    for start in range(0, n + 1, _NODES):  # small temporaries on long lifts
        rows = slice(start, start + _NODES)
        d = moves[columns.which[rows]]  # (nodes, w, 6)
        lever = x[..., rows, None, :] - x[..., columns.origin[rows], :]
        T[..., rows, 3:, :] = np.swapaxes(d[..., 3:], -1, -2)
        T[..., rows, :3, :] = np.swapaxes(d[..., :3] + cross(d[..., 3:], lever), -1, -2)
    return NodeMaps(columns.cols, T)


_NODES = 4096


@dataclass(frozen=True)
class NodeColumns:
    """The reduced coordinates each node depends on, and what each one is."""

    cols: NDArray[np.intp]  # (n + 1, w) as NodeMaps.cols
    origin: NDArray[np.intp]  # (n + 1, w) each column's origin node (n: the ground, padding)
    which: NDArray[np.intp]  # (n + 1, w) its motion: 0-5 a root's, 6 + f free motion f


def node_columns(e: Elimination) -> NodeColumns:
    """The reduced coordinates each node depends on (its tree's six first, then the free
    motions along its path; ``r`` pads), found level by level down the trees, with each
    one's origin and motion."""
    n, r = e.arrays.n_nodes, e.n_reduced
    levels = int(e.depth[-1]) if len(e.depth) else 0  # steps come breadth-first: by depth
    bounds = np.searchsorted(e.depth, np.arange(1, levels + 2)).tolist()
    free_bounds = np.searchsorted(e.free_step, bounds).tolist()
    used = np.zeros(n + 1, np.intp)
    used[e.roots] = 6
    for start, stop in itertools.pairwise(bounds):
        used[e.child[start:stop]] = used[e.parent[start:stop]] + e.n_free[start:stop]
    cols = np.full((n + 1, int(used.max(initial=0))), r, np.intp)
    if len(e.roots):
        cols[e.roots, :6] = 6 * np.arange(len(e.roots))[:, None] + np.arange(6)
    step_start = np.cumsum(e.n_free) - e.n_free  # each step's first free motion
    for level in range(levels):
        start, stop = bounds[level], bounds[level + 1]
        cols[e.child[start:stop]] = cols[e.parent[start:stop]]
        free = np.arange(free_bounds[level], free_bounds[level + 1])
        step = e.free_step[free]
        cols[e.child[step], used[e.parent[step]] + free - step_start[step]] = e.free_q[free]
    k6 = 6 * len(e.roots)
    root, moving = cols < k6, (cols >= k6) & (cols < r)
    origin = np.full(cols.shape, n)
    origin[root] = e.roots[cols[root] // 6]
    origin[moving] = e.child[e.free_step[cols[moving] - k6]]
    which = np.full(cols.shape, 6 + len(e.free_q))  # a zero motion: the padding
    which[root] = cols[root] % 6
    which[moving] = 6 + cols[moving] - k6
    return NodeColumns(cols, origin, which)


@dataclass(frozen=True)
class RelativeTree:
    """Reduced coordinates of each constraint tree relative to a parent tree.

    The root of tree ``k`` moves as ``U_k = D(x_k − x_p) U_p + V_k`` with ``p =
    parent[k]`` (the ground, index ``len(parent)``, does not move): ``V_k`` is
    the deformation between neighbouring trees, and a node's rigid part is
    ``Σ D(x_n − x_k) V_k`` over the trees ``k`` from its own down to the
    ground. In a beam's deformation ``t_b − D(x_b − x_a) t_a`` the trees below
    the two ends' common ancestor cancel exactly, analytically: only the
    ``cycle`` of trees between them remains. Long slender structures (lifts
    of thousands of stages) keep their accuracy this way: in absolute
    coordinates their soft motions are small differences of large deflections,
    and the condition number of a lift grows like n⁴ in its stages (measured),
    in relative coordinates like n².
    """

    root_of: NDArray[np.intp]  # (n + 1,) each node's tree; len(parent) for the ground's
    parent: NDArray[np.intp]  # (n_trees,) parent tree
    order: NDArray[np.intp]  # (n_trees,) the trees breadth-first, parents before children
    origin: NDArray[np.float64]  # (n_trees, 3) each tree root's coordinates (m)
    cycle: NDArray[np.intp]  # (m, S) trees in each beam's cycle; −1 pads
    sign: NDArray[np.float64]  # (m, S) +1 on the end-j side, −1 on the end-i side

    def chain(self, node: int) -> NDArray[np.intp]:
        """Trees from ``node``'s own down to the ground's (excluded)."""
        out, k, ground = [], self.root_of[node], len(self.parent)
        while k != ground:
            out.append(k)
            k = self.parent[k]
        return np.array(out, np.intp)


MAX_CYCLE = 8
"""Most trees a beam's cycle may pass for relative coordinates to be used."""


def relative_tree(
    e: Elimination, cols: NDArray[np.intp], coords: NDArray[np.float64]
) -> RelativeTree | None:
    """The breadth-first tree of constraint trees joined by beams, or None.

    None where some beam's cycle passes more than :data:`MAX_CYCLE` trees
    (rings, grids: absolute coordinates are then both sparser and accurate).
    """
    ground = len(e.roots)
    root_of = np.where(cols[:, 0] < 6 * ground, cols[:, 0] // 6, ground)
    ends = root_of[e.arrays.beams.ends]
    order, parent = breadth_first(ends, ground + 1, ground)
    if len(order) != ground + 1:
        return None
    depth = tree_depths(parent)
    a, b = ends[:, 0].copy(), ends[:, 1].copy()
    cycle, sign = [], []
    for _ in range(MAX_CYCLE + 1):
        differ = a != b
        if not differ.any():
            break
        up_a = differ & (depth[a] >= depth[b])
        up_b = differ & ~up_a
        cycle.append(np.where(up_a, a, np.where(up_b, b, -1)))
        sign.append(np.where(up_a, -1.0, 1.0))
        a = np.where(up_a, parent[a], a)
        b = np.where(up_b, parent[b], b)
    else:
        return None
    m = len(ends)
    return RelativeTree(
        root_of,
        parent[:ground],
        order[1:].astype(np.intp),
        coords[e.roots].reshape(-1, 3),
        np.stack(cycle, axis=1) if cycle else np.zeros((m, 0), np.intp),
        np.stack(sign, axis=1) if sign else np.zeros((m, 0)),
    )
