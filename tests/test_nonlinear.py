"""Geometrically nonlinear statics (DESIGN.md section 8) against independent oracles.

- The corotational element: zero energy under rigid motions, the linear
  stiffness at rest, forces against finite differences of its energy.
- The reduced tangent against central differences of the reduced residual.
- Closed forms: a cantilever rolled into a full circle by the end moment
  2πEI/L (with n equal beams the deformed beam is a closed regular polygon:
  the tip returns to the clamp exactly); the elastica of a cantilever under a
  tip force, integrated by scipy's solve_ivp in the test; Bathe and Bolourchi's
  45-degree bend against its published tip displacements; a bar whose slider
  slides along the bar as it turns (the prismatic axis carried by its body),
  solved by scipy's fsolve.
- OpenSeesPy's Corotational transformation on the pinned-top double pantograph.
- The issue's known values of the roller-top lift where they do not depend on
  how the roller is modelled (see ``test_lift_known_values``).
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve, minimize_scalar

import models
from msa_core import (
    IllConditionedWarning,
    InaccurateError,
    Material,
    ModelError,
    NoEquilibriumError,
    Section,
    Structure,
)
from msa_core.accuracy import perturbed_error
from msa_core.certificate import TOLERANCE, relative_error
from msa_core.corotational import (
    beam_energy,
    beam_forces,
    beam_forces_and_tangent,
    rotation_exp,
    rotation_log,
)
from msa_core.elements import BeamProperties, beam_local_stiffness, beam_rotations, to_global
from msa_core.elimination import node_maps
from msa_core.pattern import Factor

MATERIAL = Material(E=70e9, G=25.5e9)
CIRCLE = Section.circle(0.03)
RECT = Section(A=6e-4, Iy=5e-8, Iz=1.8e-7, J=1.1e-7)
DOWN = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]


def random_beams(rng, m=4):
    xi = rng.normal(size=(m, 3))
    xj = xi + rng.normal(size=(m, 3))
    E0, L0 = beam_rotations(xi, xj, rng.normal(size=(m, 3)))
    k = beam_local_stiffness(BeamProperties.from_section(RECT, MATERIAL), L0)
    return xi, xj, E0, L0, k


# --- the corotational element ----------------------------------------------------------------


def test_rotation_exp_and_log_are_inverse():
    rng = np.random.default_rng(0)
    phi = rng.normal(size=(20, 3))
    phi *= (rng.uniform(0, 3.0, 20) / np.linalg.norm(phi, axis=1))[:, None]  # angles below π
    R = rotation_exp(phi)
    np.testing.assert_allclose(
        R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-14
    )
    np.testing.assert_allclose(rotation_log(R), phi, atol=1e-13)


def test_element_at_rest_has_the_linear_stiffness_and_rigid_motions_cost_nothing():
    rng = np.random.default_rng(1)
    xi, xj, E0, L0, k = random_beams(rng)
    rest = np.broadcast_to(np.eye(3), E0.shape)
    forces, tangent = beam_forces_and_tangent(xi, xj, rest, rest, E0, L0, k)
    K = to_global(k, E0)
    assert np.abs(forces).max() < 1e-6  # N: round-off of EA·eps
    np.testing.assert_allclose(tangent, K, atol=1e-9 * np.abs(K).max())
    Q = rotation_exp(rng.normal(size=(len(L0), 3)))
    c = rng.normal(size=(len(L0), 3))
    moved = [c + np.einsum("mab,mb->ma", Q, x) for x in (xi, xj)]
    energy = beam_energy(*moved, Q, Q, E0, L0, k)
    assert np.abs(energy).max() < 1e-12 * np.abs(K).max()


def test_element_forces_are_the_derivatives_of_its_energy():
    rng = np.random.default_rng(2)
    xi, xj, E0, L0, k = random_beams(rng)
    t = 1e-2 * rng.normal(size=(len(L0), 12))  # a deformed state
    Ri, Rj = rotation_exp(t[:, 3:6]), rotation_exp(t[:, 9:12])
    yi, yj = xi + t[:, :3], xj + t[:, 6:9]
    forces = beam_forces(yi, yj, Ri, Rj, E0, L0, k)
    h, fd = 1e-6, np.zeros_like(forces)
    for a in range(12):
        step = np.zeros(12)
        step[a] = h

        def energy(s):
            return beam_energy(
                yi + s[:3],
                yj + s[6:9],
                rotation_exp(s[3:6]) @ Ri,
                rotation_exp(s[9:12]) @ Rj,
                E0,
                L0,
                k,
            )

        fd[:, a] = (energy(step) - energy(-step)) / (2 * h)
    # Central differences of the energy: truncation h² and round-off eps·U/h, ~1e-7 here.
    np.testing.assert_allclose(forces, fd, atol=1e-6 * np.abs(forces).max())


# --- the reduced tangent ---------------------------------------------------------------------


def finite_difference_tangent(model, pose, f, factor, h=1e-6):
    columns = []
    for k in range(model.size):
        step = np.zeros(model.size)
        step[k] = h
        plus = model.residual(pose.moved(step), f, factor)[0]
        minus = model.residual(pose.moved(-step), f, factor)[0]
        columns.append((plus - minus) / (2 * h))
    return np.array(columns).T


def assert_tangent_is_the_derivative(s: Structure, loads, seed: int) -> None:
    """At a random pose near the unloaded one, the tangent against central differences of the
    residual. Away from equilibrium the derivative in rotation increments is not symmetric;
    the tangent is the Hessian of the potential, its symmetric part. Central differences:
    ~1e-9 of the largest entry; the element tangent's own error ~1e-10."""
    model = s.nonlinear()
    f = s._loads(loads)
    pose = model.start().moved(1e-2 * np.random.default_rng(seed).normal(size=model.size))
    _, K, *_ = model.evaluate(pose, f, 1.0)
    fd = finite_difference_tangent(model, pose, f, 1.0)
    np.testing.assert_allclose(K.toarray(), 0.5 * (fd + fd.T), atol=1e-8 * np.abs(fd).max())


