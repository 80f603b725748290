"""Every bad input gets a clear error naming the item, before any solve."""

import warnings

import numpy as np
import pytest
from structures import MATERIAL, cantilever

import models
from msa_core import (
    IllConditionedWarning,
    InaccurateError,
    Material,
    MechanismError,
    ModelError,
    Section,
    SolverError,
    Structure,
)

SEC = Section.circle(0.02)


def two_nodes(b=(1.0, 0.0, 0.0)):
    s = Structure()
    s.add_node("a", (0, 0, 0))
    s.add_node("b", b)
    return s


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda s: s.add_node("a", (1, 2, 3)), "duplicate node 'a'"),
        (lambda s: s.add_node("c", (np.nan, 0, 0)), "node 'c' coordinates: must be finite"),
        (lambda s: s.add_node("ground", (0, 0, 0)), "reserved"),
        (lambda s: s.add_beam("a", "zz", section=SEC, material=MATERIAL), "unknown node 'zz'"),
        (
            lambda s: s.add_beam("a", "b", section=SEC, material=MATERIAL, orientation=(2, 0, 0)),
            "parallel",
        ),
        (lambda s: s.add_joint("a", "b"), "not coincident"),
        (lambda s: s.add_support("a", kind="revolute", axis=(0, 2, 0)), "unit vector"),
        (lambda s: s.add_support("a", kind="revolute", axis=(0, 0, 0)), "unit vector"),
        (lambda s: s.add_support("a", kind="hinge"), "kind must be one of"),
        (
            lambda s: s.add_support("a", kind="prismatic", axis=(1, 0, 0), stiffness=-1.0),
            "stiffness: must be a finite number > 0",
        ),
        (lambda s: s.add_support("a", kind="fixed", stiffness=1.0), "no free motion"),
        (lambda s: s.add_support("a", kind=["fixed"]), r"kind must be one of .*; got \['fixed'\]"),
        (lambda s: s.add_joint("a", "b", kind=np.array(["weld"])), "kind must be one of"),
        (lambda s: s.add_support("a", kind="revolute", stiffness=True), "stiffness: .* got True"),
        (lambda s: s.add_support("a", kind="revolute", stiffness="1e6"), "stiffness: .* got '1e6'"),
        (
            lambda s: s.add_node(3, [10**5000, 0, 0]),
            "node 3 coordinates: .* list too long to print",
        ),
        (
            lambda s: s.add_beam(10**5000, "b", section=SEC, material=MATERIAL),
            "unknown node int too long to print",
        ),
        (
            lambda s: s.add_beam("a", "b", section=[10**5000], material=MATERIAL),
            "section must be a msa_core.Section, got list too long to print",
        ),
    ],
)
def test_bad_definitions(build, match):
    with pytest.raises(ModelError, match=match):
        build(two_nodes())


def test_zero_length_beam():
    with pytest.raises(ModelError, match="zero length"):
        two_nodes((0.0, 0.0, 0.0)).add_beam("a", "b", section=SEC, material=MATERIAL)


def test_duplicate_connection_name():
    s = two_nodes()
    s.add_beam("a", "b", section=SEC, material=MATERIAL, name="arm")
    with pytest.raises(ModelError, match="duplicate connection 'arm'"):
        s.add_rigid_link("a", "b", name="arm")


@pytest.mark.parametrize(
    "loads, match",
    [
        ({"zz": [1, 0, 0, 0, 0, 0]}, "unknown node 'zz'"),
        ({"tip": [1, 0, 0]}, r"shape \(6,\)"),
        ({"tip": [np.inf, 0, 0, 0, 0, 0]}, "finite"),
    ],
)
def test_bad_loads(loads, match):
    with pytest.raises(ModelError, match=match):
        cantilever().solve(loads)


def test_unsupported_part_is_named():
    s = cantilever()
    s.add_node("x", (5, 0, 0))
    s.add_node("y", (6, 0, 0))
    s.add_beam("x", "y", section=SEC, material=MATERIAL)
    with pytest.raises(MechanismError, match="'x', 'y' are connected to no support"):
        s.compliance("tip")


