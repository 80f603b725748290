"""How a structure is solved: one plan, elimination or Lagrange multipliers, and why.

:func:`plan` decides, from the structure and the user's ``solver`` and
``method``, whether the constraints are eliminated exactly
(:mod:`msa_core.reduction`) or kept as Lagrange multipliers of the
saddle-point system (:mod:`msa_core.analysis`). An :class:`Engine` holds one
structure's factorisations and answers every question (a load case, a
compliance, a stiffness) by that plan. Where the eliminated system cannot
certify its answer (not safely positive definite, or a backward error above
the limit), the same question goes once to the saddle-point system, which
diagnoses mechanisms and redundancies; the reason is recorded in the
answer's :class:`~msa_core.solvers.SolverInfo`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from . import analysis, eliminated
from .accuracy import eliminated_energy, estimate, saddle_energy
from .arrays import StructureArrays
from .assembly import System, assemble
from .certificate import SINGULAR_FLOOR, TOLERANCE, judge, relative_error
from .elimination import Elimination, elimination
from .errors import MechanismError, ModelError, SolverError
from .members import Members, members_of
from .reduction import InaccurateSolve, ReducedFactorization, reduce
from .results import Solution
from .solvers import ScaledFactorization
from .vocabulary import METHODS, SOLVERS

__all__ = ["Plan", "plan", "check_choice", "Engine", "INVERTIBLE", "SOLVER_OPTIONS"]

SOLVER_OPTIONS: Mapping[str, tuple[str, ...]] = {"direct": (), "lsqr": ("iter_lim",), "pinv": ()}
"""The keyword options each solver takes."""

INVERTIBLE = 1e4
"""Largest condition of the unit-diagonal compliance that :meth:`Engine.stiffness` inverts
(it loses at most four digits so)."""


@dataclass(frozen=True)
class Plan:
    """How the constraints are imposed, and why.

    Attributes
    ----------
    method : {"elimination", "lagrange"}
    reason : str
        Why, in the user's words.
    elimination : Elimination or None
        The constraint forest, where ``method`` is ``"elimination"``.
    """

    method: Literal["elimination", "lagrange"]
    reason: str
    elimination: Elimination | None = None


def check_choice(solver: str, method: str, options: Mapping[str, object]) -> None:
    """Refuse an unknown solver, method or solver option, or a pair that does not go together.

    Raises
    ------
    ModelError
    """
    if solver not in SOLVERS:
        raise ModelError(f"solver must be one of {', '.join(SOLVERS)}; got {solver!r}")
    if method not in METHODS:
        raise ModelError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    if method == "elimination" and solver != "direct":
        raise ModelError(f"method='elimination' works with solver='direct', not {solver!r}")
    unknown = sorted(set(options) - set(SOLVER_OPTIONS[solver]))
    if unknown:
        takes = ", ".join(SOLVER_OPTIONS[solver]) or "none"
        raise ModelError(
            f"unknown option{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} for "
            f"solver {solver!r} (it takes: {takes})"
        )


def plan(arrays: StructureArrays, solver: str = "direct", method: str = "auto") -> Plan:
    """Decide how the constraints of ``arrays`` are imposed for ``solver`` and ``method``.

    Elimination needs the direct solver and joints, supports and rigid links
    that close no loop among themselves; ``auto`` and ``elimination`` choose it
    wherever it applies, and the saddle-point system (Lagrange multipliers)
    elsewhere.

    Raises
    ------
    ModelError
        Unknown names, or ``method="elimination"`` with another solver.
    """
    check_choice(solver, method, {})
    if method == "lagrange":
        return Plan("lagrange", "method='lagrange' was asked for")
    if solver != "direct":
        return Plan("lagrange", f"solver {solver!r} works on the saddle-point system")
    e = elimination(arrays)
    if e is None:
        why = "the joints, supports and rigid links close a loop among themselves"
    elif e.n_reduced == 0:
        why = "no node is free to move"
    else:
        return Plan("elimination", "the constraints form a forest: eliminated exactly", e)
    return Plan("lagrange", why)


class Engine:
    """The analyses of one structure, planned and factorised once, reused across calls.

    Parameters
    ----------
    arrays : StructureArrays
    """

    def __init__(self, arrays: StructureArrays):
        self.arrays = arrays
        self._plans: dict[tuple[str, str], Plan] = {}
        self._reduced: ReducedFactorization | None = None
        self._systems: dict[int | None, System] = {}
        self._factors: dict[tuple[Any, ...], ScaledFactorization] = {}
        self._members: Members | None = None

    def members(self) -> Members:
        """The beams as unloaded :class:`~msa_core.members.Members` (made once)."""
        if self._members is None:
            self._members = members_of(self.arrays)
        return self._members

    def plan(self, solver: str = "direct", method: str = "auto") -> Plan:
        """The :class:`Plan` for ``solver`` and ``method`` (see :func:`plan`)."""
        key = (solver, method)
        if key not in self._plans:
            self._plans[key] = plan(self.arrays, solver, method)
        return self._plans[key]

    def system(self, hold: int | None = None) -> System:
        """The saddle-point system; ``hold`` adds six rows prescribing that node's deflection."""
        if hold not in self._systems:
            self._systems[hold] = assemble(self.arrays, hold=hold)
        return self._systems[hold]

    def solution(
        self,
        f: NDArray[np.float64],
        solver: str,
        method: str,
        options: Mapping[str, Any],
        beam_load: NDArray[np.float64] | float = 0.0,
        accept_inaccurate: bool = False,
    ) -> Solution:
        """Deflections and wrenches under node wrenches ``f`` (n, 6) and uniform beam loads.

        ``beam_load`` (b, 3) (N/m, local axes, broadcast) enters as the beams'
        equivalent nodal loads, the negative of their fixed-end forces; the beams'
        end wrenches of the answer include the fixed-end forces, and its ``loads``
        are ``f``. The answer is judged by :func:`msa_core.certificate.judge` on the
        estimated error of the work of its loads (the saddle-point system answers where
        the eliminated one is not certified and ``method`` is ``auto``).
        """
        check_choice(solver, method, options)
        members = self.members()
        loaded = bool(np.any(beam_load))
        nodal, fixed = f, np.zeros(0)
        if loaded:
            members = members.loaded(np.broadcast_to(beam_load, members.load.shape).copy())
            fixed = members.fixed_end()
            nodal = self.nodal_loads(f, beam_load)
        reduced, reason = self._eliminated(solver, method)
        best: tuple[Solution, float] | None = None
        if reduced is not None:
            try:
                best = eliminated.solution(reduced, self.arrays, nodal, reason, members)
            except InaccurateSolve as err:
                reason = f"{err}; solved on the saddle-point system"
        if best is None or (best[1] > TOLERANCE and method == "auto"):
            try:
                other = self._lagrange_solution(nodal, solver, options, reason, members)
            except SolverError:
                if best is None:
                    raise
            else:
                best = other if best is None or other[1] < best[1] else best
        solved, error = best
        judge(error, "the solution", accept_inaccurate, stacklevel=3)
        if not loaded:
            return solved
        wrenches = solved.end_wrenches.copy()
        wrenches[members.conn] += fixed
        return replace(solved, loads=f, end_wrenches=wrenches)

    def _lagrange_solution(
        self,
        nodal: NDArray[np.float64],
        solver: str,
        options: Mapping[str, Any],
        reason: str,
        members: Members,
    ) -> tuple[Solution, float]:
        """The saddle-point system's solution under node wrenches ``nodal`` (n, 6), with the
        estimated relative error of the work of its loads."""
        system = self.system()
        rhs = np.zeros((system.matrix.shape[0], 1))
        rhs[: system.n_dof, 0] = nodal.ravel()
        factor = self._factor(None, solver, options)
        x, residual = analysis.solve(system, factor, rhs)
        info = replace(factor.info, method="lagrange", reason=reason)
        solved = analysis.to_solution(system, x[:, 0], nodal, residual, info, members)
        t = x[: system.n_dof]
        work = rhs[: system.n_dof].T @ t
        error = estimate(work, *saddle_energy(system, t))[0, 0]
        return solved, float(error / abs(work[0, 0])) if work[0, 0] else 0.0

    def nodal_loads(
        self, f: NDArray[np.float64], beam_load: NDArray[np.float64] | float
    ) -> NDArray[np.float64]:
        """Node wrenches ``f`` (n, 6) plus the beams' uniform loads ``beam_load`` (b, 3) (N/m,
        local axes) as their consistent equivalent nodal loads (minus the fixed-end forces)."""
        members = self.members()
        fixed = members.loaded(np.broadcast_to(beam_load, members.load.shape).copy()).fixed_end()
        nodal = f.copy()
        for end in (0, 1):
            np.subtract.at(nodal, members.ends[:, end], fixed[:, end])
        return nodal

    def compliance(
        self,
        i: int,
        solver: str,
        method: str,
        options: Mapping[str, Any],
        what: str,
        accept_inaccurate: bool = False,
    ) -> NDArray[np.float64]:
        """6x6 compliance at node index ``i``, checked for reciprocity (``what`` names it) and
        judged on its estimated error (:func:`msa_core.certificate.judge`)."""
        check_choice(solver, method, options)
        best = self._eliminated_compliance(i, solver, method)
        if best is None or (best[1] > TOLERANCE and method == "auto"):
            best = self._better(best, lambda: self._held(None, i, solver, options))
        judge(best[1], what, accept_inaccurate, stacklevel=3)
        return analysis.reciprocal(best[0], what, best[1] if accept_inaccurate else 0.0)

    def stiffness(
        self,
        i: int,
        solver: str,
        method: str,
        options: Mapping[str, Any],
        what: str,
        accept_inaccurate: bool = False,
    ) -> NDArray[np.float64]:
        """6x6 Cartesian stiffness at node index ``i`` (:meth:`msa_core.Structure.stiffness`),
        judged on its estimated error."""
        check_choice(solver, method, options)
        best = None
        eliminated = self._eliminated_compliance(i, solver, method)
        if eliminated is not None:
            compliance, error = eliminated
            k = analysis.inverse_compliance(compliance, INVERTIBLE)
            if k is not None:
                # δK = −K δC K: each entry bounded by |K| |δC| |K|, |δC| by the estimate
                d = np.sqrt(np.diag(compliance))
                bound = np.abs(k) @ (error * np.outer(d, d)) @ np.abs(k)
                best = (k, relative_error(bound, k, SINGULAR_FLOOR))
        if best is None or best[1] > TOLERANCE:
            best = self._better(best, lambda: self._held(i, i, solver, options))
        judge(best[1], what, accept_inaccurate, stacklevel=3)
        return analysis.reciprocal(best[0], what, best[1] if accept_inaccurate else 0.0)

    @staticmethod
    def _better(
        best: tuple[NDArray[np.float64], float] | None,
        other: Any,
    ) -> tuple[NDArray[np.float64], float]:
        """The more accurate of ``best`` and the saddle-point system's answer ``other()``;
        ``best`` alone where the saddle-point system cannot answer (not a mechanism)."""
        try:
            answer: tuple[NDArray[np.float64], float] = other()
        except MechanismError:
            raise
        except SolverError:
            if best is None:
                raise
            return best
        return answer if best is None or answer[1] < best[1] else best

    def _held(
        self, hold: int | None, i: int, solver: str, options: Mapping[str, Any]
    ) -> tuple[NDArray[np.float64], float]:
        """The saddle-point system's compliance (``hold`` None) or stiffness (``hold`` = ``i``)
        at node index ``i``, with its estimated relative error (the energy identity: the
        work of the unit loads, or of the holding wrenches, is the strain energy)."""
        system = self.system(hold=hold)
        rhs = np.zeros((system.matrix.shape[0], 6))
        rows = slice(-6, None) if hold is not None else slice(6 * i, 6 * i + 6)
        rhs[rows] = np.eye(6)
        x, _ = analysis.solve(system, self._factor(hold, solver, options), rhs)
        answer = -x[-6:] if hold is not None else x[6 * i : 6 * i + 6]
        energy, unseen = saddle_energy(system, x[: system.n_dof])
        floor = SINGULAR_FLOOR if hold is not None else 0.0
        return answer, relative_error(estimate(answer, energy, unseen), answer, floor)

    def _eliminated_compliance(
        self, i: int, solver: str, method: str
    ) -> tuple[NDArray[np.float64], float] | None:
        """The compliance at node index ``i`` by elimination where the plan chooses it, with
        its estimated relative error (:mod:`msa_core.accuracy`); None for the saddle-point
        system to answer."""
        reduced, _ = self._eliminated(solver, method)
        if reduced is None:
            return None
        tn = reduced.basis.of(i, reduced.size)
        if not tn.any():  # held rigidly: it does not move
            return np.zeros((6, 6)), 0.0
        try:
            x, _ = reduced.solve(tn.T)
        except InaccurateSolve:
            return None
        compliance, error = _eliminated_estimate(reduced, tn, x)
        if error > TOLERANCE:  # round-off of the assembly: refined on the elements' own sums
            compliance, error = _eliminated_estimate(
                reduced, tn, reduced.refined_by_elements(tn.T, x)
            )
        return compliance, error

    def _eliminated(self, solver: str, method: str) -> tuple[ReducedFactorization | None, str]:
        """The eliminated factorisation where the plan chooses it and it is positive definite,
        with the reason for the choice."""
        chosen = self.plan(solver, method)
        if chosen.elimination is None:
            return None, chosen.reason
        if self._reduced is None:
            self._reduced = reduce(self.arrays, chosen.elimination)
        if not self._reduced.positive:
            return None, (
                "the eliminated stiffness is not safely positive definite (a mechanism, or too "
                "ill-conditioned to tell): the saddle-point system diagnoses it"
            )
        return self._reduced, chosen.reason

    def _factor(
        self, hold: int | None, solver: str, options: Mapping[str, Any]
    ) -> ScaledFactorization:
        key = (hold, solver, tuple(sorted(options.items())))
        if key not in self._factors:
            self._factors[key] = analysis.prepare(self.system(hold), solver, **options)
        return self._factors[key]


def _eliminated_estimate(
    reduced: ReducedFactorization, tn: NDArray[np.float64], x: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """The compliance ``tn x`` of the unit loads ``tn`` (6, r) and its estimated relative error:
    the identity holds for the reduced unknowns, ``Tᵀ x`` against ``xᵀ K x``."""
    compliance = tn @ x
    energy, unseen = eliminated_energy(reduced, x)
    return compliance, relative_error(estimate(compliance, energy, unseen), compliance)
