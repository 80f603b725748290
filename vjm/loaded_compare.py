"""The loaded VJM against MSA's loaded mode on the scissor lift (issue 17's comparator).

At each platform height: MSA's critical payload (:meth:`msa_core.Structure.critical_load`)
and the loaded VJM's (:func:`vjm.critical_load`); at fractions of MSA's
critical payload, the ``ee`` deflection and tangent compliance of both
(:meth:`msa_core.Structure.equilibrium`, :func:`vjm.equilibrium`) on the same
structure, and the unloaded compliance, where the two are equal (the
loop-closed VJM is MSA's condensed stiffness). :func:`mesh_refinement`: both
on one lift with more beams per half-arm, where the VJM's lumping matters less.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from models.scissor import scissor_lift
from msa_core.errors import ModelError

from .loaded import critical_load, equilibrium

__all__ = ["LoadedComparison", "compare_loaded", "Refinement", "mesh_refinement", "DOWN"]

DOWN: dict[Hashable, list[float]] = {"ee": [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]}
"""The reference payload: 1 N down at ``ee``."""


@dataclass(frozen=True)
class LoadedComparison:
    """MSA's and the loaded VJM's lift under payloads, over platform heights.

    Attributes
    ----------
    heights : ndarray, shape (k,)
        Platform heights (m).
    fractions : ndarray, shape (m,)
        Payloads as fractions of MSA's critical payload at each height.
    model : dict
        The lift's keywords (:func:`models.scissor_lift`).
    msa_critical, vjm_critical : ndarray, shape (k,)
        Critical payloads (N) of MSA and of the loaded VJM.
    msa_kinds, vjm_kinds : tuple of str
        ``"limit point"`` or ``"bifurcation"`` at each height.
    payloads : ndarray, shape (k, m)
        The payloads (N, downward at ``ee``).
    msa_deflection, vjm_deflection : ndarray, shape (k, m, 6)
        ``ee``'s ``[u, θ]`` under them (m, rad); NaN beyond a critical payload.
    msa_compliance, vjm_compliance : ndarray, shape (k, m, 6, 6)
        Tangent compliance at ``ee`` there (m/N, ...); NaN beyond a critical payload.
    unloaded : ndarray, shape (k, 6, 6)
        Compliance at ``ee`` of the unloaded pose (MSA's; the loop-closed VJM's equals it).
    """

    heights: NDArray[np.float64]
    fractions: NDArray[np.float64]
    model: dict[str, Any]
    msa_critical: NDArray[np.float64]
    vjm_critical: NDArray[np.float64]
    msa_kinds: tuple[str, ...]
    vjm_kinds: tuple[str, ...]
    payloads: NDArray[np.float64]
    msa_deflection: NDArray[np.float64]
    vjm_deflection: NDArray[np.float64]
    msa_compliance: NDArray[np.float64]
    vjm_compliance: NDArray[np.float64]
    unloaded: NDArray[np.float64]

    def select(self, heights: Sequence[int]) -> LoadedComparison:
        """The comparison at the heights of indices ``heights`` only."""
        at = np.asarray(heights, np.intp)
        return replace(
            self,
            heights=self.heights[at],
            msa_critical=self.msa_critical[at],
            vjm_critical=self.vjm_critical[at],
            msa_kinds=tuple(self.msa_kinds[a] for a in at),
            vjm_kinds=tuple(self.vjm_kinds[a] for a in at),
            payloads=self.payloads[at],
            msa_deflection=self.msa_deflection[at],
            vjm_deflection=self.vjm_deflection[at],
            msa_compliance=self.msa_compliance[at],
            vjm_compliance=self.vjm_compliance[at],
            unloaded=self.unloaded[at],
        )

    def stiffness_zz(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Tangent vertical stiffness ``1 / C_zz`` (N/m) of MSA and VJM, (k, m) each, and the
        unloaded one, (k,)."""
        return (
            1 / self.msa_compliance[..., 2, 2],
            1 / self.vjm_compliance[..., 2, 2],
            1 / self.unloaded[:, 2, 2],
        )

    def difference(self) -> NDArray[np.float64]:
        """``max |C_vjm − C_msa| / max |C_msa|`` of the 6x6 tangent compliances, (k, m)."""
        gap = np.abs(self.vjm_compliance - self.msa_compliance).max(axis=(-2, -1))
        return np.asarray(gap / np.abs(self.msa_compliance).max(axis=(-2, -1)))


