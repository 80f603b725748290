"""Solving an assembled system: checks around the solver and reading the answer."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .arrays import GROUND_INDEX, StructureArrays
from .assembly import System
from .certificate import MAX_RESIDUAL
from .diagnostics import DIAGNOSED_DOFS, diagnose
from .errors import ModelError, SolverError
from .members import NO_MEMBERS, Members
from .results import Solution
from .solvers import (
    SINGULAR_CONDITION,
    ScaledFactorization,
    SingularSystemError,
    SolverInfo,
    factorize,
)

__all__ = [
    "inverse_compliance",
    "tangent_stiffness",
    "TANGENT_INVERTIBLE",
    "prepare",
    "solve",
    "reciprocal",
    "RECIPROCITY",
    "end_wrenches",
    "to_solution",
    "package",
    "connection_ends",
    "MAX_RESIDUAL",
]

RECIPROCITY = 1e-6
"""Largest relative asymmetry of a computed compliance or stiffness (Maxwell–Betti)."""


def prepare(system: System, solver: str = "direct", **options: object) -> ScaledFactorization:
    """Factorise ``system`` with ``solver``; a singular system raises the error that explains it.

    A system whose condition estimate exceeds :data:`SINGULAR_CONDITION` is
    diagnosed (structures up to a few thousand DOFs); where no mechanism or
    redundancy is found, or the structure is too large to diagnose, it is
    refused: double precision cannot tell it from a singular one.

    Raises
    ------
    MechanismError
        The structure has zero-stiffness modes (names nodes and directions).
    ModelError
        Redundant constraints (names the connections), or a bad solver choice.
    SolverError
        Singular with no mode found.
    """
    try:
        factor = factorize(
            system.matrix,
            solver,
            units=unit_scaling(system),
            **options,  # type: ignore[arg-type]
        )
    except SingularSystemError as err:
        diagnose(system)
        raise SolverError(
            f"the system is singular ({err}) but no zero-stiffness mode or redundant "
            "constraint was resolved; check for near-zero stiffnesses"
        ) from err
    if factor.info.condition > SINGULAR_CONDITION:
        diagnose(system)
        raise SolverError(
            f"the system is singular to working precision (condition estimate "
            f"{factor.info.condition:.1e} > {SINGULAR_CONDITION:.0e}): a mechanism or a "
            "redundancy that could not be named"
            + (" (too large to diagnose)" if system.n_dof > DIAGNOSED_DOFS else "")
            + ", or a structure too ill-conditioned for double precision in this formulation"
        )
    return factor


def unit_scaling(system: System) -> NDArray[np.float64]:
    """A symmetric scaling of the saddle-point matrix by the structure's own units.

    With ``L0`` the mean beam length: translations times ``L0``, rotations
    times 1, so that every stiffness term has the units of a moment; then
    constraint rows that hold translations times ``κ/L0`` and those that hold
    rotations alone times ``κ``, ``κ`` the median stiffness so scaled. Under a
    change of the length unit the scaled matrix only changes by a constant
    factor, so the equilibration that starts from it (and with it every pivot
    and condition estimate) is the same at any scale.
    """
    arrays = system.arrays
    ends = arrays.beams.ends
    lengths = np.linalg.norm(arrays.coords[ends[:, 1]] - arrays.coords[ends[:, 0]], axis=1)
    unit = float(lengths.mean()) if len(lengths) else float(np.ptp(arrays.coords, axis=0).max())
    unit = unit if unit > 0 else 1.0
    n = system.n_dof
    dof = np.where(np.arange(n) % 6 < 3, unit, 1.0)
    diagonal = np.abs(system.stiffness_matrix.diagonal()) * dof**2
    kappa = float(np.median(diagonal[diagonal > 0])) if np.any(diagonal > 0) else 1.0
    c = system.constraint_matrix.tocsr()
    on_translation = abs(c) @ (np.arange(n) % 6 < 3).astype(float) > 0
    rows = np.where(on_translation, kappa / unit, kappa)
    return np.concatenate([dof, rows])


def solve(
    system: System, factor: ScaledFactorization, rhs: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """Solve for right-hand sides ``rhs`` (N, k) and check the answer.

    Returns
    -------
    x : ndarray, shape (N, k)
    residual : float
        Largest backward error over the right-hand sides (see
        :meth:`~msa_core.solvers.ScaledFactorization.backward_error`).
    """
    try:
        x = factor.solve(rhs)
    except SingularSystemError as err:
        diagnose(system)
        raise SolverError(f"the system is singular to working precision ({err})") from err
    if not np.all(np.isfinite(x)):
        diagnose(system)
        raise SolverError("the solver returned non-finite values")
    residual = float(factor.backward_error(x, rhs).max(initial=0.0))
    if not residual <= MAX_RESIDUAL:
        diagnose(system)
        raise SolverError(
            f"solver {factor.info.solver!r} left a backward error of {residual:.1e} "
            f"(limit {MAX_RESIDUAL:.0e})"
        )
    return x, residual


def inverse_compliance(compliance: NDArray[np.float64], limit: float) -> NDArray[np.float64] | None:
    """The stiffness ``compliance⁻¹`` (6, 6), inverted scaled to unit diagonal; None where a
    diagonal entry is not positive (the node is held in that direction) or the scaled
    condition is not below ``limit`` (it loses up to log10(limit) digits so)."""
    diagonal = np.diag(compliance)
    if not np.all(diagonal > 0):
        return None
    scale = 1 / np.sqrt(diagonal)
    scaled = scale[:, None] * compliance * scale
    if not np.linalg.cond(scaled) < limit:
        return None
    return np.asarray(scale[:, None] * np.linalg.inv(scaled) * scale, float)


TANGENT_INVERTIBLE = 1e12
"""Largest unit-diagonal condition of a loaded state's tangent compliance that
:func:`tangent_stiffness` inverts."""


def tangent_stiffness(compliance: NDArray[np.float64], node: object) -> NDArray[np.float64]:
    """A loaded state's tangent stiffness at ``node`` from its tangent compliance (6, 6).

    Raises
    ------
    ModelError
        ``node`` is held in some direction (its stiffness is unbounded).
    """
    stiffness = inverse_compliance(compliance, TANGENT_INVERTIBLE)
    if stiffness is None:
        raise ModelError(
            f"node {node!r} is held in some direction (its tangent compliance is singular): "
            "its stiffness is unbounded; use compliance()"
        )
    return stiffness


def reciprocal(
    matrix: NDArray[np.float64], what: str, accepted: float = 0.0
) -> NDArray[np.float64]:
    """Return a 6x6 compliance or stiffness after checking Maxwell–Betti reciprocity.

    ``max|M − Mᵀ| / max|M|`` must not exceed :data:`RECIPROCITY`, or twice
    ``accepted``, an estimated error the caller has accepted (each entry within
    ``accepted·sqrt(|M_ii M_jj|)`` of the truth breaks reciprocity by at most
    twice that of ``max|M|``). A computed
    matrix that breaks this is round-off, not mechanics: near the limits of
    double precision (lifts of about a thousand stages in absolute
    coordinates) that happens long before the residual shows it.

    Raises
    ------
    SolverError
    """
    largest = float(np.abs(matrix).max())
    if largest == 0.0:  # a node held rigidly: nothing to break
        return matrix
    worst = float(np.abs(matrix - matrix.T).max() / largest)
    if not worst <= max(RECIPROCITY, 2 * accepted):
        raise SolverError(
            f"{what} breaks reciprocity by {worst:.1e} of its largest entry (limit "
            f"{RECIPROCITY:.0e}): round-off has swamped the answer; the structure is too "
            "ill-conditioned for double precision"
        )
    return matrix


def end_wrenches(system: System, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """End wrenches of every connection, shape (c, 2, 6), for one solution vector ``x``."""
    arrays = system.arrays
    t = np.vstack([x[: system.n_dof].reshape(-1, 6), np.zeros((1, 6))])
    lam = x[system.n_dof :]
    out = np.zeros((len(arrays.connection_labels), 2, 6))

    ends = arrays.beams.ends
    pair = np.concatenate([t[ends[:, 0]], t[ends[:, 1]]], axis=1)
    out[arrays.beams.conn] = np.einsum("mab,mb->ma", system.beam_k, pair).reshape(-1, 2, 6)

    nodes = system.spring_nodes  # GROUND_INDEX (−1) picks the zero row of t
    stretch = np.einsum("mk,mk->m", system.spring_s, t[nodes[:, 0]] - t[nodes[:, 1]])
    force = (system.spring_k * stretch)[:, None] * system.spring_s
    np.add.at(out, system.spring_conn, np.stack([force, -force], axis=1))  # several per joint

    for g in system.groups:
        real = g.conn >= 0
        lg = lam[g.rows[real]]
        out[g.conn[real], 0] += np.einsum("mrk,mr->mk", g.Bi[real], lg)
        out[g.conn[real], 1] += np.einsum("mrk,mr->mk", g.Bj[real], lg)
    return out


def to_solution(
    system: System,
    x: NDArray[np.float64],
    loads: NDArray[np.float64],
    residual: float,
    info: SolverInfo,
    members: Members = NO_MEMBERS,
) -> Solution:
    """Package one solution vector as a :class:`Solution`."""
    deflections = x[: system.n_dof].reshape(-1, 6).copy()
    wrenches = end_wrenches(system, x)
    return package(system.arrays, deflections, loads, wrenches, residual, info, members)


def package(
    arrays: StructureArrays,
    deflections: NDArray[np.float64],
    loads: NDArray[np.float64],
    wrenches: NDArray[np.float64],
    residual: float,
    info: SolverInfo,
    members: Members = NO_MEMBERS,
) -> Solution:
    """A :class:`Solution` of deflections (n, 6) and connection end wrenches (c, 2, 6)."""
    labels = arrays.node_labels

    def label(i: int) -> object:
        return "ground" if i == GROUND_INDEX else labels[i]

    return Solution(
        node_labels=labels,
        coords=arrays.coords,
        deflections=deflections,
        loads=loads,
        connection_labels=arrays.connection_labels,
        connection_kinds=arrays.connection_kinds,
        connection_nodes=tuple((label(i), label(j)) for i, j in connection_ends(arrays)),
        end_wrenches=wrenches,
        residual=residual,
        info=info,
        members=members,
    )


def connection_ends(arrays: StructureArrays) -> NDArray[np.intp]:
    """Both node indices of every connection, shape (c, 2) (``GROUND_INDEX`` for the ground)."""
    ends = np.zeros((len(arrays.connection_labels), 2), np.intp)
    for family in (arrays.beams, arrays.links, arrays.joints):
        ends[family.conn] = family.ends
    return ends
