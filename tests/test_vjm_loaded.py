"""Klimchik's enhanced VJM in the loaded mode (vjm.loaded) against independent oracles.

- Zero load: the tangent of the unloaded pose is the loop-closed VJM's stiffness
  (vjm.loop_stiffness, itself MSA's condensed stiffness).
- The tangent against central differences of the VJM's own equilibrium under
  perturbed loads: the load-dependent terms are the derivative of the equilibrium.
- Closed forms, solved in the test by scipy: a rigid link on a torsion spring
  (``V'' = k + L (Fx cos ψ − Fz sin ψ)``: ``k/L² − P/L`` under an axial
  compression P), a two-link chain of elastic joints (Klimchik's serial
  ``K_θ − H_θθ(F)``), and a beam's own virtual spring, whose tip translations
  lie in its link's frame: its own force does no second-order work on it.
- MSA's loaded tangent on the double pantograph: the agreement physics predicts
  (equal unloaded; the same softening under the payload; closer as the arms are
  split into more beams, since the VJM lumps each beam's compliance at its end).
- Bad input, loads beyond the VJM's critical load, and every returned state closed.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve
from scipy.spatial.transform import Rotation
from test_vjm_loop import portal, skew_loop

import models
import vjm
from msa_core import Material, MechanismError, ModelError, NoEquilibriumError, Section, Structure
from msa_core.elements import BeamProperties, beam_local_stiffness

STEEL = Material(E=210e9, G=81e9)
ROUND = Section.circle(0.03)


def relative(actual, expected):
    """max |actual − expected| / max |expected|."""
    return np.abs(np.asarray(actual) - expected).max() / np.abs(expected).max()


ZERO_LOAD = {
    "pantograph-roller-0.1": (lambda: models.double_pantograph(0.1), "ee"),
    "pantograph-pinned-0.64": (lambda: models.double_pantograph(0.64, top="pinned"), "ee"),
    "pantograph-mid-node": (lambda: models.double_pantograph(0.5), "A1.mid"),
    "lift-3-segments-2": (lambda: models.scissor_lift(3, 0.9, segments=2), "ee"),
    "portal-knee": (portal, "knee"),
    "skew-loop-p2": (skew_loop, "p2"),
    "skew-loop-arm": (skew_loop, "arm"),
}


@pytest.mark.parametrize("case", ZERO_LOAD)
def test_zero_load_tangent_is_the_loop_vjm(case):
    build, node = ZERO_LOAD[case]
    s = build()
    expected = vjm.loop_stiffness(s, node)
    assert relative(vjm.loaded_stiffness(s, node, {}), expected) <= 1e-8


def _central_compliance(s, node, wrench, step):
    """Column k: the central difference of ``node``'s translation and incremental rotation
    (global axes) under ``wrench ± step_k e_k``, from the VJM's own equilibria."""
    columns = []
    for k in range(6):
        ends = []
        for sign in (1.0, -1.0):
            w = np.array(wrench, float)
            w[k] += sign * step[k]
            ends.append(vjm.equilibrium(s, {node: w}).final)
        i = ends[0].node_labels.index(node)
        dx = ends[0].positions[i] - ends[1].positions[i]
        dtheta = Rotation.from_matrix(ends[0].rotations[i] @ ends[1].rotations[i].T).as_rotvec()
        columns.append(np.concatenate([dx, dtheta]) / (2 * step[k]))
    return np.array(columns).T


DERIVATIVE = {
    # half the critical payload: the ee 0.1 m lower, the tangent 30 % softer than unloaded
    "pantograph-0.5": (lambda: models.double_pantograph(0.5), "ee", [0, 0, -3214.0, 0, 0, 0]),
    # a skew 3D loop turned by 0.3 m and 0.5 rad, under dead moments (tangent not symmetric)
    "skew-loop-moments": (skew_loop, "p2", [1e3, -7e2, 2e3, 80, -1.5e2, 1e2]),
    "skew-loop-arm": (skew_loop, "arm", [1e3, 2e3, -3e3, 0, 0, 0]),
}


@pytest.mark.parametrize("case", DERIVATIVE)
def test_tangent_is_the_derivative_of_the_equilibrium(case):
    build, node, wrench = DERIVATIVE[case]
    s = build()
    tangent = vjm.equilibrium(s, {node: wrench}).final.compliance(node)
    step = 1e-4 * np.abs(wrench).max() * np.ones(6)
    # Measured 1e-8: the differences' own truncation. Without the load-dependent terms
    # the tangent would be off by their size (5 % and more here).
    assert relative(_central_compliance(s, node, wrench, step), tangent) <= 1e-5


