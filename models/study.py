"""Design sweeps and Monte Carlo tolerance studies of scissor lifts, chunked over executors.

Both split their work in chunks, each solved as one batched call
(:class:`msa_core.batch.PoseSolver`), and run the chunks serially or
on any :class:`concurrent.futures.Executor`; a Dask cluster is used through
``distributed.Client(address).get_executor()``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from msa_core import ModelError, Section
from msa_core.arrays import GROUND_INDEX, StructureArrays
from msa_core.certificate import check_accept

from .paper import PAPER_ACTUATOR_STIFFNESS, PAPER_MATERIAL
from .sweep import (
    check_chunk_size,
    check_finite_deflections,
    check_sweep,
    lift_coordinates,
    lift_plan,
    map_chunks,
    sweep,
)

__all__ = [
    "PARAMETERS",
    "Distribution",
    "DesignSweep",
    "ToleranceSamples",
    "ToleranceStudy",
    "design_sweep",
    "joint_locations",
    "tolerance_study",
]

PARAMETERS = ("E", "d", "actuator_stiffness", "joint_scatter")
"""What a tolerance study samples, in the order it draws them."""


class Distribution(Protocol):
    """Anything with scipy.stats' ``rvs(size=..., random_state=...)``, e.g. ``stats.norm(0, 1)``."""

    def rvs(self, size: Any = ..., random_state: Any = ...) -> Any: ...


@dataclass(frozen=True)
class DesignSweep:
    """End-effector deflections over design points and heights.

    Attributes
    ----------
    points : tuple of dict
        Keywords of :func:`models.scissor_lift` of each design point.
    heights : ndarray, shape (k,)
    loads : ndarray, shape (m, 6)
    deflections : ndarray, shape (N, k, m, 6)
        ``ee`` deflection per point, height and load (m, rad).
    """

    points: tuple[dict[str, Any], ...]
    heights: NDArray[np.float64]
    loads: NDArray[np.float64]
    deflections: NDArray[np.float64]


def _design_chunk(
    points: list[dict[str, Any]],
    heights: NDArray[np.float64],
    loads: NDArray[np.float64],
    accept_inaccurate: bool,
) -> NDArray[np.float64]:
    return np.stack(
        [
            sweep(heights, loads, accept_inaccurate=accept_inaccurate, **p).deflections
            for p in points
        ]
    )


def design_sweep(
    designs: Mapping[str, Iterable[Any]] | Iterable[Mapping[str, Any]],
    heights: ArrayLike | None = None,
    loads: ArrayLike | None = None,
    executor: Executor | None = None,
    chunk_size: int = 16,
    progress: bool | None = None,
    accept_inaccurate: bool = False,
) -> DesignSweep:
    """Sweep heights and loads at every design point of a grid or a sampler.

    Parameters
    ----------
    designs : mapping of keyword → values, or iterable of mappings
        A grid (the Cartesian product of the values of each keyword of
        :func:`models.scissor_lift`, e.g. ``{"n_stages": [1, 2], "top": [...]}``)
        or the design points themselves (a sampler's output).
    heights, loads : array_like, optional
        As for :func:`models.sweep`.
    executor : concurrent.futures.Executor, optional
    chunk_size : int
        Design points per task.
    progress : bool or None
        As for :func:`models.sweep`.
    accept_inaccurate : bool
        As for :func:`models.sweep`: return poses whose estimated error is above the
        tolerance, with a warning, instead of refusing them.

    Raises
    ------
    ModelError
        A bad design point, height, load or chunk size, before any work (the
        message names it).
    InaccurateError
        A pose's estimated error is above the tolerance, unless ``accept_inaccurate``.

    Examples
    --------
    >>> r = design_sweep({"n_stages": [1, 2]}, heights=[0.2, 0.4])
    >>> r.deflections.shape
    (2, 2, 3, 6)
    """
    if isinstance(designs, Mapping):
        names = list(designs)
        points = [dict(zip(names, v, strict=True)) for v in itertools.product(*designs.values())]
    else:
        points = [dict(p) for p in designs]
    if not points:
        raise ModelError("designs holds no design point")
    for number, point in enumerate(points):
        try:
            h, w = check_sweep(heights, loads, 1, point)
        except ModelError as err:
            raise ModelError(f"design point {number} {point}: {err}") from err
    check_chunk_size(chunk_size)
    accept = check_accept(accept_inaccurate)
    chunks = [points[i : i + chunk_size] for i in range(0, len(points), chunk_size)]
    parts = map_chunks(
        _design_chunk,
        chunks,
        executor,
        progress,
        len(points) * h.size,
        "designs",
        heights=h,
        loads=w,
        accept_inaccurate=accept,
    )
    return DesignSweep(tuple(points), h, w, np.concatenate(parts))


