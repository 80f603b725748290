"""Sweeps of a lift's end-effector stiffness over platform heights and wrenches."""

from __future__ import annotations

import functools
import json
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass
from numbers import Integral
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from tqdm.auto import tqdm

from msa_core import ModelError
from msa_core.arrays import StructureArrays
from msa_core.batch import PoseSolver
from msa_core.certificate import check_accept
from msa_core.definition import as_vector
from msa_core.members import gravity_loads, members_of
from msa_core.vocabulary import DIRECTIONS

from .kinematics import inverse_kinematics, safe_heights
from .output import atomic_write
from .paper import PAPER_HEIGHTS, PAPER_LOADS
from .scissor import check_lift_keywords, lift_positions, scissor_lift

__all__ = [
    "PAPER_HEIGHTS",
    "PAPER_LOADS",
    "PROGRESS_THRESHOLD",
    "SweepResult",
    "sweep",
    "sweep_heights",
    "sweep_loads",
    "check_chunk_size",
    "check_sweep",
    "check_finite_deflections",
    "pose_compliance",
    "pose_self_weight",
    "lift_plan",
    "lift_coordinates",
    "map_chunks",
]


@dataclass(frozen=True)
class SweepResult:
    """End-effector response of a lift over heights.

    Attributes
    ----------
    heights : ndarray, shape (k,)
        Platform heights (m).
    loads : ndarray, shape (m, 6)
        Wrenches applied at ``ee`` (N, N·m).
    compliance : ndarray, shape (k, 6, 6)
        6x6 compliance at ``ee`` per height.
    deflections : ndarray, shape (k, m, 6)
        ``ee`` deflection per height and load (m, rad).
    model : dict
        The model parameters (keywords of :func:`models.scissor_lift`).
    gravity : tuple of 3 float or None
        (m/s²): the deflections include the lift's self-weight; None: the loads alone.
    """

    heights: NDArray[np.float64]
    loads: NDArray[np.float64]
    compliance: NDArray[np.float64]
    deflections: NDArray[np.float64]
    model: dict[str, Any]
    gravity: tuple[float, float, float] | None = None

    @property
    def magnitudes(self) -> NDArray[np.float64]:
        """|translation| of ``ee`` per height and load (m), shape (k, m)."""
        return np.hypot.reduce(self.deflections[..., :3], axis=-1)  # no overflow of the squares

    @property
    def stiffness(self) -> NDArray[np.float64]:
        """Cartesian stiffness Kc at ``ee`` per height, shape (k, 6, 6)."""
        return np.asarray(np.linalg.inv(self.compliance), dtype=np.float64)

    def table(self) -> list[dict[str, float]]:
        """One row per height and load: height, load index, deflection and magnitude."""
        rows = []
        for k, h in enumerate(self.heights):
            for m in range(len(self.loads)):
                row = {"height": float(h), "load": m}
                row.update(
                    {n: float(v) for n, v in zip(DIRECTIONS, self.deflections[k, m], strict=True)}
                )
                row["magnitude"] = float(self.magnitudes[k, m])
                rows.append(row)
        return rows

    def to_csv(self, path: str) -> None:
        """Write :meth:`table` as CSV (atomically)."""
        rows = self.table()
        header = ",".join(rows[0])
        lines = [header] + [",".join(repr(v) for v in r.values()) for r in rows]
        atomic_write(path, "\n".join(lines) + "\n")

    def to_json(self, path: str) -> None:
        """Write heights, loads, deflections and compliance as strict JSON (atomically)."""
        atomic_write(path, json.dumps(self.as_dict(), indent=1, allow_nan=False))

    def as_dict(self) -> dict[str, Any]:
        out = {
            "model": self.model,
            "heights": self.heights.tolist(),
            "loads": self.loads.tolist(),
            "deflections": self.deflections.tolist(),
            "magnitudes": self.magnitudes.tolist(),
            "compliance": self.compliance.tolist(),
        }
        if self.gravity is not None:
            out["gravity"] = list(self.gravity)
        return out


