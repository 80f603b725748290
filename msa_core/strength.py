"""Stresses along beams and their utilisation (DESIGN.md section 9).

The stresses at the critical fibre come from the shaped sections
(:meth:`msa_core.Section.normal_stress`, :meth:`~msa_core.Section.shear_stress`,
:meth:`~msa_core.Section.von_mises`); utilisation is the largest von Mises
stress over the material's yield strength. The functions here work over beams
and, through leading axes, over poses.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .errors import ModelError
from .members import Members, beam_resultants, material_values, stations, to_local
from .sections import Material, Section

__all__ = [
    "MemberStresses",
    "Utilisation",
    "member_stresses",
    "utilisation",
    "critical_stations",
    "peak_utilisation",
    "yield_strengths",
]


@dataclass(frozen=True)
class MemberStresses:
    """Stresses at the critical fibre along one beam (Pa), at stations ``x`` (m from node i).

    Attributes
    ----------
    x : ndarray, shape (k,)
    normal : ndarray, shape (k,)
        Largest |normal stress| over the section (axial force and biaxial bending).
    shear : ndarray, shape (k,)
        Largest shear stress (torsion plus transverse shear), an upper bound.
    von_mises : ndarray, shape (k,)
        ``sqrt(normal² + 3 shear²)``, an upper bound (exact where the shear vanishes).
    """

    x: NDArray[np.float64]
    normal: NDArray[np.float64]
    shear: NDArray[np.float64]
    von_mises: NDArray[np.float64]


@dataclass(frozen=True)
class Utilisation:
    """Largest von Mises stress over yield of every beam, and where the worst one is.

    Attributes
    ----------
    beams : tuple of str
        Beam labels.
    values : ndarray, shape (b,)
        Utilisation of each beam (1 = yield).
    stations : ndarray, shape (b,)
        Where along each beam it peaks (m from node i).
    von_mises : ndarray, shape (b,)
        The peak von Mises stress of each beam (Pa).
    worst : str
        The beam of the largest utilisation.
    station : float
        Where along it (m from node i).
    value : float
        Its utilisation.
    """

    beams: tuple[str, ...]
    values: NDArray[np.float64]
    stations: NDArray[np.float64]
    von_mises: NDArray[np.float64]
    worst: str
    station: float
    value: float

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: per beam and the worst."""
        return {
            "beams": {
                b: {"utilisation": float(u), "station": float(x), "von_mises": float(s)}
                for b, u, x, s in zip(
                    self.beams, self.values, self.stations, self.von_mises, strict=True
                )
            },
            "worst": {"beam": self.worst, "station": self.station, "utilisation": self.value},
        }


