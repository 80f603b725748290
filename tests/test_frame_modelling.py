"""Modelling like a frame program (issue 16): supports by their motions, elastic supports,
beam end releases, reactions and diagnostics in the user's words.

Each new form is checked against the same structure written the long way (coincident
helper nodes and one-motion joints), to round-off: 1e-10 of the largest entry.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import msa_core
from msa_core import Material, MechanismError, ModelError, Section, Structure
from msa_core.batch import PoseSolver
from msa_core.vocabulary import DIRECTIONS

RTOL = 1e-10
MATERIAL = Material(E=210e9, nu=0.3)
RECT = Section(A=6e-4, Iy=5e-8, Iz=1.8e-7, J=1.1e-7)
"""Iy != Iz, so that swapped local axes cannot pass unnoticed."""
TILTED = np.array([[0.6, 0.0, 0.8], [0.0, 1.0, 0.0], [-0.8, 0.0, 0.6]])
"""A support frame (rows) turned about global y."""
LOADS = {
    "b": [2e3, -1e3, -5e3, 300.0, 0.0, 150.0],
    "c": [0.0, 4e3, -2e3, 0.0, -200.0, 0.0],
    "e": [-1e3, 0.0, -3e3, 0.0, 0.0, 400.0],
}


def close(ours: np.ndarray, reference: np.ndarray, rtol: float = RTOL) -> None:
    scale = np.abs(reference).max()
    assert scale > 0
    worst = np.abs(ours - reference).max() / scale
    assert worst <= rtol, f"differs by {worst:.1e} of the largest entry"


def support_the_long_way(s: Structure, node, fixed=(), springs=None, frame=None) -> object:
    """A support written as a chain of coincident helper nodes, one joint per motion that is
    not held rigidly (elastic ones with their spring), welded to the ground at its end.

    Returns the last helper node (whose support carries the reaction)."""
    axes = np.eye(3) if frame is None else np.asarray(frame, float)
    springs = springs or {}
    last = node
    for k, direction in enumerate(DIRECTIONS):
        if direction in fixed:
            continue
        helper = f"{node} helper {direction}"
        s.add_node(helper, s.position(node))
        s.add_joint(
            last,
            helper,
            kind="prismatic" if k < 3 else "revolute",
            axis=axes[k % 3],
            stiffness=springs.get(direction),
        )
        last = helper
    s.add_support(last, kind="fixed")
    return last


def three_columns(e_height: float) -> Structure:
    """The frames' columns a-b, c-d, e-f and the beam b-c, node e at height ``e_height``
    (m); no supports, and no beam c-e yet."""
    s = Structure()
    for name, xyz in {
        "a": (0, 0, 0),
        "b": (0, 0, 3),
        "c": (4, 0, 3),
        "d": (4, 0, 0),
        "e": (4, 3, e_height),
        "f": (4, 3, 0),
    }.items():
        s.add_node(name, xyz)
    for i, j, v in (
        ("a", "b", (1, 0.2, 0)),
        ("b", "c", (0, 0.3, 1)),
        ("c", "d", (0, 1, 0)),
        ("e", "f", (1, 0, 0.1)),
    ):
        s.add_beam(i, j, section=RECT, material=MATERIAL, orientation=v, name=f"{i}{j}")
    return s


def frame_3d(supports) -> Structure:
    """A 3D frame of five beams on three columns; ``supports(s, node, **form)`` adds each."""
    s = three_columns(e_height=3.0)
    s.add_beam("c", "e", section=RECT, material=MATERIAL, orientation=(0.4, 0, 1), name="ce")
    supports(s, "a", fixed=("ux", "uy", "uz"), springs={"rz": 4e4})  # a ball, elastic in rz
    supports(s, "d", fixed=("ux", "uy", "uz", "rx", "rz"))  # a pin about y
    supports(
        s,
        "f",
        springs={"ux": 3e6, "uy": 2e6, "uz": 2e5, "rx": 5e4, "ry": 1e3, "rz": 2e4},
        frame=TILTED,
    )  # elastic in every motion, in a tilted frame
    return s


def new_form(s: Structure, node, **form) -> None:
    s.add_support(node, **form)


@pytest.mark.parametrize("method", ["elimination", "lagrange"])
def test_supports_by_their_motions_equal_the_long_way(method):
    short, helpers = frame_3d(new_form), {}
    long = frame_3d(
        lambda s, node, **form: helpers.__setitem__(node, support_the_long_way(s, node, **form))
    )
    ours = short.solve(LOADS, method=method)
    theirs = long.solve(LOADS, method=method)
    assert ours.info.method == method
    close(ours.deflections, theirs.deflections[: len(short.nodes)])
    for node, helper in helpers.items():
        close(ours.reaction(node), theirs.reaction(helper))
    assert np.abs(ours.resultant()).max() <= 1e-9 * np.abs(ours.loads).max()
    for node in ("b", "e"):
        close(short.compliance(node, method=method), long.compliance(node, method=method))


def test_the_batched_path_frees_several_motions_per_support():
    short = frame_3d(new_form)
    arrays = short.arrays()
    solver = PoseSolver(arrays, arrays.node_labels.index("e"))
    assert solver.batch is not None  # the batched dense path, not the single engine
    close(solver.compliance(arrays.coords[None])[0], short.compliance("e"))


def test_a_kind_support_is_the_same_support_by_its_motions():
    """``kind="revolute"`` about y is the pin ``fixed=(ux, uy, uz, rx, rz)``; with a stiffness
    it is the same with ``springs={"ry": k}``; a prismatic support along a tilted axis is
    the frame form."""

    def with_support(**form):
        s = Structure()
        s.add_node("a", (0, 0, 0))
        s.add_node("b", (2, 0, 1))
        s.add_beam("a", "b", section=RECT, material=MATERIAL)
        s.add_support("a", **form)
        s.add_support("b", kind="prismatic", axis=(0, 0, 1), stiffness=1e5)
        return s.compliance("b")

    pin = ("ux", "uy", "uz", "rx", "rz")
    close(with_support(kind="revolute"), with_support(fixed=pin))
    close(
        with_support(kind="revolute", stiffness=2e4), with_support(fixed=pin, springs={"ry": 2e4})
    )
    close(
        with_support(kind="prismatic", axis=TILTED[0], stiffness=3e5),
        with_support(fixed=("uy", "uz", "rx", "ry", "rz"), springs={"ux": 3e5}, frame=TILTED),
    )


@pytest.mark.parametrize(
    "form, message",
    [
        ({"fixed": "ux"}, r"support 'support0' fixed: expected a sequence of directions"),
        (
            {"fixed": ("ux", "uw")},
            r"each direction must be one of ux, uy, uz, rx, ry, rz; got 'uw'",
        ),
        ({"fixed": ("ux", "ux")}, r"'ux' is named twice"),
        ({"fixed": ("ux",), "springs": {"ux": 1e3}}, r"'ux' is both fixed and elastic"),
        ({"springs": {"uz": -1.0}}, r"springs\['uz'\]: must be a finite number > 0"),
        ({"springs": {"uz": None}}, r"springs\['uz'\]: must be a number > 0, got None"),
        ({"fixed": ()}, r"holds no motion"),
        ({"fixed": ("uz",), "kind": "revolute"}, r"give kind or fixed=/springs=, not both"),
        ({"fixed": ("uz",), "axis": (1, 0, 0)}, r"give axis or fixed=/springs=, not both"),
        ({"fixed": ("uz",), "frame": TILTED[[1, 0, 2]]}, r"right-handed orthonormal"),
        ({"fixed": ("uz",), "frame": 2 * TILTED}, r"right-handed orthonormal"),
        ({"frame": TILTED}, r"frame names the motions of fixed= and springs="),
        ({"kind": "fixed", "stiffness": 1.0}, r"a fixed support has no free motion"),
    ],
)
def test_bad_supports_are_refused_naming_them(form, message):
    s = Structure()
    s.add_node("a", (0, 0, 0))
    with pytest.raises(ModelError, match=message):
        s.add_support("a", **form)
    assert s.connections == []


# --- end releases --------------------------------------------------------------------------

CIRCLE = Section.circle(0.05)
PIN_Y = ("ux", "uy", "uz", "rx", "rz")
"""A pin about global y, by its fixed motions."""


def propped_cantilever(span=4.0, **releases) -> Structure:
    """Clamped at a; at b a clamp too, but the beam m-b released there (``releases``)."""
    s = Structure()
    for name, x in (("a", 0.0), ("m", span / 2), ("b", span)):
        s.add_node(name, (x, 0.0, 0.0))
    s.add_beam("a", "m", section=CIRCLE, material=MATERIAL, name="am")
    s.add_beam("m", "b", section=CIRCLE, material=MATERIAL, name="mb", releases=releases)
    s.add_support("a")
    s.add_support("b")
    return s


@pytest.mark.parametrize("method", ["elimination", "lagrange"])
def test_a_hinge_released_beam_is_the_propped_cantilever(method):
    """Point load P at midspan: prop reaction 5P/16, fixed-end moment 3PL/16, deflection
    under the load 7PL³/768EI (e.g. AISC Manual, beam diagram 13)."""
    L, P = 4.0, 1e4
    s = propped_cantilever(L, j=("ry", "rz"))
    sol = s.solve({"m": [0, 0, -P, 0, 0, 0]}, method=method)
    EI = MATERIAL.E * CIRCLE.Iy
    assert sol.deflection("m")[2] == pytest.approx(-7 * P * L**3 / (768 * EI), rel=1e-12)
    assert sol.reaction("b")[2] == pytest.approx(5 * P / 16, rel=1e-12)
    # the wall's moment about y holds the drooping beam up: x toward -z is +ry, so it is -My
    assert sol.reaction("a")[4] == pytest.approx(-3 * P * L / 16, rel=1e-12)
    assert abs(sol.reaction("b")[4]) <= 1e-9 * P * L  # the hinge carries no moment


@pytest.mark.parametrize("method", ["elimination", "lagrange"])
def test_axial_and_torsion_releases_carry_nothing(method):
    """With ux and rx released at b, a horizontal load and a torque at midspan go all to a."""
    L, H, T = 4.0, 5e3, 300.0
    s = propped_cantilever(L, j=("ux", "rx"))
    sol = s.solve({"m": [H, 0, 0, T, 0, 0]}, method=method)
    assert sol.deflection("m")[0] == pytest.approx(H * L / 2 / (MATERIAL.E * CIRCLE.A), rel=1e-12)
    assert sol.deflection("m")[3] == pytest.approx(T * L / 2 / (MATERIAL.G * CIRCLE.J), rel=1e-12)
    assert np.abs(sol.reaction("b")[[0, 3]]).max() <= 1e-12 * H
    assert sol.reaction("a")[[0, 3]] == pytest.approx([-H, -T], rel=1e-12)


def three_hinged_frame(span=6.0, height=4.0, hinge="release") -> Structure:
    """Pinned at A and E, columns A-B and E-D, beam B-C-D with a hinge at the crown C."""
    a = span / 2
    s = Structure()
    for name, xyz in {
        "A": (0, 0, 0),
        "B": (0, 0, height),
        "C": (a, 0, height),
        "D": (span, 0, height),
        "E": (span, 0, 0),
    }.items():
        s.add_node(name, xyz)
    s.add_beam("A", "B", section=CIRCLE, material=MATERIAL, orientation=(1, 0, 0))
    if hinge == "release":
        s.add_beam("B", "C", section=CIRCLE, material=MATERIAL, releases={"j": ("rz",)})
    else:  # the long way: a second node at the crown and a revolute joint about y
        s.add_node("C'", (a, 0, height))
        s.add_beam("B", "C'", section=CIRCLE, material=MATERIAL)
        s.add_joint("C'", "C", kind="revolute", axis=(0, 1, 0))
    s.add_beam("C", "D", section=CIRCLE, material=MATERIAL)
    s.add_beam("D", "E", section=CIRCLE, material=MATERIAL, orientation=(1, 0, 0))
    s.add_support("A", fixed=PIN_Y)
    s.add_support("E", fixed=PIN_Y)
    return s


def test_the_three_hinged_frame_has_its_statically_determinate_reactions():
    """P at the crown: vertical reactions P/2, horizontal thrust P a / 2h (moments about the
    crown hinge of either half), whatever the members' stiffness."""
    span, height, P = 6.0, 4.0, 2e4
    s = three_hinged_frame(span, height)
    sol = s.solve({"C": [0, 0, -P, 0, 0, 0]})
    thrust = P * (span / 2) / (2 * height)
    assert sol.reaction("A")[[0, 2]] == pytest.approx([thrust, P / 2], rel=1e-12)
    assert sol.reaction("E")[[0, 2]] == pytest.approx([-thrust, P / 2], rel=1e-12)
    long = three_hinged_frame(span, height, hinge="joint").solve({"C": [0, 0, -P, 0, 0, 0]})
    close(sol.deflections, long.deflections[: len(s.nodes)])