@dataclass(frozen=True)
class ToleranceSamples:
    """The sampled parameters, one row per sample (nominal where not sampled).

    Attributes
    ----------
    E : ndarray, shape (N,)
        Young's modulus of the arms (Pa); G follows at the nominal E/G.
    d : ndarray, shape (N,)
        Arm diameter (m), solid circle.
    actuator_stiffness : ndarray, shape (N,)
        (N/m).
    joint_offsets : ndarray, shape (N, p, 3)
        Offset of each of the ``p`` joint locations from its nominal place (m).
    """

    E: NDArray[np.float64]
    d: NDArray[np.float64]
    actuator_stiffness: NDArray[np.float64]
    joint_offsets: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.E)

    def take(self, index: slice) -> ToleranceSamples:
        """The samples ``index`` (a slice) as a new :class:`ToleranceSamples`."""
        return ToleranceSamples(
            self.E[index], self.d[index], self.actuator_stiffness[index], self.joint_offsets[index]
        )


@dataclass(frozen=True)
class ToleranceStudy:
    """Spread of the end-effector deflection over sampled parameters.

    Attributes
    ----------
    heights : ndarray, shape (k,)
    loads : ndarray, shape (m, 6)
    samples : ToleranceSamples
    deflections : ndarray, shape (N, k, m, 6)
        ``ee`` deflection per sample, height and load (m, rad).
    mean, std : ndarray, shape (k, m, 6)
        Over the samples (``std`` with ``ddof=1``).
    quantile_levels : ndarray, shape (q,)
    quantiles : ndarray, shape (q, k, m, 6)
    """

    heights: NDArray[np.float64]
    loads: NDArray[np.float64]
    samples: ToleranceSamples
    deflections: NDArray[np.float64]
    mean: NDArray[np.float64]
    std: NDArray[np.float64]
    quantile_levels: NDArray[np.float64]
    quantiles: NDArray[np.float64]


def joint_locations(arrays: StructureArrays) -> NDArray[np.intp]:
    """Joint location of each node, shape (n,): nodes joined by joints share one; −1: none."""
    parent = list(range(arrays.n_nodes))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    touched = np.zeros(arrays.n_nodes, bool)
    for i, j in arrays.joints.ends:
        touched[i] = True
        if j != GROUND_INDEX:
            touched[j] = True
            parent[find(int(i))] = find(int(j))
    roots = np.array([find(i) for i in range(arrays.n_nodes)])
    _, location = np.unique(roots, return_inverse=True)
    out = np.full(arrays.n_nodes, -1, np.intp)
    used = np.unique(location[touched])
    out[touched] = np.searchsorted(used, location[touched])
    return out


