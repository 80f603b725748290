"""Corotational 3D beams: finite rotations, small strains (DESIGN.md section 8).

A beam's element frame follows its rigid-body motion: ``e1`` along the chord,
``e3 = e1 × q / |e1 × q|`` with ``q`` the mean of the two end triads' second
axes (Battini & Pacoste, *Comput. Methods Appl. Mech. Engrg.* 191 (2002)
1755-1789), ``e2 = e3 × e1``. In that frame the end rotations are the
rotation vectors of ``Eᵀ R_a E₀`` (``E₀`` the beam's axes at the reference
pose, ``R_a`` the rotation of end a) and the elongation is ``l − L₀``; the
linear element of section 3 (:func:`~msa_core.elements.beam_local_stiffness`)
acts on these small local deformations, as in OpenSees' Corotational
transformation. The element's strain energy is then a smooth function of its
end positions and rotations.

End forces and tangent are derivatives of that energy with respect to the
increments ``[Δx_i, φ_i, Δx_j, φ_j]`` (m, rad) of the end positions and of
their rotations ``R_a → exp([φ_a]ₓ) R_a`` (global axes): the forces in closed
form, the tangent by the complex step of the forces (Squire & Trapp 1998:
exact to round-off, no difference is taken). Every function here is
complex-analytic so that the complex step applies.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[Any]
"""Real or complex (the tangent is the complex step of the end forces)."""

__all__ = [
    "cross",
    "rotation_exp",
    "rotation_log",
    "beam_local_deformations",
    "beam_energy",
    "beam_forces",
    "beam_forces_and_tangent",
]

_SMALL = 1e-8  # below this squared angle the series are exact to round-off
_COMPLEX_STEP = 1e-30
_CHUNK = 512


def _skew(v: Array) -> Array:
    """``[v]ₓ`` of vectors (..., 3), shape (..., 3, 3)."""
    out = np.zeros((*v.shape, 3), v.dtype)
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def cross(a: Array, b: Array) -> Array:
    """``a × b`` over the last axis of (..., 3) arrays, real or complex (``np.cross`` costs
    tens of µs a call on small arrays)."""
    return a[..., _NEXT] * b[..., _AFTER] - a[..., _AFTER] * b[..., _NEXT]


_NEXT, _AFTER = np.array([1, 2, 0]), np.array([2, 0, 1])


def _dot(a: Array, b: Array) -> Array:
    """``a · b`` over the last axis (``np.sum(a * b, axis=-1)`` costs twice as much)."""
    return np.einsum("...i,...i->...", a, b)


def _series_or(
    z: Array, exact: Callable[[Array], Array], series: Callable[[Array], Array]
) -> Array:
    """``exact(z)`` where ``|z|`` is not small, else ``series(z)`` (both evaluated safely)."""
    small = np.abs(z) < _SMALL
    if not small.any():
        return exact(z)
    if small.all():
        return series(z)
    return np.where(small, series(z), exact(np.where(small, 1.0, z)))


def rotation_exp(phi: Array) -> Array:
    """Rotation matrices of rotation vectors ``phi`` (..., 3) (rad), shape (..., 3, 3).

    Rodrigues' formula ``I + a [φ]ₓ + b [φ]ₓ²``, ``a = sin θ/θ``, ``b = (1 − cos θ)/θ² =
    ½ (sin(θ/2)/(θ/2))²``, with ``[φ]ₓ² = φφᵀ − θ² I``.

    >>> np.round(rotation_exp(np.array([0.0, 0.0, np.pi / 2])), 12)[:2, :2]
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    z = _dot(phi, phi)
    if np.isrealobj(phi):  # sinc is exact to round-off at any real angle, 0 included
        theta = np.sqrt(z) / np.pi
        a, b = np.sinc(theta), 0.5 * np.sinc(0.5 * theta) ** 2
    else:
        a = _series_or(
            z, lambda x: np.sin(np.sqrt(x)) / np.sqrt(x), lambda x: 1 - x / 6 + x**2 / 120
        )
        b = _series_or(
            z, lambda x: (1 - np.cos(np.sqrt(x))) / x, lambda x: 0.5 - x / 24 + x**2 / 720
        )
    out = (b[..., None, None] * phi[..., :, None]) * phi[..., None, :]
    out += a[..., None, None] * _skew(phi)
    diagonal = 1 - b * z
    for k in range(3):
        out[..., k, k] += diagonal
    return out


def rotation_log(R: Array) -> Array:
    """Rotation vectors (..., 3) of rotation matrices ``R`` (..., 3, 3) of angle below π.

    Through the unit quaternion ``(w, v)``: ``θ = 2 atan(|v|/w) v/|v|``.

    >>> rotation_log(rotation_exp(np.array([0.3, -0.2, 0.1])))
    array([ 0.3, -0.2,  0.1])
    """
    w = 0.5 * np.sqrt(1 + np.einsum("...ii->...", R))
    v = (R[..., _AFTER, _NEXT] - R[..., _NEXT, _AFTER]) / (4 * w[..., None])
    z = _dot(v, v)
    c = _series_or(
        z / w**2,
        lambda x: np.arctan(np.sqrt(x)) / np.sqrt(x),
        lambda x: 1 - x / 3 + x**2 / 5,
    )
    return 2 * (c / w)[..., None] * v