RELEASES = [
    {"j": ("ry",)},
    {"j": ("rz",)},
    {"i": ("ry", "rz")},
    {"j": ("ux",)},
    {"i": ("rx",)},
    {"i": ("ry",), "j": ("rz", "ux")},
    {"i": ("uy", "rz")},
]


def frame_with_releases(releases, long_way: bool) -> Structure:
    """The 3D frame of :func:`frame_3d` with releases on the skew beam c-e; the long way
    splits its ends and joins them by joints along or about its local axes."""
    s = three_columns(e_height=3.5)
    orientation = (0.4, 0.1, 1)
    if not long_way:
        s.add_beam(
            "c",
            "e",
            section=RECT,
            material=MATERIAL,
            orientation=orientation,
            releases=releases,
            name="ce",
        )
    else:
        ends = {"i": "c", "j": "e"}
        inner = {end: (f"{node} end" if end in releases else node) for end, node in ends.items()}
        for end, node in inner.items():
            if node != ends[end]:
                s.add_node(node, s.position(ends[end]))
        s.add_beam(
            inner["i"],
            inner["j"],
            section=RECT,
            material=MATERIAL,
            orientation=orientation,
            name="ce",
        )
        axes = s.beam_axes("ce")
        for end, directions in releases.items():
            last = inner[end]
            chain = [d for d in DIRECTIONS if d in directions]
            for direction in chain:
                k = DIRECTIONS.index(direction)
                helper = ends[end] if direction == chain[-1] else f"{last}+{direction}"
                if helper != ends[end]:
                    s.add_node(helper, s.position(ends[end]))
                s.add_joint(
                    last, helper, kind="prismatic" if k < 3 else "revolute", axis=axes[k % 3]
                )
                last = helper
    s.add_support("a")
    s.add_support("d", fixed=PIN_Y)
    s.add_support("f", fixed=("ux", "uy", "uz"), springs={"rx": 5e4, "ry": 1e3, "rz": 2e4})
    return s


