"""Natural frequencies and mode shapes (msa_core.modal): closed forms, the laws every
mode obeys, and the errors that replace a zero or an infinite frequency.

Oracles: the Euler–Bernoulli cantilever (β L = 1.8751, 4.6941, 7.8548), fixed–free
axial and torsional rods (ω = (2n − 1)π/(2L)·√(E/ρ), √(G/ρ) for a circle), a point
mass on a massless cantilever (exact: a cubic Hermite beam is its exact static
stiffness), and, for every mode, the Rayleigh quotient on the saddle-point
system's own node stiffness (independent of the elimination), mass
orthogonality, the constraints and the effective masses' sum.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from structures import portal

import models
from msa_core import Material, MechanismError, ModelError, Section, Structure, modal
from msa_core.modal import mass_matrix

STEEL = Material(E=210e9, G=80e9, rho=7850.0)
ROD = Section.circle(0.03)
BETA_L = np.array([1.8751040687, 4.6940911330, 7.8547574382])


def rod(elements: int, material: Material = STEEL, section: Section = ROD, length: float = 1.0):
    """A straight beam along x of ``elements`` beams, clamped at x = 0 (node 0)."""
    s = Structure()
    x = np.linspace(0.0, length, elements + 1)
    s.add_nodes(list(range(elements + 1)), np.c_[x, 0 * x, 0 * x])
    s.add_beams(range(elements), range(1, elements + 1), section=section, material=material)
    s.add_support(0)
    return s


def cantilever_bending(n: int) -> float:
    """The n-th (0-based) bending frequency of the clamped-free rod (Hz)."""
    EI, rhoA = STEEL.E * ROD.Iy, STEEL.rho * ROD.A
    return BETA_L[n] ** 2 * math.sqrt(EI / rhoA) / (2 * math.pi)


def rod_frequency(n: int, modulus: float, length: float = 1.0) -> float:
    """The n-th (0-based) axial or torsional frequency of the fixed-free rod (Hz)."""
    return (2 * n + 1) / (4 * length) * math.sqrt(modulus / STEEL.rho)


@pytest.mark.parametrize("mass", ["consistent", "lumped"])
def test_cantilever_converges_to_euler_bernoulli(mass):
    errors = []
    for elements in (4, 8, 16, 32):
        f = rod(elements).modes(k=6, mass=mass).frequencies
        np.testing.assert_allclose(f[::2], f[1::2], rtol=1e-9)  # a circle bends alike in y and z
        errors.append(np.abs(f[::2] / [cantilever_bending(n) for n in range(3)] - 1))
    errors = np.array(errors)
    assert np.all(np.diff(errors, axis=0) < 0)  # every mode closer at every refinement
    # The Hermite consistent mass converges as h⁴, the lumped one as h²: the last halving
    # divides every error by 16 (4).
    order = 4 if mass == "consistent" else 2
    np.testing.assert_allclose(errors[-2] / errors[-1], 2.0**order, rtol=0.02)
    assert errors[-1].max() < (3e-6 if mass == "consistent" else 3e-3)


def test_consistent_mass_bounds_the_cantilever_from_above():
    """Rayleigh–Ritz: the consistent mass with an exact-stiffness element gives upper bounds."""
    f = rod(8).modes(k=6).frequencies[::2]
    assert np.all(f > [cantilever_bending(n) for n in range(3)])


@pytest.mark.parametrize(
    ("direction", "modulus"), [("ux", STEEL.E), ("rx", STEEL.G)], ids=["axial", "torsion"]
)
def test_rods_converge_to_their_closed_forms(direction, modulus):
    errors = []
    for elements in (10, 20, 40):
        m = rod(elements).modes(k=24)
        chosen = m.frequencies[np.array(m.dominant) == direction][:2]
        errors.append(np.abs(chosen / [rod_frequency(n, modulus) for n in range(2)] - 1))
    errors = np.array(errors)
    assert np.all(np.diff(errors, axis=0) < 0)
    assert errors[-1].max() < 2e-3
    # The linear consistent mass converges as h²: halving the beams quarters the error.
    np.testing.assert_allclose(errors[1] / errors[2], 4.0, rtol=0.01)


def massless_cantilever(length: float = 0.8):
    return rod(1, Material(E=70e9, G=25.5e9), length=length)


@pytest.mark.parametrize("mass", ["consistent", "lumped"])
def test_point_mass_on_massless_cantilever(mass):
    L, m = 0.8, 12.0
    s = massless_cantilever(L)
    s.add_mass(1, m)
    E = 70e9
    got = s.modes(k=3, mass=mass)
    bending = math.sqrt(3 * E * ROD.Iy / L**3 / m) / (2 * math.pi)
    axial = math.sqrt(E * ROD.A / L / m) / (2 * math.pi)
    np.testing.assert_allclose(got.frequencies, [bending, bending, axial], rtol=1e-12)
    assert got.dominant[2] == "ux"
    with pytest.raises(ModelError, match=r"k=4 modes asked for, but at most 3 motions"):
        s.modes(k=4, mass=mass)


def test_point_mass_with_rotational_inertia():
    """Six closed forms: stretching, twist, and the two-DOF bending of a tip with inertia."""
    L, m, inertia = 0.8, 12.0, np.diag([0.3, 0.05, 0.02])
    E, G = 70e9, 25.5e9
    s = massless_cantilever(L)
    s.add_mass(1, m, inertia)
    got = s.modes(k=6).frequencies
    expected = [math.sqrt(E * ROD.A / L / m), math.sqrt(G * ROD.J / L / inertia[0, 0])]
    EI = E * ROD.Iy
    tip = np.array([[12 * EI / L**3, 6 * EI / L**2], [6 * EI / L**2, 4 * EI / L]])
    for rotary in (inertia[1, 1], inertia[2, 2]):
        mass = np.diag([m, rotary])
        w2 = np.linalg.eigvals(np.linalg.solve(mass, tip)).real
        expected += list(np.sqrt(w2))
    np.testing.assert_allclose(got, np.sort(expected) / (2 * np.pi), rtol=1e-10)


def pantograph(mass_kind_payload: float = 20.0):
    s = models.double_pantograph(0.5, material=Material(70e9, 25.5e9, rho=2700.0))
    s.add_mass("ee", mass_kind_payload, np.diag([0.2, 0.1, 0.3]))
    return s


FRAME_COLUMN = Section.rectangle(0.08, 0.05)


def frame(column: Section = FRAME_COLUMN) -> Structure:
    """A 3D portal frame: four columns, a square top of tubes, masses on two corners."""
    s = Structure()
    corners = [(0, 0), (1.2, 0), (1.2, 0.8), (0, 0.8)]
    for k, (x, y) in enumerate(corners):
        s.add_node(f"b{k}", (x, y, 0.0))
        s.add_node(f"t{k}", (x, y, 1.5))
        s.add_support(f"b{k}")
    material = Material(E=210e9, G=80e9, rho=7850.0)
    s.add_beams(
        [f"b{k}" for k in range(4)],
        [f"t{k}" for k in range(4)],
        section=column,
        material=material,
        orientation=(1, 0, 0),
    )
    s.add_beams(
        [f"t{k}" for k in range(4)],
        [f"t{(k + 1) % 4}" for k in range(4)],
        section=Section.tube(0.06, 0.004),
        material=material,
        orientation=(0, 0, 1),
    )
    s.add_mass("t0", 50.0)
    s.add_mass("t2", 30.0, np.diag([1.0, 2.0, 3.0]))
    return s


CASES = {
    "pantograph": (pantograph, "consistent"),
    "pantograph lumped": (pantograph, "lumped"),
    "frame": (frame, "consistent"),
    "frame lumped": (frame, "lumped"),
    "20-stage lift (eigsh)": (
        lambda: models.scissor_lift(20, 5.0, material=Material(70e9, 25.5e9, rho=2700.0)),
        "consistent",
    ),
}


@pytest.mark.parametrize("case", CASES)
def test_every_mode_obeys_rayleigh_orthogonality_and_the_constraints(case):
    build, mass = CASES[case]
    s = build()
    got = s.modes(k=8, mass=mass)
    U = got.shapes.reshape(len(got.frequencies), -1).T  # (6n, k)
    system = s.system()
    K, C, M = system.stiffness_matrix, system.constraint_matrix, mass_matrix(s.arrays(), mass)
    omega2 = got.omega**2
    np.testing.assert_allclose(np.einsum("ai,ai->i", U, K @ U), omega2, rtol=1e-8)
    np.testing.assert_allclose(U.T @ (M @ U), np.eye(U.shape[1]), atol=1e-8)
    assert np.abs(C @ U).max() <= 1e-10 * np.abs(U).max()
    assert np.all(np.diff(got.frequencies) >= 0) and got.frequencies[0] > 0
    np.testing.assert_allclose(got.kinetic.sum(axis=1), 1.0, rtol=1e-10)


@pytest.mark.parametrize("mass", ["consistent", "lumped"])
def test_dense_and_eigsh_agree(monkeypatch, mass):
    """Also with the lumped mass, whose rotations carry none (a singular M in shift-invert)."""
    s = models.scissor_lift(20, 5.0, material=Material(70e9, 25.5e9, rho=2700.0))
    s.add_mass("ee", 20.0)
    sparse = s.modes(k=6, mass=mass)
    monkeypatch.setattr(modal, "DENSE_MODES", 10_000)
    dense = s.modes(k=6, mass=mass)
    assert (sparse.solver, dense.solver) == ("eigsh", "dense")
    # eigsh certifies each 1/ω² to modal.RESIDUAL = 1e-8 (dense eigh is backward stable)
    np.testing.assert_allclose(sparse.frequencies, dense.frequencies, rtol=1e-8)
    sign = np.sign(np.einsum("kna,kna->k", sparse.shapes, dense.shapes))
    np.testing.assert_allclose(
        sparse.shapes * sign[:, None, None], dense.shapes, atol=1e-8 * np.abs(dense.shapes).max()
    )
    np.testing.assert_allclose(sparse.effective_mass, dense.effective_mass, rtol=1e-7, atol=1e-9)


def test_effective_masses_sum_to_the_total_mass():
    """All modes of a model whose supports carry no mass: the effective masses add up
    to the whole mass along x, y, z and to the moments of inertia about the reference."""
    s = Structure()
    s.add_nodes(["a", "b", "c", "d"], [(0, 0, 0), (0, 0, 0.3), (0.7, 0, 0.6), (0.9, 0.4, 1.0)])
    s.add_beam("a", "b", section=ROD, material=Material(E=210e9, G=80e9))  # massless stub
    s.add_beams(["b", "c"], ["c", "d"], section=ROD, material=STEEL)
    s.add_mass("d", 4.0, [[0.2, 0.01, 0], [0.01, 0.1, 0], [0, 0, 0.3]])
    s.add_support("a")
    reference = (0.1, -0.2, 0.4)
    for mass in ("consistent", "lumped"):
        r = s.plan().elimination.n_reduced
        k = r if mass == "consistent" else r - 6  # lumped: b's and c's rotations have no mass
        got = s.modes(k=k, mass=mass, reference=reference)
        np.testing.assert_allclose(got.effective_mass.sum(axis=0), got.total_mass, rtol=1e-9)
        beams = STEEL.rho * ROD.A * (np.hypot(0.7, 0.3) + np.linalg.norm([0.2, 0.4, 0.4]))
        np.testing.assert_allclose(got.total_mass[:3], beams + 4.0, rtol=1e-12)
    with pytest.raises(ModelError, match=f"k={r - 5} modes asked for, but at most {r - 6} motions"):
        s.modes(k=r - 5, mass="lumped")


def test_mass_at_a_support_moves_with_the_ground():
    s = rod(4)
    got = s.modes(k=s.plan().elimination.n_reduced)
    assert np.all(got.effective_mass.sum(axis=0)[:3] < got.total_mass[:3])


def test_payload_lowers_the_lift_and_the_stiffness_is_unchanged():
    bare = models.double_pantograph(0.5)
    loaded = models.double_pantograph(0.5, payload_mass=20.0)
    np.testing.assert_array_equal(bare.compliance("ee"), loaded.compliance("ee"))
    assert [m.node for m in loaded.masses] == ["ee"]
    with pytest.raises(ModelError, match="no mass"):
        bare.modes()
    got = loaded.modes(k=3)  # massless arms: the payload's three translations
    assert sorted(got.dominant) == ["ux", "uy", "uz"]
    assert np.all(got.frequencies > 0)


# --- errors: named, before any solve -------------------------------------------------------


@pytest.mark.parametrize("n_stages", [2, 20], ids=["dense", "eigsh"])
def test_mechanism_is_named_not_a_zero_frequency(n_stages):
    s = models.scissor_lift(n_stages, 0.25 * n_stages, actuator_stiffness=None, payload_mass=20.0)
    with pytest.raises(MechanismError, match="mechanism: 1 zero-stiffness mode") as err:
        s.modes(k=2)
    assert f"A{n_stages - 1}.top" in err.value.nodes


def test_unsupported_part_is_named():
    s = rod(2)
    s.add_nodes(["p", "q"], [(0, 1, 0), (1, 1, 0)])
    s.add_beam("p", "q", section=ROD, material=STEEL)
    with pytest.raises(MechanismError, match="'p', 'q' are connected to no support"):
        s.modes()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"k": 0}, r"k must be an integer >= 1"),
        ({"k": 2.0}, r"k must be an integer >= 1"),
        ({"k": True}, r"k must be an integer >= 1"),
        ({"k": 99}, r"k=99 modes asked for, but the structure moves in only 12 coordinates"),
        ({"mass": "diagonal"}, r"mass must be one of consistent, lumped; got 'diagonal'"),
        ({"reference": (0, 0)}, r"reference must be a point of 3 finite numbers"),
        ({"reference": (0, 0, np.nan)}, r"reference must be a point of 3 finite numbers"),
    ],
)
def test_bad_arguments_are_refused(kwargs, message):
    with pytest.raises(ModelError, match=message):
        rod(2).modes(**kwargs)


def test_no_mass_is_refused():
    with pytest.raises(ModelError, match=r"no beam has a density .* no point mass"):
        rod(2, Material(E=210e9, G=80e9)).modes()


def test_constraint_loops_are_diagnosed_by_the_saddle_point_system():
    s = portal()
    s.add_rigid_link("tl", "tr")
    s.add_rigid_link("tl", "tr'")
    s.add_mass("tl", 1.0)
    with pytest.raises(ModelError, match="redundant constraints: 'joint0', 'link0'"):
        s.modes(k=1)


def test_modes_as_strict_json(tmp_path):
    got = pantograph().modes(k=4)
    path = tmp_path / "modes.json"
    got.to_json(path)
    data = json.loads(path.read_text())
    np.testing.assert_array_equal(data["frequencies"], got.frequencies)
    assert data["dominant"] == list(got.dominant) and data["nodes"] == list(got.node_labels)
    assert np.array(data["shapes"]).shape == got.shapes.shape
    np.testing.assert_array_equal(got.shape("ee"), got.shapes[:, got.node_labels.index("ee")])
    with pytest.raises(ModelError, match="unknown node 'nowhere'"):
        got.shape("nowhere")


# --- the lift over its heights -----------------------------------------------------------

ALUMINIUM = Material(70e9, 25.5e9, rho=2700.0)


def test_frequency_sweep_is_each_pose_s_modes():
    heights = np.linspace(0.1, 0.9, 7)
    r = models.frequency_sweep(heights, k=5, payload_mass=20.0, material=ALUMINIUM)
    assert r.frequencies.shape == (7, 5) and r.dominant.shape == (7, 5)
    for h, f, eff in zip(heights, r.frequencies, r.effective_mass, strict=True):
        one = models.double_pantograph(h, payload_mass=20.0, material=ALUMINIUM).modes(k=5)
        np.testing.assert_allclose(f, one.frequencies, rtol=1e-12)
        np.testing.assert_allclose(eff, one.effective_mass, rtol=1e-9, atol=1e-12)


def test_frequency_sweep_on_an_executor_and_in_chunks():
    from concurrent.futures import ThreadPoolExecutor

    serial = models.frequency_sweep(k=4, payload_mass=20.0, material=ALUMINIUM)
    with ThreadPoolExecutor(2) as pool:
        parallel = models.frequency_sweep(
            k=4, executor=pool, chunk_size=7, payload_mass=20.0, material=ALUMINIUM
        )
    np.testing.assert_array_equal(serial.frequencies, parallel.frequencies)
    assert json.loads(json.dumps(serial.as_dict()))["dominant"] == serial.dominant.tolist()


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"k": 0}, ModelError, "k must be an integer >= 1"),
        ({}, ModelError, "the structure has no mass"),
        ({"payload_mass": 20.0, "k": 4}, ModelError, "at most 3 motions"),
        ({"payload_mass": -1.0}, ModelError, "payload_mass must be a finite number > 0"),
        ({"payload_inertia": np.eye(3)}, ModelError, "payload_inertia needs a payload_mass"),
        ({"payload_mass": 20.0, "actuator_stiffness": None, "k": 2}, MechanismError, "mechanism"),
        ({"payload_mass": 20.0, "height": 0.5}, ModelError, "height is not a keyword"),
    ],
)
def test_frequency_sweep_refuses_bad_input_by_name(kwargs, error, message):
    kwargs = {"k": 3, **kwargs}
    with pytest.raises(error, match=message):
        models.frequency_sweep([0.3, 0.6], **kwargs)


def test_figures_of_frequencies_and_mode_shapes(tmp_path):
    from models.modal_figures import frequency_figure, mode_shape_figure, mode_solution

    r = models.frequency_sweep(np.linspace(0.2, 0.8, 4), k=4, payload_mass=20.0, material=ALUMINIUM)
    png = b"\x89PNG\r\n\x1a\n"
    assert frequency_figure(r, tmp_path / "f.png").read_bytes().startswith(png)
    lift = models.double_pantograph(0.5, payload_mass=20.0, material=ALUMINIUM)
    found = lift.modes(k=6)
    assert mode_shape_figure(lift, found, tmp_path / "m.png").read_bytes().startswith(png)
    drawn = mode_solution(lift, found, 0)
    assert np.linalg.norm(drawn.deflections[:, :3], axis=1).max() == pytest.approx(1e-3)
    with pytest.raises(ModelError, match="mode 6 out of range: 6 modes"):
        mode_solution(lift, found, 6)
    with pytest.raises(ModelError, match="of another structure"):
        mode_solution(models.double_pantograph(0.5, top="pinned"), found, 0)
    out_of_plane = models.double_pantograph(0.5, payload_mass=20.0).modes(k=3)
    out_of_plane = dataclasses.replace(out_of_plane, kinetic=np.eye(6)[[1, 1, 1]])
    with pytest.raises(ModelError, match="none of the 3 modes moves in the x-z plane"):
        mode_shape_figure(lift, out_of_plane, tmp_path / "none.png")


def test_modes_of_a_beam_with_end_releases_are_refused_by_name():
    """Released beams condense their stiffness; their mass is not condensed yet: refused."""
    s = Structure()
    s.add_nodes(["a", "b"], [(0, 0, 0), (1, 0, 0)])
    s.add_beam(
        "a",
        "b",
        section=Section.circle(0.03),
        name="arm",
        material=Material(E=70e9, G=25.5e9, rho=2700),
        releases={"j": ("ry",)},
    )
    s.add_support("a")
    with pytest.raises(ModelError, match="beam 'arm' has end releases"):
        s.modes(k=2)