@pytest.mark.parametrize("top", ["roller", "pinned"])
def test_tangent_is_the_derivative_of_the_residual(top):
    s = models.scissor_lift(height=0.5, top=top)
    assert_tangent_is_the_derivative(s, {"ee": [300.0, 200.0, -3000.0, 10.0, 20.0, 30.0]}, 3)


def slider_on_a_turning_bar():
    s = Structure()
    s.add_nodes(["pin", "end", "slider"], [(0, 0, 0), (0.8, 0, 0), (0.8, 0, 0)])
    s.add_rigid_link("pin", "end")
    s.add_support("pin", kind="revolute", axis=(0, 1, 0), stiffness=2e3)
    s.add_joint("end", "slider", kind="prismatic", axis=(1, 0, 0), stiffness=5e4)
    return s


@pytest.mark.parametrize(
    "make",
    [
        lambda: models.scissor_lift(height=0.5),
        lambda: models.scissor_lift(height=0.5, top="pinned"),
        lambda: frame_on_partial_supports(),
        slider_on_a_turning_bar,
    ],
    ids=["roller", "pinned", "partial supports", "slider"],
)
def test_node_maps_at_a_pose_are_those_of_the_elimination(make):
    """The engine's closed-form node maps (:func:`msa_core.elimination.node_maps`) at a finite
    pose, with the joints' axes where they are turned, against a walk down the trees written
    here: each step carries its parent's map by its lever, then adds its free motions."""
    model = make().nonlinear()
    e, n = model.e, model.arrays.n_nodes
    pose = model.start().moved(0.1 * np.random.default_rng(4).normal(size=model.size))
    x, _, directions = model.kinematics(pose)
    got = node_maps(e, x[:n], directions)
    expected = np.zeros_like(got.T)
    for root in e.roots:  # a root's own six coordinates come first
        expected[root][:, :6] = np.eye(6)
    free = 0
    for step, (parent, child) in enumerate(zip(e.parent, e.child, strict=True)):
        if parent >= 0:
            lever = x[child] - x[parent]
            carried = expected[parent].copy()
            carried[:3] += np.cross(carried[3:].T, lever).T
            expected[child] = carried
        for _ in range(e.n_free[step]):
            slot = list(got.cols[child]).index(e.free_q[free])
            expected[child][:, slot] = directions[free]
            free += 1
    np.testing.assert_allclose(got.T, expected, rtol=0, atol=1e-14 * np.abs(expected).max())


def test_tangent_at_equilibrium_is_the_derivative_of_the_residual():
    s = models.scissor_lift(height=0.5)
    state = s.equilibrium({"ee": [0, 0, -3000.0, 0, 0, 0]}).final
    model = s.nonlinear()
    f = s._loads({"ee": [0, 0, -3000.0, 0, 0, 0]})
    _, K, *_ = model.evaluate(state.pose, f, 1.0)
    fd = finite_difference_tangent(model, state.pose, f, 1.0)
    np.testing.assert_allclose(K.toarray(), fd, atol=1e-8 * np.abs(fd).max())


# --- closed forms ----------------------------------------------------------------------------


def cantilever(n, section, length=1.0):
    s = Structure()
    s.add_nodes(
        [f"n{k}" for k in range(n + 1)], [(x, 0.0, 0.0) for x in np.linspace(0.0, length, n + 1)]
    )
    s.add_beams(
        [f"n{k}" for k in range(n)],
        [f"n{k + 1}" for k in range(n)],
        section=section,
        material=MATERIAL,
    )
    s.add_support("n0")
    return s