@pytest.mark.parametrize("releases", RELEASES, ids=[str(r) for r in RELEASES])
@pytest.mark.parametrize("method", ["elimination", "lagrange"])
def test_releases_in_local_axes_equal_the_long_way(releases, method):
    short, long = frame_with_releases(releases, False), frame_with_releases(releases, True)
    ours = short.solve(LOADS, method=method)
    theirs = long.solve(LOADS, method=method)
    assert ours.info.method == method
    index = [long.nodes.index(n) for n in short.nodes]
    close(ours.deflections, theirs.deflections[index])
    for node in ("a", "d", "f"):
        close(ours.reaction(node), theirs.reaction(node))
    close(short.compliance("e", method=method), long.compliance("e", method=method))


def test_a_released_beam_keeps_the_relative_reduction_exact():
    """The relative coordinates meet each beam as K_jj of its deformation t_j − D t_i: exact
    for a condensed stiffness too (its rigid motions stay in the null space), so
    K = Mᵀ K_jj M, M = [−D, I], for every release that leaves no mechanism."""
    from msa_core.elements import BeamProperties, beam_local_stiffness, condense, rigid_transfer

    properties = BeamProperties(MATERIAL.E, MATERIAL.G, RECT.A, RECT.Iy, RECT.Iz, RECT.J)
    k = beam_local_stiffness(properties, [1.7])
    lever = np.array([[1.7, 0.0, 0.0]])
    M = np.hstack([-rigid_transfer(lever)[0], np.eye(6)])
    for releases in RELEASES:
        mask = frame_with_releases(releases, False).runs[4].releases  # the beam c-e
        kc = condense(k, mask[None])[0]
        close(kc, M.T @ kc[6:, 6:] @ M, rtol=1e-13)
    s = frame_with_releases(RELEASES[-2], False)
    from msa_core import reduction
    from msa_core.elimination import elimination

    arrays = s.arrays()
    reduced = reduction.reduce(arrays, elimination(arrays))
    assert isinstance(reduced.basis, reduction.RelativeBasis)
    e = arrays.node_labels.index("e")
    close(reduced.compliance(e), s.compliance("e", method="lagrange"))


