"""A-posteriori error estimates of compliances and load cases, by the energy identity.

For the exact solution ``X = K⁻¹ T`` of unit loads ``T`` the flexibility and the
strain energy agree: ``Tᵀ X = Xᵀ K X``. For a computed ``X = X* + δ`` (whatever
made ``δ``: the factorisation, or round-off in assembling ``K``) the two differ,
to first order, by the error itself: ``Tᵀ X − Xᵀ K X = −(Tᵀ δ)ᵀ``. The strain
energy is evaluated element by element from the beams' deformations and the
springs' stretches (never from the assembled matrix, in which a soft spring's
stiffness can be round-off of the stiff terms summed with it), so the
difference estimates the compliance's actual error, not a bound of it: on
random soft hinges (issue 14, finding 2) it is within 0.3 % of the true error
measured against the closed form, where a normwise bound (condition ×
backward error) is 1e2-1e5 times too large on long lifts. It costs one product
of the elements' maps with ``X``, which the answer needs nowhere else.

Two terms are added that the identity cannot see, each bounded:

- the energy's own round-off, ``2·c·u Σ |k d|ᵀ (|Tₑ| |X|)`` (``u`` the unit
  round-off, ``c`` the terms of a map's row): small, since the element forces
  ``k d`` carry no cancellation;
- round-off in the element matrices themselves, ``12·u Σ |d|ᵀ |k| |d|``, which
  the solve and the energy share. In relative coordinates ``d`` is a beam's
  deformation and this is ~u of the energy; in absolute coordinates (the
  saddle-point system) ``d`` holds the beam's rigid motion, which a rounded
  stiffness does not leave free: the reason long cantilevers lose digits there.

An estimate is about the first order: it is doubled before it is compared with
the tolerance (:func:`estimate`), which covers the second-order remainder as long
as the estimate is small (it is then exact to its own square).

The loaded mode's tangent (:mod:`msa_core.nonlinear`) is in absolute
coordinates and carries its elements' second-order terms, which an energy
cannot be summed from: there the error of a compliance is estimated from the
round-off its entries carry (:func:`perturbed_error`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .arrays import GROUND_INDEX
from .assembly import System
from .certificate import UNIT_ROUNDOFF
from .reduction import ReducedFactorization

__all__ = ["eliminated_energy", "saddle_energy", "estimate", "perturbed_error", "SAFETY"]

_CHUNK = 1024
SAFETY = 2.0
"""Factor on the first-order estimate (its second-order remainder)."""


def estimate(
    flexibility: NDArray[np.float64],
    energy: NDArray[np.float64],
    unseen: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The estimated error (6, 6) of ``flexibility`` (``Tᵀ X``), from the energy ``Xᵀ K X``
    and the bound ``unseen`` of what the identity cannot see (module docstring)."""
    return SAFETY * np.abs(energy.T - flexibility) + unseen


