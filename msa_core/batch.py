"""Many poses of one topology at once: the eliminated system as batched dense algebra.

With the constraint forest of :mod:`msa_core.elimination`, every node's
deflection is ``t = T q`` in the reduced coordinates, and the beams'
stiffness condenses to ``K_r = Tᵀ K T``: for a small structure, a small
symmetric positive definite matrix per pose, built from the beams' natural
deformations (``K_r = Aᵀ A``, :func:`msa_core.elements.natural_deformations`).

The reduced coordinates are numbered so that those the loaded node depends on
come last; with ``K_r = L Lᵀ`` (Cholesky) the trailing rows of ``L⁻¹`` give
the compliance at the node, and ``L⁻¹`` the condition estimate that certifies
each pose.

:class:`PoseSolver` is the entry point: it plans once per topology
(:func:`msa_core.engine.plan`), solves small eliminated structures here, and
hands every other pose, and every pose not certified here, to the single
structure's :class:`~msa_core.engine.Engine`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.sparse.csgraph import connected_components

from .arrays import StructureArrays, released_beam
from .certificate import TOLERANCE, UNIT_ROUNDOFF, check_accept
from .definition import as_vector
from .elements import BeamProperties, beam_rotations, natural_deformations
from .eliminated import close_trees
from .elimination import Elimination, elimination, node_maps
from .engine import Engine, plan
from .errors import InaccurateError, MechanismError, ModelError
from .members import beam_fixed_end_forces, gravity_loads, members_of, to_local
from .reduction import PIVOT_RATIO
from .solvers import SINGULAR_CONDITION

__all__ = [
    "BatchPlan",
    "BatchResult",
    "PoseSolver",
    "PoseSolutions",
    "batch_plan",
    "batch_compliance",
    "BATCH_LIMIT",
]


def _blocks(A: NDArray[np.float64]) -> list[tuple[NDArray[np.intp], NDArray[np.intp]]]:
    """Independent blocks of ``Aᵀ A`` over all poses (``A``: shape (rows, r, P)).

    Returns the (rows, sorted columns) of each block.

    Columns that no row of any pose couples are exactly uncoupled in ``K_r``
    (e.g. in-plane and out-of-plane motion of a planar structure), so each
    block is factorised on its own: a fraction of the dense cost. The coupling
    is found on the pattern of nonzeros (one float32 product: exact counts).
    """
    pattern = np.asarray(A.any(axis=2))  # (rows, r); r ≤ BATCH_LIMIT here
    counts = pattern.T.astype(np.float32) @ pattern.astype(np.float32)  # exact below 2**24
    _, label = connected_components(sp.csr_array(counts > 0), directed=False)
    used = pattern.any(axis=1)
    row_label = np.full(pattern.shape[0], -1)
    row_label[used] = label[np.argmax(pattern[used], axis=1)]
    return [
        (np.flatnonzero(row_label == b), np.flatnonzero(label == b))
        for b in range(label.max(initial=-1) + 1)
    ]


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
        Reduced coordinate of each free motion of a joint or support.
    n_node : int
    """

    elimination: Elimination
    node: int
    node_cols: NDArray[np.intp]
    scatter: NDArray[np.intp]
    free_q: NDArray[np.intp]
    n_node: int

    def _factored(
        self, coords: NDArray[np.float64], properties: dict[str, ArrayLike | None]
    ) -> _Factored:
        """The poses' reduced stiffness, factorised block by block."""
        arrays = self.elimination.arrays
        b = arrays.beams
        P, m = coords.shape[0], len(b.conn)
        r = self.elimination.n_reduced
        unknown = sorted(set(properties) - {*_POSE_PROPERTIES, "joint_stiffness"})
        if unknown:
            raise ModelError(f"unknown pose properties {unknown}")
        beam = BeamProperties(
            *(
                np.broadcast_to(np.asarray(getattr(b, k) if v is None else v, float), (P, m))
                for k in _POSE_PROPERTIES
                for v in [properties.get(k)]
            )
        )
        given_springs = properties.get("joint_stiffness")
        springs = np.broadcast_to(
            np.asarray(arrays.joints.stiffness if given_springs is None else given_springs),
            (P, len(arrays.joints.conn), 6),
        )[:, self.elimination.free_row, self.elimination.free_dof]

        T = node_maps(self.elimination, coords).T  # (P, n + 1, 6, s) on the columns node_cols
        pi = coords[:, b.ends[:, 0]].reshape(-1, 3)
        pj = coords[:, b.ends[:, 1]].reshape(-1, 3)
        R, L = beam_rotations(pi, pj, np.broadcast_to(b.orientation, (P, m, 3)).reshape(-1, 3))
        R, L = R.reshape(P, m, 3, 3), L.reshape(P, m)
        H = natural_deformations(R, L, beam)
        deform = H @ T[:, b.ends]  # (P, m, 2, 6, s): each end's share, on its own columns
        # Rows of all beams' deformations against all reduced coordinates: K_r = Aᵀ A.
        # Built pose-last, so that each scattered entry is a contiguous run over poses.
        A_t = np.zeros((6 * m * (r + 1), P))
        A_t[self.scatter[0]] = deform[:, :, 0].reshape(P, -1).T
        A_t[self.scatter[1]] += deform[:, :, 1].reshape(P, -1).T
        A_3 = A_t.reshape(6 * m, r + 1, P)
        blocks = []
        rows_of: list[tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]] = []
        condition = np.ones(P)
        certified = np.ones(P, bool)
        for rows, cols in _blocks(A_3[:, :r]):
            A_b = np.ascontiguousarray(A_3[rows[:, None], cols].transpose(2, 0, 1))
            K = A_b.transpose(0, 2, 1) @ A_b
            spring = np.isin(self.free_q, cols)
            at = np.searchsorted(cols, self.free_q[spring])
            K[:, at, at] += springs[:, spring]
            block = _SPDBlock.factor(K)
            certified &= block.certified
            condition = np.fmax(condition, block.condition)
            blocks.append((cols, block))
            rows_of.append((A_b, springs[:, spring], at))
        covered = sum(len(cols) for cols, _ in blocks)
        certified &= covered == r  # a coordinate no beam moves is left to the diagnosing path
        return _Factored(T, R, L, H, blocks, condition, certified, rows_of)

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
    ) -> BatchResult:
        """6x6 compliance at :attr:`node` for each pose; see :func:`batch_compliance`."""
        given = {
            "E": E,
            "G": G,
            "A": A,
            "Iy": Iy,
            "Iz": Iz,
            "J": J,
            "joint_stiffness": joint_stiffness,
        }
        fa = self._factored(coords, given)
        P = coords.shape[0]
        r, c = self.elimination.n_reduced, self.n_node
        Tn = fa.T[:, self.node, :, :c]  # its columns are the last c reduced coordinates, in order
        compliance = np.zeros((P, 6, 6))
        check = np.flatnonzero(fa.certified & (self._a_priori(fa) > TOLERANCE))
        energy, unseen = np.zeros((check.size, 6, 6)), np.zeros((check.size, 6, 6))
        for (cols, block), (A_b, springs, at) in zip(fa.blocks, fa.rows_of, strict=True):
            mine = np.flatnonzero(cols >= r - c)  # the node's coordinates in this block, last
            if mine.size:
                part, X = block.inverse_on(mine, Tn[:, :, cols[mine] - (r - c)], check)
                compliance += part
                # the energy identity (msa_core.accuracy): Tᵀ X against Xᵀ K X, by deformations
                d = A_b[check] @ X
                energy += d.transpose(0, 2, 1) @ d
                x = X[:, at]
                energy += np.einsum("pf,pfk,pfl->pkl", springs[check], x, x)
                gross = np.abs(A_b[check]) @ np.abs(X)
                unseen += (
                    2 * (A_b.shape[2] + 1) * UNIT_ROUNDOFF * np.abs(d).transpose(0, 2, 1) @ gross
                )
        relative = self._a_priori(fa)
        mine_c = compliance[check]
        error = 2.0 * np.abs(energy.transpose(0, 2, 1) - mine_c) + unseen
        d = np.sqrt(np.abs(np.einsum("pkk->pk", mine_c)))
        floor = np.maximum(d.max(axis=1, initial=0.0), np.finfo(float).tiny)[:, None]
        d = np.where(d > 0, d, floor)
        relative[check] = (error / (d[:, :, None] * d[:, None, :])).max(axis=(1, 2), initial=0.0)
        certified = fa.certified & np.isfinite(compliance).all(axis=(1, 2))
        certified &= relative <= TOLERANCE
        return BatchResult(compliance, fa.condition, certified, relative)

    @staticmethod
    def _a_priori(fa: _Factored) -> NDArray[np.float64]:
        """A bound (P,) of each pose's relative compliance error before any check: a Gram
        matrix ``AᵀA`` scaled to unit diagonal is formed to ``γ_rows`` in each entry (by
        Cauchy–Schwarz its absolute terms are at most the diagonal's), and its Cholesky
        factor is backward stable to ``γ_c`` (Higham 2002, thm. 10.3), so each entry of
        the compliance is within ``(rows + c) u c κ`` of ``sqrt(C_ii C_jj)``, ``κ`` the
        condition; doubled, as LAPACK's estimate is a lower bound. Poses it does not
        certify get the energy check."""
        size = max(((A.shape[1] + A.shape[2]) * A.shape[2] for A, _, _ in fa.rows_of), default=0)
        bound: NDArray[np.float64] = 2 * size * UNIT_ROUNDOFF * fa.condition
        return bound

    def solve(
        self, coords: NDArray[np.float64], f: NDArray[np.float64]
    ) -> tuple[_Factored, NDArray[np.float64], NDArray[np.float64]]:
        """Deflections and beam end wrenches of each pose under node wrenches.

        Parameters
        ----------
        coords : ndarray, shape (P, n, 3)
        f : ndarray, shape (P, n + 1, 6)
            Node wrenches (N, N·m), global; the last row (the ground) is ignored.

        Returns
        -------
        factored : _Factored
            What certifies each pose, and its beams' rotations and lengths.
        deflections : ndarray, shape (P, n + 1, 6)
            (m, rad); the last row, the ground, is zero.
        beam_wrenches : ndarray, shape (P, m, 2, 6)
            The wrench each beam receives from its two end nodes for its deformation
            (global axes, about each node).
        """
        fa = self._factored(coords, {})
        P, r = coords.shape[0], self.elimination.n_reduced
        Tf = np.einsum("pnks,pnk->pns", fa.T, f)
        fr = np.zeros((r + 1, P))
        np.add.at(fr, self.node_cols, Tf.transpose(1, 2, 0))
        q = np.zeros((P, r + 1))
        work, energy, unseen = np.zeros(P), np.zeros(P), np.zeros(P)
        for (cols, block), (A_b, springs, at) in zip(fa.blocks, fa.rows_of, strict=True):
            qb = block.solve(fr[cols].T)
            q[:, cols] = qb
            # the energy identity (msa_core.accuracy) for this load case: work against energy
            d = np.einsum("prc,pc->pr", A_b, qb)
            work += np.einsum("pc,pc->p", fr[cols].T, qb)
            energy += np.einsum("pr,pr->p", d, d) + np.einsum("pf,pf->p", springs, qb[:, at] ** 2)
            gross = np.einsum("prc,pc->pr", np.abs(A_b), np.abs(qb))
            unseen += (
                2 * (A_b.shape[2] + 1) * UNIT_ROUNDOFF * np.einsum("pr,pr->p", np.abs(d), gross)
            )
        error = np.divide(
            2.0 * np.abs(work - energy) + unseen,
            np.abs(work),
            out=np.zeros(P),
            where=work != 0,
        )
        fa = replace(fa, certified=fa.certified & (error <= TOLERANCE))
        t = np.einsum("pnks,pns->pnk", fa.T, q[:, self.node_cols])
        ends = self.elimination.arrays.beams.ends
        d = np.einsum("pmekg,pmeg->pmk", fa.H, t[:, ends])
        return fa, t, np.einsum("pmekg,pmk->pmeg", fa.H, d)


