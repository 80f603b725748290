"""Why a system is singular: zero-stiffness modes and redundant constraints.

Run when a solver finds the system singular. A mechanism mode is a deflection
``t`` with ``K t = 0`` and ``C t = 0`` (no strain energy, no constraint
violated); a redundancy is a set of constraint rows with ``Cᵀ λ = 0`` (their
wrenches are not unique). Both are found as the null spaces of positive
semi-definite matrices of the equilibrated system, made scale-free first
(:func:`unit_stiffness`), by dense eigen-analysis up to :data:`DIAGNOSED_DOFS`
unknowns. Beyond, an eigenvalue cut cannot tell a mechanism from the soft
modes of a large valid structure in these absolute coordinates (a
1000-stage lift's unit-stiffness system has eigenvalues below any safe cut).
Larger structures whose constraints form a forest are diagnosed on their
eliminated stiffness instead (:func:`large_mechanism`), in the relative
coordinates of :mod:`msa_core.reduction`, where the soft modes of valid
structures stay far above round-off; others are refused unnamed.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .arrays import StructureArrays
from .assembly import HOLD, System, assemble
from .elimination import elimination
from .errors import MechanismError, ModelError
from .reduction import reduce
from .solvers import equilibrate
from .vocabulary import DIRECTIONS

__all__ = [
    "DIRECTIONS",
    "DIAGNOSED_DOFS",
    "diagnose",
    "large_mechanism",
    "null_modes",
    "unit_stiffness",
    "LARGE_ZERO",
]

_ZERO_PER_UNKNOWN = 10 * float(np.finfo(float).eps)
"""An eigenvalue below this times the size times the largest counts as zero: a symmetric
eigensolver's error is a modest multiple of eps times the largest (backward stability)."""
DIAGNOSED_DOFS = 3000
"""Largest structure (DOFs) diagnosed (dense eigen-analysis)."""
_SHOWN = 8
LARGE_ZERO = 1e3 * float(np.finfo(float).eps)
"""An eigenvalue of the unit-diagonal eliminated stiffness below this counts as zero in
:func:`large_mechanism`: its entries carry round-off of a few eps (measured: a free mode
comes out at 1e-17 to 3e-17 up to 2e5 coordinates), while a valid structure's smallest
eigenvalue in relative coordinates falls like 1/n² in its stages (1.2e-11 for a
10,000-stage lift), so the cut keeps two orders of magnitude from both."""
_LARGE_MODES = 6


def null_modes(psd: NDArray[np.float64]) -> NDArray[np.float64]:
    """Orthonormal basis (columns) of the numerical null space of a dense PSD matrix.

    Eigenvalues below ``10 n eps`` of the largest count as zero.
    """
    n = psd.shape[0]
    if n == 0:
        return np.zeros((0, 0))
    w, v = scipy.linalg.eigh(psd)
    return v[:, w < _ZERO_PER_UNKNOWN * n * max(w[-1], 1e-300)]


def unit_stiffness(arrays: StructureArrays) -> StructureArrays:
    """The same structure, scale-free: unit moduli, section constants and spring stiffnesses,
    and lengths in units of its mean beam length.

    Whether a structure is a mechanism depends on its geometry and on which of
    its parts are elastic, not on how stiff or how large they are; the unit
    version keeps the diagnosis free of the stiffness ratios that make real
    systems ill-conditioned, and of the powers of length (``EA/L`` against
    ``12EI/L³``) that a change of units would bring in.
    """
    one = np.ones_like(arrays.beams.E)
    beams = replace(arrays.beams, E=one, G=one, A=one, Iy=one, Iz=one, J=one)
    joints = replace(arrays.joints, stiffness=(arrays.joints.stiffness > 0).astype(float))
    coords = arrays.coords
    ends = arrays.beams.ends
    lengths = np.linalg.norm(coords[ends[:, 1]] - coords[ends[:, 0]], axis=1)
    unit = float(lengths.mean()) if len(lengths) else float(np.ptp(coords, axis=0).max())
    return replace(arrays, coords=coords / (unit if unit > 0 else 1.0), beams=beams, joints=joints)


