"""vjm: virtual joint modelling, the comparator of msa_core (paper sections IV and VII).

- :mod:`vjm.transforms`: elementary homogeneous transforms and derivatives.
- :mod:`vjm.chains`: serial chains as data, analytic Jacobians, eqs. 8–12.
- :mod:`vjm.classic`: the paper's classic VJM of the double pantograph.
- :mod:`vjm.loop`: loop-closed VJM of any msa_core structure (eqs. 31–33).
- :mod:`vjm.loaded`: Klimchik's enhanced VJM in the loaded mode (the loop-closed VJM
  under a dead load: equilibrium, tangent stiffness with the load-dependent terms).
- :mod:`vjm.loaded_compare`: the loaded VJM against MSA's loaded mode on the lift.
- :mod:`vjm.deflection`: deflection from a possibly singular stiffness.
- :mod:`vjm.compare`: the paper's section VIII comparison.
"""

from .chains import Chain, Step, chain_stiffness, parallel_stiffness
from .classic import paper_deflection, paper_joint_stiffness, paper_legs, paper_stiffness
from .compare import Comparison, compare
from .deflection import deflection, free_directions
from .loaded import VJMCritical, VJMPath, VJMState, critical_load, equilibrium, loaded_stiffness
from .loaded_compare import LoadedComparison, compare_loaded
from .loop import loop_jacobians, loop_stiffness

__all__ = [
    "Chain",
    "Step",
    "chain_stiffness",
    "parallel_stiffness",
    "paper_legs",
    "paper_joint_stiffness",
    "paper_stiffness",
    "paper_deflection",
    "loop_stiffness",
    "loop_jacobians",
    "equilibrium",
    "loaded_stiffness",
    "critical_load",
    "VJMState",
    "VJMPath",
    "VJMCritical",
    "LoadedComparison",
    "compare_loaded",
    "deflection",
    "free_directions",
    "Comparison",
    "compare",
]
