"""No confident wrong number (issue 14): random families of each finding, with fresh seeds.

Each family has an independent oracle: a closed form, a transformation law, or
the structure's known nature (a mechanism). An answer is accepted when it is
exact to the stated tolerance (msa_core.certificate.TOLERANCE, 1e-6), or refused
with the project's error; only with ``accept_inaccurate=True`` is it returned, with
an IllConditionedWarning whose estimate must cover its actual error. Never wrong
and silent.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_properties import blockdiag, probe, random_structure, scaled_error

import msa_core
from msa_core import IllConditionedWarning, InaccurateError, MechanismError, Structure
from msa_core.io import from_dict, to_dict

FRESH = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
"""Fresh seeds on every run (not derandomized): CI explores new cases each time."""

SECTION = msa_core.Section.circle(0.03)
MATERIAL = msa_core.Material(E=70e9, G=25.5e9)
ROTATION = np.array([0, 0, 0, 1, 1, 1])


def unit_vector(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


@FRESH
@given(st.integers(0, 2**32 - 1), st.sampled_from(["auto", "lagrange"]))
def test_a_rigid_body_with_its_own_beam_on_a_pin_is_a_mechanism(seed, method):
    """Finding 1: the beam's stiffness cancels to round-off inside the rigid body, so the pin
    leaves a free rotation; it used to come back as 1e13 with no warning."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=3)
    b = a + unit_vector(rng) * rng.uniform(0.1, 2.0)
    s = Structure()
    s.add_node("a", a)
    s.add_node("b", b)
    s.add_rigid_link("a", "b")
    s.add_beam(
        "a", "b", section=SECTION, material=MATERIAL, orientation=np.cross(b - a, unit_vector(rng))
    )
    s.add_support("a", kind="revolute", axis=unit_vector(rng))
    with pytest.raises(MechanismError, match="mechanism"):
        s.compliance("b", method=method)
    with pytest.raises(MechanismError, match="mechanism"):
        s.solve({"b": [0, 0, -100, 0, 0, 0]}, method=method)


def cantilever_rotation_compliance(p, q, orientation):
    """Rotation compliance (3, 3) at the free end q of a cantilever clamped at p, under a pure
    moment: ``R diag(L/GJ, L/EIy, L/EIz) Rᵀ`` (closed form)."""
    L = np.linalg.norm(q - p)
    ex = (q - p) / L
    ez = orientation - orientation @ ex * ex
    ez /= np.linalg.norm(ez)
    R = np.column_stack([ex, np.cross(ez, ex), ez])
    local = np.diag(
        [L / (MATERIAL.G * SECTION.J), L / (MATERIAL.E * SECTION.Iy), L / (MATERIAL.E * SECTION.Iz)]
    )
    return R @ local @ R.T


def soft_hinge(rng: np.random.Generator) -> tuple[Structure, np.ndarray, float]:
    """Two beams joined by an elastic pin of random axis and stiffness (1e-8 to 1e3 N·m/rad),
    clamped at ``a``; returns it, the axis and the tip's rotation compliance about the axis
    (closed form: the series sum of the two cantilevers' and the hinge's 1/k)."""
    k = 10 ** rng.uniform(-8, 3)
    a = np.zeros(3)
    b = a + unit_vector(rng) * rng.uniform(0.2, 1.0)
    c = b + unit_vector(rng) * rng.uniform(0.2, 1.0)
    axis = unit_vector(rng)
    v1, v2 = np.cross(b - a, unit_vector(rng)), np.cross(c - b, unit_vector(rng))
    s = Structure()
    s.add_nodes(["a", "b", "b'", "c"], [a, b, b, c])
    s.add_beam("a", "b", section=SECTION, material=MATERIAL, orientation=v1)
    s.add_beam("b'", "c", section=SECTION, material=MATERIAL, orientation=v2)
    s.add_joint("b", "b'", kind="revolute", axis=axis, stiffness=k)
    s.add_support("a")
    exact = (
        axis
        @ (cantilever_rotation_compliance(a, b, v1) + cantilever_rotation_compliance(b, c, v2))
        @ axis
        + 1 / k
    )
    return s, axis, exact