def test_end_moment_rolls_a_cantilever_into_a_full_circle():
    # Bent about global y (local z, Iz); the out-of-plane rigidities made large: a moment of
    # fixed direction is not conservative out of the plane, where it would buckle the beam.
    section = Section(A=CIRCLE.A, Iy=100 * CIRCLE.Iz, Iz=CIRCLE.Iz, J=100 * CIRCLE.Iz)
    n = 8
    moment = 2 * np.pi * MATERIAL.E * section.Iz
    state = cantilever(n, section).equilibrium({f"n{n}": [0, 0, 0, 0, -moment, 0]}).final
    np.testing.assert_allclose(state.positions[-1], [0.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(state.rotations[-1], np.eye(3), atol=1e-9)
    # The nodes are the vertices of a regular n-gon tangent to the beam's axis at the clamp.
    polygon = (1 / n) / (2 * np.sin(np.pi / n))  # its circumradius (L = 1 m)
    distance = np.linalg.norm(state.positions - [0.0, 0.0, polygon], axis=1)
    np.testing.assert_allclose(distance, polygon, rtol=1e-9)


def elastica_tip(load_parameter):
    """Tip deflection (Δx, Δz)/L of an inextensible cantilever under a transverse tip force
    P = k EI/L², by shooting on θ'' = −k cos θ (arc length s/L, θ the slope)."""

    def rhs(_, y):
        return [y[1], -load_parameter * np.cos(y[0]), np.cos(y[0]), np.sin(y[0])]

    def moment_at_tip(curvature):
        return solve_ivp(rhs, [0, 1], [0, curvature, 0, 0], rtol=1e-12, atol=1e-14).y[1, -1]

    curvature = brentq(moment_at_tip, 0.0, 10 * load_parameter)
    end = solve_ivp(rhs, [0, 1], [0, curvature, 0, 0], rtol=1e-12, atol=1e-14).y[:, -1]
    return np.array([end[2] - 1, -end[3]])


def test_elastica_of_a_cantilever_under_a_tip_force():
    # Axially 100x stiffer: the elastica is inextensible (the strain left is 2e-6).
    section = Section(A=100 * CIRCLE.A, Iy=CIRCLE.Iy, Iz=CIRCLE.Iz, J=CIRCLE.J)
    k = 3.0
    exact = elastica_tip(k)
    force = k * MATERIAL.E * section.Iz
    errors = []
    for n in (8, 16, 32):
        tip = cantilever(n, section).equilibrium({f"n{n}": [0, 0, -force, 0, 0, 0]}).final
        errors.append(np.abs(tip.deflection(f"n{n}")[[0, 2]] - exact).max() / np.abs(exact).max())
    # The corotational chords converge as h² (measured ratios 3.9 and 4.0).
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5
    assert errors[2] < 1e-4


def forty_five_degree_bend(n: int) -> tuple[Structure, str]:
    """Bathe and Bolourchi's 45-degree bend: a cantilever on a 45° arc of radius 100 in the
    x-y plane, clamped at the origin with its tangent along y, the centre at (100, 0, 0);
    1 x 1 square section, E = 1e7, G = E/2 (ν = 0), GJ = 8.333e5; ``n`` equal chords."""
    s = Structure()
    t = np.linspace(0, np.pi / 4, n + 1)
    s.add_nodes(
        [f"n{k}" for k in range(n + 1)], np.c_[100 - 100 * np.cos(t), 100 * np.sin(t), 0 * t]
    )
    s.add_beams(
        [f"n{k}" for k in range(n)],
        [f"n{k + 1}" for k in range(n)],
        section=Section(A=1.0, Iy=1 / 12, Iz=1 / 12, J=1 / 6),
        material=Material(E=1e7, G=0.5e7),
        orientation=(0, 0, 1),
    )
    s.add_support("n0")
    return s, f"n{n}"


def test_the_forty_five_degree_bend_of_bathe_and_bolourchi():
    """The classic out-of-plane benchmark (K.-J. Bathe and S. Bolourchi, Int. J. Numer.
    Meth. Eng. 14 (1979) 961-986): 600 at the tip, out of the plane (+z). Published tip
    displacements, in these axes (radial x, tangential y, out of plane z): Bathe and
    Bolourchi (-13.4, -23.5, 53.4); a converged shear-deformable spectral element on the
    same data (Kynema's verification suite) (-13.72, -23.65, 53.58). Ours converges to
    (-13.60, -23.56, 53.47) (64 chords): 0.12 from the converged rod (0.3 % of the
    out-of-plane deflection allowed: a small-strain corotational beam and a geometrically
    exact, shear-deformable rod may differ by the order of the strains, ~1 %) and 0.20 from
    Bathe and Bolourchi's 3-digit figures of their own 8-element mesh (0.5 % allowed)."""
    tips = []
    for n in (16, 32):
        s, tip = forty_five_degree_bend(n)
        tips.append(s.equilibrium({tip: [0, 0, 600, 0, 0, 0]}).final.deflection(tip)[:3])
    assert np.abs(tips[0] - tips[1]).max() <= 1e-3 * 53.4  # converged in the mesh
    for published, within in (([-13.72, -23.65, 53.58], 3e-3), ([-13.4, -23.5, 53.4], 5e-3)):
        assert np.abs(tips[1] - published).max() <= within * 53.4


def test_a_slider_slides_along_its_turning_bar():
    """A rigid bar on a pin with a rotational spring k, a slider on it along the bar with a
    spring c, a vertical force P on the slider: ``kφ = P(L + s) cos φ``, ``c s = P sin φ``."""
    k, c, length, P = 2.0e3, 5.0e4, 0.8, 1.0e3
    s = Structure()
    s.add_nodes(["pin", "end", "slider"], [(0, 0, 0), (length, 0, 0), (length, 0, 0)])
    s.add_rigid_link("pin", "end")
    s.add_support("pin", kind="revolute", axis=(0, 1, 0), stiffness=k)
    s.add_joint("end", "slider", kind="prismatic", axis=(1, 0, 0), stiffness=c)
    state = s.equilibrium({"slider": [0, 0, -P, 0, 0, 0]}).final
    phi, slide = fsolve(
        lambda v: [k * v[0] - P * (length + v[1]) * np.cos(v[0]), c * v[1] - P * np.sin(v[0])],
        [0.3, 0.0],
        xtol=1e-14,
    )
    along = np.array([np.cos(phi), 0, -np.sin(phi)])
    np.testing.assert_allclose(state.positions[2], (length + slide) * along, atol=1e-10)
    np.testing.assert_allclose(state.deflection("end")[3:], [0, phi, 0], atol=1e-10)


# --- behaviour -------------------------------------------------------------------------------


def test_small_loads_give_the_linear_answer():
    s = models.scissor_lift(height=0.4)
    load = {"ee": [1e-3, 2e-3, -3e-3, 1e-4, 2e-4, 3e-4]}
    state = s.equilibrium(load).final
    linear = s.solve(load).deflection("ee")
    np.testing.assert_allclose(state.deflection("ee"), linear, atol=1e-6 * np.abs(linear).max())
    base = s.compliance("ee")
    np.testing.assert_allclose(state.compliance("ee"), base, atol=1e-6 * np.abs(base).max())


def test_tangent_compliance_is_the_derivative_of_the_deflection():
    s = models.scissor_lift(height=0.5)
    payload = np.array([0, 0, -3000.0, 0, 0, 0])
    state = s.equilibrium({"ee": payload}).final
    compliance = state.compliance("ee")
    scale = np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])  # N and N·m
    for a in range(6):
        extra = np.zeros(6)
        extra[a] = 1e-2 * scale[a]
        moved = []
        for sign in (1, -1):
            other = s.equilibrium({"ee": payload + sign * extra}).final
            # Translations, and the rotation increment in global axes: log(R' Rᵀ).
            i = s.nodes.index("ee")
            moved.append(
                np.concatenate(
                    [other.positions[i], rotation_log(other.rotations[i] @ state.rotations[i].T)]
                )
            )
        column = (moved[0] - moved[1]) / (2 * extra[a])
        np.testing.assert_allclose(
            column, compliance[:, a], rtol=1e-5, atol=1e-5 * np.abs(compliance[:, a]).max()
        )
    np.testing.assert_allclose(state.stiffness("ee") @ compliance, np.eye(6), atol=1e-8)


