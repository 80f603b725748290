"""Geometrically nonlinear statics on the constraint forest (DESIGN.md section 8).

The reduced coordinates of :mod:`msa_core.elimination` extend to finite motion:
each tree root has a position and a rotation ``R ∈ SO(3)`` (updated as
``R → exp([δθ]ₓ) R``), each joint's free motion a value ``s`` (an angle about,
or a slide along, its axis carried by the parent body). Down the trees, exactly:

- rigid link ``x_c = x_p + R_p r₀``, ``R_c = R_p``;
- revolute ``x_c = x_p``, ``R_c = R_p exp(s [a]ₓ)``; prismatic ``x_c = x_p + s R_p a``,
  ``R_c = R_p``; weld ``x_c = x_p``, ``R_c = R_p``; a support's parent is the
  ground (its axis fixed in space).

The total potential is the beams' corotational strain energy
(:mod:`msa_core.corotational`), the springs' ``½ k s²`` and the dead loads'
``−λ f·x``. Its gradient in the increments ``δ`` of the reduced coordinates is
the residual ``Tᵀ g`` (``T`` the node maps at the current pose,
:func:`~msa_core.elimination.node_maps` with the joints' axes and levers where
they are now) and its Hessian the tangent
``Tᵀ K T + Σ G_c · ∂²t_c/∂δ² + K_springs``: the last sum is the second-order
term of each step of the trees (a rigid link's or a slide's lever turning with
its parent, a joint axis turning with its parent), ``G_c`` the wrench the step
carries (what equilibrium leaves it: every node's force beyond it). Dead
moments do work on the rotation increments with no load stiffness of their own.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Generic, TypeVar

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .accuracy import perturbed_error
from .analysis import tangent_stiffness
from .arrays import StructureArrays, refuse_releases
from .certificate import TOLERANCE, check_accept, judge, relative_error
from .corotational import (
    beam_forces,
    beam_forces_and_tangent,
    cross,
    rotation_exp,
    rotation_log,
)
from .elements import BeamProperties, beam_local_stiffness, beam_rotations
from .eliminated import close_trees
from .elimination import Elimination, node_columns, node_maps
from .errors import ModelError, NoEquilibriumError, SolverError
from .pattern import DENSE_TANGENT, Factor, Pattern
from .reduction import Basis

__all__ = [
    "Pose",
    "LoadedState",
    "EquilibriumPath",
    "PoseState",
    "NonlinearModel",
    "Evaluation",
    "RESIDUAL",
    "AIM",
]

RESIDUAL = 1e-9
"""Largest residual of a converged state, relative to the reduced load ``λ·Tᵀf`` (∞-norm)..."""

NOISE = 1e3 * np.finfo(float).eps
"""... plus this times the largest axial rigidity ``E·A`` (N): a beam's axial force is known
to about ``eps·E·A`` at best, its elongation being a difference of lengths."""

_ITERATIONS = 30
_DIVERGED = 1e6
_FAR = 0.5
_DIAGONAL = np.arange(3)
AIM = 6
"""Newton iterations a load or arc-length step is sized for (Crisfield's rule)."""
_POSITIVE = 1e-12  # smallest eigenvalue (or pivot) of the diagonally scaled tangent that is stable


@dataclass(frozen=True)
class Pose:
    """A configuration in reduced coordinates: tree roots' positions (k, 3) (m) and
    rotations (k, 3, 3), and the joints' free motions (f,) (rad or m)."""

    x: NDArray[np.float64]
    R: NDArray[np.float64]
    s: NDArray[np.float64]

    def moved(self, delta: NDArray[np.float64]) -> Pose:
        """The pose after the increment ``delta`` (r,): ``[δx, δθ]`` per root, then ``δs``."""
        k = len(self.x)
        root = delta[: 6 * k].reshape(k, 6)
        return Pose(
            self.x + root[:, :3], rotation_exp(root[:, 3:]) @ self.R, self.s + delta[6 * k :]
        )


@dataclass(frozen=True)
class PoseState:
    """An equilibrium under ``factor`` times the load, as a pose: what MSA's
    :class:`LoadedState` and the loaded VJM's state (:class:`vjm.VJMState`) share.

    Attributes
    ----------
    factor : float
        Load factor λ.
    node_labels : tuple
    coords : ndarray, shape (n, 3)
        The unloaded node coordinates (m).
    positions : ndarray, shape (n, 3)
        Deformed node positions (m).
    rotations : ndarray, shape (n, 3, 3)
        Node rotations from the unloaded pose.
    residual : float
        The equilibrium residual, relative (as each model defines it).
    """

    factor: float
    node_labels: tuple[Hashable, ...]
    coords: NDArray[np.float64]
    positions: NDArray[np.float64]
    rotations: NDArray[np.float64]
    residual: float
    _index: dict[Hashable, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(self.node_labels)})

    def _node(self, node: Hashable) -> int:
        try:
            return self._index[node]
        except KeyError:
            raise ModelError(f"unknown node {node!r}") from None

    def deflection(self, node: Hashable) -> NDArray[np.float64]:
        """``[u, θ]`` of ``node`` (m, rad), shape (6,); ``θ`` is its rotation vector."""
        i = self._node(node)
        return np.concatenate([self.positions[i] - self.coords[i], rotation_log(self.rotations[i])])

    def compliance(self, node: Hashable) -> NDArray[np.float64]:
        """Tangent 6x6 compliance at ``node`` (each model's)."""
        raise NotImplementedError

    def stiffness(self, node: Hashable) -> NDArray[np.float64]:
        """Tangent 6x6 Cartesian stiffness at ``node``: the inverse of :meth:`compliance`.

        Raises
        ------
        ModelError
            ``node`` is held in some direction (its compliance is singular, its
            stiffness unbounded), or the state is unstable.
        """
        return tangent_stiffness(self.compliance(node), node)