def test_lift_without_actuator_is_a_mechanism_of_its_height():
    s = models.double_pantograph(0.5, actuator_stiffness=None)  # a passive slider
    with pytest.raises(MechanismError, match="1 zero-stiffness mode") as err:
        s.compliance("ee")
    assert ("A1.top", "uz") in err.value.modes[0] and ("B1.top", "uz") in err.value.modes[0]


def test_stiffness_at_a_fixed_node_is_unbounded():
    with pytest.raises(ModelError, match="redundant constraints"):
        cantilever().stiffness("n0")


def test_unknown_solver_and_pinv_size_limit():
    with pytest.raises(ModelError, match="solver must be one of"):
        cantilever().solve({"tip": [1, 0, 0, 0, 0, 0]}, solver="cholesky")
    with pytest.raises(ModelError, match="limited to 3000 unknowns"):
        cantilever(segments=600).compliance("tip", solver="pinv")


def test_lsqr_that_does_not_converge_says_so():
    with pytest.raises(SolverError, match="lsqr did not converge in 3 iterations"):
        models.double_pantograph(0.5).compliance("ee", solver="lsqr", iter_lim=3)


def hinged_cantilever(k: float) -> Structure:
    """Two beams joined by an elastic pin of stiffness ``k`` (N·m/rad), fixed at ``a``."""
    s = Structure()
    for name, x in (("a", 0.0), ("b", 0.5), ("b'", 0.5), ("c", 1.0)):
        s.add_node(name, (x, 0, 0))
    s.add_beam("a", "b", section=SEC, material=MATERIAL)
    s.add_beam("b'", "c", section=SEC, material=MATERIAL)
    s.add_joint("b", "b'", kind="revolute", axis=(0, 1, 0), stiffness=k)
    s.add_support("a")
    return s


def test_an_answer_above_the_tolerance_is_refused_and_returned_on_request():
    """A pin of 1e-8 N·m/rad between two stiff beams: its pivot is below what the eliminated
    factor can tell from zero, and the saddle-point answer, in which the beams' rounded terms
    swamp the spring, is off by more than the tolerance. Refused by default, saying by how
    much and how to opt in; with accept_inaccurate=True returned with a warning whose
    estimate covers the error against the closed form (the series sum of the hinge's swing
    (L/2)²/k and the cantilever's L³/3EI)."""
    k = 1e-8
    exact = 0.25 / k + 1 / (3 * MATERIAL.E * SEC.Iy)
    with pytest.raises(
        InaccurateError, match=r"estimated error is \d\.\de-0\d.*accept_inaccurate=True"
    ) as refused:
        hinged_cantilever(k).compliance("c")
    assert refused.value.estimate > refused.value.tolerance == 1e-6
    with pytest.warns(IllConditionedWarning, match=r"may be off by (\d\.\de-\d\d)") as caught:
        C = hinged_cantilever(k).compliance("c", accept_inaccurate=True)
    (warned,) = [w for w in caught if w.category is IllConditionedWarning]
    estimate = float(str(warned.message).split("off by ")[1].split()[0])
    assert abs(C[2, 2] - exact) <= estimate * C[2, 2]


@pytest.mark.parametrize("k, tolerance", [(1e-7, 1e-9), (1e-4, 1e-6)])
def test_a_soft_pin_the_factor_resolves_is_certified(k, tolerance):
    """A pin the eliminated factor resolves is answered silently, its compliance and a load
    case alike. At 1e-7 N·m/rad the first
    answer is 1.5e-6 off (round-off of the beams' terms summed with the spring's), above the
    tolerance: refined on the elements' own sums it is exact (to 1e-9 of the closed form);
    at 1e-4 the first answer is certified as it is (2e-9 off), to the stated 1e-6."""
    exact = 0.25 / k + 1 / (3 * MATERIAL.E * SEC.Iy)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        C = hinged_cantilever(k).compliance("c")
        uz = hinged_cantilever(k).solve({"c": [0, 0, -1.0, 0, 0, 0]}).deflection("c")[2]
    assert abs(C[2, 2] - exact) <= tolerance * exact
    assert abs(-uz - exact) <= tolerance * exact  # a load case the same as the compliance


def test_well_conditioned_system_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", IllConditionedWarning)
        hinged_cantilever(1e2).compliance("c")