@dataclass(frozen=True)
class _Factored:
    """The poses' node maps T (P, n + 1, 6, s), beam rotations R (P, m, 3, 3) and lengths
    L (P, m), scaled natural deformations H (P, m, 2, 6, 6), factorised blocks (columns,
    block) of the reduced stiffness, condition estimates and certification (P,)."""

    T: NDArray[np.float64]
    R: NDArray[np.float64]
    L: NDArray[np.float64]
    H: NDArray[np.float64]
    blocks: list[tuple[NDArray[np.intp], _SPDBlock]]
    condition: NDArray[np.float64]
    certified: NDArray[np.bool_]
    rows_of: list[tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]]
    """Per block: the deformation rows A (P, rows, c) with K = AᵀA + springs, the springs
    (P, f) and the block columns they act on (f,)."""


@dataclass(frozen=True)
class BatchResult:
    """Compliances of a batch of poses, with what certifies each.

    Attributes
    ----------
    compliance : ndarray, shape (P, 6, 6)
        Meaningful where ``certified``.
    condition : ndarray, shape (P,)
        Estimate of the condition number of each pose's unit-diagonal reduced
        stiffness (LAPACK's, see :func:`_reciprocal_condition`).
    certified : ndarray of bool, shape (P,)
        Safely positive definite, its condition estimate below
        :data:`~msa_core.solvers.SINGULAR_CONDITION`, and its estimated error (the
        energy identity of :mod:`msa_core.accuracy`) within
        :data:`~msa_core.certificate.TOLERANCE`.
    error : ndarray, shape (P,)
        The estimated relative error of each pose's compliance (as
        :func:`msa_core.certificate.relative_error`).
    """

    compliance: NDArray[np.float64]
    condition: NDArray[np.float64]
    certified: NDArray[np.bool_]
    error: NDArray[np.float64]


