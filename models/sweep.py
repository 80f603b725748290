"""Sweeps of a lift's end-effector stiffness over platform heights and wrenches."""

from __future__ import annotations

import json
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from msa_core import ModelError
from msa_core.batch import batch_compliance

from .kinematics import inverse_kinematics
from .output import atomic_write
from .scissor import lift_positions, scissor_lift

__all__ = ["PAPER_HEIGHTS", "PAPER_LOADS", "SweepResult", "sweep", "pose_compliance"]

PAPER_HEIGHTS = np.linspace(0.1, 0.9, 30)
"""The paper's 30 platform heights (m)."""
PAPER_LOADS = 100.0 * np.eye(6)[:3]
"""The paper's wrenches: 100 N along x, y and z, shape (3, 6)."""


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
    """

    heights: NDArray[np.float64]
    loads: NDArray[np.float64]
    compliance: NDArray[np.float64]
    deflections: NDArray[np.float64]
    model: dict[str, Any]

    @property
    def magnitudes(self) -> NDArray[np.float64]:
        """|translation| of ``ee`` per height and load (m), shape (k, m)."""
        return np.linalg.norm(self.deflections[..., :3], axis=-1)

    @property
    def stiffness(self) -> NDArray[np.float64]:
        """Cartesian stiffness Kc at ``ee`` per height, shape (k, 6, 6)."""
        return np.linalg.inv(self.compliance)

    def table(self) -> list[dict[str, float]]:
        """One row per height and load: height, load index, deflection and magnitude."""
        rows = []
        names = ("ux", "uy", "uz", "rx", "ry", "rz")
        for k, h in enumerate(self.heights):
            for m in range(len(self.loads)):
                row = {"height": float(h), "load": m}
                row.update(
                    {n: float(v) for n, v in zip(names, self.deflections[k, m], strict=True)}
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
        """Write heights, loads, deflections and compliance as JSON (atomically)."""
        atomic_write(path, json.dumps(self.as_dict(), indent=1))

    def as_dict(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "heights": self.heights.tolist(),
            "loads": self.loads.tolist(),
            "deflections": self.deflections.tolist(),
            "magnitudes": self.magnitudes.tolist(),
            "compliance": self.compliance.tolist(),
        }


def pose_compliance(heights: ArrayLike, **model_kw: Any) -> NDArray[np.float64]:
    """6x6 compliance at ``ee`` for each height, shape (k, 6, 6).

    The lift is built once; all poses are solved together by constraint
    elimination (:func:`msa_core.batch.batch_compliance`). Should a pose not
    be safely positive definite there, every pose is solved one by one by the
    sparse path, which diagnoses mechanisms and warns on ill-conditioning.
    """
    h = np.atleast_1d(np.asarray(heights, float))
    n_stages = model_kw.get("n_stages", 2)
    arm_length = model_kw.get("arm_length", 0.5)
    pose = inverse_kinematics(h, n_stages, arm_length)
    reference = scissor_lift(height=float(h[0]), **model_kw)
    arrays = reference.arrays()
    position = lift_positions(
        n_stages, pose.half_span, pose.stage_height, model_kw.get("top", "roller")
    )
    coords = np.stack([position[name] for name in arrays.node_labels], axis=1)
    batched = batch_compliance(arrays, coords, arrays.node_labels.index("ee"))
    if batched is not None:
        return batched
    return np.array([scissor_lift(height=float(x), **model_kw).compliance("ee") for x in h])


def sweep(
    heights: ArrayLike | None = None,
    loads: ArrayLike | None = None,
    executor: Executor | None = None,
    chunk_size: int = 64,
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
        Runs chunks of heights in parallel (threads, processes, Dask).
    chunk_size : int
        Heights per task given to the executor.
    **model_kw
        Keywords of :func:`models.scissor_lift` (n_stages, top, section, ...).

    Examples
    --------
    >>> r = sweep()
    >>> r.deflections.shape
    (30, 3, 6)
    """
    h = PAPER_HEIGHTS if heights is None else np.atleast_1d(np.asarray(heights, float))
    w = PAPER_LOADS if loads is None else np.atleast_2d(np.asarray(loads, float))
    if h.ndim != 1 or h.size == 0:
        raise ModelError(f"heights must be a non-empty 1-D array, got shape {h.shape}")
    if w.ndim != 2 or w.shape[1] != 6 or not np.all(np.isfinite(w)):
        raise ModelError(f"loads must be finite wrenches of shape (m, 6), got shape {w.shape}")
    if executor is None:
        compliance = pose_compliance(h, **model_kw)
    else:
        chunks = [h[i : i + chunk_size] for i in range(0, h.size, chunk_size)]
        futures = [executor.submit(pose_compliance, c, **model_kw) for c in chunks]
        compliance = np.concatenate([f.result() for f in futures])
    deflections = np.einsum("kab,mb->kma", compliance, w)
    return SweepResult(h, w, compliance, deflections, dict(model_kw))