def test_answer_swamped_by_round_off_is_refused():
    """A 1000-stage lift at h/l = 0.5 in absolute coordinates (the saddle-point system):
    condition ~1e15; its computed compliance breaks Maxwell–Betti reciprocity and is refused.
    (The default relative coordinates answer it: tests/test_long_lifts.py.)"""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IllConditionedWarning)
        with pytest.raises(SolverError, match="singular to working precision|breaks reciprocity"):
            models.scissor_lift(1000, 250.0).compliance("ee", method="lagrange")


SECTIONS = {
    "circle overflows": (
        lambda: Section.circle(1e200),
        r"^Section\.circle\(d=1e\+200\): a property overflows floating point$",
    ),
    "numpy circle overflows": (
        lambda: Section.circle(np.float64(1e200)),
        r"Section\.circle\(d=np\.float64\(1e\+200\)\): a property "
        "overflows",
    ),
    "int circle overflows": (
        lambda: Section.circle(10**200),
        r"Section\.circle\(d=1000.*overflows",
    ),
    "circle to inf": (
        lambda: Section.circle(1e77),
        r"Section\.circle\(d=1e\+77\): Section\.Iy: must be a finite number > 0, "
        r"got inf",
    ),
    "circle underflows": (
        lambda: Section.circle(1e-100),
        r"Section\.circle\(d=1e-100\): Section\.Iy: .* got 0\.0",
    ),
    "rectangle overflows": (
        lambda: Section.rectangle(1e200, 1.0),
        r"Section\.rectangle\(b=1e\+200, h=1\.0\): a property overflows",
    ),
    "rectangle underflows": (
        lambda: Section.rectangle(1e-200, 1e-200),
        r"Section\.rectangle\(b=1e-200, h=1e-200\): Section\.A: .* got 0\.0",
    ),
    "circle inf": (lambda: Section.circle(float("inf")), r"Section\.circle\.d: .* got inf"),
    "circle nan": (lambda: Section.circle(float("nan")), r"Section\.circle\.d: .* got nan"),
    "circle bool": (lambda: Section.circle(True), r"Section\.circle\.d: .* got True"),
    "circle str": (lambda: Section.circle("0.03"), r"Section\.circle\.d: .* got '0\.03'"),
    "circle huge int": (
        lambda: Section.circle(10**5000),
        r"Section\.circle\.d: .* got int too long to print",
    ),
    "rectangle str": (lambda: Section.rectangle(0.1, "h"), r"Section\.rectangle\.h: .* got 'h'"),
    "section inf": (lambda: Section(A=1e308 * 10, Iy=1.0, Iz=1.0, J=1.0), r"Section\.A: .* inf"),
    "section bool": (lambda: Section(A=1.0, Iy=1.0, Iz=False, J=1.0), r"Section\.Iz: .* False"),
    "section str": (lambda: Section(A=1.0, Iy=1.0, Iz=1.0, J="1"), r"Section\.J: .* '1'"),
    "section list": (lambda: Section(A=[1.0], Iy=1.0, Iz=1.0, J=1.0), r"Section\.A: .* \[1\.0\]"),
    "material nan": (lambda: Material(E=float("nan"), G=1.0), r"Material\.E: .* nan"),
    "material huge int": (lambda: Material(E=1.0, G=10**400), r"Material\.G: .* 1000"),
    "material bool": (lambda: Material(E=True, G=1.0), r"Material\.E: .* True"),
    "material str": (lambda: Material(E=70e9, G="25e9"), r"Material\.G: .* '25e9'"),
}


@pytest.mark.parametrize("case", SECTIONS)
def test_sections_and_materials_refuse_what_floating_point_cannot_hold(case):
    """Issue 14 #12: Section.circle(1e200) overflowed into a raw OverflowError."""
    make, message = SECTIONS[case]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning on the way either
        with pytest.raises(ModelError, match=message):
            make()


def test_sections_near_the_limits_are_kept_exactly():
    assert Section.circle(1e70).A == np.pi * 1e70**2 / 4
    assert Section.rectangle(1e-50, 2e-50).Iy == 1e-50 * (2e-50) ** 3 / 12
