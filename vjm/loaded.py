"""Klimchik's enhanced VJM in the loaded mode: the loop-closed VJM under a dead load.

The virtual springs, passive joints and elastic joints are those of
:mod:`vjm.loop` (:func:`~vjm.loop.relations`), with finite motion. Every
connection ``c`` takes its child node's pose from its parent's (``p``; the
ground for a support, at the supported node, axes fixed in space) and its own
variables ``φ_c``::

    x_c = x_p + R_p (r_c + P_c φ_c),     R_c = R_p exp([A_c φ_c]ₓ)

``r_c`` the lever (a beam's or rigid link's ``X_c − X_p``, zero for joints)
and ``[P; A]`` the columns ``G_c`` of the linear relation ``t_c − D_c t_p = G_c
φ_c`` of :mod:`vjm.loop`, of which this is the finite form: a beam is a rigid
link with a 6-DOF virtual spring at its far end whose translations are in the
link's frame and whose rotation is the rotation vector ``θ`` of the far end
relative to it (the paper's ``Tx(l) T3D(θ)``, eqs. 6-7, with ``exp([θ]ₓ)`` for
``Rx Ry Rz``: the same to first order, frame-indifferent beyond); a revolute
joint turns about, a prismatic one slides along, its axis carried by its
parent body (DESIGN.md section 8). The total potential is the springs'
``½ φᵀ Kφ φ`` (eq. 31) less the dead forces' work ``λ f·x``; dead moments do
work ``λ m·δω`` on the nodes' incremental rotations (global axes).

Node poses are kept as unknowns beside ``φ``, each connection's relation a
constraint ``h_c = 0`` with multipliers ``μ_c`` (6 rows: ``x_c − x_p − R_p(r +
Pφ)`` and ``vee(skew(R_c R_predᵀ))``). Eliminating the node poses along a
spanning tree would give exactly the loop-closed VJM (forward kinematics
plus one closure per independent loop, eqs. 32–33); keeping them makes every
Hessian local. Newton's method solves the equilibrium
``∇(½φᵀKφ − λ f·x) + ∇hᵀ μ = 0, h = 0`` (Klimchik, Pashkevich & Chablat's
``J_θᵀF = K_θ θ``, ``J_qᵀF = 0`` for a serial chain), load step by load step
from zero. Its Jacobian, the tangent, is ``[[Kφ + Σ μ_c ∇²h_c, ∇hᵀ], [∇h,
0]]``: the multipliers times the constraints' Hessians are the load-dependent
terms (Klimchik's ``H_θθ``, ``H_qθ``, ``H_qq``: the external wrench carried to
each joint times the Hessian of the kinematics). They are computed exactly, by
the complex step (Squire & Trapp 1998) of the constraints' analytic first
derivatives at the moved pose, which makes them the Jacobian of the residual
itself (so a dead moment's non-conservative term is in it too).

Tangent compliance at a node: its translation and incremental rotation
(global axes) per small dead wrench added there, as for
:meth:`msa_core.LoadedState.compliance`; at zero load it is the inverse of
:func:`vjm.loop_stiffness`. Newton's steps and the compliance by sparse LU; the
stability check (the tangent on the null space of the constraints) is dense, for
models of a few hundred unknowns (the double pantograph has 280, 710 with four
beams per half-arm).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from msa_core import Structure
from msa_core.arrays import GROUND_INDEX, StructureArrays
from msa_core.continuation import ORTHOGONAL
from msa_core.corotational import rotation_exp
from msa_core.definition import as_vector
from msa_core.errors import ModelError, NoEquilibriumError, SolverError
from msa_core.nonlinear import EquilibriumPath, PoseState
from msa_core.solvers import equilibrate

from .loop import Relations, loop_stiffness, relations

__all__ = [
    "VJMState",
    "VJMPath",
    "VJMCritical",
    "LoadedVJM",
    "equilibrium",
    "loaded_stiffness",
    "critical_load",
    "RESIDUAL",
    "CLOSURE",
]

RESIDUAL = 1e-9
"""Largest equilibrium residual of a converged state (∞-norm, moments over the mean beam
length) relative to the largest load or spring force there."""

CLOSURE = 1e-12
"""Largest closure residual of a converged state: rad, and times the mean beam length, m."""

_ITERATIONS = 15
_DIVERGED = 1e3
_FAR = 0.5
_JUMP = 0.05  # of the structure's size: the most a node moves in one load step
_SINGULAR = 1e-12
_STEP = 1e-30  # complex step
_SMALL = 1e-8  # below this squared angle the series are exact to round-off
_MAX_STEPS = 400  # Newton solves looking for the first instability
_LOCAL = 18  # a connection's increments: parent [δx, δω], child [δx, δω], its 6 variables


def _skew(v: NDArray[Any]) -> NDArray[Any]:
    """``[v]ₓ`` of vectors (..., 3), real or complex, shape (..., 3, 3)."""
    z = np.zeros_like(v[..., 0])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], axis=-1),
            np.stack([v[..., 2], z, -v[..., 0]], axis=-1),
            np.stack([-v[..., 1], v[..., 0], z], axis=-1),
        ],
        axis=-2,
    )


def _left_jacobian(v: NDArray[Any]) -> NDArray[Any]:
    """``J(v)`` with ``exp([v + δv]ₓ) = exp([J δv]ₓ) exp([v]ₓ)``, (..., 3, 3), complex-analytic.

    ``J = I + b [v]ₓ + c [v]ₓ²``, ``b = (1 − cos θ)/θ²``, ``c = (θ − sin θ)/θ³``.
    """
    z = np.sum(v * v, axis=-1)
    small = np.abs(z) < _SMALL
    safe = np.where(small, 1.0, z)
    t = np.sqrt(safe)
    b = np.where(small, 0.5 - z / 24 + z**2 / 720, (1 - np.cos(t)) / safe)
    c = np.where(small, 1 / 6 - z / 120 + z**2 / 5040, (t - np.sin(t)) / (safe * t))
    w = _skew(v)
    return np.eye(3) + b[..., None, None] * w + c[..., None, None] * (w @ w)


def _relation(
    xp: NDArray[Any],
    Rp: NDArray[Any],
    xc: NDArray[Any],
    Rc: NDArray[Any],
    phi: NDArray[Any],
    lever: NDArray[Any],
    P: NDArray[Any],
    A: NDArray[Any],
) -> tuple[NDArray[Any], NDArray[Any]]:
    """Constraint ``h`` (..., 6) of connections and its derivative (..., 6, 18) in the local
    increments ``[δx_p, δω_p, δx_c, δω_c, δφ]`` (rotations ``R → exp([δω]ₓ) R``).

    ``h = [x_c − x_p − R_p v, vee(skew(Q))]`` with ``v = r + Pφ``, ``Q = R_c R_predᵀ``,
    ``R_pred = R_p exp([Aφ]ₓ)``. With ``[w]ₓM + Mᵀ[w]ₓ = [(tr M − M) w]ₓ``, ``δ vee(skew Q)
    = ½ (tr Q − Q) ω_c − ½ (tr Q − Qᵀ) ω_pred``, ``ω_pred = δω_p + R_p J(Aφ) A δφ``.
    Real or complex (every operation is analytic; transposes, not conjugates).
    """
    v = lever + np.einsum("...ab,...b->...a", P, phi)
    turn = np.einsum("...ab,...b->...a", A, phi)
    Rpred = Rp @ rotation_exp(turn)
    arm = np.einsum("...ab,...b->...a", Rp, v)
    Q = Rc @ np.swapaxes(Rpred, -1, -2)
    skew = 0.5 * (Q - np.swapaxes(Q, -1, -2))
    h = np.concatenate(
        [xc - xp - arm, np.stack([skew[..., 2, 1], skew[..., 0, 2], skew[..., 1, 0]], -1)], -1
    )
    trace = (Q[..., 0, 0] + Q[..., 1, 1] + Q[..., 2, 2])[..., None, None] * np.eye(3)
    Mc = 0.5 * (trace - Q)
    Mp = 0.5 * (trace - np.swapaxes(Q, -1, -2))
    eye = np.broadcast_to(np.eye(3), Q.shape)
    D = np.zeros((*h.shape, _LOCAL), dtype=np.result_type(h, Rp))
    D[..., :3, 0:3] = -eye
    D[..., :3, 3:6] = _skew(arm)
    D[..., :3, 6:9] = eye
    D[..., :3, 12:] = -Rp @ P
    D[..., 3:, 3:6] = -Mp
    D[..., 3:, 9:12] = Mc
    D[..., 3:, 12:] = -Mp @ Rp @ _left_jacobian(turn) @ A
    return h, D


def _scaled_solve(matrix: sp.csc_array, rhs: NDArray[np.float64]) -> NDArray[np.float64]:
    """``matrix⁻¹ rhs`` by sparse LU of the Ruiz-equilibrated matrix
    (:func:`msa_core.solvers.equilibrate`).

    Raises
    ------
    numpy.linalg.LinAlgError
        The matrix is exactly singular.
    """
    s = equilibrate(matrix.tocsr())
    scaled = sp.diags_array(s) @ matrix @ sp.diags_array(s)
    try:
        lu = spla.splu(sp.csc_array(scaled))
    except RuntimeError as err:
        raise np.linalg.LinAlgError(str(err)) from err
    scale = s if rhs.ndim == 1 else s[:, None]
    return np.asarray(scale * lu.solve(scale * rhs))


@dataclass(frozen=True)
class _Iterate:
    """Node positions (n, 3), rotations (n, 3, 3), variables φ (p,) and multipliers (c, 6)."""

    x: NDArray[np.float64]
    R: NDArray[np.float64]
    phi: NDArray[np.float64]
    mu: NDArray[np.float64]


@dataclass(frozen=True)
class VJMState(PoseState):
    """One converged equilibrium of the loaded VJM under ``factor`` times the load.

    Attributes
    ----------
    factor, node_labels, coords, positions, rotations
        As :class:`msa_core.nonlinear.PoseState`.
    variables : ndarray, shape (p,)
        The VJM's joint coordinates ``φ`` (m, rad): virtual springs (in their
        links' frames), elastic and passive joints, in :func:`vjm.loop.relations`'
        order.
    residual : float
        The equilibrium residual relative to the largest load or spring force
        (moments over the mean beam length).
    lowest : float
        Smallest eigenvalue of the scaled tangent reduced to the motions the
        constraints allow, over the largest; > 0 where the state is stable.
    """

    variables: NDArray[np.float64]
    lowest: float
    _tangent: sp.csc_array = field(repr=False)
    _mode: NDArray[np.float64] = field(repr=False)

    @property
    def stable(self) -> bool:
        """Whether the tangent is positive definite on the motions the constraints allow."""
        return self.lowest > _SINGULAR

    def compliance(self, node: Hashable) -> NDArray[np.float64]:
        """Tangent compliance at ``node`` (6, 6): its translation and incremental rotation
        (global axes) per small dead wrench added there (m/N, m/(N·m), rad/N, rad/(N·m)).

        Not symmetrised: with dead moments in the load the tangent is not symmetric.

        Raises
        ------
        ModelError
            Unknown node, or the state is unstable.
        """
        i = self._node(node)
        if not self.stable:
            raise ModelError(
                f"the VJM state at load factor {self.factor:.6g} is unstable: no tangent compliance"
            )
        rhs = np.zeros((self._tangent.shape[0], 6))
        rhs[6 * i : 6 * i + 6] = np.eye(6)
        return np.asarray(_scaled_solve(self._tangent, rhs)[6 * i : 6 * i + 6])


VJMPath = EquilibriumPath[VJMState]
"""Converged VJM states from zero load to the asked one (``.factors``, ``.states``, ``.final``),
as MSA's :class:`msa_core.nonlinear.EquilibriumPath`."""