@dataclass(frozen=True)
class _SPDBlock:
    """A batch of SPD blocks scaled to unit diagonal, by their Cholesky factors.

    The Cholesky factorisation of a positive definite matrix is backward
    stable a priori (Higham, *Accuracy and Stability of Numerical Algorithms*,
    2002, thm. 10.3), so what certifies a pose is its condition, estimated by
    LAPACK (:func:`_reciprocal_condition`).
    """

    scale: NDArray[np.float64]  # (P, c) 1/√diag
    chol: NDArray[np.float64]  # (P, c, c) lower Cholesky factor L of the scaled block
    condition: NDArray[np.float64]  # (P,)
    certified: NDArray[np.bool_]  # (P,)

    @classmethod
    def factor(cls, K: NDArray[np.float64]) -> _SPDBlock:
        """Factor the blocks ``K`` (P, c, c), which it scales in place (they are spent)."""
        P, c, _ = K.shape
        diag = np.einsum("prr->pr", K)
        positive = np.all(diag > 0, axis=1)
        scale = 1 / np.sqrt(np.where(diag > 0, diag, 1.0))
        scaled = K
        scaled *= scale[:, :, None]
        scaled *= scale[:, None, :]
        chol = _cholesky(scaled, positive)
        pivot = np.einsum("prr->pr", chol) ** 2
        positive &= np.all(np.isfinite(pivot) & (pivot > PIVOT_RATIO), axis=1)
        chol[~positive] = np.eye(c)  # reported uncertified; kept from failing the batch
        norm = np.abs(scaled).sum(axis=2).max(axis=1)
        with np.errstate(divide="ignore"):
            condition = np.where(positive, 1 / _reciprocal_condition(chol, norm), np.inf)
        certified = positive & (condition <= SINGULAR_CONDITION)
        return cls(scale, chol, condition, certified)

    @cached_property
    def factor_inverse(self) -> NDArray[np.float64]:
        """``L⁻¹`` (P, c, c), made when first asked for (full solves)."""
        inverse: NDArray[np.float64] = np.asarray(np.linalg.inv(self.chol), float)
        return inverse

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``K⁻¹ b`` per pose, ``b`` (P, c)."""
        y = np.einsum("pij,pj->pi", self.factor_inverse, self.scale * b)
        return self.scale * np.einsum("pji,pj->pi", self.factor_inverse, y)

    def inverse_on(
        self, mine: NDArray[np.intp], Tn: NDArray[np.float64], poses: NDArray[np.intp]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``Tn K⁻¹[mine, mine] Tnᵀ`` per pose, ``Tn`` (P, 6, k) on the block's last columns
        ``mine`` (``K⁻¹ = L⁻ᵀ L⁻¹``, and ``L⁻¹`` is lower triangular), and for ``poses`` the
        solution ``X = K⁻¹ B`` (len(poses), c, 6) of the unit loads ``B`` that ``Tn``
        spreads on the block."""
        first = int(mine[0])
        # The trailing block of L⁻¹ is the inverse of L's trailing block (both triangular).
        trailing = np.linalg.inv(self.chol[:, first:, first:])
        Y = trailing[:, :, mine - first] * self.scale[:, None, mine]  # (P, c - first, k)
        W = Y @ Tn.transpose(0, 2, 1)
        # X = S L⁻ᵀ [0; W]: back substitution through every row of the block
        c = self.scale.shape[1]
        chol = self.chol[poses]
        X = np.zeros((len(poses), c, 6))
        X[:, first:] = W[poses]
        for k in range(c - 1, -1, -1):
            s = np.einsum("pj,pjl->pl", chol[:, k + 1 :, k], X[:, k + 1 :])
            X[:, k] = ((X[:, k] if k >= first else 0.0) - s) / chol[:, k, k, None]
        return W.transpose(0, 2, 1) @ W, X * self.scale[poses][:, :, None]


