"""msa_core: sparse matrix structural analysis of structures of beams, rigid links and joints.

Conventions: SI units, global frame, node deflection ``[ux, uy, uz, rx, ry, rz]``,
wrench ``[Fx, Fy, Fz, Mx, My, Mz]``.
"""

from .errors import (
    IllConditionedWarning,
    InaccurateError,
    MechanismError,
    ModelError,
    MSAError,
    NoEquilibriumError,
    SolverError,
)
from .io import load, load_with_loads, save
from .results import Solution
from .sections import Material, Section
from .solvers import SolverInfo
from .structure import GROUND, Structure
from .vocabulary import JOINT_KINDS, SOLVERS, SUPPORT_KINDS

__all__ = [
    "Structure",
    "Section",
    "Material",
    "Solution",
    "SolverInfo",
    "GROUND",
    "JOINT_KINDS",
    "SUPPORT_KINDS",
    "SOLVERS",
    "MSAError",
    "ModelError",
    "MechanismError",
    "SolverError",
    "InaccurateError",
    "NoEquilibriumError",
    "IllConditionedWarning",
    "save",
    "load",
    "load_with_loads",
]
