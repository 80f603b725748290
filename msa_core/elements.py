"""Element formulas as pure vectorised functions.

Every function takes arrays over ``m`` elements and returns arrays with a
leading axis ``m``. DOF order of a node: ``[ux, uy, uz, rx, ry, rz]``; of a
two-node element: node i then node j.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "beam_local_stiffness",
    "beam_rotations",
    "to_global",
    "orthonormal_frames",
    "rigid_transfer",
]

_BENDING = np.array(
    [
        [12.0, 6.0, -12.0, 6.0],
        [6.0, 4.0, -6.0, 2.0],
        [-12.0, -6.0, 12.0, -6.0],
        [6.0, 2.0, -6.0, 4.0],
    ]
)
# Powers of L dividing each entry of the bending block (EI/L³ · [12, 6L, ...]).
_BENDING_POWER = np.array([[3, 2, 3, 2], [2, 1, 2, 1], [3, 2, 3, 2], [2, 1, 2, 1]])
# Local DOFs of bending in the x-y plane (v, θz) and in the x-z plane (w, θy); in
# the x-z plane a positive θy lowers w, hence the sign flip.
_AXIAL = np.array([0, 6])
_TORSION = np.array([3, 9])
_XY = np.array([1, 5, 7, 11])
_XZ = np.array([2, 4, 8, 10])
_XZ_SIGN = np.array([1.0, -1.0, 1.0, -1.0])


def _properties(*values: ArrayLike) -> list[NDArray[np.float64]]:
    """Beam properties broadcast together as arrays of shape (m,) (a scalar is one beam)."""
    return [np.atleast_1d(x) for x in np.broadcast_arrays(*(np.asarray(v, float) for v in values))]


def beam_local_stiffness(
    E: ArrayLike,
    G: ArrayLike,
    A: ArrayLike,
    Iy: ArrayLike,
    Iz: ArrayLike,
    J: ArrayLike,
    L: ArrayLike,
) -> NDArray[np.float64]:
    """Local 12x12 stiffness of 3D Euler–Bernoulli beams (no shear deformation).

    The blocks K11, K12, K21 = K12ᵀ, K22 of Przemieniecki, *Theory of Matrix
    Structural Analysis* (1968), eq. 5.116, which are the paper's section III
    matrices with the standard signs of K12.

    Parameters
    ----------
    E, G : array_like, shape (m,)
        Young's and shear moduli (Pa).
    A, Iy, Iz, J : array_like, shape (m,)
        Area (m²), second moments about local y and z, torsion constant (m⁴).
    L : array_like, shape (m,)
        Lengths (m).

    Returns
    -------
    ndarray, shape (m, 12, 12)
        Stiffness in the local axes, DOFs ``[u v w θx θy θz]`` of end i then j.
    """
    E, G, A, Iy, Iz, J, L = _properties(E, G, A, Iy, Iz, J, L)
    m = len(L)
    k = np.zeros((m, 12, 12))
    axial = E * A / L
    torsion = G * J / L
    pair = np.array([[1.0, -1.0], [-1.0, 1.0]])
    k[np.ix_(np.arange(m), _AXIAL, _AXIAL)] = axial[:, None, None] * pair
    k[np.ix_(np.arange(m), _TORSION, _TORSION)] = torsion[:, None, None] * pair
    scale = L.reshape(m, 1, 1) ** _BENDING_POWER
    k[np.ix_(np.arange(m), _XY, _XY)] = (E * Iz).reshape(m, 1, 1) * _BENDING / scale
    flip = np.outer(_XZ_SIGN, _XZ_SIGN)
    k[np.ix_(np.arange(m), _XZ, _XZ)] = (E * Iy).reshape(m, 1, 1) * _BENDING * flip / scale
    return k


def beam_end_stiffness(
    E: ArrayLike,
    G: ArrayLike,
    A: ArrayLike,
    Iy: ArrayLike,
    Iz: ArrayLike,
    J: ArrayLike,
    L: ArrayLike,
) -> NDArray[np.float64]:
    """K22 of :func:`beam_local_stiffness`: the stiffness of end j with end i clamped.

    Parameters and units as for :func:`beam_local_stiffness`.

    Returns
    -------
    ndarray, shape (m, 6, 6)
        In the local axes, DOFs ``[u v w θx θy θz]`` of end j.
    """
    E, G, A, Iy, Iz, J, L = _properties(E, G, A, Iy, Iz, J, L)
    k = np.zeros((len(L), 6, 6))
    k[:, 0, 0] = E * A / L
    k[:, 3, 3] = G * J / L
    for bend, shear, rotation, sign in ((E * Iz, 1, 5, -1.0), (E * Iy, 2, 4, 1.0)):
        k[:, shear, shear] = 12 * bend / L**3
        k[:, shear, rotation] = k[:, rotation, shear] = sign * 6 * bend / L**2
        k[:, rotation, rotation] = 4 * bend / L
    return k


def orthonormal_frames(axis: ArrayLike) -> NDArray[np.float64]:
    """Right-handed frames ``[a b c]`` (columns) whose first axis is the unit ``a``.

    Parameters
    ----------
    axis : array_like, shape (m, 3)
        Unit vectors.

    Returns
    -------
    ndarray, shape (m, 3, 3)
        Rotations whose columns are ``a``, ``b``, ``c`` with ``a × b = c``.
    """
    a = np.atleast_2d(np.asarray(axis, float))
    helper = np.eye(3)[np.argmin(np.abs(a), axis=1)]
    b = np.cross(a, helper)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    c = np.cross(a, b)
    return np.stack([a, b, c], axis=2)


def beam_rotations(
    pi: ArrayLike, pj: ArrayLike, orientation: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Local-to-global rotations of beams, OpenSees' ``vecxz`` convention.

    ``ex = (pj − pi)/L``; ``ez`` = the part of ``orientation`` orthogonal to
    ``ex``, normalised; ``ey = ez × ex``.

    Parameters
    ----------
    pi, pj : array_like, shape (m, 3)
        End coordinates (m).
    orientation : array_like, shape (m, 3)
        Orientation vectors, not parallel to the beams.

    Returns
    -------
    R : ndarray, shape (m, 3, 3)
        Columns ``ex ey ez`` in global coordinates.
    L : ndarray, shape (m,)
        Lengths (m).
    """
    d = np.asarray(pj, float) - np.asarray(pi, float)
    L = np.linalg.norm(d, axis=-1)
    ex = d / L[:, None]
    v = np.asarray(orientation, float)
    ez = v - np.sum(v * ex, axis=-1, keepdims=True) * ex
    ez /= np.linalg.norm(ez, axis=-1, keepdims=True)
    ey = np.cross(ez, ex)
    return np.stack([ex, ey, ez], axis=-1), L