def _link_on_spring(k, length):
    s = Structure()
    s.add_nodes(["a", "b"], [(0, 0, 0), (length, 0, 0)])
    s.add_rigid_link("a", "b")
    s.add_support("a", kind="revolute", axis=(0, 1, 0), stiffness=k)
    return s


@pytest.mark.parametrize(
    "fx, fz, my",
    [(-100.0, 0.0, 0.0), (-100.0, 40.0, 0.0), (150.0, -80.0, 5.0), (0.0, -200.0, 0.0)],
)
def test_link_on_a_torsion_spring(fx, fz, my):
    """Rotation ψ about y takes the tip to L (cos ψ, 0, −sin ψ); V = ½kψ² − F·x − My ψ."""
    k, length = 250.0, 0.8
    s = _link_on_spring(k, length)
    st = vjm.equilibrium(s, {"b": [fx, 0, fz, 0, my, 0]}).final

    def gradient(p):
        return k * p + fx * length * np.sin(p) + fz * length * np.cos(p) - my

    psi = brentq(gradient, -1.5, 1.5, xtol=1e-15)
    curvature = k + fx * length * np.cos(psi) - fz * length * np.sin(psi)
    J = np.array([-length * np.sin(psi), 0, -length * np.cos(psi), 0, 1, 0])
    assert st.deflection("b")[4] == pytest.approx(psi, rel=1e-12, abs=1e-15)
    assert relative(st.compliance("b"), np.outer(J, J) / curvature) <= 1e-12


def test_axial_compression_on_a_torsion_spring_is_k_over_l2_minus_p_over_l():
    k, length, p = 250.0, 0.8, 100.0
    st = vjm.equilibrium(_link_on_spring(k, length), {"b": [-p, 0, 0, 0, 0, 0]}).final
    assert 1 / st.compliance("b")[2, 2] == pytest.approx(k / length**2 - p / length, rel=1e-12)


def test_two_elastic_joints_in_series_is_klimchiks_serial_chain():
    """Planar chain a-b-c of rigid links, elastic revolutes at a (support) and b.

    Klimchik's loaded-mode stiffness of a serial chain: equilibrium ``K_θ θ = J_θᵀ F``
    and compliance ``J (K_θ − H_θθ(F))⁻¹ Jᵀ`` with ``H = ∂(J_θᵀ F)/∂θ``, here in closed form
    with ``e(φ) = (cos φ, 0, −sin φ)``: ``x_c = L1 e(ψ1) + L2 e(ψ1 + ψ2)``.
    """
    k1, k2, L1, L2 = 900.0, 400.0, 0.6, 0.45
    F = np.array([-300.0, 0.0, -500.0])
    s = Structure()
    s.add_nodes(["a", "b", "b'", "c"], [(0, 0, 0), (L1, 0, 0), (L1, 0, 0), (L1 + L2, 0, 0)])
    s.add_rigid_link("a", "b")
    s.add_joint("b", "b'", kind="revolute", axis=(0, 1, 0), stiffness=k2)
    s.add_rigid_link("b'", "c")
    s.add_support("a", kind="revolute", axis=(0, 1, 0), stiffness=k1)
    st = vjm.equilibrium(s, {"c": [*F, 0, 0, 0]}).final

    def e(p):
        return np.array([np.cos(p), 0.0, -np.sin(p)])

    def de(p):
        return np.array([-np.sin(p), 0.0, -np.cos(p)])

    def gradient(q):
        a, b = q
        return [k1 * a - F @ (L1 * de(a) + L2 * de(a + b)), k2 * b - F @ (L2 * de(a + b))]

    q = fsolve(gradient, [0.0, 0.0], xtol=1e-15)
    a, b = q
    H = np.diag([k1, k2]) + np.array(
        [
            [F @ (L1 * e(a) + L2 * e(a + b)), F @ (L2 * e(a + b))],
            [F @ (L2 * e(a + b)), F @ (L2 * e(a + b))],
        ]
    )
    J = np.zeros((6, 2))
    J[:3, 0], J[:3, 1] = L1 * de(a) + L2 * de(a + b), L2 * de(a + b)
    J[4] = 1.0
    assert np.abs(gradient(q)).max() < 1e-9
    assert st.deflection("c")[4] == pytest.approx(a + b, rel=1e-10)
    assert relative(st.compliance("c"), J @ np.linalg.solve(H, J.T)) <= 1e-10


def _left_jacobian(theta):
    """``exp(θ + δ) = exp(J δ) exp(θ)``, from scipy's rotations by central differences."""
    h, out = 1e-6, np.zeros((3, 3))
    for k in range(3):
        d = np.zeros(3)
        d[k] = h
        plus = Rotation.from_rotvec(theta + d) * Rotation.from_rotvec(theta).inv()
        minus = Rotation.from_rotvec(theta - d) * Rotation.from_rotvec(theta).inv()
        out[:, k] = (plus.as_rotvec() - minus.as_rotvec()) / (2 * h)
    return out