def test_a_load_beyond_the_critical_one_is_an_error_saying_how_far_it_got():
    s = models.scissor_lift(height=0.1)
    with pytest.raises(NoEquilibriumError, match="past its critical load") as err:
        s.equilibrium({"ee": [0, 0, -60.0, 0, 0, 0]})
    assert 40.0 / 60 < err.value.reached < 47.62 / 60


def test_bad_input_is_refused():
    s = models.scissor_lift(height=0.3)
    with pytest.raises(ModelError, match="steps must be"):
        s.equilibrium({"ee": DOWN}, steps=0)
    with pytest.raises(ModelError, match="unknown node"):
        s.equilibrium({"nowhere": DOWN})
    with pytest.raises(ModelError, match="does no work"):
        s.equilibrium({"ee": [0.0] * 6})
    loop = Structure()  # ground - a - b - ground: the constraints close a loop
    loop.add_nodes(["a", "b"], [(0, 0, 0), (1, 0, 0)])
    loop.add_beams(["a"], ["b"], section=RECT, material=MATERIAL)
    loop.add_rigid_link("a", "b")
    loop.add_support("a", kind="revolute", axis=(0, 1, 0))
    loop.add_support("b", kind="prismatic", axis=(1, 0, 0))
    with pytest.raises(ModelError, match="close a loop"):
        loop.equilibrium({"b": DOWN})
    held = s.equilibrium({"ee": [0, 0, -100.0, 0, 0, 0]}).final
    with pytest.raises(ModelError, match="held in some direction"):
        held.stiffness("A0.bot")


# --- instability -----------------------------------------------------------------------------


def test_a_perfect_column_bifurcates_at_its_euler_load():
    length = 1.0
    # Axially 100x stiffer: the column's shortening before it buckles (which raises the load
    # by about twice the strain, 4e-4 with RECT's area) stays below 1e-5.
    section = Section(A=100 * RECT.A, Iy=RECT.Iy, Iz=RECT.Iz, J=RECT.J)
    euler = np.pi**2 * MATERIAL.E * min(RECT.Iy, RECT.Iz) / (2 * length) ** 2
    errors = []
    for n in (4, 8, 16):
        s = Structure()
        s.add_nodes(
            [f"n{k}" for k in range(n + 1)],
            [(0.0, 0.0, z) for z in np.linspace(0.0, length, n + 1)],
        )
        s.add_beams(
            [f"n{k}" for k in range(n)],
            [f"n{k + 1}" for k in range(n)],
            section=section,
            material=MATERIAL,
        )
        s.add_support("n0")
        c = s.critical_load({f"n{n}": DOWN})
        assert c.kind == "bifurcation"
        sway = c.mode[:, :3]
        assert np.abs(sway[:, 2]).max() < 1e-6 * np.abs(sway).max()  # a sideways mode
        errors.append(c.factor / euler - 1)
    # The corotational chords converge from above as h² (measured ratios 4.0 and 3.9): the
    # linear element in the rotating frame has only the chord's geometric stiffness.
    assert 0 < errors[2] < errors[1] < errors[0]
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5
    assert errors[2] < 1e-3


