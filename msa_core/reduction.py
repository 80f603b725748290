"""Constraint elimination for one large structure: a sparse, symmetric positive definite system.

Where the joints, supports and rigid links form a forest (see
:mod:`msa_core.elimination`), every node's deflection is an exact
linear function ``t_n = T_n q`` of the reduced coordinates ``q``. The beams'
and springs' stiffness condenses to ``K_r = Tᵀ K T``: half the size of the
saddle-point system, positive definite, and factorised by a symmetric
ordering without pivoting. A pivot that is not safely positive (a mechanism,
or too ill-conditioned to tell) hands the structure back to the saddle-point
path, which diagnoses it.

Slender structures (lifts, chains) are reduced in relative coordinates
(:class:`RelativeTree`): each constraint tree moves relative to a neighbour,
so that their soft motions are not tiny differences of huge deflections. A
1000-stage lift has a condition number of ~1e15 in absolute coordinates and
~1e10 in relative ones. One step of refinement with the residual in extended
precision recovers what is left of the factor's loss; the compliance then
follows the lift's exact cubic law in n to ~1e-9 up to 3000 stages.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, fields
from functools import cached_property
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .arrays import StructureArrays
from .certificate import MAX_RESIDUAL
from .elements import (
    BeamProperties,
    about,
    beam_end_stiffness,
    beam_rotations,
    carry,
    rigid_transfer,
    to_global,
)
from .elimination import Elimination, NodeMaps, RelativeTree, node_maps, relative_tree
from .errors import SolverError
from .solvers import DENSE_CONDITION, SINGULAR_CONDITION

__all__ = [
    "ReducedFactorization",
    "InaccurateSolve",
    "reduce",
    "condense",
    "PIVOT_RATIO",
]

PIVOT_RATIO = 1e-12
"""Smallest pivot of the gross-diagonal-scaled stiffness accepted as positive definite."""

_PIVOT_SCREEN = 1e-8
_CHUNK = 2048
ELEMENT_STEPS = 3
"""Refinement steps on element-by-element residuals where an answer is not certified."""
_ROWS = 1 << 14  # rows of the stiffness converted to extended precision at a time
_COLUMNS = 1 << 19
"""Entries of a right-hand side (~4 MB) above which the eliminated solve takes a column at
a time."""
_PANEL = 8
"""Columns of SuperLU's panels (its default, 20, takes a dense workspace of 20 columns of
the matrix's size: ~35 MB on a 10,000-stage lift, held at the factorisation's peak; 8 is
as fast on lifts and grids)."""


def _free_blocks(
    cols: NDArray[np.intp], T: NDArray[np.float64], n_rigid: int, r: int
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """The columns of ``cols, T`` that are joints' free motions (not a tree's six), packed.

    :func:`~msa_core.elimination.node_maps` puts a node's tree coordinates (if any) first,
    then its free ones.
    """
    first = np.where(cols[:, 0] < n_rigid, 6, 0)
    width = int(((cols >= n_rigid) & (cols < r)).sum(axis=1).max(initial=0))
    take = np.minimum(first[:, None] + np.arange(width), cols.shape[1] - 1)
    packed = np.take_along_axis(cols, take, axis=1)
    kept = (packed >= n_rigid) & (packed < r) & (first[:, None] + np.arange(width) < cols.shape[1])
    Tq = np.take_along_axis(T, take[:, None, :], axis=2) * kept[:, None, :]
    return np.where(kept, packed, r), Tq


def reduce(arrays: StructureArrays, e: Elimination) -> ReducedFactorization:
    """Factorise the eliminated system of ``arrays`` by its constraint forest ``e``.

    Raises
    ------
    ValueError
        ``e`` has no reduced coordinate (nothing moves).
    """
    if e.n_reduced == 0:
        raise ValueError("the elimination has no reduced coordinate")
    basis, beams = _beam_products(arrays, e)
    kr, gross = _assembled(beams, arrays, e)
    return ReducedFactorization(kr, gross, basis, beams, e)


def _beam_products(
    arrays: StructureArrays, e: Elimination
) -> tuple[Basis | RelativeBasis, BeamProducts]:
    """The node basis and the beams' maps and stiffness of ``arrays`` reduced by ``e`` (the
    absolute node maps, not kept in relative coordinates, are freed on return)."""
    maps = node_maps(e, arrays.coords)
    cols = maps.cols
    b = arrays.beams
    r = e.n_reduced
    tree = relative_tree(e, cols, arrays.coords)
    properties = BeamProperties.of(b)
    R, L = beam_rotations(arrays.coords[b.ends[:, 0]], arrays.coords[b.ends[:, 1]], b.orientation)
    if tree is None:
        k, kind = _distinct_stiffness(properties, L, b.releases, R)
        groups = _deformation_groups(cols, maps.T, arrays.coords, b.ends, r)
        return Basis(cols, maps.T), BeamProducts(groups, k, kind)
    qcols, Tq = _free_blocks(cols, maps.T, 6 * len(e.roots), r)
    del maps  # before the beams' matrices are made: a long lift's maps are its largest array
    k, kind = _distinct_stiffness(properties, L, b.releases, R)
    groups = _relative_groups(tree, qcols, Tq, arrays.coords, b.ends, r)
    return RelativeBasis(qcols, Tq, tree, arrays.coords), BeamProducts(groups, k, kind)


_MIX = np.uint64(0x9E3779B97F4A7C15) ** np.arange(1, 29, dtype=np.uint64)
"""Odd multipliers of a hash of 28 columns of bits (modulo 2**64)."""


def _distinct_stiffness(
    properties: BeamProperties,
    L: NDArray[np.float64],
    releases: NDArray[np.bool_],
    R: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """K_jj (global axes) of each distinct beam, and which one each beam is.

    Beams alike bit for bit in properties, length, releases and rotation share a matrix
    (a lift's 40,000 beams are two: 11 MB less kept, and no (m, 12, 12) temporaries): the
    same matrices bit for bit. Alike is told by a hash of the bits, checked; a collision
    leaves every beam its own, as do structures of up to :data:`_CHUNK` beams.
    """
    m, names = len(L), [field.name for field in fields(BeamProperties)]
    if m <= _CHUNK:  # a few beams: their matrices are small, the search is not free
        return to_global(beam_end_stiffness(properties, L, releases), R), np.arange(m)
    key = np.empty((m, 28))
    for column, name in enumerate(names):
        key[:, column] = getattr(properties, name)
    key[:, 6], key[:, 7:16], key[:, 16:] = L, R.reshape(m, 9), releases
    bits = key.view(np.uint64)
    _, first, kind = np.unique(bits @ _MIX, return_index=True, return_inverse=True)  # wraps
    if not np.array_equal(bits, bits[first[kind]]):
        first, kind = np.arange(m), np.arange(m)
    alike = BeamProperties(*(getattr(properties, name)[first] for name in names))
    released = np.broadcast_to(releases, (m, 12))[first]
    return to_global(beam_end_stiffness(alike, L[first], released), R[first]), kind.reshape(m)


def _assembled(
    beams: BeamProducts, arrays: StructureArrays, e: Elimination
) -> tuple[NDArray[np.float64] | sp.csr_array, NDArray[np.float64]]:
    """The eliminated stiffness of the beams and springs, dense up to :data:`DENSE_CONDITION`
    coordinates, and its gross diagonal (the triplets are freed on return, before any
    factorisation; they are the nonzeros alone, no list of chunks nor a copy of them)."""
    r = e.n_reduced
    spring = arrays.joints.stiffness[e.free_row, e.free_dof]
    stiff = spring > 0
    free = e.free_q[stiff].astype(np.int32)
    data, (i, j), gross = _condensed(beams, r, (free, spring[stiff]))
    gross += np.bincount(free, spring[stiff], minlength=r)
    if r <= DENSE_CONDITION:  # dense: no sparse set-up on small structures
        return np.bincount(i * r + j, data, minlength=r * r).reshape(r, r), gross
    kr = sp.coo_array((data, (i, j)), shape=(r, r)).tocsr()
    # tocsr sums the duplicates in place and keeps views of arrays sized for every triplet
    # (a 10,000-stage lift: 29 MB for 23): the nonzeros copied once the triplets are freed
    del data, i, j
    kr.data, kr.indices = kr.data.copy(), kr.indices.copy()
    return kr, gross


def condense(
    maps: NodeMaps, ends: NDArray[np.intp], k: NDArray[np.float64], r: int
) -> sp.csc_array:
    """``Σ Tₑᵀ kₑ Tₑ``: two-node element matrices condensed on absolute reduced coordinates.

    Parameters
    ----------
    maps : NodeMaps
        The absolute node maps of one pose (:func:`~msa_core.elimination.node_maps`).
    ends : ndarray, shape (m, 2)
        Each element's two nodes.
    k : ndarray, shape (m, 12, 12)
        Element matrices (global axes) on ``[t_i; t_j]``.
    r : int
        Number of reduced coordinates.

    Returns
    -------
    scipy.sparse.csc_array, shape (r, r)
    """
    groups = _absolute_groups(maps.cols, maps.T, ends, r)
    data, entries, _ = _condensed(BeamProducts(groups, k, np.arange(len(k))), r)
    return sp.coo_array((data, entries), shape=(r, r)).tocsc()


_Group = tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.int32]]
"""Beams ``at``, their maps ``te`` (g, rows, c) from reduced coordinates ``ce`` (g, c, int32
as the triplets); the value ``r`` pads ``ce`` (its columns of ``te`` are zero)."""


@dataclass(frozen=True)
class BeamProducts:
    """The beams' maps from the reduced coordinates, and the stiffness they meet: each map
    gives the beam's deformation ``t_j − D(x_j − x_i) t_i`` (6 rows), and ``k[kind]`` is
    K_jj (6 x 6, global axes): beams alike share one."""

    groups: list[_Group]
    k: NDArray[np.float64]
    kind: NDArray[np.intp]

    def stiffness(self, at: NDArray[np.intp]) -> NDArray[np.float64]:
        """The matrices of beams ``at``."""
        return self.k[self.kind[at]]


def _alike(*counts: NDArray[np.intp]) -> list[tuple[NDArray[np.intp], list[int]]]:
    """The beams sharing each combination of ``counts``, with that combination.

    Up to :data:`_CHUNK` beams form one group at the largest of each count (padded: the
    padding coordinate ``r`` has zero maps, so it adds exact zeros, dropped): one batched
    product, not one per kind of beam.
    """
    if len(counts[0]) <= _CHUNK:
        return [(np.arange(len(counts[0])), [int(c.max(initial=0)) for c in counts])]
    dims = tuple(int(c.max(initial=0)) + 1 for c in counts)
    key = np.ravel_multi_index(counts, dims)
    order = np.argsort(key, kind="stable")
    kinds, bounds = np.unique(key[order], return_index=True)
    bounds = np.append(bounds, len(key))
    combination = np.stack(np.unravel_index(kinds, dims), axis=1).tolist()
    return [(order[bounds[g] : bounds[g + 1]], combination[g]) for g in range(len(kinds))]


def _absolute_groups(
    cols: NDArray[np.intp], T: NDArray[np.float64], ends: NDArray[np.intp], r: int
) -> list[_Group]:
    """Each beam's end deflections ``[t_i; t_j]`` on the reduced coordinates (12 rows),
    grouped by their ends' widths (:func:`_alike`)."""
    i, j = ends[:, 0], ends[:, 1]
    width = (cols < r).sum(axis=1)  # node_maps packs each node's coordinates first
    groups = []
    for at, (a, c) in _alike(width[i], width[j]):
        if a + c:
            te = np.zeros((len(at), 12, a + c))
            te[:, :6, :a] = T[i[at], :, :a]
            te[:, 6:, a:] = T[j[at], :, :c]
            ce = np.concatenate([cols[i[at], :a], cols[j[at], :c]], axis=1, dtype=np.int32)
            groups.append((at, te, ce))
    return groups


def _deformation_groups(
    cols: NDArray[np.intp],
    T: NDArray[np.float64],
    coords: NDArray[np.float64],
    ends: NDArray[np.intp],
    r: int,
) -> list[_Group]:
    """Each beam's deformation ``t_j − D(x_j − x_i) t_i`` on absolute reduced coordinates
    (6 rows), met by K_jj.

    The same energy as ``[t_i; t_j]`` met by the whole 12 x 12 stiffness, but the beam's
    rigid motions cost nothing exactly, not to the rounding of that matrix: in absolute
    coordinates a beam's deflections are mostly its rigid motion (a 30 x 30 grid's
    answer would otherwise carry, and its certificate count, the rounded stiffness's
    work on it). Grouped by :func:`_alike`.
    """
    width = (cols < r).sum(axis=1)  # node_maps packs each node's coordinates first
    i, j = ends[:, 0], ends[:, 1]
    groups = []
    for at, (a, c) in _alike(width[i], width[j]):
        if a + c:
            arm = rigid_transfer(coords[j[at]] - coords[i[at]])
            te = np.concatenate([-arm @ T[i[at], :, :a], T[j[at], :, :c]], axis=2)
            ce = np.concatenate([cols[i[at], :a], cols[j[at], :c]], axis=1, dtype=np.int32)
            groups.append((at, te, ce))
    return groups


def _relative_groups(
    tree: RelativeTree,
    qcols: NDArray[np.intp],
    Tq: NDArray[np.float64],
    coords: NDArray[np.float64],
    ends: NDArray[np.intp],
    r: int,
) -> list[_Group]:
    """Each beam's deformation ``t_j − D(x_j − x_i) t_i`` in relative coordinates (6 rows).

    Its energy is ``½ dᵀ K_jj d`` exactly wherever rigid motions are in the beam
    stiffness's null space (with end releases too: condensation keeps them
    there); the trees below the cycle cancel analytically. Grouped by :func:`_alike`
    (a cycle shorter than its group's pads with no tree and maps to ``r``).
    """
    steps = (tree.cycle >= 0).sum(axis=1)  # cycles and free columns come packed first
    free = (qcols < r).sum(axis=1)
    i, j = ends[:, 0], ends[:, 1]
    groups = []
    for at, (s, a, c) in _alike(steps, free[j], free[i]):
        if not s + a + c:
            continue
        cycle, xj = tree.cycle[at, :s], coords[j[at]]
        lever = (xj[:, None, :] - tree.origin[cycle]).reshape(-1, 3)
        through = rigid_transfer(lever).reshape(len(at), s, 6, 6)
        through *= np.where(cycle >= 0, tree.sign[at, :s], 0.0)[..., None, None]
        te = np.concatenate(
            [
                through.transpose(0, 2, 1, 3).reshape(len(at), 6, 6 * s),
                Tq[j[at], :, :a],
                -rigid_transfer(xj - coords[i[at]]) @ Tq[i[at], :, :c],
            ],
            axis=2,
        )
        slots = np.where(cycle[..., None] >= 0, 6 * cycle[..., None] + np.arange(6), r)
        slots = slots.reshape(len(at), 6 * s)
        columns = [slots, qcols[j[at], :a], qcols[i[at], :c]]
        groups.append((at, te, np.concatenate(columns, axis=1, dtype=np.int32)))
    return groups


def _condensed(
    beams: BeamProducts,
    r: int,
    diagonal: tuple[NDArray[np.int32], NDArray[np.float64]] | None = None,
) -> tuple[NDArray[np.float64], tuple[NDArray[np.int32], NDArray[np.int32]], NDArray[np.float64]]:
    """Nonzero triplets ``(values, (rows, columns))`` of ``teᵀ k te`` of every group, then of
    ``diagonal`` (coordinates and values), and the gross diagonal ``Σ |te|ᵀ |k| |te|`` (r,):
    the size of what each diagonal entry sums, which bounds its round-off (``eps`` times
    it) whatever cancels (``diagonal`` not included).

    The products are formed a few thousand beams at a time (small temporaries stay in the
    allocator's reach: fresh pages cost here) and written into one set of triplet arrays
    sized for every entry, of which only the pages of the nonzeros are touched."""
    extra = (np.zeros(0, np.int32), np.zeros(0)) if diagonal is None else diagonal
    size = sum(len(at) * te.shape[2] ** 2 for at, te, _ in beams.groups) + len(extra[0])
    values, rows, columns = np.empty(size), np.empty(size, np.int32), np.empty(size, np.int32)
    gross = np.zeros(r)
    filled = 0
    for at, te, ce in beams.groups:
        for start in range(0, len(at), _CHUNK):
            t, cc = te[start : start + _CHUNK], ce[start : start + _CHUNK]
            kc = beams.stiffness(at[start : start + _CHUNK])
            ke = t.transpose(0, 2, 1) @ kc @ t
            used = cc < r
            if not used.all():  # the padding coordinate gets no entry, even where k is not finite
                ke = np.where(used[:, :, None] & used[:, None, :], ke, 0.0)
            # Exact zeros are dropped: e.g. in-plane against out-of-plane motion of a planar
            # structure.
            nonzero = np.flatnonzero(ke)
            end, c = filled + len(nonzero), t.shape[2]
            np.take(ke, nonzero, out=values[filled:end])
            np.take(np.repeat(cc, c, axis=1), nonzero, out=rows[filled:end])  # (g, c·c)
            np.take(np.tile(cc, (1, c)), nonzero, out=columns[filled:end])
            filled = end
            magnitude = np.abs(t)
            weighed = np.einsum("grc,grc->gc", magnitude, np.abs(kc) @ magnitude)
            gross += np.bincount(cc.ravel(), weighed.ravel(), minlength=r + 1)[:r]
    end = filled + len(extra[0])
    values[filled:end], rows[filled:end], columns[filled:end] = extra[1], extra[0], extra[0]
    return values[:end], (rows[:end], columns[:end]), gross


@dataclass(frozen=True)
class Basis:
    """Node deflections in absolute reduced coordinates: ``t_n = T[n] @ q[cols[n]]``."""

    cols: NDArray[np.intp]
    T: NDArray[np.float64]

    def of(self, node: int, r: int) -> NDArray[np.float64]:
        """The (6, r) map from the reduced coordinates to ``node``'s deflection."""
        tn = np.zeros((6, r + 1))
        tn[:, self.cols[node]] = self.T[node]
        return tn[:, :r]

    def deflections(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Every node's deflection, shape (n + 1, 6) (the last row: the ground, zero)."""
        return np.einsum("nkw,nw->nk", self.T, np.append(q, 0.0)[self.cols])

    def loads(self, f: NDArray[np.float64], r: int) -> NDArray[np.float64]:
        """The reduced load vector (r,) of node wrenches ``f`` (n + 1, 6): the transpose map."""
        b = np.zeros(r + 1)  # the last entry collects the padding
        np.add.at(b, self.cols, np.einsum("nkw,nk->nw", self.T, f))
        return b[:-1]


@dataclass(frozen=True)
class RelativeBasis:
    """Node deflections in the relative coordinates of a :class:`RelativeTree`."""

    qcols: NDArray[np.intp]
    Tq: NDArray[np.float64]
    tree: RelativeTree
    coords: NDArray[np.float64]

    def of(self, node: int, r: int) -> NDArray[np.float64]:
        """The (6, r) map from the reduced coordinates to ``node``'s deflection."""
        chain = self.tree.chain(node)
        tn = np.zeros((6, r + 1))
        tn[:, self.qcols[node]] = self.Tq[node]
        blocks = rigid_transfer(self.coords[node] - self.tree.origin[chain])
        tn[:, (6 * chain[:, None] + np.arange(6)).ravel()] = blocks.transpose(1, 0, 2).reshape(
            6, -1
        )
        return tn[:, :r]

    def deflections(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Every node's deflection, shape (n + 1, 6) (the last row: the ground, zero).

        A tree's root moves as ``U_k = Σ D(x_k − x_j) V_j`` over its chain,
        ``= D(x_k) P_k`` with ``P`` the chain sums of ``D(−x_j) V_j``: one
        triangular solve along the breadth-first order.
        """
        trees = len(self.tree.parent)
        t = np.einsum("nkw,nw->nk", self.Tq, np.append(q, 0.0)[self.qcols])
        sums = self._along(carry(q[: 6 * trees].reshape(-1, 6), -self.tree.origin), lower=True)
        inside = np.flatnonzero(self.tree.root_of[:-1] < trees)
        t[inside] += carry(sums[self.tree.root_of[inside]], self.coords[inside])
        return t

    def loads(self, f: NDArray[np.float64], r: int) -> NDArray[np.float64]:
        """The reduced load vector (r,) of node wrenches ``f`` (n + 1, 6): the transpose map."""
        trees = len(self.tree.parent)
        b = np.zeros(r + 1)  # the last entry collects the padding
        np.add.at(b, self.qcols, np.einsum("nkw,nk->nw", self.Tq, f))
        inside = np.flatnonzero(self.tree.root_of[:-1] < trees)
        about_origin = np.zeros((trees, 6))
        np.add.at(about_origin, self.tree.root_of[inside], about(f[inside], self.coords[inside]))
        below = self._along(about_origin, lower=False)  # each tree and those it carries
        b[: 6 * trees] += about(below, -self.tree.origin).ravel()
        return b[:-1]

    def _along(self, values: NDArray[np.float64], lower: bool) -> NDArray[np.float64]:
        """Sums of ``values`` (trees, 6) over each tree's chain (``lower``) or its subtree."""
        order = self.tree.order
        matrix = self._steps if lower else self._steps_up
        out = np.empty_like(values)
        out[order] = spla.spsolve_triangular(matrix, values[order], lower=lower, unit_diagonal=True)
        return out

    @cached_property
    def _steps(self) -> sp.csr_array:
        """``I − A`` in breadth-first order, ``A`` the parent links between trees."""
        order, parent = self.tree.order, self.tree.parent
        position = np.empty(len(order), np.intp)
        position[order] = np.arange(len(order))
        child = np.flatnonzero(parent < len(order))  # not hung from the ground
        diagonal = np.arange(len(order))
        return sp.csr_array(
            (
                np.concatenate([np.ones(len(order)), -np.ones(len(child))]),
                (
                    np.concatenate([diagonal, position[child]]),
                    np.concatenate([diagonal, position[parent[child]]]),
                ),
            ),
            shape=(len(order),) * 2,
        )

    @cached_property
    def _steps_up(self) -> sp.csr_array:
        return self._steps.T.tocsr()


def _row_blocks(matrix: sp.csr_array) -> Iterator[tuple[slice, slice]]:
    """The rows of ``matrix`` in blocks of :data:`_ROWS`, and the span of their entries."""
    for start in range(0, matrix.shape[0], _ROWS):
        stop = min(start + _ROWS, matrix.shape[0])
        yield slice(start, stop), slice(int(matrix.indptr[start]), int(matrix.indptr[stop]))


def _block(matrix: sp.csr_array, rows: slice, entries: slice, data: NDArray[Any]) -> sp.csr_array:
    """Rows ``rows`` of ``matrix`` (entries ``entries``), with ``data`` for their values."""
    indptr = matrix.indptr[rows.start : rows.stop + 1] - entries.start
    shape = (rows.stop - rows.start, matrix.shape[1])
    return sp.csr_array((data, matrix.indices[entries], indptr), shape=shape)


def _norm(matrix: NDArray[np.float64] | sp.csr_array) -> float:
    """The ∞-norm of ``matrix``, a block of rows at a time."""
    if isinstance(matrix, np.ndarray):
        return float(np.abs(matrix).sum(axis=1).max())
    sums = [
        _block(matrix, rows, entries, np.abs(matrix.data[entries])).sum(axis=1).max(initial=0.0)
        for rows, entries in _row_blocks(matrix)
    ]
    return float(max(sums, default=0.0))


def _scale(matrix: sp.csr_array, s: NDArray[np.float64]) -> None:
    """``matrix ← diag(s) matrix diag(s)``, in place, a block of rows at a time."""
    for rows, entries in _row_blocks(matrix):
        matrix.data[entries] *= s[matrix.indices[entries]]
        matrix.data[entries] *= np.repeat(
            s[rows], np.diff(matrix.indptr[rows.start : rows.stop + 1])
        )


def _largest(a: NDArray[np.float64]) -> float:
    """``max |a|`` (a NaN stays one) without an array of ``|a|``."""
    return float(np.maximum(a.max(), -a.min()))


class InaccurateSolve(SolverError):
    """The eliminated system's solve could not be certified to :data:`MAX_RESIDUAL`."""


class ReducedFactorization:
    """Factorisation of the eliminated stiffness scaled by its gross diagonal.

    Each diagonal entry of ``K_r`` sums beam and spring terms whose absolute
    sum, the gross diagonal ``g``, bounds its round-off; where terms cancel
    (a rigid body's own beam, a soft hinge behind a stiff beam) the entry can
    be round-off alone. Scaled as ``g^{-½} K_r g^{-½}``, a pivot below
    :data:`PIVOT_RATIO` is not told from zero whatever the units: the
    structure is then not certified positive definite here, and the
    saddle-point system diagnoses it. The scale is ``g^{-½}`` rounded to a
    power of two, so that scaling is exact. Up to :data:`DENSE_CONDITION`
    coordinates the scaled system is factorised densely (Cholesky, LAPACK's
    condition estimate); beyond, by sparse LU, the condition estimated where a
    pivot is small.
    """

    def __init__(
        self,
        kr: NDArray[np.float64] | sp.csr_array,
        gross: NDArray[np.float64],
        basis: Basis | RelativeBasis,
        beams: BeamProducts,
        elimination: Elimination,
    ):
        self._kr = kr
        self.gross = gross
        self.basis, self.beams, self.elimination = basis, beams, elimination
        self._extended: NDArray[np.longdouble] | None = None
        self._norm = _norm(kr)  # for the backward error
        self.condition = np.nan
        self.positive = False
        self._cholesky: NDArray[np.float64] | None = None
        if not np.all(kr.diagonal() > PIVOT_RATIO * gross):  # nothing resists: round-off
            return
        # Powers of two: the scaling is exact, so the stiffness is scaled in place for the
        # sparse factorisation (no copy of a long lift's matrix) and restored bit for bit.
        self._s = np.exp2(np.round(-0.5 * np.log2(gross)))
        if isinstance(kr, np.ndarray):
            self._factor_dense(self._s[:, None] * kr * self._s)
        else:
            _scale(kr, self._s)
            try:  # K_r is symmetric to its assembly's rounding: its CSR arrays read as CSC are
                # K_rᵀ, factored without a copy; the refinement's residual is of K_r itself
                self._factor_sparse(sp.csc_array((kr.data, kr.indices, kr.indptr), shape=kr.shape))
            finally:
                _scale(kr, 1 / self._s)

    def _factor_dense(self, scaled: NDArray[np.float64]) -> None:
        """Cholesky of a small scaled stiffness, with its condition estimated by LAPACK's
        ``dpocon`` (as the batched path: exact on lifts, within 15 % on a chain of beams; an
        exact inverse costs more, and its threaded BLAS stalls for milliseconds on a busy
        machine)."""
        chol, info = scipy.linalg.lapack.dpotrf(scaled, lower=1, clean=0)
        if info != 0 or not np.diag(chol).min() ** 2 > PIVOT_RATIO:  # a mechanism
            return
        self._cholesky = chol
        rcond, _ = scipy.linalg.lapack.dpocon(chol, np.abs(scaled).sum(axis=0).max(), uplo="L")
        self.condition = 1 / rcond if rcond > 0 else np.inf
        self.positive = self.condition <= SINGULAR_CONDITION

    def _factor_sparse(self, scaled: sp.csc_array) -> None:
        """Sparse LU (symmetric ordering, no pivoting); the condition estimated where a pivot
        is small."""
        try:
            self._lu = spla.splu(
                scaled,
                permc_spec="MMD_AT_PLUS_A",
                diag_pivot_thresh=0.0,
                options={"SymmetricMode": True},
                panel_size=_PANEL,
            )
        except RuntimeError:  # an exactly zero pivot: a mechanism
            return
        pivots = self._lu.U.diagonal()
        self.positive = bool(pivots.min() > PIVOT_RATIO)
        if self.positive and pivots.min() < _PIVOT_SCREEN:
            inverse = spla.LinearOperator(
                scaled.shape, matvec=self._lu.solve, rmatvec=self._lu.solve, dtype=float
            )
            self.condition = spla.norm(scaled, 1) * spla.onenormest(inverse)

    def _solve_scaled(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """The scaled system's solution for ``b`` (r, k)."""
        if self._cholesky is not None:
            x: NDArray[np.float64] = scipy.linalg.lapack.dpotrs(self._cholesky, b, lower=1)[0]
            return x
        return np.asarray(self._lu.solve(b))

    @property
    def stiffness(self) -> sp.csc_array:
        """The eliminated stiffness ``K_r`` (r, r), unscaled."""
        return sp.csc_array(self._kr)

    @property
    def size(self) -> int:
        """Number of reduced coordinates r."""
        return int(self._kr.shape[0])

    def compliance(self, node: int) -> NDArray[np.float64]:
        """6x6 compliance at node index ``node``.

        Raises
        ------
        InaccurateSolve
        """
        tn = self.basis.of(node, self._kr.shape[0])
        if not tn.any():  # held rigidly: it does not move
            return np.zeros((6, 6))
        x, _ = self.solve(tn.T)
        return tn @ x

    def solve(self, rhs: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        """``K_r⁻¹ rhs`` (r, k) and its normwise backward error.

        Raises
        ------
        InaccurateSolve
            The backward error exceeds :data:`~msa_core.certificate.MAX_RESIDUAL`.
        """
        r, k = rhs.shape
        x = np.empty((r, k))  # row-major: the energy gathers rows of it
        # Large systems are solved a column at a time: SuperLU copies its right-hand side,
        # and a residual is an (r, k) array more, so that a long lift's six columns at once
        # would take ~40 MB of fresh pages at its first call's peak (columns are the same
        # answer bit for bit; they fit in memory the allocator has freed). Below
        # :data:`_COLUMNS` entries, all at once (a solve's set-up costs per call).
        width = k if r * k <= _COLUMNS else 1
        largest = []
        for start in range(0, k, width):
            b = rhs[:, start : start + width]
            x[:, start : start + width] = xb = self._refined(b)
            largest.append(self._residual_max(b, xb))
        scale = self._norm * _largest(x) + _largest(rhs)
        residual = float(np.max(largest)) / scale if scale else 0.0
        if not residual <= MAX_RESIDUAL:
            raise InaccurateSolve(
                f"the eliminated solve left a backward error of {residual:.1e} (limit "
                f"{MAX_RESIDUAL:.0e})"
            )
        return x, residual

    def _refined(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``K_r⁻¹ b`` (r, w) with one step of refinement on a residual in extended precision
        (Moler 1967): it carries the digits that cancel in K x ≈ b, so x gains those the
        factor lost. Scaled and added in place."""
        s = self._s[:, None]
        x = self._solve_scaled(s * b)
        x *= s
        step = self._wide_residual(b, x)
        step *= s
        step = self._solve_scaled(step)
        step *= s
        x += step
        return x

    def refined_by_elements(
        self, rhs: NDArray[np.float64], x: NDArray[np.float64], steps: int = ELEMENT_STEPS
    ) -> NDArray[np.float64]:
        """``x`` (r, k) refined ``steps`` times on residuals ``rhs − K x`` summed element by
        element in extended precision (the beams' maps and stiffness, the springs).

        Where a soft spring joins stiff beams, its stiffness in the assembled ``K_r`` is
        partly round-off of the stiff terms summed with it, and a refinement on ``K_r``
        converges to the answer of that rounded matrix; the elements' own sums carry the
        spring whole, so these steps converge to the structure's answer (a 1e-8 N·m/rad
        hinge between two beams to ~1e-14). Costlier than :meth:`solve`'s step: for
        answers that solve cannot certify.
        """
        s = self._s[:, None]
        for _ in range(steps):
            residual = rhs - self._element_product(x)
            x = x + s * self._solve_scaled(s * residual.astype(float))
        return x

    def _element_product(self, x: NDArray[np.float64]) -> NDArray[np.longdouble]:
        """``K_r x`` (r, k) summed element by element in extended precision, a few thousand
        beams at a time."""
        r, k = x.shape
        wide = np.zeros((r + 1, k), np.longdouble)
        wide[:r] = x
        out = np.zeros((r + 1, k), np.longdouble)
        for at, te, ce in self.beams.groups:
            for start in range(0, len(at), _CHUNK):
                t = te[start : start + _CHUNK].astype(np.longdouble)
                cc = ce[start : start + _CHUNK]
                ke = self.beams.stiffness(at[start : start + _CHUNK]).astype(np.longdouble)
                forces = t.transpose(0, 2, 1) @ (ke @ (t @ wide[cc]))
                np.add.at(out, cc, forces)
        e = self.elimination
        spring = e.arrays.joints.stiffness[e.free_row, e.free_dof]
        q = e.free_q[spring > 0]
        np.add.at(out, q, spring[spring > 0, None].astype(np.longdouble) * wide[q])
        return out[:r]

    def _wide_residual(
        self, rhs: NDArray[np.float64], x: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """``rhs − K_r x`` (r, k), formed in extended precision (numpy's longdouble) and rounded:
        the dense stiffness converted once; the sparse one by blocks of rows, so that no
        extended copy of a long lift's matrix, nor of its product, is made."""
        kr, wide = self._kr, np.ascontiguousarray(x, np.longdouble)
        if isinstance(kr, np.ndarray):
            if self._extended is None:
                self._extended = kr.astype(np.longdouble)
            return (rhs - self._extended @ wide).astype(float)
        out = np.empty_like(rhs, dtype=float)
        for rows, entries in _row_blocks(kr):
            block = _block(kr, rows, entries, kr.data[entries].astype(np.longdouble))
            out[rows] = rhs[rows] - block @ wide
        return out

    def _residual_max(self, rhs: NDArray[np.float64], x: NDArray[np.float64]) -> float:
        """``max |K_r x − rhs|`` (a NaN stays one)."""
        product = self._kr @ x
        product -= rhs
        return float(np.abs(product, out=product).max())
