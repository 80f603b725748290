"""One load case on the eliminated system: every node's deflection, every connection's wrenches.

The reduced solve gives the free coordinates; :meth:`msa_core.reduction.Basis.deflections`
turns them into node deflections. Beams' end wrenches follow from their
deformations (in relative coordinates these carry no round-off of large
rigid motions). The joints, supports and rigid links that were eliminated
carry what equilibrium leaves them: each constraint tree is closed from its
leaves to its root, the wrench across a step balancing everything at and
beyond its child node.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .accuracy import eliminated_energy, estimate
from .analysis import connection_ends, package
from .arrays import StructureArrays
from .certificate import TOLERANCE
from .elements import about
from .elimination import Elimination
from .members import NO_MEMBERS, Members
from .reduction import ReducedFactorization
from .results import Solution
from .solvers import SolverInfo

__all__ = ["solution", "close_trees"]


def solution(
    factor: ReducedFactorization,
    arrays: StructureArrays,
    loads: NDArray[np.float64],
    reason: str,
    members: Members = NO_MEMBERS,
) -> tuple[Solution, float]:
    """The solution under node wrenches ``loads`` (n, 6); ``reason`` says why it is eliminated.

    Returns it with the estimated relative error of the work of its loads
    (:mod:`msa_core.accuracy`).

    Raises
    ------
    InaccurateSolve
        The reduced solve's backward error is above the limit.
    """
    f = np.vstack([loads, np.zeros((1, 6))])  # the last row: the ground
    b = factor.basis.loads(f, factor.size)[:, None]
    x, residual = factor.solve(b)
    error = _work_error(factor, b, x)
    if error > TOLERANCE:  # round-off of the assembly: refined on the elements' own sums
        x = factor.refined_by_elements(b, x)
        error = _work_error(factor, b, x)
    q = x[:, 0]
    wrenches = np.zeros((len(arrays.connection_labels), 2, 6))
    received = np.zeros((arrays.n_nodes + 1, 6))  # wrenches the connections take from each node
    _beam_wrenches(factor, arrays, q, wrenches, received)
    _constraint_wrenches(factor, arrays, f, wrenches, received)
    deflections = factor.basis.deflections(q)[:-1]
    info = SolverInfo("direct", factor.condition, method="elimination", reason=reason)
    return package(arrays, deflections, loads, wrenches, residual, info, members), error


def _work_error(
    factor: ReducedFactorization, b: NDArray[np.float64], x: NDArray[np.float64]
) -> float:
    """The estimated relative error of the work ``bᵀ x`` of the reduced loads ``b`` (r, 1)."""
    energy, unseen = eliminated_energy(factor, x)
    work = b.T @ x
    return float(estimate(work, energy, unseen)[0, 0] / abs(work[0, 0])) if work[0, 0] else 0.0


def _beam_wrenches(
    factor: ReducedFactorization,
    arrays: StructureArrays,
    q: NDArray[np.float64],
    wrenches: NDArray[np.float64],
    received: NDArray[np.float64],
) -> None:
    b, beams = arrays.beams, factor.beams
    padded = np.append(q, 0.0)  # the groups' padding coordinate r
    for at, te, ce in beams.groups:
        w = np.einsum("grs,gs->gr", beams.stiffness(at), np.einsum("grc,gc->gr", te, padded[ce]))
        lever = arrays.coords[b.ends[at, 1]] - arrays.coords[b.ends[at, 0]]
        w = np.concatenate([-about(w, lever), w], axis=1)  # the end-j wrench, balanced at i
        wrenches[b.conn[at]] = w.reshape(-1, 2, 6)
    np.add.at(received, b.ends[:, 0], wrenches[b.conn, 0])
    np.add.at(received, b.ends[:, 1], wrenches[b.conn, 1])


def _constraint_wrenches(
    factor: ReducedFactorization,
    arrays: StructureArrays,
    f: NDArray[np.float64],
    wrenches: NDArray[np.float64],
    received: NDArray[np.float64],
) -> None:
    close_trees(factor.elimination, arrays.coords[None], f[None], wrenches[None], received[None])


def close_trees(
    e: Elimination,
    coords: NDArray[np.float64],
    f: NDArray[np.float64],
    wrenches: NDArray[np.float64],
    received: NDArray[np.float64],
) -> None:
    """The wrenches of the eliminated joints, supports and links of poses, by equilibrium.

    Each constraint tree is closed from its leaves to its root: the wrench
    across a step balances everything at and beyond its child node.

    Parameters
    ----------
    e : Elimination
    coords : ndarray, shape (P, n, 3)
        Node coordinates of each pose (m).
    f : ndarray, shape (P, n + 1, 6)
        Node wrenches (the last row: the ground).
    wrenches : ndarray, shape (P, c, 2, 6)
        Connection end wrenches: the beams' are read, the eliminated steps' written.
    received : ndarray, shape (P, n + 1, 6)
        What the connections take from each node so far (the beams'); updated.
    """
    first = connection_ends(e.arrays)[:, 0]
    P = coords.shape[0]
    for level in range(int(e.depth.max(initial=0)), 0, -1):
        at = np.flatnonzero(e.depth == level)
        child, parent, conn = e.child[at], e.parent[at], e.conn[at]
        carried = f[:, child] - received[:, child]  # what the step takes from its child node
        lever = coords[:, child] - np.where(
            (parent >= 0)[:, None], coords[:, parent], coords[:, child]
        )
        balance = -about(carried.reshape(-1, 6), lever.reshape(-1, 3)).reshape(P, -1, 6)
        np.add.at(received.swapaxes(0, 1), parent, balance.swapaxes(0, 1))  # from the parent
        child_first = (first[conn] == child)[:, None]
        wrenches[:, conn, 0] = np.where(child_first, carried, balance)
        wrenches[:, conn, 1] = np.where(child_first, balance, carried)