def von_mises_truss(rise: float, section: Section) -> Structure:
    """Two beams from pins at x = ±1 m to a hinged apex ``rise`` above them: bars under axial
    force alone (the hinges carry no moment), exact at any motion."""
    s = Structure()
    s.add_nodes(["L", "Cl", "Cr", "R"], [(-1.0, 0, 0), (0, 0, rise), (0, 0, rise), (1.0, 0, 0)])
    s.add_beams(["L", "Cr"], ["Cl", "R"], section=section, material=MATERIAL)
    s.add_support("L", kind="revolute", axis=(0, 1, 0))
    s.add_support("R", kind="revolute", axis=(0, 1, 0))
    s.add_joint("Cl", "Cr", kind="revolute", axis=(0, 1, 0))
    return s


@pytest.mark.parametrize("rise", [0.02, 0.04, 0.06])
def test_a_shallow_truss_snaps_through_at_its_closed_form_limit_load(rise):
    """The von Mises truss: with the apex lowered by w, each bar of length L(w) carries
    EA (L₀ − L)/L₀ and the load is P(w) = 2 EA/L₀ (L₀ − L)(rise − w)/L; its maximum, found
    here by scipy, is the limit point. The 0.02 m truss snaps through within the first
    arc-length step of a tenth of its span; that step once landed on the stable tension
    branch beyond, and no instability was found at all. The stocky bars buckle well above."""
    section = Section.circle(0.05)
    length = np.hypot(1.0, rise)

    def load(w: float) -> float:
        now = np.hypot(1.0, rise - w)
        return 2 * MATERIAL.E * section.A / length * (length - now) * (rise - w) / now

    peak = minimize_scalar(
        lambda w: -load(w), bounds=(0, rise), method="bounded", options={"xatol": 1e-14}
    )
    c = von_mises_truss(rise, section).critical_load({"Cl": DOWN})
    assert c.kind == "limit point"
    np.testing.assert_allclose(c.factor, load(peak.x), rtol=1e-7)  # the bracket's 1e-7


@pytest.mark.parametrize("height, longest", [(0.16 + 6 * 0.74 / 11, 4), (0.8172, 1)])
def test_the_critical_payload_does_not_depend_on_the_step_lengths(monkeypatch, height, longest):
    """The critical payload with the default steps (their longest a quarter, or here all, of
    the lift's size) against a trace in steps of a fortieth: both are bracketed to 1e-7.
    Found on these lifts: the bracket once closed with both ends below the peak (3.7e-7
    low), and once on a step that did not converge, taken for an instability (3.5e-3 low)."""
    import msa_core.continuation as continuation

    def critical(first: float, longest: float) -> float:
        monkeypatch.setattr(continuation, "_FIRST", first)
        monkeypatch.setattr(continuation, "_LONGEST", longest)
        return models.scissor_lift(height=height).critical_load({"ee": DOWN}).factor

    fine = critical(40, 40)
    np.testing.assert_allclose(critical(10, longest), fine, rtol=2e-7)


LIFT = [  # issue 17, the default double pantograph, roller top
    (0.1, 47.6, 0.043),
    (0.5, 6431.0, 0.307),
]


@pytest.mark.parametrize("height, payload, sag", LIFT)
def test_lift_known_values(height, payload, sag):
    c = models.scissor_lift(height=height).critical_load({"ee": DOWN})
    assert c.kind == "limit point"
    lowered = -c.state.deflection("ee")[2]
    np.testing.assert_allclose(lowered, sag, atol=0.5e-3)  # the last digit, halved
    if height == 0.1:  # ±0.05 N: the last digit, halved
        np.testing.assert_allclose(c.factor, payload, atol=0.05)
    else:
        # 6428.8 N here. The issue measured OpenSees with the roller as equalDOF in global z,
        # so the payload reaches the platform's end rather than the rolling contact point.
        np.testing.assert_allclose(c.factor, payload, rtol=5e-4)


@pytest.mark.opensees
@pytest.mark.parametrize("height, payload", [(0.3, 2000.0), (0.5, 3215.6), (0.8, 5000.0)])
def test_pinned_lift_against_opensees_corotational(height, payload):
    expected = opensees_pinned_lift(height, payload)
    s = models.scissor_lift(height=height, top="pinned")
    got = s.equilibrium({"ee": [0, 0, -payload, 0, 0, 0]}).final.deflection("ee")
    # The platform is two beams 1e5 times stiffer than the arms in OpenSees: ~2e-6 left.
    np.testing.assert_allclose(got, expected, atol=1e-5 * np.abs(expected).max())


