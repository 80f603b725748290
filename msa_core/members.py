"""Beams as members: uniform loads, fixed-end forces and section resultants (DESIGN.md section 9).

A beam under a uniform load ``w`` (N/m, local axes) enters the engine as its
consistent equivalent nodal loads, minus the fixed-end forces of
:func:`beam_fixed_end_forces`; its end wrenches are those of its deformation
plus the fixed-end forces. Along the beam the resultants
``[N, Vy, Vz, T, My, Mz]`` then follow exactly from the end wrench at node i
and ``w`` (:func:`beam_resultants`): linear in x for N, V and T, quadratic for M.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .elements import _AXIAL, _XY, _XZ, _XZ_SIGN, beam_rotations
from .errors import ModelError, shown
from .sections import Material, Section

if TYPE_CHECKING:
    from .arrays import StructureArrays

__all__ = [
    "beam_fixed_end_forces",
    "beam_resultants",
    "Members",
    "NO_MEMBERS",
    "members_of",
    "gravity_loads",
    "material_values",
    "stations",
    "to_local",
]

# Fixed-end forces of a uniform load per unit w·L: the shares of the two ends, and the end
# moments (× L) in the x-y plane (v, θz of end i then j); in the x-z plane θy flips sign.
_FIXED_BENDING = np.array([-1 / 2, -1 / 12, -1 / 2, 1 / 12])
_FIXED_BENDING_POWER = np.array([0, 1, 0, 1])
_FIXED_AXIAL = np.array([-1 / 2, -1 / 2])


def beam_fixed_end_forces(w: ArrayLike, L: ArrayLike) -> NDArray[np.float64]:
    """Fixed-end forces of beams clamped at both ends under uniform loads.

    The wrenches the two clamped ends exert on the beam (the negative of the
    consistent equivalent nodal loads, from the cubic Hermite interpolation of
    bending and the linear one of stretching; Przemieniecki, *Theory of Matrix
    Structural Analysis*, 1968, section 12.1): axial ``−wx·L/2`` at each end; in
    the x-y plane ``−wy·L/2`` at each end and the end moments ``Mz = ∓wy·L²/12``;
    in the x-z plane the same with ``wz`` and ``My = ±wz·L²/12`` (a positive θy
    lowers w). No torque.

    Parameters
    ----------
    w : array_like, shape (m, 3)
        Uniform loads per length ``[wx, wy, wz]`` (N/m), local axes.
    L : array_like, shape (m,)
        Lengths (m).

    Returns
    -------
    ndarray, shape (m, 12)
        ``[Fx, Fy, Fz, Mx, My, Mz]`` at end i then end j (N, N·m), local axes.

    Examples
    --------
    >>> beam_fixed_end_forces([[0.0, -120.0, 0.0]], [1.0])[0, [1, 5, 7, 11]]
    array([ 60.,  10.,  60., -10.])
    """
    w = np.atleast_2d(np.asarray(w, float))
    L = np.atleast_1d(np.asarray(L, float))
    out = np.zeros((len(L), 12))
    total = w * L[:, None]  # (m, 3)
    scale = L[:, None] ** _FIXED_BENDING_POWER
    out[:, _AXIAL] = total[:, :1] * _FIXED_AXIAL
    out[:, _XY] = total[:, 1:2] * _FIXED_BENDING * scale
    out[:, _XZ] = total[:, 2:3] * _FIXED_BENDING * _XZ_SIGN * scale
    return out


def beam_resultants(end_i: ArrayLike, w: ArrayLike, x: ArrayLike) -> NDArray[np.float64]:
    """Section resultants ``[N, Vy, Vz, T, My, Mz]`` along beams (DESIGN.md section 9).

    The wrench that the part of the beam beyond station x exerts on the part
    before it, about the section's centroid, local axes; from the equilibrium
    of the part ``[0, x]`` under the end wrench ``W`` it receives from node i and
    the uniform load ``w``: ``N = −Wx − wx·x``, ``Vy = −Wy − wy·x``,
    ``Vz = −Wz − wz·x``, ``T = −Mx``, ``My = −My_i − x·Wz − wz·x²/2``,
    ``Mz = −Mz_i + x·Wy + wy·x²/2``. N > 0 is tension.

    Parameters
    ----------
    end_i : array_like, shape (..., 6)
        The wrench each beam receives from node i (N, N·m), local axes, about node i.
    w : array_like, shape (..., 3)
        Uniform loads per length (N/m), local axes.
    x : array_like, shape (..., k)
        Stations (m from node i).

    Returns
    -------
    ndarray, shape (..., k, 6)

    Examples
    --------
    A cantilever of length 2 clamped at node j, loaded by 10 N/m along −z:
    node i, the free end, gives nothing; at the root ``Vz = −wz·L`` and
    ``My = −wz·L²/2``.

    >>> beam_resultants(np.zeros(6), [0.0, 0.0, -10.0], [2.0])[0, [2, 4]]
    array([20., 20.])
    """
    W = np.asarray(end_i, float)[..., None, :]
    w = np.asarray(w, float)[..., None, :]
    x = np.asarray(x, float)[..., :, None]
    S = np.empty(np.broadcast_shapes(W.shape, w[..., :1].shape, x.shape)[:-1] + (6,))
    S[..., :3] = -W[..., :3] - w * x
    S[..., 3] = -W[..., 3]
    S[..., 4] = -W[..., 4] - x[..., 0] * W[..., 2] - w[..., 2] * x[..., 0] ** 2 / 2
    S[..., 5] = -W[..., 5] + x[..., 0] * W[..., 1] + w[..., 1] * x[..., 0] ** 2 / 2
    return S


def to_local(R: NDArray[np.float64], W: NDArray[np.float64]) -> NDArray[np.float64]:
    """Wrenches ``W`` (..., 6), or vectors (..., 3), from global to the local axes of
    rotations ``R`` (..., 3, 3)."""
    pairs = W.reshape(*W.shape[:-1], -1, 3)
    return np.einsum("...ji,...kj->...ki", R, pairs).reshape(W.shape)


def stations(L: NDArray[np.float64], points: int) -> NDArray[np.float64]:
    """``points`` evenly spaced stations on each beam, shape (m, points) (m from node i).

    Raises
    ------
    ModelError
        ``points`` is not an integer >= 2.
    """
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise ModelError(
            f"points must be an integer >= 2 (stations along a beam), got {shown(points)}"
        )
    return L[:, None] * np.linspace(0.0, 1.0, int(points))


@dataclass(frozen=True)
class Members:
    """The beams of a structure as members: geometry, properties and uniform loads.

    Attributes
    ----------
    labels : tuple of str
        Beam labels, in the order of the beam arrays.
    conn : ndarray, shape (b,)
        Their connection indices.
    ends : ndarray, shape (b, 2)
        Node indices of end i and end j.
    rotation : ndarray, shape (b, 3, 3)
        Local-to-global rotations, columns ``ex ey ez``.
    length : ndarray, shape (b,)
        (m).
    load : ndarray, shape (b, 3)
        Uniform load per length ``[wx, wy, wz]`` (N/m), local axes.
    properties : tuple of (Section, Material)
        The distinct section and material pairs.
    property_of : ndarray, shape (b,)
        Index in ``properties`` of each beam's pair.
    """

    labels: tuple[str, ...]
    conn: NDArray[np.intp]
    ends: NDArray[np.intp]
    rotation: NDArray[np.float64]
    length: NDArray[np.float64]
    load: NDArray[np.float64]
    properties: tuple[tuple[Section, Material], ...]
    property_of: NDArray[np.intp]
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {c: k for k, c in enumerate(self.labels)})

    def index(self, beam: Hashable) -> int:
        """Index of the beam labelled ``beam``.

        Raises
        ------
        ModelError
            No beam of that label.
        """
        try:
            return self._index[beam]  # type: ignore[index]
        except (KeyError, TypeError):
            raise ModelError(f"unknown beam {shown(beam)}") from None

    def loaded(self, load: NDArray[np.float64]) -> Members:
        """These members under uniform loads ``load`` (b, 3) (N/m, local axes)."""
        return replace(self, load=load)

    def fixed_end(self) -> NDArray[np.float64]:
        """Fixed-end forces of the loads in global axes, about each end node, shape (b, 2, 6)."""
        local = beam_fixed_end_forces(self.load, self.length).reshape(-1, 4, 3)
        return np.einsum("bij,bkj->bki", self.rotation, local).reshape(-1, 2, 6)

    def total_load(self) -> NDArray[np.float64]:
        """Resultant force of each beam's load (N), global axes, shape (b, 3); it acts at
        the beam's midpoint."""
        return np.einsum("bij,bj->bi", self.rotation, self.load) * self.length[:, None]

    def end_i(self, end_wrenches: NDArray[np.float64]) -> NDArray[np.float64]:
        """The wrench each beam receives from node i, local axes, shape (b, 6), of the
        connection end wrenches (c, 2, 6) of a solution."""
        return to_local(self.rotation, end_wrenches[self.conn, 0])

    def resultants(
        self, end_wrenches: NDArray[np.float64], beam: Hashable, points: int
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Stations (points,) and resultants (points, 6) along ``beam`` (see
        :meth:`msa_core.Solution.member_forces`)."""
        k = self.index(beam)
        x = stations(self.length[k : k + 1], points)[0]
        W = to_local(self.rotation[k], end_wrenches[self.conn[k], 0])
        return x, beam_resultants(W, self.load[k], x)

    def sections(self) -> list[tuple[Section, Material, NDArray[np.intp]]]:
        """Each distinct (section, material) pair with the indices of its beams."""
        return [
            (s, m, np.flatnonzero(self.property_of == k))
            for k, (s, m) in enumerate(self.properties)
        ]


NO_MEMBERS = Members(
    (),
    np.zeros(0, np.intp),
    np.zeros((0, 2), np.intp),
    np.zeros((0, 3, 3)),
    np.zeros(0),
    np.zeros((0, 3)),
    (),
    np.zeros(0, np.intp),
)
"""A structure without beams."""


def members_of(arrays: StructureArrays) -> Members:
    """The beams of ``arrays`` as unloaded :class:`Members`."""
    b = arrays.beams
    R, L = beam_rotations(arrays.coords[b.ends[:, 0]], arrays.coords[b.ends[:, 1]], b.orientation)
    labels = tuple(arrays.connection_labels[c] for c in b.conn)
    return Members(labels, b.conn, b.ends, R, L, np.zeros((len(L), 3)), b.properties, b.property_of)


def material_values(members: Members, attribute: str, missing: str) -> NDArray[np.float64]:
    """Each distinct (section, material) pair's material ``attribute`` (p,), e.g. ``"rho"``.

    Raises
    ------
    ModelError
        A material without it (None), naming its first beam: ``"beam 'b': " + missing``.
    """
    values = np.zeros(len(members.properties))
    for p, (_, material) in enumerate(members.properties):
        value = getattr(material, attribute)
        if value is None:
            first = members.labels[int(np.flatnonzero(members.property_of == p)[0])]
            raise ModelError(f"beam {first!r}: {missing}")
        values[p] = value
    return values


def gravity_loads(
    arrays: StructureArrays, members: Members, gravity: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Self-weight: point masses' weight at their nodes and each beam's ``ρ·A·g`` per length.

    Parameters
    ----------
    arrays : StructureArrays
    members : Members
        Of ``arrays``.
    gravity : ndarray, shape (3,)
        Acceleration of gravity (m/s²), global frame, e.g. ``(0, 0, −9.81)``.

    Returns
    -------
    nodal : ndarray, shape (n, 6)
        ``m·g`` on the translations of each node that carries point masses (N).
    per_length : ndarray, shape (b, 3)
        Each beam's weight per length (N/m), global axes (:func:`to_local` turns it
        into a beam's uniform load). Rigid links and joints are massless.

    Raises
    ------
    ModelError
        A beam whose material has no density (``Material(..., rho=None)``): named.
        ``rho=0`` is how a user says a beam weighs nothing.
    """
    rho = material_values(
        members,
        "rho",
        "its material has no density, so it has no self-weight under gravity; give "
        "Material(..., rho=...) in kg/m³ (rho=0 for a beam that weighs nothing)",
    )
    area = np.array([s.A for s, _ in members.properties])
    per_length = (rho * area)[members.property_of][:, None] * gravity  # (b, 3) global
    nodal = np.zeros((arrays.n_nodes, 6))
    np.add.at(nodal[:, :3], arrays.masses.node, arrays.masses.mass[:, None] * gravity)
    return nodal, per_length