def eliminated_energy(
    factor: ReducedFactorization, X: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``Xᵀ K X`` (k, k) by elements for reduced coordinates ``X`` (r, k), and the bound of
    what it cannot see (k, k)."""
    beams = factor.beams
    k = X.shape[1]
    energy, unseen = np.zeros((k, k)), np.zeros((k, k))
    for at, te, ce in beams.groups:
        for start in range(
            0, len(at), _CHUNK
        ):  # temporaries in the allocator's (and cache's) reach
            # The padding coordinate r meets zero columns of te: any finite row of X stands for
            # it exactly (no padded copy of X)
            t = te[start : start + _CHUNK]
            xe = X.take(ce[start : start + _CHUNK], axis=0, mode="clip")
            ke = beams.stiffness(at[start : start + _CHUNK])
            d = t @ xe
            f = ke @ d
            energy += np.einsum("grk,grl->kl", d, f)
            gross = np.abs(t) @ np.abs(xe)
            unseen += 2 * t.shape[2] * UNIT_ROUNDOFF * np.einsum("grk,grl->kl", np.abs(f), gross)
            ad = np.abs(d)
            unseen += 12 * UNIT_ROUNDOFF * np.einsum("grk,grl->kl", ad, np.abs(ke) @ ad)
    e = factor.elimination
    spring = e.arrays.joints.stiffness[e.free_row, e.free_dof]
    stiff = spring > 0
    x = X[e.free_q[stiff]]
    energy += np.einsum("f,fk,fl->kl", spring[stiff], x, x)
    return energy, unseen


def saddle_energy(
    system: System, t: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``tᵀ K t`` (k, k) by elements for node deflections ``t`` (n_dof, k) of the saddle-point
    system, and the bound of what it cannot see (k, k)."""
    k = t.shape[1]
    nodes = np.vstack([t.reshape(-1, 6, k), np.zeros((1, 6, k))])  # the ground: zero
    ends = system.arrays.beams.ends
    xe = np.concatenate([nodes[ends[:, 0]], nodes[ends[:, 1]]], axis=1)  # (m, 12, k)
    f = system.beam_k @ xe
    energy = np.einsum("grk,grl->kl", xe, f)
    ax = np.abs(xe)
    unseen = 12 * UNIT_ROUNDOFF * np.einsum("grk,grl->kl", ax, np.abs(system.beam_k) @ ax)
    sn = np.where(system.spring_nodes == GROUND_INDEX, len(nodes) - 1, system.spring_nodes)
    stretch = np.einsum("sd,sdk->sk", system.spring_s, nodes[sn[:, 0]] - nodes[sn[:, 1]])
    energy += np.einsum("s,sk,sl->kl", system.spring_k, stretch, stretch)
    return energy, unseen


_DRAWS = np.array(
    [
        [0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F],
        [0x165667B19E3779F9, 0xD6E8FEB86659FD93],
        [0xFF51AFD7ED558CCD, 0xC4CEB9FE1A85EC53],
    ],
    np.uint64,
)
"""Odd multipliers of the symmetric sign hashes, one pair per draw."""


def _signs(rows: NDArray[np.intp], columns: NDArray[np.intp], draw: int) -> NDArray[np.float64]:
    """±1 of entries ``(rows, columns)``, the same for ``(i, j)`` and ``(j, i)``: a fixed,
    well-mixed pattern (the top bit of a hash of ``i·j`` and ``i + j``)."""
    i, j = rows.astype(np.uint64), columns.astype(np.uint64)
    a, b = _DRAWS[draw]
    mixed = (i * j + np.uint64(1)) * a ^ (i + j) * b
    return 1.0 - 2.0 * (mixed >> np.uint64(63)).astype(np.float64)


def perturbed_error(X: NDArray[np.float64], magnitude: Any) -> NDArray[np.float64]:
    """Estimated error (k, k) of ``Xᵀ K X`` and of ``Tᵀ X`` for ``X = K⁻¹ T`` (r, k), where each
    entry of ``K`` carries round-off of up to the unit round-off times ``magnitude`` (r, r),
    dense or sparse: the sum of its terms' absolute values.

    The error to first order is ``−Xᵀ δK X``. Round-off is taken as ``δK = u S ∘ |K|``
    with ``S`` a symmetric pattern of signs, which mixes like independent roundings
    (a bound would take every sign aligned: on long lifts 10-60 times too large):
    the largest of three patterns, doubled (:data:`SAFETY`). On lifts of 2 to 1000
    stages at zero load it is 3-6.5 times the error measured against the certified
    linear compliance (the loaded tangent is in absolute coordinates).
    """
    worst = np.zeros((X.shape[1], X.shape[1]))
    if isinstance(magnitude, np.ndarray):
        grid = np.indices(magnitude.shape)
        rows, columns = grid[0], grid[1]
        for draw in range(len(_DRAWS)):
            perturbation = _signs(rows, columns, draw) * magnitude
            worst = np.maximum(worst, np.abs(X.T @ (perturbation @ X)))
    else:
        coo = magnitude.tocoo()
        for draw in range(len(_DRAWS)):
            perturbation = coo.copy()
            perturbation.data = _signs(coo.row, coo.col, draw) * coo.data
            worst = np.maximum(worst, np.abs(X.T @ (perturbation.tocsr() @ X)))
    return SAFETY * UNIT_ROUNDOFF * worst
