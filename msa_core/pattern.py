"""Matrices assembled on a fixed sparsity pattern, and their factorisations.

A structure's tangent changes its values at every Newton iteration but never
its pattern: each element's entries land on the reduced coordinates its node
maps name, whatever the pose. :class:`Pattern` finds where every triplet goes
once; each assembly is then one ``bincount`` of the values (duplicates summed),
into a dense array for small systems (a Cholesky there beats any sparse
set-up) or into the data of a CSC array whose indices are made once.
:class:`Factor` factorises either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

__all__ = ["Pattern", "Factor", "DENSE_TANGENT"]

DENSE_TANGENT = 600
"""Most coordinates assembled and factorised densely."""


@dataclass(frozen=True)
class Pattern:
    """Where each triplet of an (r, r) matrix goes.

    Attributes
    ----------
    size : int
        r.
    slot : ndarray, shape (t,)
        Each triplet's position: in the raveled dense array, or in the CSC data;
        ``n_slots`` (one past the last) for a triplet on the padding row or
        column ``r``, which is dropped.
    n_slots : int
    indices, indptr : ndarray or None
        The CSC structure (None where dense).
    """

    size: int
    slot: NDArray[np.intp]
    n_slots: int
    indices: NDArray[np.int32] | None
    indptr: NDArray[np.int32] | None

    @classmethod
    def of(cls, rows: NDArray[np.intp], columns: NDArray[np.intp], r: int) -> Pattern:
        """The pattern of triplets at ``rows``, ``columns`` (t,) of an (r, r) matrix; index
        ``r`` pads (the triplet is dropped)."""
        rows, columns = rows.ravel(), columns.ravel()
        kept = (rows < r) & (columns < r)
        if r <= DENSE_TANGENT:
            slot = np.where(kept, rows * r + columns, r * r)
            return cls(r, slot.astype(np.intp), r * r, None, None)
        key = columns[kept].astype(np.int64) * r + rows[kept]
        unique, inverse = np.unique(key, return_inverse=True)
        slot = np.full(len(rows), len(unique), np.intp)
        slot[kept] = inverse.ravel()
        indptr = np.searchsorted(unique // r, np.arange(r + 1)).astype(np.int32)
        return cls(r, slot, len(unique), (unique % r).astype(np.int32), indptr)

    @property
    def dense(self) -> bool:
        """Whether matrices of this pattern are dense arrays."""
        return self.indices is None

    def assemble(self, values: NDArray[np.float64]) -> NDArray[np.float64] | sp.csc_array:
        """The matrix whose triplets have ``values`` (t,): dense (r, r), or CSC."""
        data = np.bincount(self.slot, values, minlength=self.n_slots + 1)[: self.n_slots]
        data = data.astype(float, copy=False)  # (an empty bincount is of integers)
        r = self.size
        if self.indices is None:
            return data.reshape(r, r)
        return sp.csc_array((data, self.indices, self.indptr), shape=(r, r))


class Factor:
    """A factorised symmetric matrix, dense or sparse: Cholesky where it is positive
    definite, else LU with pivoting (an unstable tangent is indefinite).

    Raises
    ------
    numpy.linalg.LinAlgError
        The matrix is exactly singular, or not finite.
    """

    def __init__(self, K: NDArray[np.float64] | sp.csc_array):
        self.positive = False
        if isinstance(K, np.ndarray):
            if not np.all(np.isfinite(K)):
                raise np.linalg.LinAlgError("the matrix is not finite")
            try:
                self._cho = scipy.linalg.cho_factor(K, check_finite=False)
                self.positive = True
            except np.linalg.LinAlgError:
                self._lu = scipy.linalg.lu_factor(K, check_finite=False)
                if not np.all(np.diag(self._lu[0])):
                    raise np.linalg.LinAlgError("the matrix is exactly singular") from None
        else:
            try:
                self._splu = spla.splu(K)
            except RuntimeError as err:
                raise np.linalg.LinAlgError(str(err)) from err

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``K⁻¹ b`` for ``b`` (r,) or (r, k)."""
        if hasattr(self, "_splu"):
            return np.asarray(self._splu.solve(np.ascontiguousarray(b)))
        if self.positive:
            return np.asarray(scipy.linalg.cho_solve(self._cho, b, check_finite=False))
        return np.asarray(scipy.linalg.lu_solve(self._lu, b, check_finite=False))