def test_a_beams_own_force_does_no_second_order_work_on_its_virtual_spring():
    """One beam, fixed at a: the VJM is a rigid link and a 6-DOF spring K22 at b whose tip
    translations lie in the link's frame. Under a tip force its deflection is K22⁻¹ [F; 0]
    whatever the force, and the tangent compliance ``T K22⁻¹ Tᵀ``, ``T = blockdiag(I, J(θ))``
    (the tip rotation θ only maps moments to the spring). The corotational beam of MSA
    softens across it under the same axial compression, by about P/L (its chord turns)."""
    length, P = 0.5, 20e3
    s = Structure()
    s.add_nodes(["a", "b"], [(0, 0, 0), (length, 0, 0)])
    s.add_beam("a", "b", section=ROUND, material=STEEL)
    s.add_support("a")
    k22 = beam_local_stiffness(BeamProperties.from_section(ROUND, STEEL), length)[0, 6:, 6:]
    force = np.array([-P, 3e3, -5e3, 0, 0, 0])
    st = vjm.equilibrium(s, {"b": force}).final
    phi = np.linalg.solve(k22, force)
    T = np.eye(6)
    T[3:, 3:] = _left_jacobian(phi[3:])
    assert relative(st.deflection("b"), phi) <= 1e-10
    assert relative(st.compliance("b"), T @ np.linalg.solve(k22, T.T)) <= 1e-8

    axial = {"b": [-P, 0, 0, 0, 0, 0]}
    vjm_c = vjm.equilibrium(s, axial).final.compliance("b")
    msa = s.equilibrium(axial).final
    assert relative(vjm_c, np.linalg.inv(k22)) <= 1e-12
    drop = 3 * STEEL.E * ROUND.Iz / length**3 - 1 / msa.compliance("b")[2, 2]
    assert drop == pytest.approx(P / length, rel=5e-3)  # measured 1.2e-3


# -- against MSA's loaded mode on the double pantograph ---------------------------------


def test_critical_payload_at_h_0_1_is_the_mechanisms():
    """At H = 0.1 m the lift snaps through as a mechanism on its actuator spring (the
    rigid-arm estimate is 48.6 N): the arms' bending, where VJM and MSA differ, hardly
    enters, so the two critical payloads agree (measured 1.3e-5)."""
    lift = models.double_pantograph(0.1)
    down = {"ee": [0, 0, -1.0, 0, 0, 0]}
    v, m = vjm.critical_load(lift, down), lift.critical_load(down)
    assert v.kind == m.kind == "limit point"
    assert v.factor == pytest.approx(m.factor, rel=1e-4)


@pytest.mark.parametrize("height", [0.3, 0.5])
def test_softening_under_the_payload_matches_msa(height):
    """At half MSA's critical payload: zero-load tangents are equal (the loop VJM is
    MSA's), so the payload's softening of k_zz is compared; same sign, within 10 % of
    MSA's (measured 1 % at 0.3 m, 9 % at 0.5 m), the sag within 2 % (0.2 %, 1.3 %) and the
    whole 6x6 tangent within 1 % of its largest entry (0.13 %, 0.54 %)."""
    lift = models.double_pantograph(height)
    payload = 0.5 * lift.critical_load({"ee": [0, 0, -1.0, 0, 0, 0]}).factor
    load = {"ee": [0, 0, -payload, 0, 0, 0]}
    msa, loaded = lift.equilibrium(load).final, vjm.equilibrium(lift, load).final
    unloaded = vjm.loaded_stiffness(lift, "ee", {})
    c0 = np.linalg.inv(unloaded)
    assert relative(c0, lift.compliance("ee")) <= 1e-8
    soft_msa = c0[2, 2] / msa.compliance("ee")[2, 2] - 1
    soft_vjm = c0[2, 2] / loaded.compliance("ee")[2, 2] - 1
    assert soft_msa < -0.2 and soft_vjm < -0.2
    assert soft_vjm / soft_msa == pytest.approx(1, abs=0.1)
    assert loaded.deflection("ee")[2] == pytest.approx(msa.deflection("ee")[2], rel=0.02)
    assert relative(loaded.compliance("ee"), msa.compliance("ee")) <= 0.01