@pytest.mark.opensees
def test_pinned_lift_tangent_compliance_against_opensees():
    """The in-plane block (ux, uz, ry) of the tangent compliance at the loaded state against
    central differences of OpenSees' equilibria under the payload plus small wrenches."""
    height, payload = 0.5, 3215.6
    state = (
        models.scissor_lift(height=height, top="pinned")
        .equilibrium({"ee": [0, 0, -payload, 0, 0, 0]})
        .final
    )
    plane = [0, 2, 4]
    compliance = state.compliance("ee")[np.ix_(plane, plane)]
    expected = np.zeros((3, 3))
    for column, (dof, size) in enumerate(zip(plane, (1.0, 1.0, 0.1), strict=True)):
        extra = np.zeros(6)
        extra[dof] = size
        plus = opensees_pinned_lift(height, payload, extra=extra)
        minus = opensees_pinned_lift(height, payload, extra=-extra)
        expected[:, column] = (plus - minus)[plane] / (2 * size)
    # Central differences of converged states (to 1e-12 in displacement) over 1 N and
    # 0.1 N·m, and the platform's finite stiffness in OpenSees (measured: 5e-6).
    np.testing.assert_allclose(compliance, expected, atol=1e-4 * np.abs(expected).max())


def opensees_pinned_lift(height, payload, steps=20, stiff=1e5, extra=None):
    """The ee deflection of the pinned-top double pantograph in OpenSees (Corotational), with
    DESIGN.md section 8's rules: the platform as two stiff beams, the carriage node fixed and
    sprung itself, pins as equalDOF on a retained node that is not constrained."""
    from msa_core.opensees import import_opensees

    ops = import_opensees()
    s = models.scissor_lift(height=height, top="pinned")
    names = [n for n in s.nodes if n != "carriage"]
    tag = {n: k + 1 for k, n in enumerate(names)}
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    for n in names:
        ops.node(tag[n], *map(float, s.position(n)))
    sec, mat = models.PAPER_SECTION, models.PAPER_MATERIAL
    ops.geomTransf("Corotational", 1, 0.0, 1.0, 0.0)
    beams = [
        (f"{arm}{k}.{a}", f"{arm}{k}.{b}", 1.0)
        for k in range(2)
        for arm in "AB"
        for a, b in (("bot", "mid"), ("mid", "top"))
    ]
    beams += [("ee", "P-", stiff), ("ee", "P+", stiff)]
    for e, (i, j, scale) in enumerate(beams, 1):
        ops.element(
            "elasticBeamColumn",
            e,
            tag[i],
            tag[j],
            sec.A * scale,
            mat.E,
            mat.G,
            sec.J * scale,
            sec.Iy * scale,
            sec.Iz * scale,
            1,
        )
    pin = (1, 2, 3, 4, 6)
    for retained, constrained in (
        ("A0.mid", "B0.mid"),
        ("A1.mid", "B1.mid"),
        ("A0.top", "B1.bot"),
        ("B0.top", "A1.bot"),
        ("P-", "B1.top"),
        ("P+", "A1.top"),
    ):
        ops.equalDOF(tag[retained], tag[constrained], *pin)
    ops.fix(tag["A0.bot"], 1, 1, 1, 1, 0, 1)
    ops.fix(tag["B0.bot"], 0, 1, 1, 1, 0, 1)
    ground = len(names) + 1
    ops.node(ground, *map(float, s.position("B0.bot")))
    ops.fix(ground, 1, 1, 1, 1, 1, 1)
    ops.uniaxialMaterial("Elastic", 1, 1e6)
    ops.element("zeroLength", len(beams) + 1, ground, tag["B0.bot"], "-mat", 1, "-dir", 1)
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    wrench = np.array([0.0, 0.0, -payload, 0.0, 0.0, 0.0])
    if extra is not None:
        wrench += extra
    ops.load(tag["ee"], *map(float, wrench))
    ops.constraints("Transformation")
    ops.numberer("RCM")
    ops.system("UmfPack")
    ops.test("NormDispIncr", 1e-12, 50)
    ops.algorithm("Newton")
    ops.integrator("LoadControl", 1.0 / steps)
    ops.analysis("Static")
    try:
        if ops.analyze(steps) != 0:
            raise RuntimeError("OpenSees did not converge")
        return np.array(ops.nodeDisp(tag["ee"]))
    finally:
        ops.wipe()


def test_connection_wrenches_balance_in_the_deformed_pose():
    s = models.scissor_lift(height=0.5)
    payload = np.array([200.0, 50.0, -3000.0, 5.0, 10.0, 20.0])
    state = s.equilibrium({"ee": payload}).final
    x = np.vstack([state.positions, np.zeros((1, 3))])  # the ground's row: supports' far side
    index = {n: k for k, n in enumerate(s.nodes)} | {"ground": -1}
    applied = np.zeros((len(s.nodes) + 1, 6))
    applied[index["ee"]] = payload
    taken = np.zeros_like(applied)
    scale = np.abs(payload).max()
    ends = {c: (i, j) for run in s.runs for c, i, j in zip(run.labels, run.i, run.j, strict=True)}
    for label in s.connections:
        w = state.wrench(label)
        a, b = (index[n] for n in ends[label])
        taken[a] += w[0]
        taken[b] += w[1]
        if b >= 0:  # each connection in equilibrium: both end wrenches about node a
            moved = w[1].copy()
            moved[3:] += np.cross(x[b] - x[a], w[1][:3])
            np.testing.assert_allclose(w[0] + moved, 0.0, atol=1e-9 * scale)
    # Every node's connections take exactly its applied load.
    np.testing.assert_allclose(taken[:-1], applied[:-1], atol=1e-9 * scale)