def sweep_heights(
    heights: ArrayLike | None, n_stages: int = 2, arm_length: float = 0.5
) -> NDArray[np.float64]:
    """The platform heights of a sweep (m), shape (k,): a copy of ``heights``, or the default.

    The one place the default is applied: :data:`PAPER_HEIGHTS`, the paper's 30
    heights from 0.1 to 0.9 m.

    Parameters
    ----------
    heights : array_like, shape (k,) or scalar, or None
        Platform heights H (m); None for the default.
    n_stages : int
    arm_length : float
        Of the lift (m), whose safe range the heights must lie in.

    Raises
    ------
    ModelError
        Heights that are not numbers, not 1-D, empty or outside the safe range.
    """
    if heights is None:
        h = PAPER_HEIGHTS.copy()
    else:
        try:
            h = np.array(heights, dtype=float, ndmin=1)
        except (TypeError, ValueError, OverflowError) as err:
            raise ModelError(f"heights must be numbers (m), got {heights!r}") from err
    if h.ndim != 1 or h.size == 0:
        raise ModelError(f"heights must be a non-empty 1-D array, got shape {h.shape}")
    try:
        inverse_kinematics(h, n_stages, arm_length)
    except ModelError as err:
        if heights is None:
            raise ModelError(
                f"the default heights (the paper's, 0.1..0.9 m) do not fit: {err}; give heights"
            ) from err
        raise
    return h


def sweep_loads(loads: ArrayLike | None) -> NDArray[np.float64]:
    """The wrenches of a sweep (N, N·m), shape (m, 6): a copy of ``loads``, or the default.

    The one place the default is applied: :data:`PAPER_LOADS`, 100 N along x, y
    and z.

    Parameters
    ----------
    loads : array_like, shape (m, 6) or (6,), or None
        Wrenches ``[Fx, Fy, Fz, Mx, My, Mz]`` at ``ee``, global frame; None for the default.

    Raises
    ------
    ModelError
        Loads that are not finite numbers of shape (m, 6), m >= 1.
    """
    if loads is None:
        return PAPER_LOADS.copy()
    try:
        w = np.array(loads, dtype=float, ndmin=2)
    except (TypeError, ValueError, OverflowError) as err:
        raise ModelError(f"loads must be numbers (N, N·m), got {loads!r}") from err
    if w.ndim != 2 or w.shape[0] == 0 or w.shape[1] != 6:
        raise ModelError(f"loads must be wrenches of shape (m, 6), got shape {w.shape}")
    bad = np.argwhere(~np.isfinite(w))
    if bad.size:
        raise ModelError(f"loads must be finite: load {bad[0][0]} is {w[bad[0][0]].tolist()}")
    return w


def check_chunk_size(chunk_size: object) -> None:
    """Refuse a ``chunk_size`` that is not an integer >= 1 (a :class:`ModelError` naming it)."""
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, Integral) or chunk_size < 1:
        raise ModelError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")


def check_finite_deflections(
    deflections: NDArray[np.float64], heights: NDArray[np.float64], loads: NDArray[np.float64]
) -> None:
    """Refuse deflections, shape (..., k, m, 6), that overflowed (a :class:`ModelError`).

    Linear statics scales with the load, so only loads near the float range
    (about 1e300 N) overflow; the message names the first such height and load.
    A finite deflection whose |translation| overflows is refused too.
    """
    ok = np.isfinite(deflections).all(axis=-1) & np.isfinite(
        np.hypot.reduce(deflections[..., :3], axis=-1)
    )
    bad = np.argwhere(~ok)
    if bad.size:
        k, m = bad[0][-2:]
        raise ModelError(
            f"the deflection at height {heights[k]:g} m under load {m} {loads[m].tolist()} "
            "is not finite (it overflows double precision); scale the loads down"
        )


PROGRESS_THRESHOLD = 20_000
"""Poses above which ``progress=None`` shows a bar (when stderr is a terminal)."""


def lift_plan(**model_kw: Any) -> tuple[StructureArrays, PoseSolver]:
    """A lift's arrays and pose solver for ``ee``, built once per set of keywords.

    Parameters
    ----------
    **model_kw
        Keywords of :func:`models.scissor_lift` except ``height``.

    Returns
    -------
    arrays : StructureArrays
        Of the lift at mid-range height (poses supply their own coordinates).
    solver : PoseSolver
        Its compliance at ``ee`` over poses.

    Raises
    ------
    ModelError
        A keyword of the wrong name, type or range.
    """
    if "height" in model_kw:
        raise ModelError("height is not a keyword of a lift plan: poses supply their heights")
    check_lift_keywords(model_kw)
    key = tuple(sorted(model_kw.items()))
    try:
        hash(key)
    except TypeError:  # an unhashable keyword value: build without caching
        return _build_plan(model_kw)
    return _cached_plan(key)