def beam_local_deformations(
    xi: Array, xj: Array, Ri: Array, Rj: Array, E0: Array, L0: Array
) -> tuple[Array, Array, Array, Array]:
    """Corotational deformations of beams, and their element frames.

    Parameters
    ----------
    xi, xj : ndarray, shape (..., 3)
        End positions (m).
    Ri, Rj : ndarray, shape (..., 3, 3)
        End rotations from the reference pose.
    E0 : ndarray, shape (..., 3, 3)
        The beams' axes at the reference pose, columns ``ex ey ez``
        (:func:`~msa_core.elements.beam_rotations`).
    L0 : ndarray, shape (...)
        Reference lengths (m).

    Returns
    -------
    u : ndarray, shape (...)
        Elongation ``l − L₀`` (m).
    theta_i, theta_j : ndarray, shape (..., 3)
        End rotations in the element frame (rad), local axes.
    E : ndarray, shape (..., 3, 3)
        The element frame, columns ``e1 e2 e3``.
    """
    u, theta, E = _deformations(xj - xi, np.stack([Ri @ E0, Rj @ E0], axis=-3), L0)
    return u, theta[..., 0, :], theta[..., 1, :], E


def _deformations(d: Array, Q: Array, L0: Array) -> tuple[Array, Array, Array]:
    """:func:`beam_local_deformations` of chords ``d`` (..., 3) and the end triads
    ``Q = R E₀`` of both ends (..., 2, 3, 3): the end rotations come as (..., 2, 3)."""
    length = np.sqrt(_dot(d, d))
    e1 = d / length[..., None]
    e3 = cross(e1, 0.5 * (Q[..., 0, :, 1] + Q[..., 1, :, 1]))
    e3 = e3 / np.sqrt(_dot(e3, e3))[..., None]
    E = np.stack([e1, cross(e3, e1), e3], axis=-1)
    return length - L0, rotation_log(np.swapaxes(E, -1, -2)[..., None, :, :] @ Q), E


def beam_energy(
    xi: Array, xj: Array, Ri: Array, Rj: Array, E0: Array, L0: Array, k: Array
) -> Array:
    """Strain energy (J) of corotational beams, shape (...).

    ``½ dᵀ k d`` with the local end deflections ``d = [0, 0, 0, θ_i, u, 0, 0, θ_j]``
    and ``k`` (..., 12, 12) the local linear stiffness; other arguments as for
    :func:`beam_local_deformations`.
    """
    u, ti, tj, _ = beam_local_deformations(xi, xj, Ri, Rj, E0, L0)
    z = np.zeros_like(u)[..., None]
    d = np.concatenate([z, z, z, ti, u[..., None], z, z, tj], axis=-1)
    return 0.5 * np.einsum("...a,...ab,...b->...", d, k, d)


def _inverse_jacobian_coefficient(z: Array) -> Array:
    """``1/θ² − (1 + cos θ)/(2θ sin θ)`` of ``z = θ²``."""
    theta = np.sqrt(z)
    return 1 / z - (1 + np.cos(theta)) / (2 * theta * np.sin(theta))


def _inverse_jacobian_transpose(theta: Array, m: Array) -> Array:
    """``J(θ)⁻ᵀ m`` (..., 3), ``J`` the left Jacobian of SO(3): ``exp(θ + δθ) = exp(J δθ) exp(θ)``.

    ``J⁻¹ = I − ½[θ]ₓ + c [θ]ₓ²``, ``c = 1/θ² − (1 + cos θ)/(2θ sin θ)``.
    """
    z = _dot(theta, theta)
    c = _series_or(z, _inverse_jacobian_coefficient, lambda x: 1 / 12 + x / 720 + x**2 / 30240)
    across = cross(theta, m)
    return m + 0.5 * across + c[..., None] * cross(theta, across)


_DEFORMING = np.array([3, 4, 5, 6, 9, 10, 11])
"""The local end deflections a corotational beam has: ``θ_i``, ``u``, ``θ_j``."""
_END_MOMENTS = np.array([3, 4, 5, 9, 10, 11])


