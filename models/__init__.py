"""models: scissor topologies built on msa_core, their kinematics, sweeps, figures and CLI."""

from .kinematics import SAFE_RATIO, Pose, forward_kinematics, inverse_kinematics, safe_heights
from .sweep import PAPER_HEIGHTS, PAPER_LOADS, SweepResult, sweep
from .scissor import PAPER_MATERIAL, PAPER_NODES, PAPER_SECTION, double_pantograph, scissor_lift

__all__ = [
    "scissor_lift",
    "sweep",
    "SweepResult",
    "PAPER_HEIGHTS",
    "PAPER_LOADS",
    "double_pantograph",
    "inverse_kinematics",
    "forward_kinematics",
    "safe_heights",
    "Pose",
    "SAFE_RATIO",
    "PAPER_SECTION",
    "PAPER_MATERIAL",
    "PAPER_NODES",
]