@dataclass(frozen=True)
class VJMCritical:
    """The first instability of the loaded VJM on its equilibrium path from zero load.

    Attributes
    ----------
    factor : float
        Load factor of the last stable state (bracketed to ``rtol`` of itself).
    kind : {"limit point", "bifurcation"}
        A limit point where the load does work on the critical mode, a
        bifurcation where the mode is orthogonal to it.
    state : VJMState
        The last stable state.
    """

    factor: float
    kind: Literal["limit point", "bifurcation"]
    state: VJMState


class LoadedVJM:
    """The loop-closed VJM of ``structure`` with finite motion (see the module docstring).

    Parameters
    ----------
    structure : msa_core.Structure
        Any structure of beams, rigid links, joints and supports; point masses are
        ignored (loads are passed explicitly).
    """

    def __init__(self, structure: Structure):
        self.structure = structure
        arrays: StructureArrays = structure.arrays()
        rel: Relations = relations(arrays)
        self.arrays, self.relations = arrays, rel
        n, p = arrays.n_nodes, rel.n_var
        support = rel.ends[:, 1] == GROUND_INDEX
        sign = np.where(support, -1.0, 1.0)[:, None, None]
        self.parent = np.where(support, GROUND_INDEX, rel.ends[:, 0])
        self.child = np.where(support, rel.ends[:, 0], rel.ends[:, 1])
        self.P = sign * rel.G[:, :3, :]
        self.A = sign * rel.G[:, 3:, :]
        D = rel.D  # [[I, −[r]ₓ], [0, I]]: a joint's lever is zero
        self.lever = np.stack([D[:, 1, 5], D[:, 2, 3], D[:, 0, 4]], axis=-1)
        self.K = rel.K_phi()
        self._springs = np.nonzero(self.K)
        self.n_nodes, self.n_var, self.n_conn = n, p, len(rel.ends)
        self.n_z = 6 * n + p
        k = np.arange(6)
        parent_dofs = np.where(
            (self.parent == GROUND_INDEX)[:, None], -1, 6 * self.parent[:, None] + k
        )
        var_dofs = np.where(rel.var >= 0, 6 * n + rel.var, -1)
        self.slots = np.concatenate([parent_dofs, 6 * self.child[:, None] + k, var_dofs], axis=1)
        beams = arrays.beams.ends
        lengths = np.linalg.norm(arrays.coords[beams[:, 1]] - arrays.coords[beams[:, 0]], axis=1)
        unit = float(lengths.mean()) if len(lengths) else 0.0
        self.size = float(np.ptp(arrays.coords, axis=0).max()) or 1.0
        """The structure's largest extent (m)."""
        self.unit = unit if unit > 0 else self.size
        """Mean beam length (m): moments are compared with forces over it."""
        translational = np.zeros(p, bool)
        used = rel.var >= 0
        translational[rel.var[used]] = (np.abs(rel.G[:, :3, :]).max(axis=1) > 0)[used]
        rotational_z = np.concatenate([np.tile(np.repeat([False, True], 3), n), ~translational])
        self.per_length = np.where(rotational_z, 1 / self.unit, 1.0)
        """Per unknown of z: 1 for a force row, 1/unit for a moment row."""
        self.weights = np.where(rotational_z, self.unit, 1.0)
        """Per unknown of z: 1 for a translation, the unit length for a rotation (m)."""

    # -- loads and poses ---------------------------------------------------------------

    def loads(self, loads: Mapping[Hashable, ArrayLike]) -> NDArray[np.float64]:
        """Node wrenches (n, 6) of a mapping node → 6 numbers (N, N·m, global), checked.

        Raises
        ------
        ModelError
            Not a mapping, an unknown node, or not 6 finite numbers (names the node).
        """
        if not isinstance(loads, Mapping):
            raise ModelError(f"loads must be a mapping of node → 6 numbers, got {loads!r}")
        f = np.zeros((self.n_nodes, 6))
        labels = self.arrays.node_labels
        for node, wrench in loads.items():
            try:
                i = labels.index(node)
            except ValueError:
                raise ModelError(f"load at node {node!r}: unknown node") from None
            f[i] += as_vector(wrench, f"load at node {node!r}", 6)
        return f

    def start(self) -> _Iterate:
        """The unloaded pose, zero variables and multipliers."""
        n = self.n_nodes
        return _Iterate(
            self.arrays.coords.copy(),
            np.tile(np.eye(3), (n, 1, 1)),
            np.zeros(self.n_var),
            np.zeros((self.n_conn, 6)),
        )

    def _moved(self, it: _Iterate, delta: NDArray[np.float64]) -> _Iterate:
        n, z = self.n_nodes, self.n_z
        nodes = delta[: 6 * n].reshape(n, 6)
        return _Iterate(
            it.x + nodes[:, :3],
            rotation_exp(nodes[:, 3:]) @ it.R,
            it.phi + delta[6 * n : z],
            it.mu + delta[z:].reshape(-1, 6),
        )

    def _local(
        self, it: _Iterate
    ) -> tuple[
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
    ]:
        """Each connection's parent and child poses and padded variables."""
        ground = self.parent == GROUND_INDEX
        parent = np.where(ground, 0, self.parent)
        xp = np.where(ground[:, None], self.arrays.coords[self.child], it.x[parent])
        Rp = np.where(ground[:, None, None], np.eye(3), it.R[parent])
        var = self.relations.var
        phi = np.where(var >= 0, it.phi[np.maximum(var, 0)], 0.0)
        return xp, Rp, it.x[self.child], it.R[self.child], phi

    # -- residual and tangent ----------------------------------------------------------

    def evaluate(
        self, it: _Iterate, f: NDArray[np.float64], factor: float
    ) -> tuple[NDArray[np.float64], sp.csc_array]:
        """Residual (6n + p + 6c,) and its Jacobian, the tangent, under ``factor`` times ``f``.

        Rows: node forces and moments, the variables' generalised forces, the closures.
        """
        z = self.n_z
        local = self._local(it)
        h, D = _relation(*local, self.lever, self.P, self.A)
        valid = self.slots >= 0
        residual = np.zeros(z + 6 * self.n_conn)
        forces = np.einsum("cka,ck->ca", D, it.mu)
        np.add.at(residual, self.slots[valid], forces[valid])
        residual[: 6 * self.n_nodes] -= factor * f.ravel()
        residual[6 * self.n_nodes : z] += self.K @ it.phi
        residual[z:] = h.ravel()
        # Σ μ_c ∇²h_c: the complex step of each connection's Dᵀμ along its 18 increments.
        eps = _STEP * np.eye(_LOCAL)
        xp, Rp, xc, Rc, phi = local
        moved = (
            xp[:, None] + 1j * eps[:, 0:3],
            rotation_exp(1j * eps[:, 3:6]) @ Rp[:, None],
            xc[:, None] + 1j * eps[:, 6:9],
            rotation_exp(1j * eps[:, 9:12]) @ Rc[:, None],
            phi[:, None] + 1j * eps[:, 12:],
        )
        _, Dm = _relation(*moved, self.lever[:, None], self.P[:, None], self.A[:, None])
        hessian = np.einsum("ckra,cr->cak", Dm.imag, it.mu) / _STEP
        rows = np.broadcast_to(self.slots[:, :, None], hessian.shape)
        cols = np.broadcast_to(self.slots[:, None, :], hessian.shape)
        keep = (rows >= 0) & (cols >= 0)
        c_rows = z + 6 * np.arange(self.n_conn)[:, None, None] + np.arange(6)[None, :, None]
        c_rows = np.broadcast_to(c_rows, D.shape)
        c_cols = np.broadcast_to(self.slots[:, None, :], D.shape)
        ok = c_cols >= 0
        kr, kc = self._springs
        size = residual.size
        tangent = sp.coo_array(
            (
                np.concatenate([hessian[keep], D[ok], D[ok], self.K[kr, kc]]),
                (
                    np.concatenate([rows[keep], c_rows[ok], c_cols[ok], 6 * self.n_nodes + kr]),
                    np.concatenate([cols[keep], c_cols[ok], c_rows[ok], 6 * self.n_nodes + kc]),
                ),
            ),
            shape=(size, size),
        )
        return residual, sp.csc_array(tangent)

    def _errors(
        self, residual: NDArray[np.float64], it: _Iterate, f: NDArray[np.float64], factor: float
    ) -> tuple[float, float]:
        """Equilibrium residual relative to the largest load or spring force, and the largest
        closure residual (rad; m over the unit length)."""
        z, n = self.n_z, self.n_nodes
        w = self.per_length
        load = np.zeros(z)
        load[: 6 * n] = factor * f.ravel()
        load[6 * n :] = self.K @ it.phi
        scale = float(np.abs(w * load).max(initial=0.0))
        size = float(np.abs(w * residual[:z]).max(initial=0.0))
        closure = residual[z:].reshape(-1, 6)
        gap = max(
            float(np.abs(closure[:, :3]).max(initial=0.0)) / self.unit,
            float(np.abs(closure[:, 3:]).max(initial=0.0)),
        )
        return (size / scale if scale > 0 else size), gap

    def _converged(self, errors: tuple[float, float]) -> bool:
        return errors[0] <= RESIDUAL and errors[1] <= CLOSURE

    def newton(
        self, it: _Iterate, f: NDArray[np.float64], factor: float
    ) -> tuple[_Iterate, tuple[NDArray[np.float64], sp.csc_array], int, bool] | None:
        """Newton's iterations from ``it`` at a fixed factor: the converged iterate, its
        residual and tangent, the iterations taken, and whether the step was too long (a
        node moved, or turned times the mean beam length, by more than 5 % of the
        structure's size). None if they do not converge (or stall: less than halve the
        error in an iteration from the third on), or where the corrections add up to more
        than half of the first increment: a step that long may have found another branch
        of equilibria."""
        first, last, predicted = np.inf, np.inf, np.zeros(self.n_z)
        corrected = np.zeros(self.n_z)
        with np.errstate(all="ignore"):
            for iteration in range(_ITERATIONS):
                residual, tangent = self.evaluate(it, f, factor)
                errors = self._errors(residual, it, f, factor)
                if self._converged(errors):
                    far = np.linalg.norm(self.weights * corrected)
                    if far > _FAR * np.linalg.norm(self.weights * predicted):
                        return None
                    moved = np.abs(self.weights * (predicted + corrected)).max()
                    return it, (residual, tangent), iteration, bool(moved > _JUMP * self.size)
                size = max(errors)
                if iteration == 0:
                    first = size
                elif not size < _DIVERGED * first or (iteration >= 3 and size > 0.5 * last):
                    return None
                last = size
                try:
                    delta = _scaled_solve(tangent, -residual)
                except np.linalg.LinAlgError:
                    return None
                if not np.all(np.isfinite(delta)):
                    return None
                if iteration == 0:
                    predicted = delta[: self.n_z]
                else:
                    corrected += delta[: self.n_z]
                it = self._moved(it, delta)
        return None

    def _lowest(self, tangent: sp.csc_array) -> tuple[float, NDArray[np.float64]]:
        """Smallest eigenvalue over the largest of the scaled, symmetrised tangent on the
        null space of the constraints, and its mode (z,)."""
        z = self.n_z
        s = equilibrate(tangent.tocsr())[:z]
        tangent = tangent.toarray()
        H = s[:, None] * tangent[:z, :z] * s
        Z = scipy.linalg.null_space(tangent[z:, :z] * s, rcond=1e-12)
        values, vectors = np.linalg.eigh(Z.T @ (0.5 * (H + H.T)) @ Z)
        top = float(np.abs(values).max(initial=0.0))
        return (float(values[0]) / top if top > 0 else 0.0), s * (Z @ vectors[:, 0])

    def state(
        self,
        it: _Iterate,
        f: NDArray[np.float64],
        factor: float,
        evaluation: tuple[NDArray[np.float64], sp.csc_array] | None = None,
    ) -> VJMState:
        """The converged state at ``it``, its residuals checked (``evaluation``: the residual
        and tangent there, if known).

        Raises
        ------
        SolverError
            ``it`` is not converged.
        """
        residual, tangent = self.evaluate(it, f, factor) if evaluation is None else evaluation
        errors = self._errors(residual, it, f, factor)
        if not self._converged(errors):
            raise SolverError(
                f"a VJM state at load factor {factor:.6g} left the equilibrium residual "
                f"{errors[0]:.1e} and the closure residual {errors[1]:.1e}"
            )
        lowest, mode = self._lowest(tangent)
        arrays = self.arrays
        return VJMState(
            factor,
            arrays.node_labels,
            arrays.coords,
            it.x,
            it.R,
            errors[0],
            it.phi,
            lowest,
            tangent,
            mode,
        )

    def unloaded(self, node: Hashable) -> VJMState:
        """The state at zero load, after :meth:`_refuse_singular` with ``node`` to diagnose."""
        f = np.zeros((self.n_nodes, 6))
        self._refuse_singular(node)
        return self.state(self.start(), f, 0.0)

    def _refuse_singular(self, node: Hashable) -> None:
        """Refuse a VJM whose unloaded tangent is singular. Its stiffness is MSA's, so
        :meth:`msa_core.Structure.compliance` at ``node`` names the mechanism (or the
        redundant connections), and :func:`vjm.loop_stiffness` redundant closures."""
        _, tangent = self.evaluate(self.start(), np.zeros((self.n_nodes, 6)), 0.0)
        s = equilibrate(tangent.tocsr())
        if not 1 / np.linalg.cond(s[:, None] * tangent.toarray() * s) > 1e-13:
            self.structure.compliance(node)  # raise the diagnosis
            loop_stiffness(self.structure, node)
            raise SolverError("the unloaded VJM tangent is singular to working precision")

    def _check(self, f: NDArray[np.float64]) -> None:
        """Refuse a zero load, and a singular VJM (diagnosed at the first loaded node)."""
        loaded = np.flatnonzero(np.abs(f).max(axis=1) > 0)
        if not len(loaded):
            raise ModelError("the load is zero: there is no loaded equilibrium to follow")
        self._refuse_singular(self.arrays.node_labels[int(loaded[0])])

    def path(self, f: NDArray[np.float64], steps: int = 10, factor: float = 1.0) -> VJMPath:
        """Load control from zero to ``factor``: Newton at each step, steps halved where it
        fails, every state's residuals checked and its tangent positive definite.

        Raises
        ------
        NoEquilibriumError
            Newton fails with steps below 1e-4 of the load, or a state turns unstable.
        """
        self._check(f)
        it, reached, step = self.start(), 0.0, factor / steps
        states = []
        while reached < factor * (1 - 1e-12):
            target = min(reached + step, factor)
            found = self.newton(it, f, target)
            state = None if found is None else self.state(found[0], f, target, found[1])
            if found is None or state is None or found[3] or not state.stable:
                step /= 2
                if step < 1e-4 * factor:
                    raise NoEquilibriumError(
                        f"the VJM found no stable equilibrium beyond {reached:.6g} of the load "
                        f"(asked {factor:.6g}): it is past its critical load there",
                        reached,
                    )
                continue
            it, reached = found[0], target
            states.append(state)
            if found[2] <= 4:
                step = min(step * 1.5, factor / steps * 4)
        return VJMPath(np.array([s.factor for s in states]), tuple(states))

    def critical(self, f: NDArray[np.float64], rtol: float = 1e-6) -> VJMCritical:
        """The first instability under λ ``f``: load steps that double while Newton converges
        quickly, then bisection between the last stable state and the lowest factor where
        none was found, to ``rtol`` of the factor.

        A factor where Newton failed from a distant state is retried from the last
        stable one once the bracket has closed on it: only a failure from within
        ``rtol`` ends the search.

        Raises
        ------
        ModelError
            A zero load, or no instability within 400 Newton solves.
        """
        self._check(f)
        first = self._first_step(f)
        it, reached, step = self.start(), 0.0, first or 1.0
        longest = 4 * first if first else np.inf
        last: VJMState | None = None
        ceiling = np.inf  # the lowest factor without a stable state found so far
        for _ in range(_MAX_STEPS):
            closed = bool(np.isfinite(ceiling) and ceiling - reached <= rtol * ceiling)
            target = ceiling if closed else reached + min(step, 0.5 * (ceiling - reached))
            found = self.newton(it, f, target)
            if found is not None and found[3]:  # too long a step: shorter, no bound
                step = 0.5 * (target - reached)
                continue
            state = None if found is None else self.state(found[0], f, target, found[1])
            if found is not None and state is not None and state.stable:
                quick = found[2] <= 4
                step = min((2 if quick else 1) * (target - reached), longest)
                it, reached, last = found[0], target, state
                ceiling = np.inf if closed else ceiling
            elif closed:
                break
            else:  # past an instability, or Newton fails from here
                ceiling, step = target, 0.5 * (target - reached)
        else:
            raise ModelError(
                f"no instability of the VJM found within {_MAX_STEPS} load steps (load factor "
                f"{reached:.6g})"
            )
        if last is None:
            raise ModelError("no stable loaded state of the VJM found under this load")
        b = np.zeros(self.n_z)
        b[: 6 * self.n_nodes] = f.ravel()
        work = abs(last._mode @ b) / (np.linalg.norm(last._mode) * np.linalg.norm(b))
        kind: Literal["limit point", "bifurcation"] = (
            "limit point" if work > ORTHOGONAL else "bifurcation"
        )
        return VJMCritical(last.factor, kind, last)

    def _first_step(self, f: NDArray[np.float64]) -> float | None:
        """A tenth of the VJM's linear buckling factor (``Kφ + λ Σ μ₁·∇²h`` singular at the
        unloaded pose, ``μ₁`` the multipliers of the linear answer under ``f``); None where
        no positive factor makes it singular."""
        start = self.start()
        residual, sparse = self.evaluate(start, f, 1.0)
        linear = self._moved(start, _scaled_solve(sparse, -residual))
        # The load-dependent terms per unit load, at the unloaded pose with linear multipliers.
        _, loaded_sparse = self.evaluate(_Iterate(start.x, start.R, start.phi, linear.mu), f, 1.0)
        tangent, loaded = sparse.toarray(), loaded_sparse.toarray()
        z = self.n_z
        Z = scipy.linalg.null_space(tangent[z:, :z])
        K0 = Z.T @ tangent[:z, :z] @ Z
        G = Z.T @ (loaded - tangent)[:z, :z] @ Z
        G = 0.5 * (G + G.T)
        values = scipy.linalg.eigvals(-G, 0.5 * (K0 + K0.T))
        with np.errstate(divide="ignore"):
            factors = 1 / values.real[np.abs(values.imag) <= 1e-9 * np.abs(values).max()]
        positive = factors[np.isfinite(factors) & (factors > 0)]
        return float(positive.min()) / 10 if len(positive) else None