def _stresses(
    properties: Sequence[tuple[Section, Material]],
    property_of: NDArray[np.intp],
    labels: Sequence[str],
    S: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Normal and shear stress at the critical fibre of resultants ``S`` (..., b, k, 6)."""
    sigma = np.empty(S.shape[:-1])
    tau = np.empty(S.shape[:-1])
    for p, (section, _) in enumerate(properties):
        at = np.flatnonzero(property_of == p)
        if not at.size:
            continue
        if section.shape is None:
            raise ModelError(
                f"beam {labels[int(at[0])]!r}: stresses need a shaped section "
                "(Section.circle, Section.tube or Section.rectangle); its section is a bare "
                f"Section(A={section.A:g}, Iy={section.Iy:g}, Iz={section.Iz:g}, J={section.J:g})"
            )
        part = S[..., at, :, :]
        sigma[..., at, :] = section.normal_stress(part[..., 0], part[..., 4], part[..., 5])
        tau[..., at, :] = section.shear_stress(part[..., 3], part[..., 1], part[..., 2])
    return sigma, tau


def yield_strengths(members: Members) -> NDArray[np.float64]:
    """Yield strength of every beam's material (Pa), shape (b,).

    Raises
    ------
    ModelError
        A beam whose material has no yield strength (named).
    """
    values = material_values(
        members,
        "yield_strength",
        "its material has no yield strength; give Material(..., yield_strength=...) in Pa "
        "for its utilisation",
    )
    return values[members.property_of]


def member_stresses(
    members: Members, end_wrenches: NDArray[np.float64], beam: Hashable, points: int = 11
) -> MemberStresses:
    """Stresses at the critical fibre along ``beam`` of a solution (see :class:`MemberStresses`).

    Parameters
    ----------
    members : Members
    end_wrenches : ndarray, shape (c, 2, 6)
        Of the solution.
    beam : str
    points : int
        Evenly spaced stations, ends included (>= 2).

    Raises
    ------
    ModelError
        An unknown beam, bad ``points``, a bare section.
    """
    x, S = members.resultants(end_wrenches, beam, points)
    k = members.index(beam)
    sigma, tau = _stresses(
        members.properties, members.property_of[k : k + 1], members.labels[k : k + 1], S[None]
    )
    return MemberStresses(x, sigma[0], tau[0], np.sqrt(sigma[0] ** 2 + 3 * tau[0] ** 2))


def critical_stations(
    end_i: NDArray[np.float64], load: NDArray[np.float64], L: NDArray[np.float64], points: int
) -> NDArray[np.float64]:
    """Stations where the von Mises stress is evaluated, shape (..., b, points + 2) (m).

    The ``points`` evenly spaced ones, and where each bending moment has its
    extremum inside the beam (its shear vanishes: ``x = −W/w``), clipped to it.
    """
    even = stations(L.reshape(-1), points).reshape(*L.shape, points)
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(load[..., 1:] != 0, -end_i[..., 1:3] / load[..., 1:], 0.0)
    vertex = np.clip(np.nan_to_num(vertex), 0.0, L[..., None])
    return np.concatenate([even, vertex], axis=-1)


def peak_utilisation(
    members: Members,
    end_i: NDArray[np.float64],
    load: NDArray[np.float64],
    L: NDArray[np.float64],
    points: int = 11,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Peak von Mises stress and its station of every beam, over leading pose axes.

    Parameters
    ----------
    members : Members
        Labels and properties of the beams.
    end_i : ndarray, shape (..., b, 6)
        The wrench each beam receives from node i, local axes.
    load : ndarray, shape (..., b, 3)
        Uniform loads (N/m), local axes.
    L : ndarray, shape (..., b)
        Lengths (m).
    points : int

    Returns
    -------
    von_mises : ndarray, shape (..., b)
        (Pa).
    station : ndarray, shape (..., b)
        (m from node i).
    """
    x = critical_stations(end_i, load, L, points)
    S = beam_resultants(end_i, load, x)
    sigma, tau = _stresses(members.properties, members.property_of, members.labels, S)
    vm = np.sqrt(sigma**2 + 3 * tau**2)
    at = np.argmax(vm, axis=-1)[..., None]
    return np.take_along_axis(vm, at, -1)[..., 0], np.take_along_axis(x, at, -1)[..., 0]


def utilisation(
    members: Members, end_wrenches: NDArray[np.float64], points: int = 11
) -> Utilisation:
    """Utilisation of every beam of a solution: max von Mises / yield strength.

    The von Mises stress (an upper bound, :meth:`msa_core.Section.von_mises`) is
    evaluated at ``points`` evenly spaced stations and where each bending moment
    peaks inside the beam.

    Raises
    ------
    ModelError
        No beams, bad ``points``, a bare section, a material without a yield strength.
    """
    if not members.labels:
        raise ModelError("the structure has no beams to be utilised")
    fy = yield_strengths(members)
    end_i = to_local(members.rotation, end_wrenches[members.conn, 0])
    vm, x = peak_utilisation(members, end_i, members.load, members.length, points)
    values = vm / fy
    worst = int(np.argmax(values))
    return Utilisation(
        members.labels, values, x, vm, members.labels[worst], float(x[worst]), float(values[worst])
    )
