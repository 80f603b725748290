"""Member forces, stresses and self-weight (issue 18, DESIGN.md section 9) against closed forms.

Closed forms of beam statics read like a spec: a cantilever under a tip load
and under its own weight, torsion and tension, a two-span beam, a portal frame.
Each case runs on both ways of imposing the constraints (elimination and
Lagrange multipliers). Tolerance RTOL = 1e-9: the closed forms are exact for
Euler-Bernoulli beams with consistent fixed-end forces, so only round-off of
small systems separates them (measured about 1e-13).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import models
from msa_core import Material, ModelError, Section, Structure

RTOL = 1e-9
G_EARTH = np.array([0.0, 0.0, -9.81])
STEEL = Material(E=210e9, G=81e9, rho=7850.0, yield_strength=250e6)
ROUND = Section.circle(0.03)
METHODS = ["elimination", "lagrange"]
N, VY, VZ, T, MY, MZ = range(6)


def weight_per_length(section: Section = ROUND, material: Material = STEEL) -> float:
    return float(material.rho * section.A * 9.81)


def cantilever(
    length: float = 2.0,
    section: Section = ROUND,
    material: Material = STEEL,
    orientation=(0.0, 0.0, 1.0),
) -> Structure:
    """Along global x, clamped at x = 0; with orientation +z the local axes are the global
    ones (ez = +z, ey = ez × ex = +y)."""
    s = Structure()
    s.add_node("root", (0.0, 0.0, 0.0))
    s.add_node("tip", (length, 0.0, 0.0))
    s.add_beam(
        "root", "tip", section=section, material=material, orientation=orientation, name="arm"
    )
    s.add_support("root")
    return s


@pytest.mark.parametrize("method", METHODS)
def test_cantilever_under_a_tip_load(method):
    """Tip loads along y and z: V = P all along, M linear, zero at the tip."""
    L, Pz, Py = 2.0, -100.0, 40.0
    sol = cantilever(L).solve({"tip": [0, Py, Pz, 0, 0, 0]}, method=method)
    x, S = sol.member_forces("arm", points=5)
    assert_allclose(x, np.linspace(0, L, 5), rtol=RTOL)
    # The part beyond x carries the tip load; it exerts the load on the part before x,
    # moved to the section: force (Py, Pz), moment (L − x) ex × P.
    assert_allclose(S[:, VY], Py, rtol=RTOL)
    assert_allclose(S[:, VZ], Pz, rtol=RTOL)
    assert_allclose(S[:, MY], -(L - x) * Pz, rtol=RTOL, atol=RTOL * abs(Pz) * L)
    assert_allclose(S[:, MZ], (L - x) * Py, rtol=RTOL, atol=RTOL * abs(Py) * L)
    assert_allclose(S[:, [N, T]], 0.0, atol=RTOL * abs(Pz))
    # Root value is minus the end wrench from node i (local = global here), mid-span half.
    assert_allclose(S[0], -sol.wrench("arm")[0], rtol=RTOL, atol=1e-12)
    assert_allclose(S[2, MY], -L / 2 * Pz, rtol=RTOL)


@pytest.mark.parametrize("method", METHODS)
def test_cantilever_under_its_own_weight(method):
    """w = ρAg along −z: Vz(x) = −w (L − x), My(x) = w (L − x)²/2."""
    L = 2.0
    w = weight_per_length()
    sol = cantilever(L).solve({}, method=method, gravity=G_EARTH)
    x, S = sol.member_forces("arm", points=11)
    # The part beyond x weighs w (L − x) and acts on the part before x through the section.
    assert_allclose(S[:, VZ], -w * (L - x), rtol=RTOL, atol=RTOL * w * L)
    assert_allclose(S[:, MY], w * (L - x) ** 2 / 2, rtol=RTOL, atol=RTOL * w * L**2)
    assert_allclose(S[0, MY], w * L**2 / 2, rtol=RTOL)  # root
    assert_allclose(S[5, MY], w * L**2 / 8, rtol=RTOL)  # mid-span
    assert_allclose(S[5, VZ], -w * L / 2, rtol=RTOL)
    assert_allclose(sol.reaction("root")[[2, 4]], [w * L, -w * L**2 / 2], rtol=RTOL)


@pytest.mark.parametrize("method", METHODS)
def test_hanging_bar_tension_and_torsion(method):
    """A vertical bar hanging from its top, a tip weight P and a torque Mt at its foot:
    N(x) = P + w (L − x) (tension), T = Mt along the whole bar."""
    L, P, Mt = 1.5, 300.0, 12.0
    s = Structure()
    s.add_node("top", (0.0, 0.0, 0.0))
    s.add_node("foot", (0.0, 0.0, -L))
    s.add_beam("top", "foot", section=ROUND, material=STEEL, orientation=(1, 0, 0), name="bar")
    s.add_support("top")
    sol = s.solve({"foot": [0, 0, -P, 0, 0, -Mt]}, method=method, gravity=G_EARTH)
    x, S = sol.member_forces("bar", points=7)
    w = weight_per_length()
    assert_allclose(S[:, N], P + w * (L - x), rtol=RTOL)
    # ex = −z: the torque −Mt about z is +Mt about ex.
    assert_allclose(S[:, T], Mt, rtol=RTOL)
    assert_allclose(S[:, [VY, VZ, MY, MZ]], 0.0, atol=RTOL * P)


def two_span(L: float = 3.0) -> Structure:
    """A continuous beam on three pins (x = 0, L, 2L), in the x-z plane."""
    s = Structure()
    s.add_nodes(["a", "b", "c"], [(0, 0, 0), (L, 0, 0), (2 * L, 0, 0)])
    s.add_beams(
        ["a", "b"],
        ["b", "c"],
        section=ROUND,
        material=STEEL,
        orientation=(0, 0, 1),
        names=["left", "right"],
    )
    for node in "abc":
        s.add_support(node, kind="revolute", axis=(0, 1, 0), name=f"pin {node}")
    return s


@pytest.mark.parametrize("method", METHODS)
def test_two_span_beam_under_self_weight(method):
    """Continuous beam of two equal spans under uniform w: reactions 3wL/8, 10wL/8, 3wL/8;
    hogging moment wL²/8 over the middle support; peak sagging 9wL²/128 at 3L/8."""
    L = 3.0
    w = weight_per_length()
    sol = two_span(L).solve({}, method=method, gravity=G_EARTH)
    reactions = [sol.reaction(n)[2] for n in "abc"]
    assert_allclose(reactions, [3 * w * L / 8, 10 * w * L / 8, 3 * w * L / 8], rtol=RTOL)
    x, S = sol.member_forces("left", points=9)
    # My > 0 here is hogging (the part beyond pulls the top fibre, z up, in tension).
    assert_allclose(S[-1, MY], w * L**2 / 8, rtol=RTOL)
    assert_allclose(S[3, MY], -9 * w * L**2 / 128, rtol=RTOL)  # x = 3L/8
    assert_allclose(S[:, MY], -(3 * w * L / 8) * x + w * x**2 / 2, rtol=RTOL, atol=RTOL * w * L**2)
    _, right = sol.member_forces("right", points=9)
    assert_allclose(right[0, MY], w * L**2 / 8, rtol=RTOL)


def portal(
    span: float = 4.0,
    height: float = 3.0,
    column: Section = ROUND,
    girder: Section = ROUND,
    material: Material = STEEL,
) -> Structure:
    """Fixed-base portal frame in the x-z plane: columns a-b and d-c, girder b-c."""
    s = Structure()
    s.add_nodes(["a", "b", "c", "d"], [(0, 0, 0), (0, 0, height), (span, 0, height), (span, 0, 0)])
    s.add_beams(
        ["a", "d"],
        ["b", "c"],
        section=column,
        material=material,
        orientation=(0, 1, 0),
        names=["left", "right"],
    )
    s.add_beam("b", "c", section=girder, material=material, orientation=(0, 1, 0), name="girder")
    s.add_support("a", name="base a")
    s.add_support("d", name="base d")
    return s


@pytest.mark.parametrize("method", METHODS)
def test_portal_frame_under_gravity(method):
    """Fixed-base portal, self-weight: symmetry and statics fix the column forces exactly,
    and the girder's moment is its simply supported parabola less the end moment.

    Closed form without axial shortening (Kleinlogel's frame, fixed bases, uniform load
    w on the girder, k = (I_g/span)/(I_c/height)): girder end moment wL²/(6(k + 2)),
    base moment wL²/(12(k + 2)), thrust wL²/(4h(k + 2)). Axial shortening of the columns
    is equal on both sides (symmetry) and does not change it; the girder's own is
    resisted by the columns' sway stiffness only: its effect falls as 1/A (measured
    2.3e-5 of the thrust at the real area, 2.3e-10 with areas 1e5 times larger, which
    keep the condition below the ill-conditioning warning).
    """
    L, h = 4.0, 3.0
    stiff = Section(A=ROUND.A * 1e5, Iy=ROUND.Iy, Iz=ROUND.Iz, J=ROUND.J)
    heavy = Material(E=STEEL.E, G=STEEL.G, rho=STEEL.rho / 1e5)  # the weight of ROUND
    s = portal(L, h, stiff, stiff, heavy)
    sol = s.solve({}, method=method, gravity=G_EARTH)
    w = weight_per_length()
    k = (ROUND.Iy / L) / (ROUND.Iy / h)
    # Columns: half of everything above each base, plus their own weight, in compression.
    _, left = sol.member_forces("left", points=3)
    assert_allclose(left[:, N], -(w * L / 2 + w * h * np.array([1.0, 0.5, 0.0])), rtol=RTOL)
    thrust, end, base = (
        w * L**2 / (4 * h * (k + 2)),
        w * L**2 / (6 * (k + 2)),
        w * L**2 / (12 * (k + 2)),
    )
    assert_allclose(abs(sol.reaction("a")[0]), thrust, rtol=RTOL)
    assert_allclose(sol.reaction("a")[0], -sol.reaction("d")[0], rtol=RTOL)
    assert_allclose(abs(sol.reaction("a")[4]), base, rtol=RTOL)
    x, girder = sol.member_forces("girder", points=5)
    assert_allclose(abs(girder[[0, -1], MZ]), end, rtol=RTOL)
    # Along the girder: M(x) = M(0) + the simply supported parabola, exactly by statics
    # (local y is global −z: the load is +wy, and sagging is Mz < 0).
    parabola = w * x * (L - x) / 2
    assert_allclose(girder[:, MZ] - girder[0, MZ], -parabola, rtol=RTOL, atol=RTOL * w * L**2)


# --- statics: every beam, every joint, every node and the whole structure ---------------------


def lift(method: str):
    aluminium = Material(E=70e9, G=25.5e9, rho=2700.0, yield_strength=276e6)
    s = models.double_pantograph(0.4, material=aluminium)
    s.add_mass("ee", 5.0)
    return s, s.solve({"ee": [30, -20, -800, 1, 2, 3]}, method=method, gravity=G_EARTH)


@pytest.mark.parametrize("method", METHODS)
def test_every_part_of_a_loaded_lift_is_in_equilibrium(method):
    s, sol = lift(method)
    assert sol.info.method == method
    scale = 1000.0  # N: the load
    m = sol.members
    coords = sol.coords
    for k, beam in enumerate(m.labels):  # end wrenches balance the beam's own weight
        Wi, Wj = sol.wrench(beam)
        pi, pj = coords[m.ends[k]]
        weight = m.total_load()[k]
        force = Wi[:3] + Wj[:3] + weight
        moment = Wi[3:] + Wj[3:] + np.cross(pj - pi, Wj[:3]) + np.cross((pj - pi) / 2, weight)
        assert_allclose(np.concatenate([force, moment]), 0.0, atol=1e-12 * scale)
        # and the resultants are continuous with the end wrenches at both ends
        x, S = sol.member_forces(beam, points=2)
        Rt = m.rotation[k].T
        assert_allclose(S[-1], np.concatenate([Rt @ Wj[:3], Rt @ Wj[3:]]), atol=1e-12 * scale)
    for c, kind in enumerate(sol.connection_kinds):  # joints between coincident nodes
        if kind == "joint":
            assert_allclose(sol.end_wrenches[c].sum(axis=0), 0.0, atol=1e-12 * scale)
    # every node: what its connections take from it is its load (the point mass's weight too)
    index = {n: i for i, n in enumerate(sol.node_labels)}
    taken = np.zeros_like(sol.loads)
    for c, (a, b) in enumerate(sol.connection_nodes):
        for end, node in enumerate((a, b)):
            if node != "ground":
                taken[index[node]] += sol.end_wrenches[c, end]
    assert_allclose(taken, sol.loads, atol=1e-12 * scale)
    assert_allclose(sol.loads[index["ee"]], [30, -20, -800 - 5 * 9.81, 1, 2, 3], rtol=1e-15)
    assert_allclose(sol.resultant(), 0.0, atol=1e-12 * scale)
    assert_allclose(sol.resultant(np.array([1.0, 2.0, 3.0])), 0.0, atol=1e-11 * scale)


def test_both_paths_give_the_same_member_forces():
    _, eliminated = lift("elimination")
    _, lagrange = lift("lagrange")
    for beam in eliminated.members.labels:
        assert_allclose(
            eliminated.member_forces(beam)[1],
            lagrange.member_forces(beam)[1],
            rtol=1e-9,
            atol=1e-9 * 1000,
        )


def test_gravity_without_weight_is_the_payload_alone():
    s, _ = lift("elimination")
    weightless = s.solve({"ee": [0, 0, -800, 0, 0, 0]})
    assert_allclose(weightless.loads.sum(axis=0)[2], -800)
    assert not weightless.members.load.any()


def test_beam_axes_are_rows_of_the_local_frame():
    s = cantilever()
    assert_allclose(s.beam_axes("arm"), np.eye(3), atol=1e-15)
    s = models.double_pantograph(0.5)
    axes = s.beam_axes("A0.bot-mid")
    assert_allclose(axes @ axes.T, np.eye(3), atol=1e-15)
    assert_allclose(axes[2], [0, 1, 0])  # orientation y
    p = s.position("A0.mid") - s.position("A0.bot")
    assert_allclose(axes[0], p / np.linalg.norm(p))


# --- stresses against hand formulas -----------------------------------------------------------


@pytest.mark.parametrize(
    "section, c_y, c_z, shear_peak, torsion_modulus",
    [
        (Section.circle(0.03), None, None, 4 / 3, np.pi * 0.03**3 / 16),
        (Section.tube(0.04, 0.003), None, None, 2.0, np.pi * (0.04**4 - 0.034**4) / (16 * 0.04)),
        (Section.rectangle(0.02, 0.05), 0.01, 0.025, 1.5, None),
    ],
    ids=["circle", "tube", "rectangle"],
)
def test_root_stresses_match_hand_formulas(section, c_y, c_z, shear_peak, torsion_modulus):
    L, Py, Pz, P, Mt = 0.8, 70.0, -150.0, 2000.0, 9.0
    s = cantilever(L, section=section)
    sol = s.solve({"tip": [P, Py, Pz, Mt, 0, 0]})
    st = sol.member_stresses("arm", points=3)
    My, Mz = -L * Pz, L * Py  # at the root
    if section.shape == "rectangle":
        b, h = section.dimensions
        sigma = P / (b * h) + abs(My) / (b * h**2 / 6) + abs(Mz) / (h * b**2 / 6)
        r = min(b, h) / max(b, h)
        factor = 1 + 0.6095 * r + 0.8865 * r**2 - 1.8023 * r**3 + 0.9100 * r**4
        torsion_modulus = max(b, h) * min(b, h) ** 2 / (3 * factor)
    else:
        d = section.dimensions[0]
        sigma = P / section.A + np.hypot(My, Mz) * (d / 2) / section.Iy
    tau = Mt / torsion_modulus + shear_peak * np.hypot(Py, Pz) / section.A
    assert_allclose(st.normal[0], sigma, rtol=1e-12)
    assert_allclose(st.shear[0], tau, rtol=1e-12)
    assert_allclose(st.von_mises[0], np.sqrt(sigma**2 + 3 * tau**2), rtol=1e-12)
    assert_allclose(st.normal[-1], P / section.A, rtol=1e-9)  # tip: no bending


def test_utilisation_names_the_worst_beam_and_station():
    s, sol = lift("elimination")
    u = sol.utilisation()
    assert u.beams == sol.members.labels
    worst = int(np.argmax(u.values))
    assert (u.worst, u.value, u.station) == (u.beams[worst], u.values[worst], u.stations[worst])
    # The peak is no lower than the stresses at the evenly spaced stations of every beam.
    for k, beam in enumerate(u.beams):
        st = sol.member_stresses(beam, points=101)
        assert st.von_mises.max() <= u.von_mises[k] * (1 + 1e-12)
        assert u.von_mises[k] <= st.von_mises.max() * 1.01
    assert_allclose(u.values, u.von_mises / 276e6, rtol=1e-15)


def test_utilisation_finds_a_peak_between_stations():
    """The two-span beam's sagging peak is at 3L/8, between the 3 stations asked for."""
    L = 3.0
    sol = two_span(L).solve({}, gravity=G_EARTH)
    st = sol.member_stresses("left", points=1001)
    u = sol.utilisation(points=3)
    k = u.beams.index("left")
    assert u.station == pytest.approx(L)  # the hogging moment over the support is larger
    sagging = 9 * weight_per_length() * L**2 / 128 * (0.015) / ROUND.Iy
    assert st.von_mises.max() == pytest.approx(u.von_mises[k], rel=1e-9)
    assert sagging < u.von_mises[k]