def equilibrium(
    structure: Structure, loads: Mapping[Hashable, ArrayLike], steps: int = 10
) -> VJMPath:
    """The loaded VJM's equilibrium path under the dead ``loads``, from zero load to them.

    Parameters
    ----------
    structure : msa_core.Structure
    loads : mapping of node → array_like, shape (6,)
        Dead wrenches (N, N·m), global frame.
    steps : int
        Initial number of load steps (halved where Newton fails).

    Returns
    -------
    VJMPath
        ``factors``, ``states`` and ``final`` (the state under ``loads``).

    Raises
    ------
    ModelError
        Bad loads (names the node), a zero load, a mechanism or redundant closures.
    NoEquilibriumError
        The load is beyond the VJM's critical load; ``reached`` says how far it got.

    Examples
    --------
    >>> import models
    >>> lift = models.double_pantograph(0.5)
    >>> st = equilibrium(lift, {"ee": [0, 0, -1000, 0, 0, 0]}).final
    >>> float(round(-1e3 * st.deflection("ee")[2], 1))  # sag (mm)
    27.5
    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise ModelError(f"steps must be an integer >= 1, got {steps!r}")
    model = LoadedVJM(structure)
    return model.path(model.loads(loads), int(steps))


def loaded_stiffness(
    structure: Structure, node: Hashable, loads: Mapping[Hashable, ArrayLike]
) -> NDArray[np.float64]:
    """Tangent Cartesian stiffness (6, 6) of the loaded VJM at ``node`` under ``loads``.

    The counterpart of :func:`vjm.loop_stiffness` at the equilibrium under the
    dead ``loads``, with the load-dependent terms; under zero loads (``{}``) the
    tangent of the unloaded pose, which equals :func:`vjm.loop_stiffness`.

    Raises
    ------
    ModelError
        As :func:`equilibrium`; ``node`` unknown or held.
    NoEquilibriumError
        The load is beyond the VJM's critical load.
    """
    model = LoadedVJM(structure)
    f = model.loads(loads)
    if not np.abs(f).max(initial=0.0) > 0:
        return model.unloaded(node).stiffness(node)
    return model.path(f).final.stiffness(node)


def critical_load(
    structure: Structure, loads: Mapping[Hashable, ArrayLike], rtol: float = 1e-6
) -> VJMCritical:
    """The loaded VJM's first instability under λ times the reference ``loads``.

    Load steps from zero that grow while Newton converges quickly, then
    bisection between the last stable state and the first load factor without
    one, to ``rtol`` of the factor.

    Raises
    ------
    ModelError
        Bad loads, a zero load, or no instability found within 400 Newton solves.
    """
    model = LoadedVJM(structure)
    return model.critical(model.loads(loads), rtol)
