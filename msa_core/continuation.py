"""Arc-length continuation and the first instability on the equilibrium path (DESIGN.md section 8).

Crisfield's cylindrical arc length (*Comput. Struct.* 13 (1981) 55-62): each
step advances a fixed length ``Δl`` of the reduced increments (rotations
weighted by the structure's size, so that the norm is in metres) with the load
factor free, so that the path passes limit points where load control stops.
Each step is sized for about six Newton iterations (Crisfield's rule, within
a quarter of the structure's size, and ending just past where the eigenvalue
watched, if it falls, extrapolates to zero), and refused where its
corrections stray far from the tangent's prediction (another branch may have
been reached), or where it ends stable with less load than it started with or
far more than the tangent predicted (it may have passed a snap-through and
back: a shallow truss did, in one step of a tenth of its span). The tangent
is the Hessian at the current load factor (with the load's own second-order
term where it acts through a lever). At every converged state its smallest
eigenvalue is watched; where it turns negative the bracket closes by regula
falsi on it, each trial from the nearest converged state, until the load
factor is known to ``1e-7`` of itself: the stable and the unstable end differ
by less, and so does the stable end plus its slope along the path times the
bracket's width (at a limit point both ends lie below the peak). The critical
point is a *limit point* where the load does work on the critical mode
(``φ·Tᵀf ≠ 0``: the load peaks there), a *bifurcation* where the mode is
orthogonal to the load (e.g. an out-of-plane mode of a plane structure loaded
in its plane).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, NamedTuple

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .errors import ModelError, NoEquilibriumError
from .nonlinear import (
    AIM,
    RESIDUAL,
    EquilibriumPath,
    Evaluation,
    LoadedState,
    NonlinearModel,
    Pose,
)
from .pattern import Factor

__all__ = ["CriticalLoad", "CriticalKind", "critical_load", "ORTHOGONAL", "MAX_STEPS"]

CriticalKind = Literal["limit point", "bifurcation"]

ORTHOGONAL = 1e-6
"""Largest ``|φ·b| / (|φ| |b|)`` of a bifurcation mode ``φ`` against the reduced load ``b``."""

MAX_STEPS = 400
"""Most arc-length steps taken looking for the first instability."""

_BRACKET = 1e-7
_BRACKET_TRIALS = 100  # converged or halved trials closing one bracket
_SHORTEST = 1e-10
_ITERATIONS = 25
_AHEAD = 1.5  # where the eigenvalue falls, the next step ends this far past its extrapolated zero
_FIRST = 10  # the first step: the structure's size over this
_LONGEST = 4  # the longest step: the structure's size over this
_FAR = 0.25  # most corrections, as a fraction of the step, before a step is retried shorter
_STIFFER = 2.0
"""Most load factor gained over a step that ends stable, as a multiple of the tangent's
prediction: more, or a loss, and the step may have passed two critical points (a snap-through
and back): it is retried shorter."""


@dataclass(frozen=True)
class CriticalLoad:
    """The first instability on the equilibrium path from zero load.

    Attributes
    ----------
    factor : float
        Its load factor λ (bracketed to 1e-7 of itself).
    kind : {"limit point", "bifurcation"}
    mode : ndarray, shape (n, 6)
        The critical mode (the tangent's null vector) as node deflections, its
        largest translation +1.
    state : LoadedState
        The last stable state, at ``factor`` (at a limit point its deflections are
        known to about the square root of the bracket, ~3e-4: the path is flat there).
    path : EquilibriumPath
        The converged states from zero load up to ``state``.
    """

    factor: float
    kind: CriticalKind
    mode: NDArray[np.float64]
    state: LoadedState
    path: EquilibriumPath[LoadedState]


def _lowest(K: Any) -> tuple[float, NDArray[np.float64]]:
    """Smallest eigenvalue of the diagonally scaled tangent, and its eigenvector (unscaled)."""
    scale = 1 / np.sqrt(np.abs(K.diagonal()))
    if isinstance(K, np.ndarray):
        scaled = scale[:, None] * K * scale
        value, vector = scipy.linalg.eigh(scaled, subset_by_index=[0, 0], check_finite=False)
        return float(value[0]), scale * vector[:, 0]
    scaled = sp.diags_array(scale) @ K @ sp.diags_array(scale)
    if K.shape[0] <= 600:
        value, vector = scipy.linalg.eigh(scaled.toarray(), subset_by_index=[0, 0])
    else:
        value, vector = spla.eigsh(scaled.tocsc(), k=1, sigma=-1e-3, which="LM")
    return float(value[0]), scale * vector[:, 0]


class _Step(NamedTuple):
    """A converged arc-length step: its end pose and load factor, the increment taken, the
    Newton iterations it took and the scaled tangent's smallest eigenvalue there."""

    pose: Pose
    factor: float
    increment: NDArray[np.float64]
    iterations: int
    value: float


class _Tracer:
    """Arc-length steps of one model under node wrenches ``f``."""

    def __init__(self, model: NonlinearModel, f: NDArray[np.float64]):
        self.model, self.f = model, f
        self.w = model.weights
        self.b0 = model.reference_load(f)
        self._f = np.vstack([f, np.zeros((1, 6))])
        self._recent: list[tuple[Pose, float, tuple[Evaluation, NDArray[np.float64]]]] = []
        if not np.abs(self.b0).max() > 0:
            raise ModelError("the load does no work on any free motion (no load, or all held)")

    def load(self, pose: Pose, factor: float) -> tuple[Evaluation, NDArray[np.float64]]:
        """The evaluation at ``pose`` under ``factor`` times the load (its tangent includes the
        load's own second-order term, ``−λ f·∂²x/∂δ²``), and the reduced load there.

        The last few answers are kept: a converged state is asked again for its
        eigenvalue, its state and the next step's predictor.
        """
        for seen, at, answer in self._recent:
            if seen is pose and at == factor:
                return answer
        ev = self.model.evaluation(pose, self.f, factor, tangent=True)
        b = ev.basis.loads(self._f, self.model.size)
        self._recent = [(pose, factor, (ev, b)), *self._recent[:2]]
        return ev, b

    def step(
        self, pose: Pose, factor: float, dl: float, previous: NDArray[np.float64] | None
    ) -> _Step | None:
        """One step of length ``dl`` from a converged state.

        None where it does not converge, or strays far from the tangent's
        prediction, or ends stable having lost load or gained more than
        :data:`_STIFFER` times the predicted (on a stable stretch the load
        rises along the path: a stable end below the start lies past two
        critical points, and one far above it may).
        """
        with np.errstate(all="ignore"):  # a diverging iterate is recognised and refused
            found = self._step(pose, factor, dl, previous)
        if found is None:
            return None
        end, end_factor, increment, iterations, gain = found
        value = _lowest(self.load(end, end_factor)[0].K)[0]
        if value > 0 and not 0 < gain <= _STIFFER:
            return None
        return _Step(end, end_factor, increment, iterations, value)

    def _step(
        self, pose: Pose, factor: float, dl: float, previous: NDArray[np.float64] | None
    ) -> tuple[Pose, float, NDArray[np.float64], int, float] | None:
        w, model = self.w, self.model
        ev, b = self.load(pose, factor)
        tangent = Factor(ev.K).solve(b)
        size = float(np.linalg.norm(w * tangent))
        sign = 1.0 if previous is None else float(np.sign(np.dot(w * tangent, w * previous))) or 1.0
        d_factor = sign * dl / size
        increment = predicted = d_factor * tangent
        start = factor
        pose, factor = pose.moved(increment), factor + d_factor
        for iteration in range(_ITERATIONS):
            ev, b = self.load(pose, factor)
            residual = ev.residual
            allowed = RESIDUAL * abs(factor) * np.abs(b).max() + model.noise
            if np.abs(residual).max() <= allowed:
                if np.linalg.norm(w * (increment - predicted)) > _FAR * dl:
                    return None  # far from the prediction: maybe another branch; go shorter
                return pose, factor, increment, iteration, (factor - start) / d_factor
            if not np.all(np.isfinite(residual)):
                return None
            try:
                lu = Factor(ev.K)
            except np.linalg.LinAlgError:
                return None
            correction, tangent = lu.solve(np.stack([-residual, b], axis=1)).T
            base = w * (increment + correction)
            wt = w * tangent
            a, half, c = wt @ wt, base @ wt, base @ base - dl**2
            disc = half**2 - a * c
            if not (disc >= 0 and np.all(np.isfinite(correction))):
                return None
            roots = (-half + np.array([1.0, -1.0]) * np.sqrt(disc)) / a
            # Crisfield: the root whose increment turns least from the one so far.
            mu = roots[np.argmax([(base + r * wt) @ (w * increment) for r in roots])]
            delta = correction + mu * tangent
            increment, factor, pose = increment + delta, factor + mu, pose.moved(delta)
        return None


_Known = tuple[float, Pose, float, NDArray[np.float64] | None]
"""A converged state in the bracket: its distance along the step, pose, factor, and its
increment pointing forward along the path (None at the unloaded pose)."""


def _bracketed(
    tracer: _Tracer,
    pose: Pose,
    factor: float,
    value: float,
    length: float,
    beyond: float,
    beyond_factor: float,
    previous: NDArray[np.float64] | None,
    size: float,
) -> tuple[Pose, float]:
    """The last stable state before the tangent's smallest eigenvalue crosses zero.

    From the stable state (``pose``, ``factor``, eigenvalue ``value`` > 0) a step
    of ``length`` lands where it is ``beyond`` <= 0 (factor ``beyond_factor``).
    The bracket of step lengths closes by regula falsi on the eigenvalue
    (Illinois' halving keeps it from stalling), between converged states only
    (a trial that does not converge is retried halfway from its start, not
    taken for instability), until the factor is known to :data:`_BRACKET` of
    itself: the two ends' factors differ by less, and so does the stable end's
    factor plus its slope along the path times the bracket's width, which
    bounds a peak inside the bracket (the path is concave about a limit point).

    Raises
    ------
    NoEquilibriumError
        The continuation stalls inside the bracket, or the bracket does not close.
    """
    low, high, low_value, high_value = 0.0, length, value, beyond
    stable = (pose, factor)
    slope = _slope(tracer, pose, factor)
    side = 0
    # Converged states by their distance s along the step: each trial starts from the
    # nearest (a short step converges in fewer iterations), forward along its increment.
    known: list[_Known] = [(0.0, pose, factor, previous)]
    halfway: float | None = None  # where to try after a step that did not converge
    for _ in range(_BRACKET_TRIALS):
        spread = max(abs(beyond_factor - stable[1]), slope * (high - low))
        if spread <= _BRACKET * abs(stable[1]) or high - low <= _SHORTEST * size:
            return stable
        if halfway is None:
            trial = low + (high - low) * low_value / (low_value - high_value)
            trial = min(max(trial, low + 0.01 * (high - low)), high - 0.01 * (high - low))
        else:
            trial = halfway
        at, base, base_factor, into = min(known, key=lambda k: abs(k[0] - trial))
        ahead = None if into is None else (into if trial > at else -into)
        found = tracer.step(base, base_factor, abs(trial - at), ahead)
        if found is None:  # no state found so far from the nearest: halfway there first
            halfway = at + 0.5 * (trial - at)
            if abs(halfway - at) <= _SHORTEST * size:
                break
            continue
        halfway = None
        forward = found.increment if trial > at else -found.increment
        known.append((trial, found.pose, found.factor, forward))
        if low < trial < high:
            if found.value > 0:
                low, low_value, stable = trial, found.value, (found.pose, found.factor)
                slope = _slope(tracer, *stable)
                high_value, side = (high_value / 2 if side == 1 else high_value), 1
            else:
                high, high_value, beyond_factor = trial, found.value, found.factor
                low_value, side = (low_value / 2 if side == -1 else low_value), -1
    raise NoEquilibriumError(
        f"the critical point near load factor {stable[1]:.6g} could not be bracketed to "
        f"{_BRACKET:g} of itself",
        stable[1],
    )


def _slope(tracer: _Tracer, pose: Pose, factor: float) -> float:
    """``dλ/ds`` along the path at a converged state: the load factor per unit arc length."""
    ev, b = tracer.load(pose, factor)
    return 1 / float(np.linalg.norm(tracer.w * Factor(ev.K).solve(b)))


def critical_load(model: NonlinearModel, f: NDArray[np.float64]) -> CriticalLoad:
    """The first instability of ``model`` on its path under node wrenches ``f`` (n, 6).

    Raises
    ------
    ModelError
        No load, or no instability within :data:`MAX_STEPS` steps.
    NoEquilibriumError
        The continuation stalls before an instability.
    """
    tracer = _Tracer(model, f)
    size = float(np.ptp(model.arrays.coords, axis=0).max()) or 1.0
    dl, pose, factor = size / _FIRST, model.start(), 0.0
    value = _lowest(tracer.load(pose, factor)[0].K)[0]
    states: list[LoadedState] = []
    previous: NDArray[np.float64] | None = None
    for _ in range(MAX_STEPS):
        found = tracer.step(pose, factor, dl, previous)
        if found is None:
            dl /= 2
            if dl < _SHORTEST * size:
                raise NoEquilibriumError(
                    f"the continuation stalls at load factor {factor:.6g}", factor
                )
            continue
        if found.value <= 0:
            pose, factor = _bracketed(
                tracer, pose, factor, value, dl, found.value, found.factor, previous, size
            )
            break
        falling = value - found.value
        pose, factor, previous, value = found.pose, found.factor, found.increment, found.value
        ev = tracer.load(pose, factor)[0]
        states.append(model.state(pose, f, tracer.b0, factor, ev, value, judged=False))
        taken = dl
        # Crisfield's rule: the next step as long as would take about AIM iterations.
        dl *= float(np.clip(np.sqrt(AIM / max(found.iterations, 1)), 0.5, 2.0))
        dl = min(dl, size / _LONGEST)
        if falling > 0:  # the eigenvalue falls: end the next step just past its zero
            dl = min(dl, max(_AHEAD * taken * value / falling, taken / 100))
    else:
        raise ModelError(
            f"no instability within {MAX_STEPS} arc-length steps (load factor {factor:.6g})"
        )
    ev, b = tracer.load(pose, factor)
    value, vector = _lowest(ev.K)
    if not states or states[-1].factor != factor:
        states.append(model.state(pose, f, tracer.b0, factor, ev, value, judged=False))
    projection = abs(vector @ b) / (np.linalg.norm(vector) * np.linalg.norm(b))
    kind: CriticalKind = "limit point" if projection > ORTHOGONAL else "bifurcation"
    state = states[-1]
    shape = ev.basis.deflections(vector)[:-1]
    translation = shape[:, :3] if np.abs(shape[:, :3]).any() else shape
    shape = shape / translation.flat[np.abs(translation).argmax()]
    return CriticalLoad(
        factor,
        kind,
        shape,
        state,
        EquilibriumPath(np.array([s.factor for s in states]), tuple(states)),
    )