def compare_loaded(
    heights: ArrayLike = (0.1, 0.3, 0.5, 0.7, 0.9),
    fractions: ArrayLike = (0.25, 0.5),
    **model_kw: Any,
) -> LoadedComparison:
    """MSA's and the loaded VJM's lift at each height under fractions of MSA's critical payload.

    Parameters
    ----------
    heights : array_like, shape (k,)
        Platform heights (m).
    fractions : array_like, shape (m,)
        Payloads as fractions of MSA's critical payload, each in (0, 1).
    **model_kw
        Keywords of :func:`models.scissor_lift` (``height`` excepted), e.g. ``segments``.

    Raises
    ------
    ModelError
        A fraction outside (0, 1), a bad height or keyword.
    """
    h = np.atleast_1d(np.asarray(heights, float))
    fr = np.atleast_1d(np.asarray(fractions, float))
    if not np.all((fr > 0) & (fr < 1)):
        raise ModelError(f"fractions must be in (0, 1), got {fr.tolist()}")
    if "height" in model_kw:
        raise ModelError("height is not a keyword of the comparison: pass heights")
    k, m = len(h), len(fr)
    nan = np.full((k, m, 6), np.nan)
    out: dict[str, Any] = {
        "msa_deflection": nan.copy(),
        "vjm_deflection": nan.copy(),
        "msa_compliance": np.full((k, m, 6, 6), np.nan),
        "vjm_compliance": np.full((k, m, 6, 6), np.nan),
    }
    critical = np.zeros((2, k))
    kinds: tuple[list[str], list[str]] = ([], [])
    unloaded = np.zeros((k, 6, 6))
    for a, height in enumerate(h):
        lift = scissor_lift(height=float(height), **model_kw)
        msa, vjm = lift.critical_load(DOWN), critical_load(lift, DOWN)
        critical[:, a] = msa.factor, vjm.factor
        kinds[0].append(msa.kind)
        kinds[1].append(vjm.kind)
        unloaded[a] = lift.compliance("ee")
        for b, fraction in enumerate(fr):
            payload: dict[Hashable, list[float]] = {
                "ee": [0.0, 0.0, -fraction * msa.factor, 0, 0, 0]
            }
            state = lift.equilibrium(payload).final
            out["msa_deflection"][a, b] = state.deflection("ee")
            out["msa_compliance"][a, b] = state.compliance("ee")
            if fraction * msa.factor < vjm.factor:
                loaded = equilibrium(lift, payload).final
                out["vjm_deflection"][a, b] = loaded.deflection("ee")
                out["vjm_compliance"][a, b] = loaded.compliance("ee")
    return LoadedComparison(
        heights=h,
        fractions=fr,
        model=dict(model_kw),
        msa_critical=critical[0],
        vjm_critical=critical[1],
        msa_kinds=tuple(kinds[0]),
        vjm_kinds=tuple(kinds[1]),
        payloads=fr[None, :] * critical[0][:, None],
        unloaded=unloaded,
        **out,
    )


@dataclass(frozen=True)
class Refinement:
    """MSA and the loaded VJM on one lift with more beams per half-arm.

    Attributes
    ----------
    height : float
        Platform height (m).
    payload : float
        The payload of the tangents (N, downward at ``ee``).
    segments : ndarray, shape (r,)
        Beams per half-arm (:func:`models.scissor_lift`'s ``segments``).
    msa_critical, vjm_critical : ndarray, shape (r,)
        Critical payloads (N).
    difference : ndarray, shape (r,)
        ``max |C_vjm − C_msa| / max |C_msa|`` of the tangent compliances at ``payload``.
    """

    height: float
    payload: float
    segments: NDArray[np.intp]
    msa_critical: NDArray[np.float64]
    vjm_critical: NDArray[np.float64]
    difference: NDArray[np.float64]


def mesh_refinement(
    height: float, payload: float, segments: ArrayLike = (1, 2, 4), **model_kw: Any
) -> Refinement:
    """Critical payloads and the tangents' difference at ``payload`` for each mesh of the arms.

    The VJM lumps each beam's compliance into one virtual spring at its far end
    (so its load-dependent terms turn levers by node rotations, not by the
    chords' rotations): it approaches MSA as the beams get shorter.

    Raises
    ------
    NoEquilibriumError
        ``payload`` is beyond a critical payload.
    """
    counts = np.atleast_1d(np.asarray(segments, np.intp))
    weight: dict[Hashable, list[float]] = {"ee": [0.0, 0.0, -float(payload), 0.0, 0.0, 0.0]}
    rows = []
    for count in counts:
        lift = scissor_lift(height=float(height), segments=int(count), **model_kw)
        msa = lift.equilibrium(weight).final.compliance("ee")
        loaded = equilibrium(lift, weight).final.compliance("ee")
        rows.append(
            (
                lift.critical_load(DOWN).factor,
                critical_load(lift, DOWN).factor,
                np.abs(loaded - msa).max() / np.abs(msa).max(),
            )
        )
    table = np.array(rows)
    return Refinement(float(height), float(payload), counts, table[:, 0], table[:, 1], table[:, 2])