def test_a_released_structure_is_solved_pose_by_pose():
    s = frame_with_releases(RELEASES[0], False)
    arrays = s.arrays()
    solver = PoseSolver(arrays, arrays.node_labels.index("e"))
    assert solver.batch is None  # the batched path factors unreleased beams only
    close(solver.compliance(arrays.coords[None])[0], s.compliance("e"))
    from msa_core.batch import batch_plan

    with pytest.raises(ModelError, match="beam 'ce' has end releases: no batched path"):
        batch_plan(arrays, 0, solver.plan.elimination)


@pytest.mark.parametrize(
    "releases, message",
    [
        ({"i": ("ux",), "j": ("ux",)}, r"beam 'beam0': releases .* a mechanism by itself"),
        ({"i": ("rx",), "j": ("rx",)}, r"a mechanism by itself"),
        ({"i": ("uy",), "j": ("uy",)}, r"a mechanism by itself"),
        ({"i": ("uz", "ry"), "j": ("ry",)}, r"a mechanism by itself"),
        ({"k": ("ux",)}, r"beam 'beam0' releases: ends are 'i' and 'j', got 'k'"),
        ({"i": "rz"}, r"releases\['i'\]: expected a sequence of directions"),
        ({"i": ("rw",)}, r"releases\['i'\]: each direction must be one of"),
        (("rz",), r"beam 'beam0' releases: expected a mapping"),
    ],
)
def test_bad_releases_are_refused_naming_the_beam(releases, message):
    s = Structure()
    s.add_node("a", (0, 0, 0))
    s.add_node("b", (1, 0, 0))
    with pytest.raises(ModelError, match=message):
        s.add_beam("a", "b", section=RECT, material=MATERIAL, releases=releases)
    assert s.connections == []