@FRESH
@given(st.integers(0, 2**32 - 1))
def test_a_soft_hinge_between_two_beams_adds_in_series(seed):
    """Finding 2: under a pure moment at the tip, the rotation about the hinge axis is exact
    to 1e-6 wherever it is returned by default, silently; otherwise refused
    (InaccurateError), and with accept_inaccurate=True returned with a warning whose
    estimate covers the actual error (the estimate is the error's first order, doubled)."""
    s, axis, exact = soft_hinge(np.random.default_rng(seed))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            C = s.compliance("c")
        except InaccurateError as err:
            refused = err
        except msa_core.SolverError as err:  # singular to working precision: refused
            assert "singular" in str(err), err
            return
        else:
            assert abs(axis @ C[3:, 3:] @ axis - exact) <= 1e-6 * exact
            return
    assert refused.estimate > 1e-6
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            C = s.compliance("c", accept_inaccurate=True)
        except msa_core.SolverError as err:  # beyond what even a warning can carry
            assert "reciprocity" in str(err) or "singular" in str(err), err
            return
    (warned,) = [w for w in caught if w.category is IllConditionedWarning]
    estimate = float(str(warned.message).split("off by ")[1].split()[0])
    # the estimate is of each entry against sqrt(C_ii C_jj): so the axis's, against this
    scale = (np.abs(axis) @ np.sqrt(np.abs(C[3:, 3:].diagonal()))) ** 2
    assert abs(axis @ C[3:, 3:] @ axis - exact) <= estimate * scale


def transformed(s: Structure, *, scale=1.0, shift=(0.0, 0.0, 0.0), order=None) -> Structure:
    """The same structure with every length times ``scale`` (and section constants, springs
    as the units demand), moved by ``shift``, its nodes listed in ``order``."""
    d = to_dict(s)
    for node in d["nodes"]:
        node["xyz"] = list(np.asarray(node["xyz"]) * scale + shift)
    for beam in d["beams"]:
        sec = beam["section"]
        sec["A"] *= scale**2
        for name in ("Iy", "Iz", "J"):
            sec[name] *= scale**4
    for joint in d["joints"] + d["supports"]:
        if joint.get("stiffness"):
            joint["stiffness"] *= scale if joint["kind"] == "prismatic" else scale**3
    if order is not None:
        d["nodes"] = [d["nodes"][k] for k in order]
    return from_dict(d)


cases = st.tuples(st.integers(0, 2**32 - 1), st.integers(3, 7), st.booleans())


@FRESH
@given(cases, st.sampled_from([1e-6, 1e-3, 1e3, 1e6]), st.sampled_from(["auto", "lagrange"]))
def test_compliance_follows_the_units(case, scale, method):
    """Finding 11: lengths times s (sections and springs with them) scale the compliance by
    s^-(1 + r_i + r_j), r = 1 on rotations: exact, whatever the scale, on both paths (the
    saddle-point system used to be refused or called a mechanism at 1e-6 and 1e6)."""
    s = random_structure(*case)
    node = probe(s)
    C = s.compliance(node, method=method)
    expected = C * scale ** -(1.0 + ROTATION[:, None] + ROTATION[None, :])
    got = transformed(s, scale=scale).compliance(node, method=method)
    assert scaled_error(got, expected, expected) < 1e-8


@FRESH
@given(cases, st.integers(0, 2**32 - 1))
def test_compliance_is_the_same_in_any_node_order_and_far_from_the_origin(case, seed):
    """Findings 1 and 13: the answer depends on neither the order of the nodes in the file
    nor the distance from the origin (1e6 times the structure's size)."""
    s = random_structure(*case)
    node = probe(s)
    C = s.compliance(node)
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(s.nodes))
    shift = unit_vector(rng) * 1e6 * np.ptp(s.arrays().coords, axis=0).max()
    for other in (transformed(s, order=order), transformed(s, shift=shift)):
        assert scaled_error(other.compliance(node), C, C) < 1e-8


def test_rigid_motion_of_the_frame_rotates_the_stiffness():
    """The frame-invariance property test (tests/test_properties.py) with a half-turn."""
    s = random_structure(5, 6, True)
    q = np.diag([-1.0, -1.0, 1.0])
    q6 = blockdiag(q)
    rotated = random_structure(5, 6, True, rotation=q)
    expected = q6 @ s.stiffness(probe(s)) @ q6.T
    assert scaled_error(rotated.stiffness(probe(s)), expected, expected) < 1e-8


