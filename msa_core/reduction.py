"""Constraint elimination for one large structure: a sparse, symmetric positive definite system.

Where the joints, supports and rigid links form a forest (see
:func:`msa_core.batch.elimination`), every node's deflection is an exact
linear function ``t_n = T_n q`` of the reduced coordinates ``q``. The beams'
and springs' stiffness condenses to ``K_r = Tᵀ K T``: half the size of the
saddle-point system, positive definite, and factorised by a symmetric
ordering without pivoting. A pivot that is not safely positive (a mechanism,
or too ill-conditioned to tell) hands the structure back to the saddle-point
path, which diagnoses it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .analysis import MAX_RESIDUAL, warn_if_ill_conditioned
from .arrays import StructureArrays
from .batch import PIVOT_RATIO, Elimination, elimination
from .elements import beam_local_stiffness, beam_rotations, rigid_transfer, to_global

__all__ = ["ReducedFactorization", "node_blocks", "reduce"]

_PIVOT_SCREEN = 1e-8


def node_blocks(
    e: Elimination, coords: NDArray[np.float64]
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Each node's deflection as ``t_n = T[n] @ q[cols[n]]``.

    Returns
    -------
    cols : ndarray, shape (n + 1, w)
        Reduced coordinates each node depends on; the value ``r`` pads. The
        last row is the ground (no coordinates).
    T : ndarray, shape (n + 1, 6, w)
    """
    n, r = e.arrays.n_nodes, e.n_reduced
    parent = np.array([s.parent for s in e.steps], np.intp)
    child = np.array([s.child for s in e.steps], np.intp)
    rigid = np.array([s.rigid for s in e.steps], bool)
    q = np.array([s.q for s in e.steps], np.intp)
    direction = np.array([np.zeros(6) if s.free is None else s.free for s in e.steps])
    depth = np.zeros(n + 1, np.intp)  # index −1 (the ground) is the last row
    for p, c in zip(parent, child, strict=True):  # steps come parent-first
        depth[c] = depth[p] + 1
    width = 6 + int(depth.max(initial=0))
    cols = np.full((n + 1, width), r, np.intp)
    T = np.zeros((n + 1, 6, width))
    used = np.zeros(n + 1, np.intp)
    roots = np.array(e.roots, np.intp)
    cols[roots, :6] = 6 * np.arange(len(roots))[:, None] + np.arange(6)
    T[roots, :, :6] = np.eye(6)
    used[roots] = 6
    step_depth = depth[child]
    for level in range(1, width - 5):
        at = np.flatnonzero(step_depth == level)
        p, c = parent[at], child[at]
        T[c] = T[p]
        links = at[rigid[at]]
        if links.size:
            lever = coords[child[links]] - coords[parent[links]]  # links never touch the ground
            T[child[links]] = rigid_transfer(lever) @ T[parent[links]]
        cols[c] = cols[p]
        used[c] = used[p]
        free = at[q[at] >= 0]
        slot = used[child[free]]
        cols[child[free], slot] = q[free]
        T[child[free], :, slot] = direction[free]
        used[child[free]] += 1
    return cols, T


def reduce(arrays: StructureArrays) -> ReducedFactorization | None:
    """Factorise the eliminated system of ``arrays``, or None to use the saddle-point path."""
    e = elimination(arrays)
    if e is None or e.n_reduced == 0:
        return None
    cols, T = node_blocks(e, arrays.coords)
    b = arrays.beams
    R, L = beam_rotations(arrays.coords[b.ends[:, 0]], arrays.coords[b.ends[:, 1]], b.orientation)
    k = to_global(beam_local_stiffness(b.E, b.G, b.A, b.Iy, b.Iz, b.J, L), R)
    w = cols.shape[1]
    m = len(b.conn)
    te = np.zeros((m, 12, 2 * w))
    te[:, :6, :w] = T[b.ends[:, 0]]
    te[:, 6:, w:] = T[b.ends[:, 1]]
    ke = te.transpose(0, 2, 1) @ k @ te
    ce = np.concatenate([cols[b.ends[:, 0]], cols[b.ends[:, 1]]], axis=1)
    r = e.n_reduced
    rows = np.broadcast_to(ce[:, :, None], ke.shape).ravel()
    columns = np.broadcast_to(ce[:, None, :], ke.shape).ravel()
    keep = (rows < r) & (columns < r)
    spring = arrays.joints.stiffness[e.free_row]
    stiff = spring > 0
    kr = sp.coo_array(
        (
            np.concatenate([ke.ravel()[keep], spring[stiff]]),
            (
                np.concatenate([rows[keep], e.free_q[stiff]]),
                np.concatenate([columns[keep], e.free_q[stiff]]),
            ),
        ),
        shape=(r, r),
    ).tocsc()
    diagonal = kr.diagonal()
    if np.any(diagonal <= 0):
        return None
    return ReducedFactorization(kr, cols, T)


class ReducedFactorization:
    """LU (symmetric ordering, no pivoting) of the Jacobi-scaled eliminated stiffness."""

    def __init__(self, kr: sp.csc_array, cols: NDArray[np.intp], T: NDArray[np.float64]):
        self._kr, self._cols, self._T = kr, cols, T
        self._s = 1 / np.sqrt(kr.diagonal())
        scale = sp.dia_array((self._s, 0), shape=kr.shape)
        scaled = (scale @ kr @ scale).tocsc()
        self._lu = spla.splu(
            scaled,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
        pivots = self._lu.U.diagonal()
        self.positive = bool(pivots.min() > PIVOT_RATIO)
        self.condition = np.nan
        if self.positive and pivots.min() < _PIVOT_SCREEN:
            inverse = spla.LinearOperator(
                scaled.shape, matvec=self._lu.solve, rmatvec=self._lu.solve, dtype=float
            )
            self.condition = spla.norm(scaled, 1) * spla.onenormest(inverse)

    def compliance(self, node: int) -> NDArray[np.float64] | None:
        """6x6 compliance at node index ``node``; None if the solve is not accurate."""
        r = self._kr.shape[0]
        tn = np.zeros((6, r + 1))
        tn[:, self._cols[node]] = self._T[node]
        tn = tn[:, :r]
        rhs = tn.T
        x = self._s[:, None] * self._lu.solve(self._s[:, None] * rhs)
        x += self._s[:, None] * self._lu.solve(self._s[:, None] * (rhs - self._kr @ x))
        residual = np.abs(self._kr @ x - rhs).max() / (
            abs(self._kr).sum(axis=1).max() * np.abs(x).max() + np.abs(rhs).max()
        )
        if not residual <= MAX_RESIDUAL:
            return None
        warn_if_ill_conditioned(self.condition, stacklevel=4)
        return tn @ x