def test_beam_axes_are_the_local_frame():
    s = frame_with_releases({}, False)
    axes = s.beam_axes("ce")
    ex = (s.position("e") - s.position("c")) / np.linalg.norm(s.position("e") - s.position("c"))
    np.testing.assert_allclose(axes[0], ex, atol=1e-15)
    np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-15)
    assert axes[2] @ np.cross(np.array([0.4, 0.1, 1.0]), ex) == pytest.approx(0, abs=1e-15)
    np.testing.assert_allclose(np.cross(axes[2], axes[0]), axes[1], atol=1e-15)
    with pytest.raises(ModelError, match="unknown beam 'nope'"):
        s.beam_axes("nope")


# --- reactions and diagnostics in the user's words -----------------------------------------

INTERNAL = ("weld", "sup:", "helper", "joint", "ground", "row", "multiplier", "lagrange", "dof")
"""Words of the engine's insides that a message about a frame of beams and supports must
not use (the structures below have no joints)."""


def speaks_the_users_words(message: str, structure: Structure) -> None:
    lowered = message.lower()
    leaked = [word for word in INTERNAL if word in lowered]
    assert not leaked, f"{leaked} in {message!r}"
    assert any(repr(n) in message or f"{n}:" in message for n in structure.nodes) or any(
        repr(c) in message for c in structure.connections
    ), message


def on_two_balls() -> Structure:
    """A beam on two ball supports: free to spin about its own axis."""
    s = Structure()
    s.add_node("left", (0, 0, 0))
    s.add_node("right", (3, 0, 0))
    s.add_beam("left", "right", section=RECT, material=MATERIAL, name="girder")
    s.add_support("left", fixed=("ux", "uy", "uz"), name="west")
    s.add_support("right", fixed=("ux", "uy", "uz"), name="east")
    return s


def twice_held() -> Structure:
    s = on_two_balls()
    s.add_support("left", fixed=("rx",), name="west again")
    s.add_support("left", fixed=("rx",), name="west once more")
    return s


def hinged_twice() -> Structure:
    """Two beams released about the same axis at their common node: the node spins."""
    s = Structure()
    for name, x in (("a", 0.0), ("m", 2.0), ("b", 4.0)):
        s.add_node(name, (x, 0.0, 0.0))
    s.add_beam("a", "m", section=RECT, material=MATERIAL, releases={"j": ("rz",)})
    s.add_beam("m", "b", section=RECT, material=MATERIAL, releases={"i": ("rz",)})
    s.add_support("a")
    s.add_support("b")
    return s