@pytest.mark.parametrize("steps", [1, 10])
def test_load_control_never_returns_a_far_branch(steps):
    """A shallow two-beam arch has a stable snapped-through state (its apex below the
    supports) under 1.5x its critical load; load control must refuse the load rather than
    jump there (one load step did, before the guard on the Newton corrections)."""
    s = Structure()
    s.add_nodes(["L", "C", "R"], [(-1.0, 0, 0), (0, 0, 0.05), (1.0, 0, 0)])
    s.add_beams(["L", "C"], ["C", "R"], section=CIRCLE, material=MATERIAL)
    s.add_support("L", kind="revolute", axis=(0, 1, 0))
    s.add_support("R", kind="revolute", axis=(0, 1, 0))
    critical = s.critical_load({"C": DOWN}).factor
    with pytest.raises(NoEquilibriumError) as err:
        s.equilibrium({"C": [0, 0, -1.5 * critical, 0, 0, 0]}, steps=steps)
    assert 0 < err.value.reached < 1 / 1.5


def test_lift_critical_payload_converges_with_segments():
    loads = [
        models.scissor_lift(height=0.5, segments=k).critical_load({"ee": DOWN}).factor
        for k in (1, 2, 4)
    ]
    # Measured: 6428.8, 6434.2, 6433.9 N; each halving of the beams closes the gap 10x+.
    assert abs(loads[2] - loads[1]) < abs(loads[1] - loads[0]) / 10
    np.testing.assert_allclose(loads[0], loads[2], rtol=1e-3)  # one beam per half-arm: 0.08 %


def frame_on_partial_supports():
    """An L-frame: at a, a support freeing the x and z slides (both on springs) and the
    turn about y; at c, one freeing only the turn about z."""
    s = Structure()
    s.add_nodes(["a", "b", "c"], [(0, 0, 0), (0, 0, 0.8), (0.6, 0.2, 0.8)])
    s.add_beams(["a", "b"], ["b", "c"], section=RECT, material=MATERIAL, orientation=(1, 0, 0))
    s.add_support("a", fixed=["uy", "rx", "rz"], springs={"ux": 2e5, "uz": 3e5})
    s.add_support("c", fixed=["ux", "uy", "uz", "rx", "ry"])
    return s


def test_partial_supports_tangent_and_small_loads():
    s = frame_on_partial_supports()
    assert_tangent_is_the_derivative(s, {"b": [300.0, 200.0, -500.0, 10.0, 20.0, 30.0]}, 5)
    load = {"b": [1e-3, 2e-3, -3e-3, 1e-4, 2e-4, 3e-4]}
    linear = s.solve(load).deflection("b")
    state = s.equilibrium(load).final
    np.testing.assert_allclose(state.deflection("b"), linear, atol=1e-6 * np.abs(linear).max())


def test_a_support_freeing_two_rotations_is_refused_by_name():
    s = Structure()
    s.add_nodes(["a", "b"], [(0, 0, 0), (0, 0, 1.0)])
    s.add_beams(["a"], ["b"], section=RECT, material=MATERIAL, orientation=(1, 0, 0))
    s.add_support("a", fixed=["ux", "uy", "uz", "rz"], name="ball")
    s.add_support("b", fixed=["ux", "uy"])
    with pytest.raises(ModelError, match="'ball' frees more than one rotation"):
        s.equilibrium({"b": DOWN})


def _weighted_cantilever(segments: int, rho: float | None = 7850.0) -> Structure:
    """A horizontal steel cantilever of 1 m in ``segments`` beams, a 3 kg point mass at its tip."""
    s = Structure()
    names = [f"n{k}" for k in range(segments + 1)]
    s.add_nodes(names, [(k / segments, 0.0, 0.0) for k in range(segments + 1)])
    steel = Material(E=210e9, G=81e9, rho=rho)
    s.add_beams(names[:-1], names[1:], section=Section.circle(0.02), material=steel)
    s.add_support("n0")
    s.add_mass(names[-1], 3.0)
    return s


def test_self_weight_under_small_loads_is_the_linear_self_weight():
    """Gravity on the loaded mode: under a weight small enough for the linear answer to hold
    (tip sag ~1e-7 of the length), the tip deflection is the linear solve's with the same
    gravity (beams' consistent loads and the point mass's m·g), to 1e-6."""
    s = _weighted_cantilever(8)
    g = (0.0, 0.0, -9.81e-4)
    linear = s.solve({}, gravity=g).deflection("n8")
    loaded = s.equilibrium({}, gravity=g).final.deflection("n8")
    assert np.abs(linear[2]) > 0
    np.testing.assert_allclose(loaded, linear, rtol=0, atol=1e-6 * np.abs(linear).max())


