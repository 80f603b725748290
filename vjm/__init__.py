"""vjm: virtual joint modelling, the comparator of msa_core (paper sections IV and VII).

- :mod:`vjm.transforms`: elementary homogeneous transforms and derivatives.
- :mod:`vjm.chains`: serial chains as data, analytic Jacobians, eqs. 8–12.
- :mod:`vjm.classic`: the paper's classic VJM of the double pantograph.
- :mod:`vjm.loop`: loop-closed VJM of any msa_core structure (eqs. 31–33).
- :mod:`vjm.deflection`: deflection from a possibly singular stiffness.
- :mod:`vjm.compare`: the paper's section VIII comparison.
"""

from .chains import Chain, Step, chain_stiffness, parallel_stiffness
from .classic import paper_deflection, paper_joint_stiffness, paper_legs, paper_stiffness
from .compare import Comparison, compare
from .deflection import deflection, free_directions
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
    "deflection",
    "free_directions",
    "Comparison",
    "compare",
]