@pytest.mark.parametrize(
    "build, error, expected",
    [
        (
            on_two_balls,
            MechanismError,
            r"mechanism: 1 zero-stiffness mode; mode 1 moves (left|right):rx",
        ),
        (
            twice_held,
            ModelError,
            r"redundant constraints: 'west again', 'west once more' hold the "
            r"same motions twice",
        ),
        (hinged_twice, MechanismError, r"mode 1 moves m:ry"),
    ],
)
@pytest.mark.parametrize("method", ["auto", "lagrange"])
def test_diagnostics_name_the_users_nodes_and_supports(build, error, expected, method):
    s = build()
    with pytest.raises(error, match=expected) as caught:
        s.solve({s.nodes[-1]: [0, 0, -1e3, 0, 0, 0]}, method=method)
    speaks_the_users_words(str(caught.value), s)


def test_the_words_check_can_fail():
    s = on_two_balls()
    with pytest.raises(AssertionError, match="weld"):
        speaks_the_users_words("a weld to 'left' is redundant", s)
    with pytest.raises(AssertionError):
        speaks_the_users_words("sup:E.1:rx moves", s)


def test_a_reaction_where_there_is_no_support_is_refused_naming_the_supports():
    s = frame_3d(new_form)
    sol = s.solve(LOADS)
    with pytest.raises(
        ModelError,
        match=r"^node 'b' has no support, so no reaction; the "
        r"supports are at nodes 'a', 'd', 'f'$",
    ):
        sol.reaction("b")


# --- the topology file ---------------------------------------------------------------------


@pytest.mark.parametrize("releases", [{}, RELEASES[-2]], ids=["no releases", "releases"])
def test_supports_by_motions_and_releases_survive_a_file(tmp_path, releases):
    s = frame_with_releases(releases, False)
    s.add_support("e", springs={"uy": 1e5}, frame=TILTED)
    path = tmp_path / "frame.json"
    s.save(path)
    data = json.loads(path.read_text())
    assert data["supports"][1] == {
        "name": "support1",
        "node": "d",
        "fixed": list(PIN_Y),
        "springs": {},
        "frame": None,
    }
    assert ("releases" in data["beams"][4]) == bool(releases)
    back = msa_core.load(path)
    assert msa_core.io.to_dict(back) == data
    close(back.compliance("e"), s.compliance("e"), rtol=0)


LEFT = {"name": "s", "node": "left"}


@pytest.mark.parametrize(
    "item, message",
    [
        ({**LEFT, "fixed": ["uw"]}, r"supports\[0\]\.fixed\[0\]: must be one of"),
        ({**LEFT, "springs": {"uz": 0}}, r"supports\[0\]\.springs\.uz: must be > 0"),
        ({**LEFT, "springs": {"zz": 1.0}}, r"supports\[0\]\.springs"),
        (LEFT, r"supports\[0\]: missing key 'kind'"),
        (
            {**LEFT, "kind": "fixed", "axis": None, "stiffness": None, "fixed": ["ux"]},
            r"supports\[0\]: support 's': give kind, axis or fixed=/springs=, not both",
        ),
        (
            {**LEFT, "fixed": ["ux"], "frame": [[1, 0, 0], [0, 0, 1], [0, 1, 0]]},
            r"supports\[0\]: support 's' frame: the rows must be right-handed orthonormal axes",
        ),
    ],
)
def test_bad_supports_in_a_file_are_named(tmp_path, item, message):
    data = msa_core.io.to_dict(on_two_balls())
    data["supports"] = [item]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ModelError, match=message):
        msa_core.load(path)


def test_bad_releases_in_a_file_are_named(tmp_path):
    data = msa_core.io.to_dict(on_two_balls())
    data["beams"][0]["releases"] = {"i": ["ux"], "j": ["ux"]}
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ModelError, match=r"beams\[0\]: beam 'girder': releases .* a mechanism"):
        msa_core.load(path)
    data["beams"][0]["releases"] = {"k": ["ux"]}
    path.write_text(json.dumps(data))
    with pytest.raises(ModelError, match=r"beams\[0\]\.releases: unknown key 'k'"):
        msa_core.load(path)


