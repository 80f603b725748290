"""The user's structure: its definition (:mod:`msa_core.definition`) and its analysis.

:meth:`Structure.arrays` is the one conversion from labels to indices;
assembly, solvers and diagnostics read those arrays.
"""

from __future__ import annotations

import os
from collections.abc import Hashable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import modal, topology
from .arrays import GROUND, StructureArrays, from_runs
from .assembly import System
from .buckling import Buckling, buckling
from .certificate import check_accept
from .continuation import CriticalLoad, critical_load
from .definition import Definition, as_vector
from .engine import INVERTIBLE, Engine, Plan, check_choice
from .errors import ModelError
from .members import gravity_loads, to_local
from .modal import MassKind, Modes
from .nonlinear import EquilibriumPath, LoadedState, NonlinearModel
from .results import Solution
from .vocabulary import JOINT_KINDS, SUPPORT_KINDS, Method, SolverName

__all__ = ["Structure", "GROUND", "SUPPORT_KINDS", "JOINT_KINDS", "INVERTIBLE"]


class Structure(Definition):
    """A structure of nodes, beams, rigid links, joints and supports.

    Examples
    --------
    A cantilever of one beam, loaded at its tip:

    >>> from msa_core import Material, Section
    >>> s = Structure()
    >>> s.add_node("a", (0, 0, 0)); s.add_node("b", (1, 0, 0))
    >>> s.add_beam("a", "b", section=Section.circle(0.03), material=Material(E=70e9, G=25.5e9))
    'beam0'
    >>> s.add_support("a")
    'support0'
    >>> uz = s.solve({"b": [0, 0, -100, 0, 0, 0]}).deflection("b")[2]
    >>> float(round(uz * 1e3, 3))  # -P L³ / 3EI, in mm
    -11.976
    """

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write this structure to a topology file (see :func:`msa_core.io.save`)."""
        topology.save(self, path)

    def arrays(self) -> StructureArrays:
        """The structure as arrays (labels mapped to indices once); checked for use.

        Raises
        ------
        MechanismError
            A part of the structure is connected to no support.
        """
        return self._cached(
            "arrays",
            lambda: from_runs(tuple(self._names), self._xyz().copy(), self._runs, self._masses),
        )

    def engine(self) -> Engine:
        """The analyses of this structure (planned and factorised once, reused across calls)."""
        return self._cached("engine", lambda: Engine(self.arrays()))

    def plan(self, solver: SolverName = "direct", method: Method = "auto") -> Plan:
        """How :meth:`solve`, :meth:`compliance` and :meth:`stiffness` impose the constraints.

        >>> from msa_core import Material, Section
        >>> s = Structure()
        >>> s.add_nodes(["a", "b"], [(0, 0, 0), (1, 0, 0)])
        >>> labels = s.add_beams(["a"], ["b"], section=Section.circle(0.03),
        ...                      material=Material(E=70e9, G=25.5e9)), s.add_support("a")
        >>> s.plan().method, s.plan(solver="lsqr").reason
        ('elimination', "solver 'lsqr' works on the saddle-point system")
        """
        return self.engine().plan(solver, method)

    def system(self, hold: Hashable | None = None) -> System:
        """The assembled system; ``hold`` adds six rows prescribing that node's deflection."""
        return self.engine().system(None if hold is None else self._index(hold))

    def solve(
        self,
        loads: Mapping[Hashable, ArrayLike],
        solver: SolverName = "direct",
        method: Method = "auto",
        *,
        gravity: ArrayLike | None = None,
        accept_inaccurate: bool = False,
        **options: Any,
    ) -> Solution:
        """Deflections and wrenches under wrenches applied at nodes, and self-weight.

        Parameters
        ----------
        loads : mapping of node → array_like, shape (6,)
            ``[Fx, Fy, Fz, Mx, My, Mz]`` (N, N·m), global frame.
        gravity : array_like, shape (3,), optional
            Acceleration of gravity (m/s², global frame), e.g. ``(0, 0, -9.81)``:
            every beam carries its weight ``rho·A·g`` per length as a uniform load
            (consistent equivalent nodal loads; the beams' end wrenches and
            :meth:`~msa_core.Solution.member_forces` include its fixed-end forces),
            every point mass (:meth:`add_mass`) its weight ``m·g``; rigid links and
            joints are massless. A beam whose material has no ``rho`` is an error
            (``rho=0`` makes it weightless). Default: no self-weight.
        solver : {"direct", "lsqr", "pinv"}
        method : {"auto", "lagrange", "elimination"}
            As for :meth:`compliance`; with elimination the eliminated joints,
            supports and links carry the wrenches that equilibrium leaves them
            (:mod:`msa_core.eliminated`). The solution's ``info`` says which
            method was used and why.
        accept_inaccurate : bool
            Return an answer whose estimated error is above the tolerance
            (:data:`msa_core.certificate.TOLERANCE`, here of the work of the loads)
            with an :class:`~msa_core.IllConditionedWarning` that says how far off it
            may be, instead of refusing it. Default False.
        **options
            Passed to the solver (``iter_lim`` for lsqr); others are refused.

        Raises
        ------
        ModelError
            Bad loads, gravity or options, a beam without density under gravity, a
            redundantly constrained structure.
        MechanismError
            The structure is a mechanism.
        InaccurateError
            The answer's estimated error is above the tolerance (round-off in a
            structure too ill-conditioned for double precision), unless
            ``accept_inaccurate``.

        Examples
        --------
        A cantilever of 1 m under its own weight: the root moment is ``ρ·A·g·L²/2``
        (about local z: the beam's local y is global −z).

        >>> from msa_core import Material, Section
        >>> s = Structure()
        >>> s.add_node("a", (0, 0, 0)); s.add_node("b", (1, 0, 0))
        >>> steel = Material(E=210e9, G=81e9, rho=7850.0)
        >>> s.add_beam("a", "b", section=Section.circle(0.03), material=steel)
        'beam0'
        >>> s.add_support("a")
        'support0'
        >>> x, S = s.solve({}, gravity=(0, 0, -9.81)).member_forces("beam0", points=3)
        >>> round(float(S[0, 5]), 4), round(7850 * Section.circle(0.03).A * 9.81 / 2, 4)
        (27.2171, 27.2171)
        """
        check_choice(solver, method, options)
        accept = check_accept(accept_inaccurate)
        f = self._loads(loads)
        beam_load = self._self_weight(gravity, f)
        return self.engine().solution(f, solver, method, options, beam_load, accept)

    def _self_weight(
        self, gravity: ArrayLike | None, f: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The beams' uniform loads (b, 3) (N/m, local axes) of self-weight under ``gravity``;
        the point masses' weight is added to the node wrenches ``f`` (n, 6)."""
        engine = self.engine()
        if gravity is None:
            return np.zeros((len(engine.arrays.beams.conn), 3))
        g = as_vector(gravity, "gravity (m/s²)", 3)
        members = engine.members()
        nodal, per_length = gravity_loads(engine.arrays, members, g)
        f += nodal
        return to_local(members.rotation, per_length)

    def _loads(self, loads: Mapping[Hashable, ArrayLike]) -> NDArray[np.float64]:
        """Node wrenches (n, 6) of a mapping node → 6 numbers, checked."""
        if not isinstance(loads, Mapping):
            raise ModelError(f"loads must be a mapping of node → 6 numbers, got {loads!r}")
        f = np.zeros((len(self._names), 6))
        for node, wrench in loads.items():
            f[self._index(node, "load")] += as_vector(wrench, f"load at node {node!r}", 6)
        return f

    def compliance(
        self,
        node: Hashable,
        solver: SolverName = "direct",
        method: Method = "auto",
        *,
        accept_inaccurate: bool = False,
        **options: Any,
    ) -> NDArray[np.float64]:
        """6x6 compliance at ``node``: column k is its deflection under the unit wrench e_k.

        One factorisation, six right-hand sides. Units: m/N, m/(N·m), rad/N, rad/(N·m).

        Parameters
        ----------
        solver : {"direct", "lsqr", "pinv"}
        method : {"auto", "lagrange", "elimination"}
            How the constraints are imposed (:meth:`plan` says which and why).
            ``lagrange``: the saddle-point system with one multiplier per
            constraint row (every solver). ``elimination`` (``direct`` only):
            the constraints are eliminated exactly (:mod:`msa_core.reduction`),
            leaving a positive definite system half the size, in relative
            coordinates where the structure is slender (long lifts keep their
            accuracy); it needs joints and links that close no loop among
            themselves. ``auto``: elimination wherever it applies. Where the
            eliminated system cannot certify its answer, the saddle-point
            system answers and diagnoses.
        accept_inaccurate : bool
            Return a compliance whose estimated error is above the tolerance
            (:data:`msa_core.certificate.TOLERANCE` of ``sqrt(C_ii C_jj)`` in each
            entry) with an :class:`~msa_core.IllConditionedWarning` that says how
            far off it may be, instead of refusing it. Default False.

        Every answer's error is estimated (:mod:`msa_core.accuracy`: the energy
        identity, the unit loads' work against the strain energy of the answer,
        element by element) and judged (:func:`msa_core.certificate.judge`).

        Raises
        ------
        MechanismError
            The structure is a mechanism (its compliance is unbounded).
        InaccurateError
            The estimated error is above the tolerance, unless ``accept_inaccurate``.
        SolverError
            Round-off swamped the answer (it breaks reciprocity, see
            :func:`msa_core.analysis.reciprocal`).
        """
        what = f"compliance at node {node!r}"
        accept = check_accept(accept_inaccurate)
        return self.engine().compliance(self._index(node), solver, method, options, what, accept)

    def stiffness(
        self,
        node: Hashable,
        solver: SolverName = "direct",
        method: Method = "auto",
        *,
        accept_inaccurate: bool = False,
        **options: Any,
    ) -> NDArray[np.float64]:
        """6x6 Cartesian stiffness at ``node`` by condensation (N/m, N, N·m/rad).

        Column k is the wrench that holds ``node`` at the unit deflection e_k with
        the rest of the structure free. Defined also where the structure is a
        mechanism whose free motion moves ``node`` (the matrix is then singular).

        By elimination it is the inverse of the eliminated compliance
        (:meth:`compliance`) wherever that is positive definite and, scaled to
        unit diagonal, of condition below :data:`~msa_core.engine.INVERTIBLE`:
        long lifts keep their accuracy so. Otherwise (``auto``), and with the
        other solvers, ``node`` is held by six more rows of the saddle-point system.
        Its error is estimated and judged as for :meth:`compliance`
        (``accept_inaccurate`` likewise).

        Raises
        ------
        MechanismError
            The structure is a mechanism even with ``node`` held.
        ModelError
            ``node`` is already held rigidly (its stiffness is unbounded).
        InaccurateError
            The estimated error is above the tolerance, unless ``accept_inaccurate``.
        """
        what = f"stiffness at node {node!r}"
        accept = check_accept(accept_inaccurate)
        return self.engine().stiffness(self._index(node), solver, method, options, what, accept)

    def modes(
        self, k: int = 6, mass: MassKind = "consistent", reference: ArrayLike = (0.0, 0.0, 0.0)
    ) -> Modes:
        """The ``k`` lowest natural frequencies (Hz) and mass-normalised mode shapes.

        Masses: the beams' density (``Material(..., rho=...)``, kg/m³; a beam
        without one is massless), with their consistent or lumped mass
        (DESIGN.md section 10), and the point masses of :meth:`add_mass`; rigid
        links and joints are massless. The mass is reduced through the same
        constraint elimination as the stiffness (:mod:`msa_core.modal`).

        Parameters
        ----------
        k : int
            Number of modes, the lowest first.
        mass : {"consistent", "lumped"}
            The beams' mass matrix.
        reference : array_like, shape (3,)
            Point (m) about which :attr:`Modes.participation` takes rotations.

        Returns
        -------
        Modes
            ``frequencies`` (Hz, ascending), ``shapes`` (k, n, 6), effective
            masses per global direction.

        Raises
        ------
        MechanismError
            A mechanism or a part connected to no support (named): never a zero frequency.
        ModelError
            Bad arguments, no mass, or fewer motions with mass than ``k``.

        Examples
        --------
        >>> from msa_core import Material, Section
        >>> s = Structure()
        >>> s.add_node("a", (0, 0, 0)); s.add_node("b", (1, 0, 0))
        >>> s.add_beam("a", "b", section=Section.circle(0.03),
        ...            material=Material(E=70e9, G=25.5e9, rho=2700.0))
        'beam0'
        >>> s.add_support("a")
        'support0'
        >>> s.add_mass("b", 10.0)
        >>> m = s.modes(k=2)
        >>> m.frequencies.shape, m.dominant
        ((2,), ('uy', 'uz'))
        """
        return modal.modes(self.engine(), k, mass, reference)

    def buckling(self, loads: Mapping[Hashable, ArrayLike], modes: int = 4) -> Buckling:
        """Linear buckling under the reference ``loads``: ``(K + λ K_g) φ = 0`` at this pose.

        A linear pre-analysis (:meth:`solve`) under ``loads`` sets the geometric
        stiffness ``K_g``: the beams' consistent one (McGuire, Gallagher &
        Ziemian) and each rigid link's second-order term (DESIGN.md section 8);
        see :mod:`msa_core.buckling`.

        Parameters
        ----------
        loads : mapping of node → array_like, shape (6,)
            The reference wrenches (N, N·m), global frame.
        modes : int
            How many of the lowest positive factors to return.

        Returns
        -------
        Buckling
            ``factors`` (ascending λ > 0) and ``modes`` (node deflections).

        Raises
        ------
        ModelError
            Bad loads, constraints that close a loop among themselves, or no
            mode buckles under ``loads``.
        MechanismError
            The structure is a mechanism.

        Examples
        --------
        >>> from msa_core import Material, Section
        >>> s = Structure()
        >>> s.add_node("a", (0, 0, 0)); s.add_node("b", (0, 0, 1))
        >>> s.add_beams(["a"], ["b"], section=Section.circle(0.03),
        ...             material=Material(E=70e9, G=25.5e9))
        ['beam0']
        >>> s.add_support("a")
        'support0'
        >>> b = s.buckling({"b": [0, 0, -1, 0, 0, 0]})
        >>> euler = np.pi**2 * 70e9 * np.pi * 0.03**4 / 64 / 4  # π²EI/(2L)²
        >>> round(float(b.factors[0] / euler), 3)  # one beam: 0.8 % above Euler
        1.008
        """
        reference = self.solve(loads)
        return buckling(self.arrays(), self.plan().elimination, reference, modes)

    def nonlinear(self) -> NonlinearModel:
        """The geometrically nonlinear model of this structure (:mod:`msa_core.nonlinear`).

        Raises
        ------
        ModelError
            The joints, supports and rigid links close a loop among themselves.
        """
        return self._cached(
            "nonlinear", lambda: NonlinearModel(self.arrays(), self.plan().elimination)
        )

    def equilibrium(
        self,
        loads: Mapping[Hashable, ArrayLike],
        steps: int = 1,
        *,
        gravity: ArrayLike | None = None,
        accept_inaccurate: bool = False,
    ) -> EquilibriumPath[LoadedState]:
        """Geometrically nonlinear equilibrium under the dead ``loads`` (DESIGN.md section 8).

        Exact finite rotations, small strains: corotational beams, rigid links and
        joints whose axes turn with their bodies. The load factor λ rises from 0
        to 1 by Newton's method, first in steps of ``1/steps`` (halved where Newton
        fails or its corrections stray far from the tangent's prediction, which
        may have found another branch; then sized for about six iterations); every
        state's residual is checked and its tangent must be positive definite.

        Parameters
        ----------
        loads : mapping of node → array_like, shape (6,)
            Dead wrenches (N, N·m), global frame.
        steps : int
            Initial number of load steps (one: the whole load at once where Newton
            converges there; more for intermediate states along the path).
        gravity : array_like, shape (3,), optional
            Acceleration of gravity (m/s², global frame), as for :meth:`solve`: the
            beams' weight enters as the consistent equivalent nodal loads of the
            unloaded pose and the point masses' as ``m·g``, all dead and scaled
            with the load factor like ``loads`` (the beams' fixed-end moments do not
            turn with them: exact as the mesh is refined). Default: none.
        accept_inaccurate : bool
            Return a state the beams do not resolve to the tolerance (a load of the
            order of 1e3·eps times their axial rigidity, or below) with an
            :class:`IllConditionedWarning` instead of refusing it.

        Returns
        -------
        EquilibriumPath
            ``factors``, ``states`` and ``final`` (the state under ``loads``).

        Raises
        ------
        NoEquilibriumError
            The load is beyond the critical load; the error says how far it got
            (``reached``, a load factor).
        InaccurateError
            A state's deflections are not resolved to the tolerance
            (:mod:`msa_core.certificate`), unless ``accept_inaccurate``.
        ModelError
            Bad loads, or constraints that close a loop among themselves.

        Examples
        --------
        >>> from msa_core import Material, Section
        >>> s = Structure()
        >>> s.add_nodes(["a", "b"], [(0, 0, 0), (1, 0, 0)])
        >>> s.add_beams(["a"], ["b"], section=Section.circle(0.03),
        ...             material=Material(E=70e9, G=25.5e9))
        ['beam0']
        >>> s.add_support("a")
        'support0'
        >>> tip = s.equilibrium({"b": [0, 0, -100, 0, 0, 0]}).final.deflection("b")
        >>> float(round(tip[2] * 1e3, 3))  # the linear -PL³/3EI is -11.976 mm
        -11.975
        """
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
            raise ModelError(f"steps must be an integer >= 1, got {steps!r}")
        f = self._loads(loads)
        if gravity is not None:
            f = self.engine().nodal_loads(f, self._self_weight(gravity, f))
        return self.nonlinear().path(f, steps, accept_inaccurate=check_accept(accept_inaccurate))

    def critical_load(self, loads: Mapping[Hashable, ArrayLike]) -> CriticalLoad:
        """The first instability on the equilibrium path from zero under λ times ``loads``.

        Arc-length continuation (:mod:`msa_core.continuation`) watching the
        tangent's smallest eigenvalue: a ``"limit point"`` (the load peaks) or a
        ``"bifurcation"`` (the tangent turns singular on a mode the load does no
        work on), its ``factor``, ``mode`` and ``state``.

        Raises
        ------
        ModelError
            Bad loads, no instability found, or constraints that close a loop.
        """
        return critical_load(self.nonlinear(), self._loads(loads))