@dataclass(frozen=True)
class LoadedState(PoseState):
    """One converged equilibrium under ``factor`` times the load.

    Attributes
    ----------
    factor, node_labels, coords, positions, rotations
        As :class:`PoseState`.
    residual : float
        ∞-norm of the reduced residual over that of the reduced load.
    stable : bool
        Whether the tangent is positive definite.
    connection_labels : tuple of str
    end_wrenches : ndarray, shape (c, 2, 6)
        The wrench each connection receives from its two end nodes, about each
        node's deformed position, global axes (N, N·m): beams their corotational
        end forces, joints, supports and links what equilibrium leaves them
        (formed when first asked for).
    """

    stable: bool
    connection_labels: tuple[str, ...]
    _wrenches: Callable[[], NDArray[np.float64]] = field(repr=False)
    pose: Pose = field(repr=False)
    _tangent: Any = field(repr=False)
    _basis: Basis = field(repr=False)
    _magnitude: Callable[[], Any] = field(repr=False)

    @cached_property
    def end_wrenches(self) -> NDArray[np.float64]:
        """Every connection's end wrenches (c, 2, 6), as the class docstring says."""
        return self._wrenches()

    def wrench(self, connection: str) -> NDArray[np.float64]:
        """End wrenches of ``connection``, shape (2, 6): received from its first and second node."""
        try:
            return self.end_wrenches[self.connection_labels.index(connection)]
        except ValueError:
            raise ModelError(f"unknown connection {connection!r}") from None

    def compliance(self, node: Hashable, accept_inaccurate: bool = False) -> NDArray[np.float64]:
        """Tangent 6x6 compliance at ``node``: its translation and incremental rotation (global
        axes) per small dead wrench added there (m/N, rad/(N·m), ...).

        Certified as every answer is (:mod:`msa_core.certificate`): its error is
        estimated from the round-off the tangent's entries carry
        (:func:`~msa_core.accuracy.perturbed_error`). The tangent is in absolute
        coordinates: a long lift loses digits here (about 3e-7 at 100 stages,
        7e-4 at 1000).

        Raises
        ------
        ModelError
            The state is not stable (its tangent is not positive definite).
        InaccurateError
            The estimated error is above the tolerance (unless ``accept_inaccurate``).
        """
        accept = check_accept(accept_inaccurate)
        if not self.stable:
            raise ModelError(
                f"the state at load factor {self.factor:.6g} is unstable: no tangent compliance"
            )
        tn = self._basis.of(self._node(node), self._tangent.shape[0])
        if not tn.any():
            return np.zeros((6, 6))
        X = Factor(self._tangent).solve(tn.T)
        c = tn @ X
        c = 0.5 * (c + c.T)
        error = relative_error(perturbed_error(X, self._magnitude()), c)
        judge(error, f"the tangent compliance at node {node!r}", accept)
        return c

    def stiffness(self, node: Hashable, accept_inaccurate: bool = False) -> NDArray[np.float64]:
        """Tangent 6x6 Cartesian stiffness at ``node``: the inverse of :meth:`compliance`
        (certified as it is).

        Raises
        ------
        ModelError
            ``node`` is held in some direction, or the state is unstable.
        InaccurateError
            As :meth:`compliance`.
        """
        return tangent_stiffness(self.compliance(node, accept_inaccurate), node)


