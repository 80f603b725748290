"""The one exception hierarchy of msa_core."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = [
    "shown",
    "MSAError",
    "ModelError",
    "MechanismError",
    "SolverError",
    "InaccurateError",
    "NoEquilibriumError",
    "IllConditionedWarning",
]


def shown(value: object) -> str:
    """``repr(value)`` for a message, or what it is where Python refuses to print it.

    >>> shown([1.5, "a"]), shown(10**5000)
    ("[1.5, 'a']", 'int too long to print')
    """
    try:
        return repr(value)
    except ValueError:  # it holds an integer of more digits than Python converts
        return f"{type(value).__name__} too long to print"


class MSAError(Exception):
    """Base class of every error raised by msa_core."""


class ModelError(MSAError, ValueError):
    """The structure or its input is invalid; the message names the item."""


class MechanismError(ModelError):
    """The structure has a zero-stiffness mode (it is a mechanism).

    Attributes
    ----------
    modes : list of list of (node, direction)
        For each independent free mode, the node DOFs that take part in it,
        largest first; a direction is one of ``ux uy uz rx ry rz``.
    """

    def __init__(self, message: str, modes: Sequence[Sequence[tuple[object, str]]] = ()):
        super().__init__(message)
        self.modes = [list(mode) for mode in modes]

    @property
    def nodes(self) -> list[object]:
        """Nodes that move in some free mode, in order of appearance."""
        return list(dict.fromkeys(node for mode in self.modes for node, _ in mode))


class NoEquilibriumError(ModelError):
    """No equilibrium under the asked load: the structure is past its critical load.

    Attributes
    ----------
    reached : float
        The largest load factor of a converged, stable state.
    """

    def __init__(self, message: str, reached: float):
        super().__init__(message)
        self.reached = reached


class SolverError(MSAError, RuntimeError):
    """A solver failed: no convergence, a non-finite result or a large residual."""


class InaccurateError(SolverError):
    """An answer's estimated error is above the tolerance: refused (see
    :mod:`msa_core.certificate`; ``accept_inaccurate=True`` returns it with a warning).

    Attributes
    ----------
    estimate : float
        The estimated relative error of the answer.
    tolerance : float
        The tolerance it exceeds.
    """

    def __init__(self, message: str, estimate: float, tolerance: float):
        super().__init__(message)
        self.estimate, self.tolerance = estimate, tolerance


class IllConditionedWarning(UserWarning):
    """An answer returned on request (``accept_inaccurate=True``) though its estimated error
    is above the tolerance; the message says how far off it may be."""