_LAPACK_POSES = 128
"""Most poses whose condition is estimated by LAPACK one by one; beyond, by LINPACK's
estimator over all poses at once (a loop over the columns, not the poses)."""


def _reciprocal_condition(L: NDArray[np.float64], norm: NDArray[np.float64]) -> NDArray[np.float64]:
    """Estimates of the reciprocal condition number of ``L Lᵀ`` from its lower Cholesky
    factors ``L`` (P, c, c) and 1-norms ``norm`` (P,), in O(c²) a pose.

    LAPACK's ``dpocon`` (Hager and Higham's 1-norm estimator) for up to
    :data:`_LAPACK_POSES` poses; beyond, the LINPACK estimator (Cline, Moler,
    Stewart and Wilkinson, SIAM J. Numer. Anal. 16, 1979) vectorised over the
    poses: solve ``L y = e`` choosing each ``e_k = ±1`` to make ``y`` grow, then
    ``Lᵀ z = y``; ``‖z‖∞`` bounds ``‖(L Lᵀ)⁻¹‖∞`` from below, as a rule within a
    small factor. Both are lower bounds of the norm of the inverse.
    """
    P, c, _ = L.shape
    if P <= _LAPACK_POSES:
        upper = np.ascontiguousarray(L.transpose(0, 2, 1))
        dpocon = scipy.linalg.lapack.dpocon
        return np.array([dpocon(u, a)[0] for u, a in zip(upper, norm, strict=True)])
    y = np.zeros((P, c))
    for k in range(c):
        s = np.einsum("pj,pj->p", L[:, k, :k], y[:, :k])
        y[:, k] = (np.where(s > 0, -1.0, 1.0) - s) / L[:, k, k]
    z = np.zeros((P, c))
    for k in range(c - 1, -1, -1):
        s = np.einsum("pj,pj->p", L[:, k + 1 :, k], z[:, k + 1 :])
        z[:, k] = (y[:, k] - s) / L[:, k, k]
    reciprocal: NDArray[np.float64] = 1 / (norm * np.abs(z).max(axis=1))
    return reciprocal