def _forces(d: Array, Q: Array, L0: Array, k: Array) -> Array:
    """The end wrenches of :func:`beam_forces` over any leading axes, shape (..., 12), from
    the chords ``d`` (..., 3), both end triads ``Q = R E₀`` (..., 2, 3, 3) and ``k``
    (..., 12, 7), the local stiffness's columns of the :data:`_DEFORMING` deflections."""
    u, theta, E = _deformations(d, Q, L0)
    deformation = np.concatenate([theta[..., 0, :], u[..., None], theta[..., 1, :]], axis=-1)
    local = np.einsum("...ab,...b->...a", k, deformation)
    e1, e2, e3 = E[..., :, 0], E[..., :, 1], E[..., :, 2]
    # The end moments' work on the local rotations, as global vectors μ: δU = μ·(φ − ω_E).
    moments = local[..., _END_MOMENTS].reshape(*local.shape[:-1], 2, 3)
    mu_ends = np.einsum("...ab,...kb->...ka", E, _inverse_jacobian_transpose(theta, moments))
    mu = mu_ends[..., 0, :] + mu_ends[..., 1, :]
    # The element frame's spin ω_E: e1 follows the chord, the twist the mean axis q.
    q_ends = Q[..., :, :, 1]
    q = 0.5 * (q_ends[..., 0, :] + q_ends[..., 1, :])
    qe1, qe2 = _dot(q, e1), _dot(q, e2)
    length = (u + L0)[..., None]
    twist = (_dot(mu, e1) / qe2)[..., None]
    on_chord = (
        -(twist * qe1[..., None]) * e3 - _dot(mu, e2)[..., None] * e3 + _dot(mu, e3)[..., None] * e2
    ) / length  # Gᵀμ on δx_j (minus it on δx_i)
    ends = mu_ends - 0.5 * twist[..., None, :] * cross(q_ends, e3[..., None, :])
    axial = local[..., 6:7] * e1
    return np.concatenate(
        [-axial + on_chord, ends[..., 0, :], axial - on_chord, ends[..., 1, :]], axis=-1
    )


def beam_forces(
    xi: Array, xj: Array, Ri: Array, Rj: Array, E0: Array, L0: Array, k: Array
) -> Array:
    """End wrenches ``∂U/∂[Δx_i, φ_i, Δx_j, φ_j]`` (m, 12) (N, N·m, global axes).

    The wrench each beam receives from its two end nodes: the local axial force
    along the chord and the local end moments (through the inverse Jacobian of
    the rotation vector), less their reaction on the element frame's spin.
    Arguments as for :func:`beam_energy`.
    """
    forces = _forces(xj - xi, np.stack([Ri @ E0, Rj @ E0], axis=-3), L0, k[..., _DEFORMING])
    return np.asarray(forces.real, float)


# The complex steps: the chord along x, y, z (the end j's move; end i's is its opposite, the
# forces depending on the chord alone), then each end turned about x, y, z.
_STEP = 1j * _COMPLEX_STEP * np.eye(3)
_CHORD = np.concatenate([_STEP, np.zeros((6, 3))])  # (9, 3)
_TURN = np.tile(np.eye(3, dtype=complex), (9, 2, 1, 1))  # (9 steps, 2 ends, 3, 3)
_TURN[3:6, 0] = _TURN[6:, 1] = rotation_exp(_STEP)


def beam_forces_and_tangent(
    xi: Array, xj: Array, Ri: Array, Rj: Array, E0: Array, L0: Array, k: Array
) -> tuple[Array, Array]:
    """End wrenches (m, 12) and the symmetric tangent ``∂²U/∂t²`` (m, 12, 12) of beams.

    The tangent is the complex step of :func:`beam_forces` along each increment,
    symmetrised (the derivative of forces conjugate to rotation increments
    differs from the energy's Hessian by a skew term of the end moments). The
    forces depend on the end positions through the chord alone: the rows of
    end i's moves are minus those of end j's.

    Parameters
    ----------
    xi, xj, Ri, Rj, E0, L0
        As for :func:`beam_local_deformations`.
    k : ndarray, shape (m, 12, 12)
        Local linear stiffness (:func:`~msa_core.elements.beam_local_stiffness`).
    """
    if len(xi) > _CHUNK:  # the complex temporaries of a few hundred beams stay in cache
        parts = [
            beam_forces_and_tangent(
                *(a[start : start + _CHUNK] for a in (xi, xj, Ri, Rj, E0, L0, k))
            )
            for start in range(0, len(xi), _CHUNK)
        ]
        return np.concatenate([f for f, _ in parts]), np.concatenate([t for _, t in parts])
    Q = np.stack([Ri @ E0, Rj @ E0], axis=1)  # (m, 2, 3, 3)
    forces = _forces(
        (xj - xi)[:, None] + _CHORD, _TURN @ Q[:, None], L0[:, None], k[:, None, :, _DEFORMING]
    )  # (m, 9, 12)
    rows = forces.imag / _COMPLEX_STEP  # row a: ∂f/∂t_a
    tangent = np.concatenate([-rows[:, :3], rows[:, 3:6], rows[:, :3], rows[:, 6:]], axis=1)
    return np.asarray(forces[:, 0].real, float), 0.5 * (tangent + np.swapaxes(tangent, 1, 2))