def test_more_beams_per_half_arm_bring_the_vjm_to_msa():
    """The VJM turns each next lever by its nodes' rotations where the beam turns its
    chord: the lumping error falls as the beams shorten (measured at H = 0.7 m and
    8 kN: 2.1 % with one beam per half-arm, 0.40 % with two, 0.083 % with four)."""
    load = {"ee": [0, 0, -8000.0, 0, 0, 0]}
    gaps = []
    for segments in (1, 2):
        lift = models.scissor_lift(height=0.7, segments=segments)
        msa = lift.equilibrium(load).final.compliance("ee")
        gaps.append(relative(vjm.equilibrium(lift, load).final.compliance("ee"), msa))
    assert gaps[0] > 0.01
    assert gaps[1] < gaps[0] / 3


# -- bad input, beyond the critical load, closed states -----------------------------------


def test_bad_loads_name_the_node():
    lift = models.double_pantograph(0.5)
    with pytest.raises(ModelError, match=r"load at node 'ee'.*finite"):
        vjm.equilibrium(lift, {"ee": [0, 0, np.nan, 0, 0, 0]})
    with pytest.raises(ModelError, match=r"load at node 'ee'.*shape"):
        vjm.equilibrium(lift, {"ee": [0, 0, -1]})
    with pytest.raises(ModelError, match=r"'nowhere'.*unknown node"):
        vjm.equilibrium(lift, {"nowhere": [0, 0, -1, 0, 0, 0]})
    with pytest.raises(ModelError, match="zero"):
        vjm.equilibrium(lift, {"ee": [0, 0, 0, 0, 0, 0]})
    with pytest.raises(ModelError, match="steps"):
        vjm.equilibrium(lift, {"ee": [0, 0, -1, 0, 0, 0]}, steps=0)
    st = vjm.equilibrium(lift, {"ee": [0, 0, -100, 0, 0, 0]}).final
    with pytest.raises(ModelError, match="unknown node 'nowhere'"):
        st.compliance("nowhere")


def test_a_node_held_has_no_stiffness():
    s = _link_on_spring(250.0, 0.8)
    with pytest.raises(ModelError, match="node 'b' is held"):
        vjm.loaded_stiffness(s, "b", {"b": [0, 0, -10, 0, 0, 0]})


def test_a_mechanism_is_named():
    s = Structure()
    s.add_nodes(["a", "b"], [(0, 0, 0), (0.5, 0, 0)])
    s.add_beam("a", "b", section=ROUND, material=STEEL)
    s.add_support("a", kind="revolute", axis=(0, 1, 0))  # passive: the beam swings freely
    with pytest.raises(MechanismError, match="mechanism") as caught:
        vjm.equilibrium(s, {"b": [0, 0, -10, 0, 0, 0]})
    assert "b" in caught.value.nodes


def test_beyond_the_critical_payload_is_refused_with_how_far_it_got():
    lift = models.double_pantograph(0.1)
    critical = vjm.critical_load(lift, {"ee": [0, 0, -1.0, 0, 0, 0]})
    assert critical.state.lowest < 1e-3  # the tangent is about to turn singular
    below = vjm.equilibrium(lift, {"ee": [0, 0, -0.999 * critical.factor, 0, 0, 0]})
    assert below.final.stable
    with pytest.raises(NoEquilibriumError, match="past its critical load") as caught:
        vjm.equilibrium(lift, {"ee": [0, 0, -2 * critical.factor, 0, 0, 0]})
    assert 0.45 < caught.value.reached <= 0.5


def test_every_state_of_a_path_is_closed():
    """Independent of the solver's own residual: the nodes of every pin coincide, every
    rigid link keeps its length, the roller stays on the platform's line, the states are
    stable, and the sag grows with the load."""
    lift = models.double_pantograph(0.5)
    path = vjm.equilibrium(lift, {"ee": [0, 0, -5000.0, 0, 0, 0]})
    index = {n: i for i, n in enumerate(path.final.node_labels)}
    edges = [d for _, _, d in lift.graph.edges(data=True)]
    pins = [d["ends"] for d in edges if d["kind"] == "joint" and d["joint"] == "revolute"]
    links = [d["ends"] for d in edges if d["kind"] == "rigid_link"]
    assert len(pins) == 7 and len(links) == 2 and path.factors[-1] == 1.0
    for st in path.states:
        x, X = st.positions, st.coords

        def at(name, points):
            return points[index[name]]

        assert st.stable and st.residual <= vjm.loaded.RESIDUAL
        for i, j in pins:
            assert np.abs(at(i, x) - at(j, x)).max() <= 1e-12
        for i, j in links:
            assert np.linalg.norm(at(j, x) - at(i, x)) == pytest.approx(
                np.linalg.norm(at(j, X) - at(i, X)), abs=1e-12
            )
        platform = at("P+", x) - at("P-", x)
        off_line = np.cross(at("roller", x) - at("P+", x), platform / np.linalg.norm(platform))
        assert np.abs(off_line).max() <= 1e-12
    assert np.all(np.diff([-st.deflection("ee")[2] for st in path.states]) > 0)