def _tolerance_chunk(
    samples: ToleranceSamples,
    heights: NDArray[np.float64],
    loads: NDArray[np.float64],
    diameter: float,
    model_kw: dict[str, Any],
    accept_inaccurate: bool = False,
) -> NDArray[np.float64]:
    arrays, solver = lift_plan(**model_kw)
    N, k = len(samples), heights.size
    location = joint_locations(arrays)
    offsets = np.concatenate([samples.joint_offsets, np.zeros((N, 1, 3))], axis=1)[:, location]
    coords = lift_coordinates(arrays, heights, **model_kw)[None] + offsets[:, None]
    b = arrays.beams
    nominal = Section.circle(diameter)
    scale = (samples.d / diameter)[:, None]
    E = samples.E[:, None]
    props = {  # each (N, 1) or (N, m): broadcast over beams
        "E": E,
        "G": E * (b.G / b.E),
        "A": nominal.A * scale**2,
        "Iy": nominal.Iy * scale**4,
        "Iz": nominal.Iz * scale**4,
        "J": nominal.J * scale**4,
    }
    actuator = np.asarray(arrays.connection_labels)[arrays.joints.conn] == "actuator"
    springs = np.where(
        actuator[:, None] & (arrays.joints.stiffness > 0),
        samples.actuator_stiffness[:, None, None],
        arrays.joints.stiffness,
    )
    C = solver.compliance(
        coords.reshape(N * k, -1, 3),
        **{name: np.repeat(x, k, axis=0) for name, x in props.items()},
        joint_stiffness=np.repeat(springs, k, axis=0),
        accept_inaccurate=accept_inaccurate,
    )
    return np.einsum("nkab,mb->nkma", C.reshape(N, k, 6, 6), loads)


def _quantile_levels(quantiles: ArrayLike) -> NDArray[np.float64]:
    try:
        levels = np.array(quantiles, dtype=float)
    except (TypeError, ValueError, OverflowError) as err:
        raise ModelError(f"quantiles must be numbers in [0, 1], got {quantiles!r}") from err
    if levels.ndim != 1 or levels.size == 0 or not np.all((levels >= 0) & (levels <= 1)):
        raise ModelError(
            f"quantiles must be a non-empty 1-D list of levels in [0, 1], got {quantiles!r}"
        )
    return levels


def _check_drawn(name: str, values: NDArray[np.float64], positive: bool) -> None:
    """Refuse sampled values that are not finite (or not > 0 when ``positive``)."""
    ok = np.isfinite(values) & ((values > 0) if positive else True)
    if not ok.all():
        index = np.argwhere(~ok)[0]
        rule = (
            "finite numbers > 0 (choose a distribution that keeps them so, e.g. "
            "truncated or lognormal)"
            if positive
            else "finite numbers"
        )
        raise ModelError(
            f"sampled {name} must be {rule}: sample {index[0]} is {float(values[tuple(index)])!r}"
        )