State = TypeVar("State")


@dataclass(frozen=True)
class EquilibriumPath(Generic[State]):
    """Converged states from zero load to the asked one, ``factors`` (k,) ascending (of MSA,
    :class:`LoadedState`; of the loaded VJM, :class:`vjm.VJMState`)."""

    factors: NDArray[np.float64]
    states: tuple[State, ...]

    @property
    def final(self) -> State:
        """The state at the last factor (the asked load)."""
        return self.states[-1]


@dataclass(frozen=True)
class Evaluation:
    """The residual (r,) at one pose and load factor, the tangent (r, r) where asked for
    (dense up to :data:`~msa_core.pattern.DENSE_TANGENT` coordinates, else CSC), the node
    maps there, node positions (n, 3) and rotations (n, 3, 3), beam end wrenches (m, 12);
    ``magnitude()`` the tangent's entries' absolute terms summed (what their round-off
    scales with, :func:`~msa_core.accuracy.perturbed_error`)."""

    residual: NDArray[np.float64]
    K: Any
    basis: Basis
    x: NDArray[np.float64]
    R: NDArray[np.float64]
    forces: NDArray[np.float64]
    magnitude: Callable[[], Any]


class NonlinearModel:
    """Residual and tangent of one structure whose constraints form a forest.

    Parameters
    ----------
    arrays : StructureArrays
    e : Elimination or None
        Its constraint forest.

    Raises
    ------
    ModelError
        The constraints close a loop among themselves (not supported yet) or hold every node.
    """

    def __init__(self, arrays: StructureArrays, e: Elimination | None):
        if e is None or e.n_reduced == 0:
            raise ModelError(
                "geometrically nonlinear analysis needs joints, supports and rigid links that "
                "form a forest; this structure's close a loop among themselves or hold every node"
            )
        refuse_releases(arrays, "geometrically nonlinear analysis")
        self.arrays, self.e = arrays, e
        b = arrays.beams
        self.E0, self.L0 = beam_rotations(
            arrays.coords[b.ends[:, 0]], arrays.coords[b.ends[:, 1]], b.orientation
        )
        self.k_local = beam_local_stiffness(BeamProperties.of(b), self.L0)
        self.n_roots = len(e.roots)
        spring = np.zeros(e.n_reduced)
        spring[e.free_q] = arrays.joints.stiffness[e.free_row, e.free_dof]
        self.spring = spring
        self.noise = NOISE * float(np.max(b.E * b.A, initial=0.0))
        size = float(np.ptp(arrays.coords, axis=0).max()) or 1.0
        turns = np.abs(e.direction[:, 3:]).sum(axis=1) > 0  # per free motion
        several = np.flatnonzero(np.bincount(e.free_step[turns], minlength=len(e.child)) > 1)
        if len(several):
            label = arrays.connection_labels[e.conn[several[0]]]
            raise ModelError(
                f"connection {label!r} frees more than one rotation: geometrically nonlinear "
                "analysis takes joints and supports that free at most one"
            )
        weights = np.ones(e.n_reduced)
        weights[: 6 * len(e.roots)] = np.tile([1, 1, 1, size, size, size], len(e.roots))
        weights[e.free_q[turns]] = size
        self.weights = weights
        """Per reduced coordinate: 1 for a translation, the structure's size (m) for a
        rotation, so that norms of increments are in metres."""
        self._converged: (
            tuple[Pose, float, NDArray[np.float64], Evaluation, float | None] | None
        ) = None
        """Newton's last converged pose, factor, load, evaluation and the deflections'
        estimated error where it judged one (:meth:`newton`)."""
        self._plan()

    def _plan(self) -> None:
        """What every evaluation reuses: each step's lever and parent row (the ground's is
        row n, at the origin, unturned), and the tangent's pattern (:class:`Pattern`): the
        node maps name the same reduced coordinates at every pose."""
        e, X, n, r = self.e, self.arrays.coords, self.arrays.n_nodes, self.e.n_reduced
        ground = e.parent < 0
        lever = np.zeros((len(e.child), 3))
        lever[e.rigid] = X[e.child[e.rigid]] - X[e.parent[e.rigid]]
        lever[ground] = X[e.child[ground]]
        self._lever = lever
        self._parent = np.where(ground, n, e.parent)
        self._moves = (6 * e.free_step[:, None] + np.arange(6)).ravel()
        depths = range(1, int(e.depth.max(initial=0)) + 1)
        levels = [np.flatnonzero(e.depth == d) for d in depths]
        self._depths = [(self._parent[at], e.child[at], at) for at in levels]
        ends = self.arrays.beams.ends
        self._ends = (6 * ends[:, :, None] + np.arange(6)).reshape(-1, 12)
        self._columns = node_columns(e)
        cols = self._columns.cols
        ce = np.concatenate([cols[ends[:, 0]], cols[ends[:, 1]]], axis=1)
        steps = np.flatnonzero(e.parent >= 0)
        pc = cols[e.parent[steps]]
        inside = np.flatnonzero(e.parent[e.free_step] >= 0)
        pf = cols[e.parent[e.free_step[inside]]]
        q = np.broadcast_to(e.free_q[inside][:, None], pf.shape)
        diagonal = np.arange(r)

        def square(c: NDArray[np.intp]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
            return np.repeat(c, c.shape[1], axis=1).ravel(), np.tile(c, (1, c.shape[1])).ravel()

        triplets = [square(ce), square(pc), (pf.ravel(), q.ravel()), (q.ravel(), pf.ravel())]
        triplets.append((diagonal, diagonal))
        self._steps = steps
        self._inside = inside
        # Each step's child's subtree: up from every node through its ancestors.
        step_of = np.full(n + 1, -1)
        step_of[e.child] = np.arange(len(e.child))
        up = np.full(n + 1, n)  # each node's parent (n: none, or the ground)
        up[e.child] = self._parent
        rows, members = [], []
        node, ancestor = np.arange(n), np.arange(n)
        while len(node):
            at = step_of[ancestor]
            kept = at >= 0
            node, ancestor = node[kept], ancestor[kept]
            rows.append(at[kept])
            members.append(node)
            ancestor = up[ancestor]
        rows_, members_ = (
            np.concatenate([np.zeros(0, np.intp), *rows]),
            np.concatenate([np.zeros(0, np.intp), *members]),
        )
        subtree = sp.csr_array(
            (np.ones(len(rows_)), (rows_, members_)), shape=(len(e.child), n + 1)
        )
        self._subtree: Any = subtree.toarray() if n <= DENSE_TANGENT else subtree

        self._pattern = Pattern.of(
            np.concatenate([t[0] for t in triplets]), np.concatenate([t[1] for t in triplets]), r
        )

    @property
    def size(self) -> int:
        """Number of reduced coordinates r (increments of roots and free motions)."""
        return self.e.n_reduced

    def start(self) -> Pose:
        """The unloaded pose."""
        roots = self.e.roots
        return Pose(
            self.arrays.coords[roots].copy(),
            np.tile(np.eye(3), (len(roots), 1, 1)),
            np.zeros(self.e.n_reduced - 6 * len(roots)),
        )

    def kinematics(
        self, pose: Pose
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Node positions (n + 1, 3), rotations (n + 1, 3, 3) (the last row: the ground) and
        each free motion's direction where it is now (f, 6)."""
        e, n = self.e, self.arrays.n_nodes
        # Each node's frame as a homogeneous [[R, x], [0, 1]]; each step's child is its
        # parent's frame times the step's [[turn, lever + slide], [0, 1]].
        H = np.zeros((n + 1, 4, 4))
        H[:, 3, 3] = 1.0
        H[n, :3, :3] = np.eye(3)
        H[e.roots, :3, :3], H[e.roots, :3, 3] = pose.R, pose.x
        # Each step's slides and turn in its parent's frame: Σ s·d over its free motions.
        moves = np.bincount(
            self._moves, (pose.s[:, None] * e.direction).ravel(), minlength=6 * len(e.child)
        ).reshape(-1, 6)
        step = np.zeros((len(e.child), 4, 4))
        step[:, 3, 3] = 1.0
        step[:, :3, :3] = rotation_exp(moves[:, 3:])
        step[:, :3, 3] = self._lever + moves[:, :3]
        for p, c, at in self._depths:
            H[c] = H[p] @ step[at]
        x, R = H[:, :3, 3], H[:, :3, :3]
        Rp = R[self._parent[e.free_step]]  # the ground's row is the identity
        directions = (Rp @ e.direction.reshape(-1, 2, 3).transpose(0, 2, 1)).transpose(0, 2, 1)
        return x, R, directions.reshape(-1, 6)

    def residual(
        self, pose: Pose, f: NDArray[np.float64], factor: float
    ) -> tuple[NDArray[np.float64], Basis, NDArray[np.float64], NDArray[np.float64]]:
        """Residual (r,) at ``pose`` under ``factor`` times node wrenches ``f`` (n, 6); the node
        maps there, positions (n, 3) and rotations (n, 3, 3)."""
        ev = self.evaluation(pose, f, factor, tangent=False)
        return ev.residual, ev.basis, ev.x, ev.R

    def evaluate(
        self, pose: Pose, f: NDArray[np.float64], factor: float
    ) -> tuple[NDArray[np.float64], sp.csc_array, Basis, NDArray[np.float64], NDArray[np.float64]]:
        """As :meth:`residual`, with the tangent (r, r) second."""
        ev = self.evaluation(pose, f, factor, tangent=True)
        return ev.residual, sp.csc_array(ev.K), ev.basis, ev.x, ev.R

    def evaluation(
        self, pose: Pose, f: NDArray[np.float64], factor: float, tangent: bool
    ) -> Evaluation:
        """Residual, tangent (if ``tangent``), node maps, positions, rotations, beam end wrenches
        at ``pose`` under ``factor`` times node wrenches ``f`` (n, 6)."""
        e, b = self.e, self.arrays.beams
        r, n = e.n_reduced, self.arrays.n_nodes
        x, R, directions = self.kinematics(pose)
        maps = node_maps(e, x[:n], directions, self._columns)  # the axes where they are now
        basis = Basis(maps.cols, maps.T)
        i, j = b.ends[:, 0], b.ends[:, 1]
        ends = (x[i], x[j], R[i], R[j], self.E0, self.L0, self.k_local)
        if tangent:
            forces, k = beam_forces_and_tangent(*ends)
        else:
            forces = beam_forces(*ends)
        summed = np.bincount(self._ends.ravel(), forces.ravel(), minlength=6 * (n + 1))
        g = summed.astype(np.float64, copy=False).reshape(-1, 6)  # (empty: integers)
        g[:n] -= factor * f
        residual = basis.loads(g, r)
        residual[6 * self.n_roots :] += self.spring[6 * self.n_roots :] * pose.s
        K: NDArray[np.float64] | sp.csc_array | None = None
        values = np.zeros(0)
        if tangent:
            Te = np.zeros((len(i), 12, 2 * maps.T.shape[2]))
            w = maps.T.shape[2]
            Te[:, :6, :w], Te[:, 6:, w:] = maps.T[i], maps.T[j]
            beams = Te.transpose(0, 2, 1) @ k @ Te
            steps, mixed = self._steps_term(g, x, directions, maps.T)
            values = np.concatenate(
                [beams.ravel(), steps.ravel(), mixed.ravel(), mixed.ravel(), self.spring]
            )
            K = self._pattern.assemble(values)
        pattern = self._pattern
        return Evaluation(
            residual, K, basis, x[:n], R[:n], forces, lambda: pattern.assemble(np.abs(values))
        )

    def _steps_term(
        self,
        g: NDArray[np.float64],
        x: NDArray[np.float64],
        directions: NDArray[np.float64],
        T: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``Σ G_c · ∂²t_c/∂δ²`` over the steps of the trees (see the module docstring): the
        (w, w) blocks on each step's parent's coordinates, and the (w,) couplings of each free
        motion whose axis its parent turns, in the order of the tangent's pattern."""
        e = self.e
        # What each step carries: its child's subtree's wrenches about the child.
        forces = g[:, :3]
        summed = self._subtree @ np.concatenate([forces, g[:, 3:] + cross(x, forces)], axis=1)
        carried = np.empty((len(x), 6))
        carried[e.child, :3] = summed[:, :3]
        carried[e.child, 3:] = summed[:, 3:] - cross(x[e.child], summed[:, :3])
        steps = self._steps
        p, c = e.parent[steps], e.child[steps]
        F = carried[c, :3]
        lever = x[c] - x[p]
        outer = F[:, :, None] * lever[:, None, :]
        S = 0.5 * (outer + outer.transpose(0, 2, 1))
        S[:, _DIAGONAL, _DIAGONAL] -= np.einsum("sa,sa->s", F, lever)[:, None]
        Tr = T[p, 3:, :]  # (steps, 3, w): the parent's rotation
        blocks = Tr.transpose(0, 2, 1) @ S @ Tr
        # A slide's axis turns with its parent (its force F), a hinge's axis too (its moment,
        # half of it by the composition of rotations).
        inside = self._inside
        step = e.free_step[inside]
        pf, carried_f = e.parent[step], carried[e.child[step]]
        d = directions[inside]
        v = cross(d[:, :3], carried_f[:, :3]) + 0.5 * cross(d[:, 3:], carried_f[:, 3:])
        mixed = (T[pf, 3:, :].transpose(0, 2, 1) @ v[:, :, None])[:, :, 0]
        return blocks, mixed

    def positive(self, K: NDArray[np.float64] | sp.csc_array) -> bool:
        """Whether the tangent is positive definite: the smallest eigenvalue of the diagonally
        scaled tangent where it is dense (:data:`~msa_core.pattern.DENSE_TANGENT`), else its
        pivots."""
        scale = 1 / np.sqrt(np.abs(K.diagonal()))
        if isinstance(K, np.ndarray):
            scaled = scale[:, None] * K * scale
            lowest = scipy.linalg.eigh(
                scaled, eigvals_only=True, subset_by_index=[0, 0], check_finite=False
            )
            return bool(lowest[0] > _POSITIVE)
        scaled = sp.diags_array(scale) @ K @ sp.diags_array(scale)
        lu = spla.splu(
            scaled.tocsc(),
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
        return bool(np.all(lu.U.diagonal() > _POSITIVE))

    def newton(
        self, pose: Pose, f: NDArray[np.float64], b: NDArray[np.float64], factor: float
    ) -> tuple[Pose, int] | None:
        """Newton's iterations from ``pose`` at a fixed factor; None if they do not converge.

        Nor where the corrections add up to more than :data:`_FAR` of the first
        increment (the tangent's prediction from the last state): a step that
        long may have found another branch of equilibria, and is retried shorter.
        A residual within the beams' noise (:meth:`state`) is converged once the
        correction it asks for is within the tolerance, or stops shrinking.
        """
        converged = RESIDUAL * abs(factor) * np.abs(b).max()
        allowed = converged + self.noise
        first, predicted = 0.0, np.zeros(self.size)
        corrected = np.zeros(self.size)
        unresolved: float | None = None  # the last such correction, relative
        # A diverging iterate may pass through rotations of π or a singular tangent: it is
        # recognised (not finite, or growing beyond the first two residuals: the tangent's
        # prediction stretches stiff members by its rotations, which the first correction
        # undoes) and the step retried shorter.
        with np.errstate(all="ignore"):
            for iteration in range(_ITERATIONS):
                evaluation = self.evaluation(pose, f, factor, tangent=True)
                residual = evaluation.residual
                size = np.abs(residual).max()
                settled = size <= allowed
                delta, error = None, None
                if settled and size > converged:  # within the noise: resolved yet?
                    delta = self._correction(evaluation)
                    error = self._unresolved(evaluation, delta)
                    if error > TOLERANCE and (unresolved is None or error < 0.5 * unresolved):
                        settled, unresolved = False, error  # not yet: one more correction
                if settled:
                    self._converged = (pose, factor, f, evaluation, error)
                    far = np.linalg.norm(self.weights * corrected)
                    if far > _FAR * np.linalg.norm(self.weights * predicted):
                        return None
                    return pose, iteration
                first = max(first, size) if iteration <= 1 else first
                if not size < _DIVERGED * first:
                    return None
                if delta is None:
                    delta = self._correction(evaluation)
                if delta is None or not np.all(np.isfinite(delta)):  # None: exactly singular
                    return None
                if iteration == 0:
                    predicted = delta
                else:
                    corrected += delta
                pose = pose.moved(delta)
        return None

    def state(
        self,
        pose: Pose,
        f: NDArray[np.float64],
        b: NDArray[np.float64],
        factor: float,
        evaluation: Evaluation | None = None,
        lowest: float | None = None,
        accept_inaccurate: bool = False,
        judged: bool = True,
    ) -> LoadedState:
        """The converged state at ``pose``, its residual checked.

        ``evaluation``: the evaluation there, if the caller has it (else Newton's own
        last one, or a new one); ``lowest``: the smallest eigenvalue of the tangent
        scaled by its diagonal, if known (it decides stability as :meth:`positive`).

        A residual above :data:`RESIDUAL` of the load, within the beams' axial noise
        (:data:`NOISE`), is as close as the beams resolve (a load of the order of
        their noise is not resolved at all): there the deflections' error is
        estimated by the Newton correction the residual still asks for, and judged
        (:func:`~msa_core.certificate.judge`), unless not ``judged``: near a critical
        point the tangent is nearly singular along the critical mode, and any residual
        asks a large correction along it (the states of :mod:`msa_core.continuation`,
        whose factor is what is bracketed; at a limit point the deflections there are
        known to about the square root of the bracket).

        Raises
        ------
        SolverError
            The residual is above what the beams resolve.
        InaccurateError
            The deflections' estimated error is above the tolerance (unless
            ``accept_inaccurate``).
        """
        last = self._converged
        error: float | None = None
        if evaluation is not None:
            ev = evaluation
        elif last is not None and last[0] is pose and last[1] == factor and last[2] is f:
            ev, error = last[3], last[4]  # Newton's own last evaluation, and its judgement
        else:
            ev = self.evaluation(pose, f, factor, tangent=True)
        residual, K, basis, x, R, forces = ev.residual, ev.K, ev.basis, ev.x, ev.R, ev.forces
        scale = abs(factor) * np.abs(b).max()
        relative = float(np.abs(residual).max() / scale) if scale else 0.0
        if not relative * scale <= RESIDUAL * scale + self.noise:
            raise SolverError(
                f"a state at load factor {factor:.6g} left the residual {relative:.1e}"
            )
        if judged and relative > RESIDUAL:
            if error is None:
                error = self._unresolved(ev, self._correction(ev))
            judge(error, f"the equilibrium at load factor {factor:.6g}", accept_inaccurate)
        arrays = self.arrays

        def wrenches() -> NDArray[np.float64]:
            out = np.zeros((len(arrays.connection_labels), 2, 6))
            out[arrays.beams.conn] = forces.reshape(-1, 2, 6)
            received = np.zeros((arrays.n_nodes + 1, 6))
            np.add.at(received, arrays.beams.ends[:, 0], forces[:, :6])
            np.add.at(received, arrays.beams.ends[:, 1], forces[:, 6:])
            loads = np.vstack([factor * f, np.zeros((1, 6))])
            close_trees(self.e, x[None], loads[None], out[None], received[None])
            return out

        return LoadedState(
            factor,
            arrays.node_labels,
            arrays.coords,
            x,
            R,
            relative,
            self.positive(K) if lowest is None else lowest > _POSITIVE,
            arrays.connection_labels,
            wrenches,
            pose,
            K,
            basis,
            ev.magnitude,
        )

    @staticmethod
    def _correction(ev: Evaluation) -> NDArray[np.float64] | None:
        """The Newton correction (r,) that the residual in ``ev`` asks for; None where the
        tangent is exactly singular."""
        try:
            return Factor(ev.K).solve(-ev.residual)
        except np.linalg.LinAlgError:
            return None

    def _unresolved(self, ev: Evaluation, delta: NDArray[np.float64] | None) -> float:
        """The relative error of the deflections evaluated in ``ev``: the Newton correction
        ``delta`` its residual asks for (translations against the largest translation,
        rotations the largest rotation; infinite where nothing has moved, or ``delta`` is
        None)."""
        if delta is None:
            return np.inf
        correction = ev.basis.deflections(delta)[: self.arrays.n_nodes]
        moved = np.concatenate([ev.x - self.arrays.coords, rotation_log(ev.R)], axis=1)
        error = 0.0
        for kind in (slice(0, 3), slice(3, 6)):
            size, off = np.abs(moved[:, kind]).max(), np.abs(correction[:, kind]).max()
            if off > 0:
                error = max(error, off / size if size > 0 else np.inf)
        return error

    def reference_load(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """The reduced reference load ``Tᵀ f`` at the unloaded pose."""
        maps = node_maps(self.e, self.arrays.coords)
        return Basis(maps.cols, maps.T).loads(np.vstack([f, np.zeros((1, 6))]), self.size)

    def path(
        self,
        f: NDArray[np.float64],
        steps: int = 1,
        factor: float = 1.0,
        accept_inaccurate: bool = False,
    ) -> EquilibriumPath[LoadedState]:
        """Load control from zero to ``factor``: Newton at each step, steps halved where it
        fails, then sized for about :data:`AIM` iterations, the tangent checked positive
        definite at every state and every state judged (:meth:`state`).

        Raises
        ------
        NoEquilibriumError
            Newton fails with steps below 1e-4 of the load, or a state turns unstable.
        InaccurateError
            A state is not resolved (unless ``accept_inaccurate``).
        """
        b = self.reference_load(f)
        if not np.abs(b).max() > 0:
            raise ModelError("the load does no work on any free motion (no load, or all held)")
        pose, reached, step = self.start(), 0.0, factor / steps
        states = []
        while reached < factor * (1 - 1e-12):
            target = min(reached + step, factor)
            found = self.newton(pose, f, b, target)
            if found is None:
                step /= 2
                if step < 1e-4 * factor:
                    raise self._beyond(reached, factor)
                continue
            state = self.state(found[0], f, b, target, accept_inaccurate=accept_inaccurate)
            if not state.stable:
                raise self._beyond(reached, factor)
            pose, reached = found[0], target
            states.append(state)
            # Crisfield's rule: the next step as long as would take about AIM iterations.
            step *= float(np.clip(np.sqrt(AIM / max(found[1], 1)), 0.5, 2.0))
        return EquilibriumPath(np.array([s.factor for s in states]), tuple(states))

    @staticmethod
    def _beyond(reached: float, factor: float) -> NoEquilibriumError:
        return NoEquilibriumError(
            f"no stable equilibrium beyond {reached:.6g} of the load (asked {factor:.6g}): the "
            "structure is past its critical load there",
            reached,
        )