def _dof_names(system: System, vector: NDArray[np.float64]) -> list[tuple[object, str]]:
    labels = system.arrays.node_labels
    order = np.argsort(-np.abs(vector), kind="stable")
    big = order[np.abs(vector[order]) > 0.1 * np.abs(vector).max()]
    return [(labels[i // 6], DIRECTIONS[i % 6]) for i in big]


def _describe(names: list[tuple[object, str]]) -> str:
    shown = ", ".join(f"{node}:{d}" for node, d in names[:_SHOWN])
    more = len(names) - _SHOWN
    return shown + (f" (+{more} more)" if more > 0 else "")


def _mechanism_error(system: System, modes: NDArray[np.float64], more: bool = False) -> None:
    """Raise the MechanismError naming the node DOFs of each mode (columns of ``modes``,
    node deflections (n_dof,) or scaled unknowns); ``more``: there may be further modes."""
    described = [_dof_names(system, modes[:, m]) for m in range(modes.shape[1])]
    text = "; ".join(f"mode {m + 1} moves {_describe(d)}" for m, d in enumerate(described))
    count = modes.shape[1]
    raise MechanismError(
        f"the structure is a mechanism: {count}{' or more' if more else ''} zero-stiffness "
        f"mode{'s' if count > 1 or more else ''}; {text}",
        described,
    )


def large_mechanism(system: System) -> None:
    """Raise the MechanismError naming the free modes of a large structure, if it has any.

    Its constraints must form a forest (:func:`~msa_core.elimination.elimination`);
    otherwise, or with a node held, it returns without a word. The unit-stiffness
    structure (:func:`unit_stiffness`) is eliminated (:func:`~msa_core.reduction.reduce`,
    relative coordinates where the structure is slender) and scaled to unit gross
    diagonal; its smallest eigenvalues are found by shift-invert Lanczos (``eigsh``
    near zero, one sparse LU), and those below :data:`LARGE_ZERO` are free modes,
    named by the node DOFs their deflections move, as :func:`diagnose` names them.
    """
    if system.hold is not None:
        return
    arrays = unit_stiffness(system.arrays)
    e = elimination(arrays)
    if e is None or e.n_reduced == 0:
        return
    reduced = reduce(arrays, e)
    kr, gross, r = reduced.stiffness, reduced.gross, reduced.size
    untouched = np.flatnonzero(~(gross > 0))  # a coordinate nothing resists moves freely
    if untouched.size:
        q = np.zeros((r, min(untouched.size, _LARGE_MODES)))
        q[untouched[: q.shape[1]], np.arange(q.shape[1])] = 1.0
        more = untouched.size > q.shape[1]
    else:
        s = sp.dia_array((1 / np.sqrt(gross), 0), shape=(r, r))
        scaled = (s @ kr @ s).tocsc()
        k = min(_LARGE_MODES, r - 1)
        try:
            w, v = spla.eigsh(scaled, k=k, sigma=-1e-9, which="LM")
        except (RuntimeError, spla.ArpackError):  # no convergence, or a singular shift
            return
        zero = w < LARGE_ZERO
        q, more = v[:, zero] * s.diagonal()[:, None], bool(zero.all())
    if not q.shape[1]:
        return
    deflections = np.stack(
        [reduced.basis.deflections(q[:, m])[:-1].ravel() for m in range(q.shape[1])], axis=1
    )
    _mechanism_error(system, deflections, more)


def diagnose(system: System) -> None:
    """Raise the error that explains a singular system, or return if none is found.

    Structures of more than :data:`DIAGNOSED_DOFS` DOFs are diagnosed for mechanisms
    only, and only where their constraints form a forest (:func:`large_mechanism`).

    Raises
    ------
    MechanismError
        Naming, for each zero-stiffness mode, the node DOFs that move.
    ModelError
        Naming the connections whose constraints are redundant.
    """
    if system.n_dof > DIAGNOSED_DOFS:
        large_mechanism(system)
        return
    system = assemble(unit_stiffness(system.arrays), hold=system.hold)
    s = equilibrate(system.matrix)
    n = system.n_dof
    scale_t = sp.dia_array((s[:n], 0), shape=(n, n))
    scale_l = sp.dia_array((s[n:], 0), shape=(system.n_rows, system.n_rows))
    k = scale_t @ system.stiffness_matrix @ scale_t
    c = scale_l @ system.constraint_matrix @ scale_t

    modes = null_modes((k + c.T @ c).toarray())
    if modes.shape[1]:
        _mechanism_error(system, modes)

    redundant = null_modes((c @ c.T).toarray())
    if redundant.shape[1]:
        rows = np.flatnonzero(np.abs(redundant).max(axis=1) > 1e-6)
        conn = np.unique(system.row_connections()[rows])
        labels = system.arrays.connection_labels
        held = system.arrays.node_labels[system.hold] if system.hold is not None else None
        names = [f"holding node {held!r}" if i == HOLD else repr(labels[i]) for i in conn]
        raise ModelError(
            "redundant constraints: " + ", ".join(names) + " hold the same motions twice "
            "(a rigid part is over-constrained), so their wrenches are not unique"
        )