def tolerance_study(
    distributions: Mapping[str, Distribution],
    n_samples: int,
    seed: int,
    heights: ArrayLike | None = None,
    loads: ArrayLike | None = None,
    executor: Executor | None = None,
    chunk_size: int = 64,
    quantiles: ArrayLike = (0.05, 0.5, 0.95),
    progress: bool | None = None,
    diameter: float = 0.03,
    accept_inaccurate: bool = False,
    **model_kw: Any,
) -> ToleranceStudy:
    """Monte Carlo study of the end-effector deflection under parameter scatter.

    All samples are drawn up front from ``numpy.random.default_rng(seed)``, in
    the order of :data:`PARAMETERS`, so a seed gives the same samples and
    results whatever the executor and chunk size.

    Parameters
    ----------
    distributions : mapping of name → distribution
        Any of ``"E"`` (Pa), ``"d"`` (arm diameter, m), ``"actuator_stiffness"``
        (N/m) and ``"joint_scatter"`` (offset of each coordinate of each joint
        location, m), each a scipy.stats-like frozen distribution; parameters
        not given keep their nominal value (paper material, ``diameter``, the
        paper's actuator stiffness 1e6 N/m, no offset).
    n_samples : int
    seed : int
    heights, loads : array_like, optional
        As for :func:`models.sweep`.
    executor : concurrent.futures.Executor, optional
    chunk_size : int
        Samples per task (each task solves ``chunk_size · k`` poses in one batch).
    quantiles : array_like, shape (q,)
        Levels in [0, 1].
    progress : bool or None
        As for :func:`models.sweep`.
    diameter : float
        Nominal arm diameter (m), a solid circle.
    accept_inaccurate : bool
        As for :func:`models.sweep`: samples whose estimated error is above the
        tolerance are returned with a warning instead of refused.
    **model_kw
        Other keywords of :func:`models.scissor_lift` (n_stages, top, ...).

    Raises
    ------
    ModelError
        A bad argument or a sampled E, d or actuator stiffness that is not a
        finite number > 0 (or a joint offset that is not finite), before any
        solve; a deflection that overflows.
    InaccurateError
        A sample's estimated error is above the tolerance, unless ``accept_inaccurate``.

    Examples
    --------
    >>> from scipy import stats
    >>> r = tolerance_study({"E": stats.norm(70e9, 2e9)}, 8, seed=1, heights=[0.5])
    >>> r.mean.shape, r.quantiles.shape
    ((1, 3, 6), (3, 1, 3, 6))
    """
    unknown = set(distributions) - set(PARAMETERS)
    if unknown:
        raise ModelError(f"unknown parameters {sorted(unknown)}; allowed: {list(PARAMETERS)}")
    if isinstance(n_samples, bool) or not isinstance(n_samples, Integral) or n_samples < 2:
        raise ModelError(f"n_samples must be an integer >= 2, got {n_samples!r}")
    for name in ("section", "material", "actuator_stiffness"):
        if name in model_kw:
            raise ModelError(
                f"{name} is set by the study (E, d, actuator_stiffness), not a keyword"
            )
    if isinstance(diameter, bool) or not (isinstance(diameter, Real) and 0 < diameter < math.inf):
        raise ModelError(f"diameter must be a finite number > 0 (m), got {diameter!r}")
    h, w = check_sweep(heights, loads, chunk_size, model_kw)
    accept = check_accept(accept_inaccurate)
    levels = _quantile_levels(quantiles)
    model_kw = {
        **model_kw,
        "section": Section.circle(diameter),
        "actuator_stiffness": PAPER_ACTUATOR_STIFFNESS,
    }
    arrays, _ = lift_plan(**model_kw)
    n_locations = int(joint_locations(arrays).max()) + 1

    rng = np.random.default_rng(seed)
    nominal = {"E": PAPER_MATERIAL.E, "d": diameter, "actuator_stiffness": PAPER_ACTUATOR_STIFFNESS}
    drawn: dict[str, NDArray[np.float64]] = {}
    for name in PARAMETERS:
        shape = (n_samples, n_locations, 3) if name == "joint_scatter" else (n_samples,)
        if name in distributions:
            drawn[name] = np.asarray(distributions[name].rvs(size=shape, random_state=rng), float)
        else:
            drawn[name] = np.full(shape, nominal.get(name, 0.0))
        _check_drawn(name, drawn[name], positive=name != "joint_scatter")
    samples = ToleranceSamples(
        drawn["E"], drawn["d"], drawn["actuator_stiffness"], drawn["joint_scatter"]
    )

    chunks = [samples.take(slice(i, i + chunk_size)) for i in range(0, n_samples, chunk_size)]
    parts = map_chunks(
        _tolerance_chunk,
        chunks,
        executor,
        progress,
        n_samples * h.size,
        "samples",
        heights=h,
        loads=w,
        diameter=diameter,
        model_kw=model_kw,
        accept_inaccurate=accept,
    )
    d = np.concatenate(parts)
    check_finite_deflections(d, h, w)
    return ToleranceStudy(
        h, w, samples, d, d.mean(0), d.std(0, ddof=1), levels, np.quantile(d, levels, axis=0)
    )