def to_global(k_local: NDArray[np.float64], R: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotate element matrices to global axes: ``T K Tᵀ`` with ``T = blockdiag(R, R, …)``.

    Parameters
    ----------
    k_local : ndarray, shape (m, 3b, 3b)
        Matrices made of b x b blocks of 3 x 3.
    R : ndarray, shape (m, 3, 3)
        Local-to-global rotations (columns are the local axes).
    """
    m, n, _ = k_local.shape
    T = np.zeros((m, n, n))
    for block in range(n // 3):
        T[:, 3 * block : 3 * block + 3, 3 * block : 3 * block + 3] = R
    return T @ k_local @ T.transpose(0, 2, 1)


def rigid_transfer(r: ArrayLike) -> NDArray[np.float64]:
    """Rigid-body transfer ``D = [[I, −[r]ₓ], [0, I]]`` with ``t_j = D t_i``.

    Parameters
    ----------
    r : array_like, shape (m, 3)
        Lever arms ``pj − pi`` (m).

    Returns
    -------
    ndarray, shape (m, 6, 6)
    """
    r = np.atleast_2d(np.asarray(r, float))
    m = r.shape[0]
    skew = np.zeros((m, 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -r[:, 2], r[:, 1], -r[:, 0]
    skew -= skew.transpose(0, 2, 1)
    d = np.tile(np.eye(6), (m, 1, 1))
    d[:, :3, 3:] = -skew
    return d


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise a × b of (m, 3) arrays (np.cross costs tens of µs a call on small arrays)."""
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def carry(t: NDArray[np.float64], lever: NDArray[np.float64]) -> NDArray[np.float64]:
    """Deflections ``t`` (m, 6) carried rigidly by ``lever`` (m, 3): ``D(lever) t``.

    The same as ``rigid_transfer(lever) @ t`` without forming the matrices.
    """
    return np.concatenate([t[:, :3] + _cross(t[:, 3:], lever), t[:, 3:]], axis=1)


def about(w: NDArray[np.float64], lever: NDArray[np.float64]) -> NDArray[np.float64]:
    """Wrenches ``w`` (m, 6) acting at ``lever`` (m, 3) from a point, about that point:
    ``D(lever)ᵀ w`` (forces unchanged, moments plus ``lever × F``)."""
    return np.concatenate([w[:, :3], w[:, 3:] + _cross(lever, w[:, :3])], axis=1)
