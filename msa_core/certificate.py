"""How far an answer can be trusted: the accuracy policy shared by every path.

Kept apart from :mod:`msa_core.analysis` (the saddle-point system) so that the
eliminated system (:mod:`msa_core.reduction`) and the diagnosis
(:mod:`msa_core.diagnostics`) use the same policy without importing each other.
"""

from __future__ import annotations

import warnings

import numpy as np

from .errors import IllConditionedWarning

__all__ = ["MAX_RESIDUAL", "WARN_CONDITION", "warn_if_ill_conditioned"]

WARN_CONDITION = 1e10
"""Condition estimate beyond which a solve warns (IllConditionedWarning): more than
10 of the 16 significant digits of double precision may be lost."""

MAX_RESIDUAL = 1e-10
"""Largest normwise backward error of the scaled system that a solve may return."""


def warn_if_ill_conditioned(condition: float, stacklevel: int = 2) -> None:
    """Warn (IllConditionedWarning) where a condition estimate exceeds :data:`WARN_CONDITION`."""
    if not condition > WARN_CONDITION:
        return
    digits = min(16, int(np.log10(condition))) if np.isfinite(condition) else 16
    warnings.warn(
        f"the system is ill-conditioned (condition estimate {condition:.1e}): its answer "
        f"may have lost up to {digits} of its 16 significant digits, and a mechanism "
        "cannot be told apart from a very soft structure at this precision",
        IllConditionedWarning,
        stacklevel=stacklevel,
    )
