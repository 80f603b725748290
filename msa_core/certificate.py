"""How far an answer can be trusted: the accuracy policy shared by every path.

Every answer is exact to :data:`TOLERANCE`, or refused with
:class:`~msa_core.errors.InaccurateError`, or (only where the caller passes
``accept_inaccurate=True``) returned with an
:class:`~msa_core.errors.IllConditionedWarning` that says how far off it may be.
The estimates themselves are made where the answers are
(:mod:`msa_core.accuracy`); this module only judges them, and is kept apart so
that the eliminated system (:mod:`msa_core.reduction`), the saddle-point system
(:mod:`msa_core.analysis`) and the diagnosis import it without importing each other.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import NDArray

from .errors import IllConditionedWarning, InaccurateError, ModelError

__all__ = [
    "MAX_RESIDUAL",
    "UNIT_ROUNDOFF",
    "TOLERANCE",
    "judge",
    "check_accept",
    "relative_error",
    "SINGULAR_FLOOR",
]

UNIT_ROUNDOFF = float(np.finfo(float).eps) / 2
"""``u``: the largest relative error of one rounding in double precision."""

MAX_RESIDUAL = 1e-10
"""Largest normwise backward error of the scaled system that a solve may return."""

TOLERANCE = 1e-6
"""The stated accuracy of every answer: each entry ``(i, j)`` of a 6x6 compliance or
stiffness to this fraction of ``sqrt(|M_ii M_jj|)`` (units-free), a load case's
deflections to this fraction of the largest translation (translations) and of the
largest rotation (rotations)."""


def check_accept(accept_inaccurate: object) -> bool:
    """The ``accept_inaccurate`` keyword, checked: a bool.

    Raises
    ------
    ModelError
    """
    if not isinstance(accept_inaccurate, bool | np.bool_):
        raise ModelError(f"accept_inaccurate must be True or False, got {accept_inaccurate!r}")
    return bool(accept_inaccurate)


SINGULAR_FLOOR = 1e-3
"""Least diagonal, as a fraction of the largest of its kind (translations, rotations), that
a stiffness's entries are judged against: a stiffness is singular where a mechanism moves
the node, and its zero directions hold round-off only (:func:`relative_error`)."""


def relative_error(
    error: NDArray[np.float64], matrix: NDArray[np.float64], floor: float = 0.0
) -> float:
    """Largest ``|error_ij| / sqrt(|M_ii M_jj|)`` of a 6x6 estimate for a 6x6 ``matrix``.

    Units-free (a compliance's translations and rotations are weighed by their own
    sizes). Each diagonal is taken at least ``floor`` times the largest of its kind
    (translations 0-2, rotations 3-5; :data:`SINGULAR_FLOOR` for a stiffness); rows and
    columns whose diagonal is exactly zero (a direction held rigidly: the whole row is
    zero) are not judged. An estimate that is not finite is infinite.
    """
    if not np.all(np.isfinite(error)):
        return np.inf
    diagonal = np.abs(np.diag(matrix))
    largest = np.repeat([diagonal[:3].max(), diagonal[3:].max()], 3)
    judged = diagonal > 0
    d = np.sqrt(np.maximum(diagonal, floor * largest)[judged])
    return float((np.abs(error[np.ix_(judged, judged)]) / np.outer(d, d)).max(initial=0.0))


def judge(error: float, what: str, accept_inaccurate: bool, stacklevel: int = 2) -> None:
    """Apply the policy to an answer whose relative error is estimated at ``error``.

    At most :data:`TOLERANCE`: nothing. Above it: refused, or, with
    ``accept_inaccurate``, a warning that says by how much it may be off.

    Raises
    ------
    InaccurateError
    """
    if error <= TOLERANCE:
        return
    size = f"{error:.1e}" if np.isfinite(error) else "unbounded"
    if not accept_inaccurate:
        raise InaccurateError(
            f"{what} is not certified: its estimated error is {size} of its size, above "
            f"the tolerance {TOLERANCE:.0e} (round-off, in a structure too ill-conditioned "
            "for double precision, e.g. a spring far softer than what it joins); pass "
            "accept_inaccurate=True to have it returned with a warning",
            error,
            TOLERANCE,
        )
    warnings.warn(
        f"{what} may be off by {size} of its size (estimated; the tolerance is "
        f"{TOLERANCE:.0e}): returned because accept_inaccurate=True was passed",
        IllConditionedWarning,
        stacklevel=stacklevel + 1,
    )