@functools.lru_cache(maxsize=32)
def _cached_plan(items: tuple[tuple[str, Any], ...]) -> tuple[StructureArrays, PoseSolver]:
    return _build_plan(dict(items))


def _build_plan(model_kw: dict[str, Any]) -> tuple[StructureArrays, PoseSolver]:
    low, high = safe_heights(model_kw.get("n_stages", 2), model_kw.get("arm_length", 0.5))
    arrays = scissor_lift(height=0.5 * (low + high), **model_kw).arrays()
    return arrays, PoseSolver(arrays, arrays.node_labels.index("ee"))


def lift_coordinates(
    arrays: StructureArrays, heights: NDArray[np.float64], **model_kw: Any
) -> NDArray[np.float64]:
    """Node coordinates of the lift ``arrays`` at each height, shape (k, n, 3) (m).

    Raises
    ------
    ModelError
        A height outside the safe range, or bad ``n_stages``/``arm_length``.
    """
    n_stages = model_kw.get("n_stages", 2)
    pose = inverse_kinematics(heights, n_stages, model_kw.get("arm_length", 0.5))
    position = lift_positions(
        n_stages,
        pose.half_span,
        pose.stage_height,
        model_kw.get("top", "roller"),
        model_kw.get("segments", 1),
    )
    return np.stack([position[str(name)] for name in arrays.node_labels], axis=1)


def pose_compliance(
    heights: ArrayLike, accept_inaccurate: bool = False, **model_kw: Any
) -> NDArray[np.float64]:
    """6x6 compliance at ``ee`` for each height, shape (k, 6, 6).

    The lift's topology is prepared once per set of keywords (:func:`lift_plan`);
    all poses are solved together by constraint elimination where that pays
    (:class:`msa_core.batch.PoseSolver`); a pose that path does not certify is
    solved on its own by the sparse path, which diagnoses mechanisms and refuses
    an answer above the tolerance (returns it with a warning with
    ``accept_inaccurate``).
    """
    h = np.atleast_1d(np.asarray(heights, float))
    inverse_kinematics(h, model_kw.get("n_stages", 2), model_kw.get("arm_length", 0.5))  # checks
    arrays, solver = lift_plan(**model_kw)
    coords = lift_coordinates(arrays, h, **model_kw)
    return solver.compliance(coords, accept_inaccurate=accept_inaccurate)


def pose_self_weight(
    heights: ArrayLike, gravity: ArrayLike, accept_inaccurate: bool = False, **model_kw: Any
) -> NDArray[np.float64]:
    """Deflection of ``ee`` under the lift's own weight at each height, shape (k, 6) (m, rad).

    All heights solved together (:meth:`msa_core.batch.PoseSolver.solve`).
    """
    h = np.atleast_1d(np.asarray(heights, float))
    arrays, solver = lift_plan(**model_kw)
    poses = solver.solve(
        lift_coordinates(arrays, h, **model_kw),
        np.zeros((arrays.n_nodes, 6)),
        gravity,
        accept_inaccurate=accept_inaccurate,
    )
    return poses.deflections[:, arrays.node_labels.index("ee")]


def map_chunks(
    function: Callable[..., NDArray[np.float64]],
    chunks: Sequence[Any],
    executor: Executor | None = None,
    progress: bool | None = None,
    n_poses: int = 0,
    desc: str = "sweep",
    **kw: Any,
) -> list[NDArray[np.float64]]:
    """``[function(c, **kw) for c in chunks]``, serially or on ``executor``, with a progress bar.

    Parameters
    ----------
    function : callable
        Picklable (a module-level function) when ``executor`` runs other processes.
    chunks : sequence
    executor : concurrent.futures.Executor, optional
        E.g. ``ProcessPoolExecutor`` or a Dask ``Client(...).get_executor()``.
    progress : bool or None
        A tqdm bar over chunks on stderr; None: only for more than
        :data:`PROGRESS_THRESHOLD` poses when stderr is a terminal.
    n_poses : int
        Poses in all chunks (for ``progress=None``).
    desc : str
        The bar's label.
    """
    if progress is None:
        progress = n_poses > PROGRESS_THRESHOLD and sys.stderr.isatty()
    with tqdm(total=len(chunks), desc=desc, unit="chunk", disable=not progress) as bar:
        if executor is None:
            out = []
            for c in chunks:
                out.append(function(c, **kw))
                bar.update()
            return out
        futures = [executor.submit(function, c, **kw) for c in chunks]
        for _ in as_completed(futures):
            bar.update()
        return [f.result() for f in futures]