def _cholesky(K: NDArray[np.float64], positive: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Lower Cholesky factors of a batch; a matrix that is not positive definite gets NaN."""
    try:
        factors: NDArray[np.float64] = np.asarray(np.linalg.cholesky(K), float)
        return factors
    except np.linalg.LinAlgError:  # some pose is not: factor one by one to find which
        chol = np.full_like(K, np.nan)
        for p in np.flatnonzero(positive):
            try:
                chol[p] = np.linalg.cholesky(K[p])
            except np.linalg.LinAlgError:
                pass
        return chol


def batch_plan(arrays: StructureArrays, node: int, e: Elimination) -> BatchPlan:
    """The per-topology part of :func:`batch_compliance`.

    Parameters
    ----------
    arrays : StructureArrays
        Topology, properties and joint axes.
    node : int
        Index of the node whose compliance is wanted.
    e : Elimination
        Of ``arrays`` (:func:`~msa_core.elimination.elimination`).

    Raises
    ------
    ModelError
        A beam has end releases: its stiffness is not that of its natural
        deformations, which this path factors (:class:`PoseSolver` solves such
        structures by the single structure's engine).
    """
    label = released_beam(arrays)
    if label is not None:
        raise ModelError(
            f"beam {label!r} has end releases: no batched path (PoseSolver solves "
            "structures with releases one pose at a time)"
        )
    r = e.n_reduced
    cols = node_maps(e, arrays.coords).cols
    # Renumber: the loaded node's coordinates last, in the order of its columns.
    last = cols[node][cols[node] < r]
    others = np.ones(r, bool)
    others[last] = False
    new = np.empty(r + 1, np.intp)
    new[np.concatenate([np.flatnonzero(others), last])] = np.arange(r)
    new[r] = r
    node_cols = new[cols]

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
    **properties: ArrayLike | None,
) -> BatchResult:
    """6x6 compliance at node index ``node`` for each pose's coordinates and properties.

    Parameters
    ----------
    arrays : StructureArrays
        Topology, joint axes and the default properties (shared by all poses).
        Its constraints must form a forest.
    coords : ndarray, shape (P, n, 3)
        Node coordinates of each pose (m). Nodes joined by a joint must coincide.
    node : int
    **properties : array_like, shape (P, m) or (m,), optional
        ``E, G, A, Iy, Iz, J``: beam properties per pose (Pa, m², m⁴); default
        those of ``arrays.beams``. ``joint_stiffness`` (P, j, 6) or (j, 6): the
        springs on each joint's and support's free motions per pose, as
        ``arrays.joints.stiffness`` (N/m or N·m/rad; 0 = passive); default that.

    Returns
    -------
    BatchResult
        Poses not ``certified`` (a mechanism, or too ill-conditioned to tell)
        are for the caller to solve by the diagnosing path.

    Raises
    ------
    ModelError
        The constraints close a loop (no elimination).
    """
    e = elimination(arrays)
    if e is None:
        raise ModelError("the joints, supports and rigid links close a loop: no batched path")
    return batch_plan(arrays, node, e).compliance(coords, **properties)


BATCH_LIMIT = 400
"""Most reduced coordinates for which poses are solved together as dense blocks; larger
structures are solved one pose at a time by the sparse eliminated system."""

_POSE_PROPERTIES = ("E", "G", "A", "Iy", "Iz", "J")


@dataclass(frozen=True)
class PoseSolutions:
    """Many poses' solutions (global frame, SI units), as :class:`msa_core.Solution` has one.

    Attributes
    ----------
    deflections : ndarray, shape (P, n, 6)
    end_wrenches : ndarray, shape (P, c, 2, 6)
        The wrench each connection receives from its two end nodes; a beam's
        includes its fixed-end forces.
    loads : ndarray, shape (P, n, 6)
        Node wrenches, the point masses' weight included.
    rotation : ndarray, shape (P, m, 3, 3)
        The beams' local axes (columns ``ex ey ez``).
    length : ndarray, shape (P, m)
    beam_load : ndarray, shape (P, m, 3)
        The beams' uniform loads (N/m), local axes.
    """

    deflections: NDArray[np.float64]
    end_wrenches: NDArray[np.float64]
    loads: NDArray[np.float64]
    rotation: NDArray[np.float64]
    length: NDArray[np.float64]
    beam_load: NDArray[np.float64]


class PoseSolver:
    """Compliance at one node of one topology, for many poses and sets of properties.

    The structure's :func:`~msa_core.engine.plan` decides once: where the
    constraints are eliminated and the structure is small (at most
    :data:`BATCH_LIMIT` reduced coordinates) and has no beam end releases, all
    poses are solved together (:class:`BatchPlan`); every pose that path does
    not certify, and every pose of other structures, is solved by the single structure's
    :class:`~msa_core.engine.Engine`, which diagnoses mechanisms and warns on
    ill-conditioning. Either way each answer is checked as a single solve is.

    Parameters
    ----------
    arrays : StructureArrays
        Topology, joint axes and the default properties.
    node : int
        Index of the node whose compliance is wanted.
    """

    def __init__(self, arrays: StructureArrays, node: int):
        self.arrays, self.node = arrays, node
        self.plan = plan(arrays)
        e = self.plan.elimination
        batched = e is not None and e.n_reduced <= BATCH_LIMIT and not arrays.beams.releases.any()
        self.batch = batch_plan(arrays, node, e) if batched and e is not None else None

    def compliance(
        self,
        coords: NDArray[np.float64],
        *,
        accept_inaccurate: bool = False,
        **properties: ArrayLike | None,
    ) -> NDArray[np.float64]:
        """6x6 compliance for each pose, shape (P, 6, 6); arguments as :func:`batch_compliance`.

        A pose whose estimated error is above the tolerance goes to the single
        structure's engine, which refuses it or, with ``accept_inaccurate``, returns it
        with a warning (:func:`msa_core.certificate.judge`).

        Raises
        ------
        MechanismError
            Some pose is a mechanism (named by its index).
        InaccurateError
            Some pose's estimated error is above the tolerance (named by its index),
            unless ``accept_inaccurate``.
        """
        accept = check_accept(accept_inaccurate)
        P = coords.shape[0]
        out = np.empty((P, 6, 6))
        todo = np.arange(P)
        if self.batch is not None:
            result = self.batch.compliance(coords, **properties)
            out[result.certified] = result.compliance[result.certified]
            todo = np.flatnonzero(~result.certified)
        label = self.arrays.node_labels[self.node]
        for p in todo:
            pose = self._pose(int(p), coords, properties)
            what = f"compliance at node {label!r} in pose {p}"
            try:
                out[p] = Engine(pose).compliance(self.node, "direct", "auto", {}, what, accept)
            except MechanismError as err:
                raise MechanismError(f"pose {p}: {err}", err.modes) from err
            except InaccurateError as err:
                raise InaccurateError(f"pose {p}: {err}", err.estimate, err.tolerance) from err
        return out

    def solve(
        self,
        coords: NDArray[np.float64],
        loads: ArrayLike,
        gravity: ArrayLike | None = None,
        *,
        accept_inaccurate: bool = False,
    ) -> PoseSolutions:
        """Deflections and every connection's end wrenches of each pose, with self-weight.

        Loads enter as in :meth:`msa_core.Structure.solve`: node wrenches plus
        each beam's uniform load (its weight under ``gravity``) as equivalent
        nodal loads; the beams' end wrenches include their fixed-end forces, and
        the eliminated joints, supports and links carry what equilibrium leaves
        them (:func:`msa_core.eliminated.close_trees`). Poses that the batched
        path does not certify are solved one by one by the single structure's
        :class:`~msa_core.engine.Engine`.

        Parameters
        ----------
        coords : ndarray, shape (P, n, 3)
            Node coordinates of each pose (m).
        loads : array_like, shape (n, 6) or (P, n, 6)
            Node wrenches (N, N·m), global frame.
        gravity : array_like, shape (3,), optional
            (m/s²), global frame.
        accept_inaccurate : bool
            As for :meth:`msa_core.Structure.solve`: poses whose estimated error is above
            the tolerance are returned with a warning instead of refused.

        Raises
        ------
        ModelError
            Bad loads or gravity, a beam without density under gravity.
        MechanismError
            Some pose is a mechanism (named by its index).
        InaccurateError
            Some pose's estimated error is above the tolerance, unless
            ``accept_inaccurate``.
        """
        accept = check_accept(accept_inaccurate)
        a = self.arrays
        P, n = coords.shape[0], a.n_nodes
        f = np.zeros((P, n + 1, 6))
        try:
            f[:, :n] = np.broadcast_to(np.asarray(loads, float), (P, n, 6))
        except (TypeError, ValueError) as err:
            raise ModelError(
                f"loads must be numbers of shape ({n}, 6) or ({P}, {n}, 6) (N, N·m), got "
                f"{np.shape(loads)}"
            ) from err
        if not np.isfinite(f).all():
            raise ModelError("loads must be finite (N, N·m)")
        unposed = members_of(a)
        per_length = np.zeros((len(a.beams.conn), 3))
        if gravity is not None:
            nodal, per_length = gravity_loads(a, unposed, as_vector(gravity, "gravity (m/s²)"))
            f[:, :n] += nodal
        b = a.beams
        m, c = len(b.conn), len(a.connection_labels)
        pi, pj = coords[:, b.ends[:, 0]].reshape(-1, 3), coords[:, b.ends[:, 1]].reshape(-1, 3)
        R, L = beam_rotations(pi, pj, np.broadcast_to(b.orientation, (P, m, 3)).reshape(-1, 3))
        R, L = R.reshape(P, m, 3, 3), L.reshape(P, m)
        load = to_local(R, np.broadcast_to(per_length, (P, m, 3)))
        local = beam_fixed_end_forces(load.reshape(-1, 3), L.reshape(-1)).reshape(P, m, 4, 3)
        fixed = np.einsum("pmij,pmkj->pmki", R, local).reshape(P, m, 2, 6)
        nodal = f.copy()  # the equivalent nodal loads: minus the fixed-end forces
        for end in (0, 1):
            np.subtract.at(nodal.swapaxes(0, 1), b.ends[:, end], fixed[:, :, end].swapaxes(0, 1))
        deflections = np.zeros((P, n + 1, 6))
        wrenches = np.zeros((P, c, 2, 6))
        todo = np.arange(P)
        if self.batch is not None:
            fa, t, beam = self.batch.solve(coords, nodal)
            deflections[:] = t
            wrenches[:, b.conn] = beam
            received = np.zeros((P, n + 1, 6))
            for end in (0, 1):
                np.add.at(received.swapaxes(0, 1), b.ends[:, end], beam[:, :, end].swapaxes(0, 1))
            close_trees(self.batch.elimination, coords, nodal, wrenches, received)
            todo = np.flatnonzero(~fa.certified)
        for p in todo:
            pose = self._pose(int(p), coords, {})
            try:
                sol = Engine(pose).solution(f[p, :n], "direct", "auto", {}, load[p], accept)
            except MechanismError as err:
                raise MechanismError(f"pose {p}: {err}", err.modes) from err
            except InaccurateError as err:
                raise InaccurateError(f"pose {p}: {err}", err.estimate, err.tolerance) from err
            deflections[p, :n] = sol.deflections
            wrenches[p] = sol.end_wrenches
            wrenches[p, b.conn] -= fixed[p]  # added back below, with the batched poses'
        wrenches[:, b.conn] += fixed
        return PoseSolutions(deflections[:, :n], wrenches, f[:, :n], R, L, load)

    def _pose(
        self, p: int, coords: NDArray[np.float64], properties: dict[str, ArrayLike | None]
    ) -> StructureArrays:
        """The structure of pose ``p``: its coordinates and properties."""
        a = self.arrays
        P = coords.shape[0]

        def of_pose(value: ArrayLike | None, default: NDArray[np.float64]) -> NDArray[np.float64]:
            if value is None:
                return default
            return np.broadcast_to(np.asarray(value, float), (P, *default.shape))[p].copy()

        changed: dict[str, Any] = {
            k: of_pose(properties.get(k), getattr(a.beams, k)) for k in _POSE_PROPERTIES
        }
        beams = replace(a.beams, **changed)
        joints = replace(
            a.joints, stiffness=of_pose(properties.get("joint_stiffness"), a.joints.stiffness)
        )
        return replace(a, coords=coords[p].copy(), beams=beams, joints=joints)