# --- bad input ---------------------------------------------------------------------------------


def test_bad_input_is_refused_naming_it():
    with pytest.raises(ModelError, match="Material.rho: must be a finite number >= 0"):
        Material(E=70e9, G=25e9, rho=-1.0)
    bare = Structure()
    bare.add_node("a", (0, 0, 0))
    bare.add_node("b", (1, 0, 0))
    bare.add_beam(
        "a", "b", section=Section(A=1e-4, Iy=1e-9, Iz=1e-9, J=2e-9), material=STEEL, name="plain"
    )
    bare.add_support("a")
    sol = bare.solve({"b": [0, 0, -1, 0, 0, 0]})
    sol.member_forces("plain")  # resultants need no shape
    with pytest.raises(ModelError, match="beam 'plain': stresses need a shaped section"):
        sol.member_stresses("plain")
    with pytest.raises(ModelError, match="beam 'plain': stresses need a shaped section"):
        sol.utilisation()
    with pytest.raises(ModelError, match="unknown beam 'nowhere'"):
        sol.member_forces("nowhere")
    with pytest.raises(ModelError, match="unknown beam 'support0'"):
        sol.member_stresses("support0")
    with pytest.raises(ModelError, match="unknown beam 'nowhere'"):
        bare.beam_axes("nowhere")
    with pytest.raises(ModelError, match=r"gravity \(m/s²\): must be finite, got \[0.0, nan"):
        bare.solve({}, gravity=(0, float("nan"), -9.81))
    with pytest.raises(ModelError, match=r"gravity \(m/s²\): expected shape \(3,\)"):
        bare.solve({}, gravity=(0, -9.81))
    with pytest.raises(ModelError, match="points must be an integer >= 2"):
        sol.member_forces("plain", points=1)
    weightless = cantilever(material=Material(E=70e9, G=25e9))
    with pytest.raises(ModelError, match="beam 'arm': its material has no density"):
        weightless.solve({}, gravity=G_EARTH)
    with pytest.raises(ModelError, match="beam 'arm': its material has no yield strength"):
        weightless.solve({"tip": [0, 0, 1, 0, 0, 0]}).utilisation()
    free = cantilever(material=Material(E=70e9, G=25e9, rho=0.0))
    assert not free.solve({}, gravity=G_EARTH).member_forces("arm")[1].any()


@pytest.mark.parametrize("solver", ["lsqr", "pinv"])
def test_every_solver_gives_the_member_forces_of_the_direct_one(solver):
    """On the saddle-point system (measured: 2e-12 of the load)."""
    s, direct = lift("elimination")
    other = s.solve({"ee": [30, -20, -800, 1, 2, 3]}, solver=solver, gravity=G_EARTH)
    for beam in direct.members.labels:
        assert_allclose(
            other.member_forces(beam)[1], direct.member_forces(beam)[1], rtol=1e-9, atol=1e-9 * 1000
        )