def sweep(
    heights: ArrayLike | None = None,
    loads: ArrayLike | None = None,
    executor: Executor | None = None,
    chunk_size: int = 1000,
    progress: bool | None = None,
    gravity: ArrayLike | None = None,
    accept_inaccurate: bool = False,
    **model_kw: Any,
) -> SweepResult:
    """End-effector deflections of a lift over heights, for several wrenches.

    Parameters
    ----------
    heights : array_like, shape (k,), optional
        Platform heights (m); default the paper's 30 from 0.1 to 0.9 m.
    loads : array_like, shape (m, 6) or (6,), optional
        Wrenches at ``ee``; default 100 N along x, y and z.
    executor : concurrent.futures.Executor, optional
        Runs chunks of heights in parallel: threads, processes, or a Dask
        cluster through ``distributed.Client(address).get_executor()`` (which
        reuses the results of identical chunks; ``get_executor(pure=False)``
        recomputes them).
    chunk_size : int
        Heights per batched solve (and per task given to the executor); large
        enough that scheduling costs little, small enough to bound memory.
    progress : bool or None
        A tqdm bar over chunks on stderr; None (auto): only for more than
        :data:`PROGRESS_THRESHOLD` heights when stderr is a terminal.
    gravity : array_like, shape (3,), optional
        (m/s²): each deflection adds the lift's self-weight (its material needs a
        density ``rho``), as :meth:`msa_core.Structure.solve` does; default none.
    accept_inaccurate : bool
        Return poses whose estimated error is above the tolerance
        (:data:`msa_core.certificate.TOLERANCE`) with a warning, instead of refusing
        them (as :meth:`msa_core.Structure.compliance`).
    **model_kw
        Keywords of :func:`models.scissor_lift` (n_stages, top, section, ...).

    Raises
    ------
    ModelError
        A bad argument (before any work), a beam without density under gravity, or a
        deflection that overflows.
    InaccurateError
        A pose's estimated error is above the tolerance (named by its index within
        its chunk), unless ``accept_inaccurate``.

    Examples
    --------
    >>> r = sweep()
    >>> r.deflections.shape
    (30, 3, 6)
    """
    h, w = check_sweep(heights, loads, chunk_size, model_kw)
    accept = check_accept(accept_inaccurate)
    g = None if gravity is None else as_vector(gravity, "gravity (m/s²)", 3)
    if g is not None:  # a beam without density is refused before the work
        arrays, _ = lift_plan(**model_kw)
        gravity_loads(arrays, members_of(arrays), g)
    chunks = [h[i : i + chunk_size] for i in range(0, h.size, chunk_size)]
    parts = map_chunks(
        pose_compliance,
        chunks,
        executor,
        progress,
        h.size,
        accept_inaccurate=accept,
        **model_kw,
    )
    compliance = np.concatenate(parts)
    deflections = np.einsum("kab,mb->kma", compliance, w)
    if g is not None:
        own = map_chunks(
            pose_self_weight,
            chunks,
            executor,
            progress,
            h.size,
            desc="self-weight",
            gravity=g,
            accept_inaccurate=accept,
            **model_kw,
        )
        deflections += np.concatenate(own)[:, None, :]
    check_finite_deflections(deflections, h, w)
    return SweepResult(
        h,
        w,
        compliance,
        deflections,
        dict(model_kw),
        None if g is None else (float(g[0]), float(g[1]), float(g[2])),
    )


def check_sweep(
    heights: ArrayLike | None,
    loads: ArrayLike | None,
    chunk_size: object,
    model_kw: dict[str, Any],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Check the arguments of :func:`sweep` before any work; returns its heights and loads.

    Raises
    ------
    ModelError
        Naming the first bad argument.
    """
    if "height" in model_kw:
        raise ModelError("height is not a keyword of a sweep: give the platform heights as heights")
    check_lift_keywords(model_kw)
    check_chunk_size(chunk_size)
    h = sweep_heights(heights, model_kw.get("n_stages", 2), model_kw.get("arm_length", 0.5))
    return h, sweep_loads(loads)