def test_a_point_mass_weighs_m_g_in_the_loaded_mode():
    """Weightless beams (rho = 0): the self-weight is the tip mass's alone, the same state as
    a dead load m·g there, to round-off (both paths converge to the same equilibrium)."""
    s = _weighted_cantilever(4, rho=0.0)
    g = 9.81 * 40  # large enough for the answer to be nonlinear
    by_gravity = s.equilibrium({}, gravity=(0, 0, -g)).final.deflection("n4")
    by_load = s.equilibrium({"n4": [0, 0, -3.0 * g, 0, 0, 0]}).final.deflection("n4")
    np.testing.assert_allclose(by_gravity, by_load, rtol=1e-9, atol=1e-12)


def test_gravity_on_a_beam_without_density_is_refused_in_the_loaded_mode():
    with pytest.raises(ModelError, match="rho"):
        _weighted_cantilever(2, rho=None).equilibrium({}, gravity=(0, 0, -9.81))


@pytest.mark.parametrize("analysis", ["buckling", "equilibrium", "modes"])
def test_analyses_without_condensed_releases_refuse_released_beams_by_name(analysis):
    """Released beams condense their linear stiffness only; buckling, the loaded mode and the
    modes refuse them rather than ignore the release (a hinge between two clamped beams)."""
    s = Structure()
    s.add_nodes(["a", "b", "c"], [(0, 0, 0), (1, 0, 0), (2, 0, 0)])
    steel = Material(E=210e9, G=81e9, rho=7850.0)
    s.add_beam(
        "a",
        "b",
        section=Section.circle(0.02),
        material=steel,
        name="arm",
        releases={"j": ("ry", "rz")},
    )
    s.add_beam("b", "c", section=Section.circle(0.02), material=steel)
    s.add_support("a")
    s.add_support("c")
    calls = {
        "buckling": lambda: s.buckling({"b": [-1, 0, 0, 0, 0, 0]}),
        "equilibrium": lambda: s.equilibrium({"b": [0, 0, -1, 0, 0, 0]}),
        "modes": lambda: s.modes(k=2),
    }
    s.compliance("b")  # the linear analysis takes it
    with pytest.raises(ModelError, match="beam 'arm' has end releases"):
        calls[analysis]()


# --- how far a loaded state can be trusted -----------------------------------------------------


@pytest.mark.parametrize("payload", [1e-5, 1e-3])
def test_a_payload_near_the_beams_noise_is_still_solved(payload):
    """A beam's axial force is known to ~1e3·eps·EA (9e-6 N on the lift's arms), so a
    payload of that order leaves a residual of its own size at any pose. The unloaded pose
    was once accepted as the equilibrium under 1e-5 N (no deflection, a residual 95 % of the
    load). Against the linear compliance (the payload is 1e-8 of the critical one)."""
    s = models.scissor_lift(height=0.5)
    state = s.equilibrium({"ee": [0, 0, -payload, 0, 0, 0]}).final
    linear = -payload * s.compliance("ee")[:, 2]
    np.testing.assert_allclose(state.deflection("ee"), linear, atol=1e-6 * np.abs(linear).max())


def test_a_payload_below_the_beams_noise_is_refused_or_warned():
    s = models.scissor_lift(height=0.5)
    load = {"ee": [0, 0, -1e-9, 0, 0, 0]}
    with pytest.raises(InaccurateError, match="equilibrium at load factor 1 is not certified"):
        s.equilibrium(load)
    with pytest.warns(IllConditionedWarning, match="equilibrium at load factor 1 may be off"):
        s.equilibrium(load, accept_inaccurate=True)


@pytest.mark.parametrize("n_stages", [10, 100, 1000])
def test_the_loaded_tangent_s_error_estimate_tracks_its_error(n_stages):
    """At zero load the loaded tangent is the linear stiffness, but in absolute coordinates:
    it loses digits that the certified linear compliance (relative coordinates) keeps. The
    estimated error must cover the error measured against that and stay within 30 times
    it; above the tolerance (1000 stages) the compliance is refused, or returned with a
    warning."""
    s = models.scissor_lift(n_stages, 0.25 * n_stages)
    linear = s.compliance("ee")
    model = s.nonlinear()
    f = np.zeros((model.arrays.n_nodes, 6))
    state = model.state(model.start(), f, model.reference_load(f), 0.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IllConditionedWarning)
        tangent = state.compliance("ee", accept_inaccurate=True)
    error = relative_error(tangent - linear, linear)
    if caught:
        estimate = float(re.search(r"off by ([0-9.e+-]+)", str(caught[0].message)).group(1))
        with pytest.raises(InaccurateError):
            state.compliance("ee")
    else:
        columns = state._basis.of(state._node("ee"), state._tangent.shape[0])
        X = Factor(state._tangent).solve(columns.T)
        estimate = relative_error(perturbed_error(X, state._magnitude()), tangent)
    assert error <= estimate <= 30 * error
    assert (estimate > TOLERANCE) == (n_stages == 1000)