def test_redundant_and_singular_structures_never_crash_the_interpreter():
    """Finding 9: redundant and singular systems, many times in one process, after ordinary
    solves: each raises the project's error; the interpreter never dies (SuperLU once
    segfaulted here)."""
    script = textwrap.dedent(
        """
        import numpy as np, models, msa_core
        from msa_core import Structure, Section, Material
        sec, mat = Section.circle(0.03), Material(E=70e9, G=25.5e9)
        refused = 0
        for trial in range(40):
            models.double_pantograph(0.2 + 0.01 * trial).compliance("ee")
            for case in range(3):
                s = Structure()
                s.add_nodes(["a", "b", "c"], [(0, 0, 0), (1, 0, 0), (0.5, 0, 0.5)])
                s.add_rigid_link("a", "b")
                s.add_beam("a", "c", section=sec, material=mat)
                s.add_beam("c", "b", section=sec, material=mat)
                if case == 0:  # two pins on one rigid body: redundant
                    s.add_support("a", kind="revolute", axis=(0, 1, 0))
                    s.add_support("b", kind="revolute", axis=(0, 1, 0))
                elif case == 1:  # one pin: a mechanism
                    s.add_support("a", kind="revolute", axis=(0, 1, 0))
                else:  # fixed twice: redundant
                    s.add_support("a"); s.add_support("b")
                for call in (lambda: s.compliance("c"), lambda: s.solve({"c": [0, 0, 1, 0, 0, 0]}),
                             lambda: s.stiffness("c"), lambda: s.compliance("c", solver="pinv")):
                    try:
                        call()
                    except msa_core.MSAError:
                        refused += 1
        print(refused)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    # Every call refused, but the stiffness at c of the pinned body: holding c stops its turn.
    assert int(done.stdout.split()[-1]) == 40 * (3 * 4 - 1)


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_a_lift_in_other_units_on_the_saddle_point_system(scale):
    """The double pantograph with every length times 1e-6 or 1e6 (sections and springs with
    them): the saddle-point system gives the compliance the units say."""
    import models

    base = models.double_pantograph(0.5).compliance("ee", method="lagrange")
    lift = models.scissor_lift(
        2,
        0.5 * scale,
        arm_length=0.5 * scale,
        section=msa_core.Section.circle(0.03 * scale),
        actuator_stiffness=1e6 * scale,
    )
    expected = base * scale ** -(1.0 + ROTATION[:, None] + ROTATION[None, :])
    got = lift.compliance("ee", method="lagrange")
    assert scaled_error(got, expected, expected) < 1e-8


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_the_loop_closed_vjm_in_other_units(scale):
    """vjm.loop_stiffness on the double pantograph in micrometres and in kilometres: the
    stiffness the units say (it used to call both a mechanism)."""
    import models
    import vjm

    base = vjm.loop_stiffness(models.double_pantograph(0.5), "ee")
    lift = models.scissor_lift(
        2,
        0.5 * scale,
        arm_length=0.5 * scale,
        section=msa_core.Section.circle(0.03 * scale),
        actuator_stiffness=1e6 * scale,
    )
    expected = base * scale ** (1.0 + ROTATION[:, None] + ROTATION[None, :])
    got = vjm.loop_stiffness(lift, "ee")
    assert scaled_error(got, expected, expected) < 1e-8


@FRESH
@given(st.integers(0, 2**32 - 1))
def test_refinement_on_the_elements_makes_a_soft_hinge_exact(seed):
    """Where the eliminated stiffness factorises, its soft hinge's stiffness is partly
    round-off of the stiff beam terms summed with it (the plain solve, refined on the
    assembled matrix, is up to 3e-5 off over this family); refined on residuals summed
    element by element in extended precision it is exact to 1e-10 of the closed form
    (measured: 2.5e-14 over 400 seeds), and the default compliance is then returned silently."""
    from msa_core.elimination import elimination
    from msa_core.reduction import reduce

    s, axis, exact = soft_hinge(np.random.default_rng(seed))
    arrays = s.arrays()
    reduced = reduce(arrays, elimination(arrays))
    if not reduced.positive:  # the hinge's pivot is below what a factor can tell from zero
        return
    tn = reduced.basis.of(arrays.node_labels.index("c"), reduced.size)
    x, _ = reduced.solve(tn.T)
    C = tn @ reduced.refined_by_elements(tn.T, x)
    assert abs(axis @ C[3:, 3:] @ axis - exact) <= 1e-10 * exact
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        C = s.compliance("c")
    assert abs(axis @ C[3:, 3:] @ axis - exact) <= 1e-6 * exact


def hinged_chain(rng: np.random.Generator, n: int, hinge: int, stiffness: float | None):
    """A random zigzag chain of ``n`` beams clamped at node 0, cut at node ``hinge`` by a
    revolute joint about a random axis (passive where ``stiffness`` is None); returns the
    structure, the node coordinates (n + 1, 3), the beams' orientations (n, 3) and the axis."""
    points = np.cumsum(rng.uniform(-1, 1, (n + 1, 3)) * 0.05 + [0.1, 0.0, 0.0], axis=0)
    axis = unit_vector(rng)
    orientations = [np.cross(points[k + 1] - points[k], unit_vector(rng)) for k in range(n)]
    s = Structure()
    s.add_nodes([f"n{k}" for k in range(n + 1)], points)
    s.add_node("h", points[hinge])
    starts = [f"n{k}" for k in range(n)]
    starts[hinge] = "h"
    s.add_beams(
        starts,
        [f"n{k + 1}" for k in range(n)],
        section=SECTION,
        material=MATERIAL,
        orientation=orientations,
    )
    s.add_joint(f"n{hinge}", "h", kind="revolute", axis=axis, stiffness=stiffness)
    s.add_support("n0")
    return s, points, orientations, axis


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.sampled_from(["auto", "lagrange"]))
def test_a_large_mechanism_is_named_by_what_moves(seed, method):
    """Finding 3: a chain of 520-700 beams (more DOFs than the dense diagnosis takes) with a
    free hinge is refused as a mechanism that names what moves: the part beyond the hinge
    turns about the axis, so every named node lies beyond it, and the first named is the
    direction in which some node moves most, ``max |(a × (x_k − x_h))_d|`` (independent of
    the engine: the rigid rotation of the outer part)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(520, 700))
    hinge = int(rng.integers(n // 4, 3 * n // 4))
    s, points, _, axis = hinged_chain(rng, n, hinge, None)
    assert 6 * len(s.nodes) > msa_core.diagnostics.DIAGNOSED_DOFS
    with pytest.raises(MechanismError, match="1 zero-stiffness mode; mode 1 moves") as caught:
        s.compliance(f"n{n}", method=method)
    moved = caught.value.modes[0]
    outer = {f"n{k}" for k in range(hinge + 1, n + 1)} | {"h"}
    assert {node for node, _ in moved} <= outer
    swing = np.cross(axis, points[hinge + 1 :] - points[hinge])
    k, d = np.unravel_index(np.argmax(np.abs(swing)), swing.shape)
    assert moved[0] == (f"n{hinge + 1 + k}", "ux uy uz".split()[d])


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_a_large_valid_structure_is_not_called_a_mechanism(seed):
    """The same chains with a spring in the hinge (1e-2 to 1e3 N·m/rad) are answered: the
    rotation about the axis at the tip under a pure moment is the series sum of the hinge's
    1/k and the beams' (closed forms, as for finding 2) to 1e-6, or the answer is refused as
    inaccurate, never as a mechanism."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(520, 700))
    hinge = int(rng.integers(n // 4, 3 * n // 4))
    k = 10 ** rng.uniform(-2, 3)
    s, points, orientations, axis = hinged_chain(rng, n, hinge, k)
    C = s.compliance(f"n{n}")
    beams = sum(
        cantilever_rotation_compliance(points[i], points[i + 1], orientations[i]) for i in range(n)
    )
    exact = axis @ beams @ axis + 1 / k
    assert abs(axis @ C[3:, 3:] @ axis - exact) <= 1e-6 * exact


def test_a_long_lift_without_its_actuator_is_named_as_a_mechanism():
    """A 2000-stage lift's free mode is about 1e-17 of its unit-diagonal eliminated stiffness,
    the valid lift's smallest eigenvalue 3e-10 (1.2e-11 at 10,000 stages): the large diagnosis
    names the first and passes the second (tests/test_long_lifts.py answers it). The free
    mode is the scissor's own: the lift folds, so the platform moves most, vertically."""
    import models

    free = models.scissor_lift(2000, 500.0, actuator_stiffness=None)
    with pytest.raises(MechanismError, match="1 zero-stiffness mode; mode 1 moves") as caught:
        free.compliance("ee")
    assert caught.value.modes[0][0][1] == "uz"
    assert "ee" in caught.value.nodes


@pytest.mark.parametrize("n", [300, 1000])
def test_long_lifts_are_certified_silently(n):
    """Long lifts are ill-conditioned (a condition estimate ~1e10 at 1000 stages, where the
    old policy warned) but accurate: their compliance is certified, with no warning, and
    follows the periodic structure's exact cubic law in n (tests/test_long_lifts.py) to 1e-6
    of the 300-stage lift's (the cubic fitted through 30, 100 and 300 stages is the
    oracle)."""
    import models

    def cz(k):
        return models.scissor_lift(k, 0.25 * k).compliance("ee")[2, 2]

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = cz(n)
        ks = np.array([30, 100, 200, 300])
        values = np.array([cz(int(k)) for k in ks])
    cubic = np.polyfit(ks, values, 3)
    assert abs(np.polyval(cubic, n) - got) <= 1e-6 * abs(got)


def test_a_4000_beam_cantilever_on_the_saddle_point_system_is_refused():
    """Finding 5: in absolute coordinates the beams' rounded stiffness does not leave their
    large rigid motions free, and the tip deflection was 0.65 % off PL³/3EI silently. Now
    refused (the error estimate counts that round-off, or the condition is past the
    singular limit); the default elimination answers it to 1e-8."""
    from structures import MATERIAL as MAT
    from structures import RECT, cantilever

    s = cantilever(segments=4000)
    with pytest.raises(msa_core.SolverError, match="not certified|singular to working"):
        s.compliance("tip", method="lagrange")
    exact = 0.7**3 / (3 * MAT.E * RECT.Iz)
    assert abs(s.compliance("tip")[2, 2] - exact) <= 1e-8 * exact


def soft_actuator_law(heights, k):
    """The sweep's compliances at actuator stiffness ``k`` by C(k) = C_inf + c/k (one spring on
    the only soft mode, exact), C_inf and c from two certified sweeps at 10 and 100 N/m (an
    extrapolation from stiffer ones, 1e3 and 1e4 N/m, is itself 1e-6 off at 1e-4 N/m)."""
    import models

    stiff = [models.sweep(heights, actuator_stiffness=a).compliance for a in (10.0, 100.0)]
    c = (stiff[0] - stiff[1]) / (1 / 10 - 1 / 100)
    return stiff[1] - c / 100 + c / k


def law_error(soft, law):
    scale = np.sqrt(np.einsum("pii->pi", soft))
    return (np.abs(soft - law) / (scale[:, :, None] * scale[:, None, :])).max()


@pytest.mark.parametrize("k", [1e-3, 1e-4])
def test_a_sweep_with_a_soft_actuator_is_exact(k):
    """Finding 4: with a 1e-3 or 1e-4 N/m actuator the batched poses are not certified and go
    to the single engine, whose refinement on the elements makes them exact: returned
    silently, and to 1e-6 of C(k) = C_inf + c/k."""
    import models

    heights = [0.3, 0.5]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        soft = models.sweep(heights, actuator_stiffness=k).compliance
    assert law_error(soft, soft_actuator_law(heights, k)) <= 1e-6


def test_a_sweep_with_a_softer_actuator_is_refused_or_returned_with_its_error():
    """At 5e-5 N/m a pose is beyond what the elimination can factor and the saddle-point
    answer is off: refused by default, naming the pose; with accept_inaccurate=True
    returned with a warning whose estimate covers its distance from C(k) = C_inf + c/k."""
    import models

    heights, k = [0.3, 0.5], 5e-5
    with pytest.raises(InaccurateError, match=r"pose \d"):
        models.sweep(heights, actuator_stiffness=k)
    with pytest.warns(IllConditionedWarning, match="may be off by") as caught:
        soft = models.sweep(heights, actuator_stiffness=k, accept_inaccurate=True).compliance
    estimate = max(
        float(str(w.message).split("off by ")[1].split()[0])
        for w in caught
        if w.category is IllConditionedWarning
    )
    assert law_error(soft, soft_actuator_law(heights, k)) <= estimate + 1e-6


def test_a_scissor_grid_in_absolute_coordinates_is_certified():
    """A 20 x 20 scissor grid closes rings, so it is reduced in absolute coordinates, where a
    beam's deflections are mostly its rigid motion. Met as deformations by K_jj, the rigid
    motions cost nothing exactly; met by the rounded 12 x 12 stiffness, the certificate had to
    count that matrix's work on them (7e-6 estimated: refused, though 3e-8 off). Returned
    silently, and within 1e-6 of the saddle-point system's answer."""
    import math

    from models.builders import grid

    s = grid(20, 20, math.radians(90))
    node = "u10,10.a.mid"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        C = s.compliance(node)
    assert s.plan().method == "elimination"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IllConditionedWarning)
        reference = s.compliance(node, method="lagrange", accept_inaccurate=True)
    scale = np.sqrt(np.outer(np.diag(C), np.diag(C)))
    assert np.abs(C - reference).max() <= 1e-6 * scale.max()