# --- the drawing ---------------------------------------------------------------------------


def test_the_drawing_shows_supports_by_their_motions_and_releases(tmp_path):
    from models.drawing import draw_structure, new_figure, plot_structure

    s = three_hinged_frame()
    s.add_node("F", (3.0, 0.0, 0.0))
    s.add_beam(
        "C",
        "F",
        section=CIRCLE,
        material=MATERIAL,
        orientation=(1, 0, 0),
        releases={"i": ("ry",), "j": ("rx",)},
    )
    s.add_support("F", fixed=("uy", "rx", "rz"), springs={"uz": 2e5, "ry": 1e3})
    fig, ax = new_figure()
    plot_structure(ax, s)
    hinges = [line for line in ax.lines if line.get_marker() == "o" and line.get_markersize() == 5]
    assert len(hinges) == 3  # the crown's release and both ends of C-F
    triangles = [p for p in ax.patches if type(p).__name__ == "Polygon"]
    assert len(triangles) == 3  # two pins and the elastic support
    sol = s.solve({"C": [0, 0, -2e4, 0, 0, 0]})
    for solution in (None, sol):
        path = draw_structure(s, solution, path=tmp_path / f"frame{solution is None}.png")
        assert path.stat().st_size > 1000


# --- the loop-closed VJM -------------------------------------------------------------------


@pytest.mark.parametrize("releases", [None, *RELEASES], ids=["supports", *map(str, RELEASES)])
def test_the_loop_vjm_equals_msa_with_supports_by_motions_and_releases(releases):
    """DESIGN section 5: on any structure of beams and joints, to 1e-8 relative."""
    import vjm

    s = frame_3d(new_form) if releases is None else frame_with_releases(releases, False)
    close(vjm.loop_stiffness(s, "e"), s.stiffness("e"), rtol=1e-8)


def test_a_hinged_end_turns_as_the_propped_cantilevers_end():
    """The beam's own end rotation at the prop, PL²/32EI (the node there is clamped), which
    the drawing uses for the deformed shape."""
    from msa_core.elements import (
        BeamProperties,
        beam_local_stiffness,
        beam_rotations,
        released_motions,
    )

    L, P = 4.0, 1e4
    s = propped_cantilever(L, j=("ry", "rz"))
    sol = s.solve({"m": [0, 0, -P, 0, 0, 0]})
    R, length = beam_rotations(s.position("m")[None], s.position("b")[None], [[0.0, 1.0, 0.0]])
    T = np.kron(np.eye(4), R[0])
    k = beam_local_stiffness(
        BeamProperties(MATERIAL.E, MATERIAL.G, CIRCLE.A, CIRCLE.Iy, CIRCLE.Iz, CIRCLE.J), length
    )
    nodes = np.concatenate([sol.deflection("m"), sol.deflection("b")])
    own = T @ released_motions(k, s.runs[1].releases[None], (T.T @ nodes)[None])[0]
    assert np.abs(sol.deflection("b")).max() == 0  # the node is clamped
    # the beam rises to the prop: its tangent (1, 0, θ) is a rotation of −θ about y
    assert own[10] == pytest.approx(-P * L**2 / (32 * MATERIAL.E * CIRCLE.Iy), rel=1e-12)
    np.testing.assert_array_equal(own[:10], nodes[:10])


@pytest.mark.parametrize("method", ["auto", "lagrange"])
def test_an_ill_conditioning_warning_uses_no_internal_words(method):
    """A beam held about its own axis by a spring a million million times too soft, twisted:
    refused by default, and on request returned with a warning in the user's words."""
    s = on_two_balls()
    s.add_support("left", springs={"rx": 1e-6}, name="twist")
    load = {"right": [0, 0, -1e3, 10, 0, 0]}
    with pytest.raises(msa_core.InaccurateError) as refused:
        s.solve(load, method=method)
    lowered = str(refused.value).lower()
    assert not [word for word in INTERNAL if word in lowered], lowered
    with pytest.warns(msa_core.IllConditionedWarning) as caught:
        s.solve(load, method=method, accept_inaccurate=True)
    for warning in caught:
        lowered = str(warning.message).lower()
        assert not [word for word in INTERNAL if word in lowered], lowered
