"""Serial chains as data: forward kinematics, analytic Jacobians and stiffness (paper sec. IV).

A chain is an ordered tuple of elementary transforms (:mod:`vjm.transforms`),
each a constant or a joint variable tagged ``active`` (actuated, locked in a
stiffness analysis), ``passive`` (free) or ``virtual`` (a virtual spring).
Values may be arrays of one common batch shape ``(...)`` (e.g. many poses);
every result then carries that leading shape.

Jacobian convention (paper, :file:`PAPER_NOTES.md`): for the joint variable
``q``, ``dT = (∂T/∂q) · blockdiag(Rᵀ, 1)`` with ``R`` the rotation of the
chain's transform ``T``; the column is
``[dT[0,3], dT[1,3], dT[2,3], dT[2,1], dT[0,2], dT[1,0]]``: the velocity of
the chain's end point and the angular velocity, both in the base frame.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from msa_core.errors import ModelError

from .transforms import AXES, derivative, transform

__all__ = [
    "Role",
    "ROLES",
    "Step",
    "Chain",
    "constant",
    "active",
    "passive",
    "virtual",
    "spring6",
    "twist_columns",
    "chain_stiffness",
    "parallel_stiffness",
]

Role = Literal["constant", "active", "passive", "virtual"]
ROLES: tuple[str, ...] = get_args(Role)


@dataclass(frozen=True)
class Step:
    """One elementary transform of a chain.

    Attributes
    ----------
    axis : {"tx", "ty", "tz", "rx", "ry", "rz"}
    value : ndarray, shape () or (...)
        The constant, or the joint's value at the evaluation point (m or rad).
    role : {"constant", "active", "passive", "virtual"}
    """

    axis: str
    value: NDArray[np.float64]
    role: str = "constant"

    def __post_init__(self) -> None:
        if self.axis not in AXES:
            raise ModelError(f"step axis must be one of {', '.join(AXES)}; got {self.axis!r}")
        if self.role not in ROLES:
            raise ModelError(f"step role must be one of {', '.join(ROLES)}; got {self.role!r}")
        value = np.asarray(self.value, dtype=float)
        if not np.all(np.isfinite(value)):
            raise ModelError(f"step {self.axis}: value must be finite, got {value!r}")
        object.__setattr__(self, "value", value)


def constant(axis: str, value: ArrayLike) -> Step:
    """A fixed transform (a link's geometry)."""
    return Step(axis, np.asarray(value, float), "constant")


def active(axis: str, value: ArrayLike) -> Step:
    """An actuated joint at ``value``; locked in a stiffness analysis."""
    return Step(axis, np.asarray(value, float), "active")


def passive(axis: str, value: ArrayLike = 0.0) -> Step:
    """A passive (free) joint at ``value``."""
    return Step(axis, np.asarray(value, float), "passive")


def virtual(axis: str, value: ArrayLike = 0.0) -> Step:
    """A virtual-spring joint, at ``value`` (0 = undeformed)."""
    return Step(axis, np.asarray(value, float), "virtual")


def spring6() -> tuple[Step, ...]:
    """The 6-DOF virtual spring ``T3D = Tx Ty Tz Rx Ry Rz`` at zero (paper eq. 7)."""
    return tuple(virtual(axis) for axis in AXES)


def twist_columns(d_transform: NDArray[np.float64], T: NDArray[np.float64]) -> NDArray[np.float64]:
    """Jacobian columns from transform derivatives, in the paper's convention.

    Parameters
    ----------
    d_transform : ndarray, shape (..., n, 4, 4)
        ``∂T/∂q_k`` for ``n`` variables.
    T : ndarray, shape (..., 4, 4)
        The transform itself.

    Returns
    -------
    ndarray, shape (..., 6, n)
        Columns ``[dp; ω]``: end-point velocity (m per unit q) and angular
        velocity (rad per unit q), base frame.
    """
    R = T[..., None, :3, :3]
    w = d_transform[..., :3, :3] @ np.swapaxes(R, -1, -2)
    cols = np.concatenate(
        [d_transform[..., :3, 3], np.stack([w[..., 2, 1], w[..., 0, 2], w[..., 1, 0]], -1)], -1
    )
    return np.swapaxes(cols, -1, -2)


@dataclass(frozen=True)
class Chain:
    """A serial chain of elementary transforms, base to tool.

    Examples
    --------
    A planar arm of two links of 1 m with passive joints at 0 and 90 degrees:

    >>> arm = Chain.of(passive("rz", 0.0), constant("tx", 1.0),
    ...                passive("rz", np.pi / 2), constant("tx", 1.0))
    >>> arm.forward()[:3, 3].round(12)
    array([1., 1., 0.])
    >>> arm.jacobian("passive")[:2].round(12)
    array([[-1., -1.],
           [ 1.,  0.]])
    """

    steps: tuple[Step, ...]

    def __post_init__(self) -> None:
        if not self.steps:
            raise ModelError("a chain needs at least one step")
        try:
            np.broadcast_shapes(*(s.value.shape for s in self.steps))
        except ValueError as err:
            shapes = sorted({s.value.shape for s in self.steps})
            raise ModelError(f"chain step values have incompatible shapes {shapes}") from err

    @classmethod
    def of(cls, *parts: Step | Iterable[Step]) -> Chain:
        """A chain from steps and iterables of steps (e.g. :func:`spring6`), in order."""
        steps: list[Step] = []
        for part in parts:
            steps.extend([part] if isinstance(part, Step) else part)
        return cls(tuple(steps))

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Common shape of the step values."""
        return np.broadcast_shapes(*(s.value.shape for s in self.steps))

    def indices(self, roles: str | Sequence[str]) -> NDArray[np.intp]:
        """Positions of the steps with role(s) ``roles``, in chain order."""
        wanted = (roles,) if isinstance(roles, str) else tuple(roles)
        unknown = set(wanted) - set(ROLES)
        if unknown:
            raise ModelError(f"roles must be among {', '.join(ROLES)}; got {sorted(unknown)}")
        return np.array([k for k, s in enumerate(self.steps) if s.role in wanted], np.intp)

    def _matrices(self) -> NDArray[np.float64]:
        shape = self.batch_shape
        return np.stack(
            [np.broadcast_to(transform(s.axis, s.value), shape + (4, 4)) for s in self.steps]
        )

    def forward(self) -> NDArray[np.float64]:
        """Transform base → tool at the steps' values, shape (..., 4, 4)."""
        out = np.broadcast_to(np.eye(4), self.batch_shape + (4, 4))
        for m in self._matrices():
            out = out @ m
        return out

    def jacobian(self, roles: str | Sequence[str]) -> NDArray[np.float64]:
        """Analytic Jacobian with respect to the steps of role(s) ``roles``.

        Returns
        -------
        ndarray, shape (..., 6, n)
            One column per selected step in chain order (see the module
            docstring for the convention), base frame.
        """
        chosen = self.indices(roles)
        mats = self._matrices()
        n = len(self.steps)
        eye = np.broadcast_to(np.eye(4), self.batch_shape + (4, 4))
        prefix = [eye]
        for m in mats[:-1]:
            prefix.append(prefix[-1] @ m)
        suffix = [eye]
        for m in mats[:0:-1]:
            suffix.append(m @ suffix[-1])
        T = prefix[-1] @ mats[-1]
        if chosen.size == 0:
            return np.zeros(self.batch_shape + (6, 0))
        d = np.stack(
            [
                prefix[k] @ derivative(self.steps[k].axis, self.steps[k].value) @ suffix[n - 1 - k]
                for k in chosen
            ],
            axis=-3,
        )
        return twist_columns(d, T)


def chain_stiffness(
    J_theta: ArrayLike, K_theta: ArrayLike, J_q: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Cartesian stiffness of a serial chain with virtual springs and passive joints.

    ``Kc0 = (Jθ Kθ⁻¹ Jθᵀ)⁻¹`` (paper eq. 8), then
    ``Kc = Kc0 − Kc0 Jq (Jqᵀ Kc0 Jq)⁻¹ Jqᵀ Kc0`` (eqs. 10, 11), with linear
    solves in place of the inverses.

    Parameters
    ----------
    J_theta : array_like, shape (..., 6, nθ)
        Jacobian with respect to the virtual joints.
    K_theta : array_like, shape (..., nθ, nθ)
        Stiffness of the virtual springs, in the variables of ``J_theta``.
    J_q : array_like, shape (..., 6, nq), optional
        Jacobian with respect to the passive joints; none if omitted.

    Returns
    -------
    ndarray, shape (..., 6, 6)
        Stiffness at the chain's end point, base frame (N/m, N, N·m/rad).

    Raises
    ------
    ModelError
        The virtual springs do not span six directions (``Jθ Kθ⁻¹ Jθᵀ`` singular),
        or the passive joints are redundant (``Jqᵀ Kc0 Jq`` singular).
    """
    jt = np.asarray(J_theta, float)
    kt = np.asarray(K_theta, float)
    if jt.shape[-2] != 6 or kt.shape[-2:] != (jt.shape[-1],) * 2:
        raise ModelError(
            f"J_theta must be (..., 6, n) and K_theta (..., n, n); got {jt.shape} and {kt.shape}"
        )
    try:
        compliance = jt @ np.linalg.solve(kt, np.swapaxes(jt, -1, -2))
        kc0 = np.linalg.solve(compliance, np.broadcast_to(np.eye(6), compliance.shape))
    except np.linalg.LinAlgError as err:
        raise ModelError(
            "the chain's virtual springs do not span six directions: Jθ Kθ⁻¹ Jθᵀ is singular"
        ) from err
    if J_q is None:
        return kc0
    jq = np.asarray(J_q, float)
    if jq.shape[-2] != 6:
        raise ModelError(f"J_q must be (..., 6, nq); got {jq.shape}")
    if jq.shape[-1] == 0:
        return kc0
    jq_t = np.swapaxes(jq, -1, -2)
    try:
        k_cq = np.linalg.solve(jq_t @ kc0 @ jq, jq_t @ kc0)
    except np.linalg.LinAlgError as err:
        raise ModelError(
            "the chain's passive joints are redundant: Jqᵀ Kc0 Jq is singular"
        ) from err
    return kc0 - kc0 @ jq @ k_cq


def parallel_stiffness(stiffnesses: Iterable[ArrayLike]) -> NDArray[np.float64]:
    """Stiffness of chains in parallel at one end point: their sum (paper eq. 12).

    Parameters
    ----------
    stiffnesses : iterable of array_like, shape (..., 6, 6)

    Returns
    -------
    ndarray, shape (..., 6, 6)
    """
    parts = [np.asarray(k, float) for k in stiffnesses]
    if not parts:
        raise ModelError("parallel_stiffness needs at least one chain stiffness")
    return np.sum(np.broadcast_arrays(*parts), axis=0)
