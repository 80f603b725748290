"""Build any :class:`msa_core.Structure` in OpenSeesPy and read its 6x6 compliance at a node.

The independent check of the engine (DESIGN.md sections 2-3), used by the tests,
the benchmarks and the report. It needs the validation extra
(``pip install "scissor-stiffness[validation]"``); without openseespy this module
still imports, and :func:`import_opensees` and :func:`opensees_compliance` raise
:class:`OpenSeesUnavailableError` saying so.

OpenSees 3.7.1 imposes multi-point constraints exactly only in a star layout:
every constrained node hangs from one retained node that is itself
unconstrained (its ``Transformation`` handler is silently wrong on chains, its
``Lagrange`` handler aborts on a partial ``equalDOF``). The bridge therefore
rewrites the structure before building it, without approximation:

- rigid links and welds merge nodes into rigid *bodies*; a body is one OpenSees
  node (its master) and beams reach their end points through rigid joint
  offsets (``geomTransf -jntOffset``);
- a node with no beam and exactly two joints (a roller, a carriage) is
  eliminated: its two joints compose into one that frees both motions;
- each remaining joint ties a *leaf* body (one that has no other joint) to a
  *hub* body by ``equalDOF`` on the constrained directions, both masters at the
  joint; an elastic joint adds a ``zeroLength`` spring on each elastic
  direction; a support (of a kind or by its motions) fixes the held directions
  of a master (``fix`` with partial flags) and adds a ``zeroLength`` spring to
  a fixed node for each elastic one;
- a passive pin between a hub and a leaf node carrying one beam, away from the
  hub's master, becomes that beam's end release (``-releasey/-releasez``);
- a beam's own moment releases are ``-releasey/-releasez`` (1: end i, 2: end j,
  3: both); its axial, shear and torsion releases are a node of their own at
  the end, tied to the body's master by ``equalDOF`` on the other directions.

Joint and support axes, and the local axes of axial, shear and torsion
releases, must be global axes; anything else, or a layout these rules cannot
express, raises NotImplementedError.
"""

from __future__ import annotations

import ctypes
import importlib.util
from collections import Counter
from collections.abc import Hashable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .arrays import GROUND_INDEX, StructureArrays
from .definition import as_vector
from .elements import about
from .errors import MSAError
from .graphs import components
from .members import gravity_loads, to_local
from .modal import beam_densities
from .structure import Structure

__all__ = [
    "INSTALL_HINT",
    "OpenSeesUnavailableError",
    "import_opensees",
    "opensees_compliance",
    "opensees_frequencies",
    "opensees_member_forces",
]

INSTALL_HINT = 'pip install "scissor-stiffness[validation]"'
"""How to get openseespy: the project's validation extra."""

GROUND = GROUND_INDEX
_AXIS_TOL = 1e-12
_POINT_TOL = 1e-12


class OpenSeesUnavailableError(MSAError, ImportError):
    """openseespy is not installed or does not load; the message says how to install it."""


def import_opensees() -> ModuleType:
    """Import ``openseespy.opensees``, preloading the BLAS bundled with ``openseespylinux``.

    Returns
    -------
    module
        ``openseespy.opensees``.

    Raises
    ------
    OpenSeesUnavailableError
        openseespy is not installed or does not load (also an ImportError).
    """
    spec = importlib.util.find_spec("openseespylinux")
    if spec is not None and spec.submodule_search_locations:
        blas = Path(next(iter(spec.submodule_search_locations))) / "lib" / "libblas.so.3"
        if blas.exists():
            ctypes.CDLL(str(blas), mode=ctypes.RTLD_GLOBAL)
    try:
        import openseespy.opensees as ops
    except Exception as err:  # openseespy raises bare Exception when its library fails to load
        raise OpenSeesUnavailableError(
            f"openseespy does not import ({err}); the OpenSees bridge needs the validation "
            f"extra: {INSTALL_HINT}"
        ) from err
    return ops


@dataclass
class _Joint:
    """A joint between two bodies after composition: ``free`` global DOFs (0..5), springs."""

    bodies: tuple[int, int]
    point: NDArray[np.float64]
    free: frozenset[int]
    springs: tuple[tuple[int, float], ...]
    passive_pin: bool


def _global_dofs(frame: NDArray[np.float64], label: str) -> NDArray[np.intp]:
    """The global DOF (0..5) of each of the six motions of a joint frame (columns a b c)."""
    hit = np.abs(np.abs(frame) - 1) < _AXIS_TOL  # (global axis, frame axis)
    if not (hit.sum(axis=0) == 1).all():
        raise NotImplementedError(
            f"{label}: axes {frame.T.tolist()} are not global axes; the OpenSees bridge "
            "supports joints and supports along global x, y or z only"
        )
    axis = np.argmax(hit, axis=0)
    return np.concatenate([axis, axis + 3])


def _released_dofs(arr: StructureArrays, e: int, release: NDArray[np.bool_]) -> NDArray[np.intp]:
    """Global DOFs (0..5) of the axial, shear and torsion releases ``release[:4]`` (local ux,
    uy, uz, rx) of one end of beam ``e``; each must be along a global axis."""
    axes = _local_axes(arr, e)
    out = []
    for k in np.flatnonzero(release[:4]):
        axis = axes[0 if k == 3 else k]
        hit = np.flatnonzero(np.abs(np.abs(axis) - 1) < _AXIS_TOL)
        if hit.size != 1:
            raise NotImplementedError(
                f"beam {arr.connection_labels[arr.beams.conn[e]]!r}: an axial, shear or torsion "
                "release along a local axis that is no global axis; the OpenSees bridge "
                "releases those by equalDOF, in global directions only"
            )
        out.append(int(hit[0]) + (3 if k == 3 else 0))
    return np.array(out, np.intp)


def _skew(r: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def _transfer(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rigid-body transfer of a deflection over the lever arm ``r`` (DESIGN.md section 3)."""
    d = np.eye(6)
    d[:3, 3:] = -_skew(r)
    return d


def _local_axes(arr: StructureArrays, e: int) -> NDArray[np.float64]:
    """Local axes (rows ex, ey, ez) of beam ``e``, DESIGN.md section 2."""
    pi, pj = arr.coords[arr.beams.ends[e]]
    ex = (pj - pi) / np.linalg.norm(pj - pi)
    v = arr.beams.orientation[e]
    ez = v - (v @ ex) * ex
    ez /= np.linalg.norm(ez)
    return np.array([ex, np.cross(ez, ex), ez])


@dataclass
class _Plan:
    """The rewritten structure: body of each node, master points, joints, released beam ends."""

    body: NDArray[np.intp]
    master: dict[int, NDArray[np.float64]]
    joints: list[_Joint]
    hub: list[int]
    released: dict[tuple[int, int], tuple[int, str]]  # (beam, end) -> (body, OpenSees flag)


def _hub_of(jt: _Joint, degree: Counter[int], out_body: int) -> int:
    """The body that retains joint ``jt``; the other one (the leaf) has no other joint."""
    a, b = jt.bodies
    if GROUND in jt.bodies:
        return GROUND
    if degree[a] == 1 and (degree[b] > 1 or a != out_body):
        return b
    if degree[b] == 1:
        return a
    raise NotImplementedError(
        f"a joint at {jt.point.tolist()} ties two bodies that both carry other joints; "
        "the OpenSees bridge cannot express that chain exactly"
    )


def _plan(arr: StructureArrays, out: int) -> _Plan:
    n, coords = arr.n_nodes, arr.coords
    # Rigid bodies: components over rigid links and welds, the ground as node n.
    ja = arr.joints
    weld = ~ja.free.any(axis=1)
    ends = np.vstack([arr.links.ends, ja.ends[weld]])
    ends = np.where(ends == GROUND, n, ends)
    _, label = components(ends, n + 1)
    body = np.where(label[:n] == label[n], GROUND, label[:n])
    out_body = int(body[out])

    joints = []
    for k in np.flatnonzero(~weld).tolist():
        i, j = ja.ends[k]
        name = arr.connection_labels[ja.conn[k]]
        pair = (int(body[i]), GROUND if j == GROUND else int(body[j]))
        if pair[0] == pair[1]:
            raise NotImplementedError(f"joint {name!r} lies inside one rigid body")
        dofs = _global_dofs(ja.frame[k], f"{arr.connection_kinds[ja.conn[k]]} {name!r}")
        free = frozenset(dofs[ja.free[k]].tolist())
        springs = tuple(
            (int(dofs[d]), float(ja.stiffness[k, d])) for d in np.flatnonzero(ja.stiffness[k] > 0)
        )
        joints.append(
            _Joint(
                pair, coords[i], free, springs, not springs and len(free) == 1 and min(free) >= 3
            )
        )

    size = Counter(body.tolist())
    beam_ends = Counter(arr.beams.ends.ravel().tolist())

    def lone_node(b: int) -> int | None:
        """The node of body ``b`` if it is a single node other than the output node."""
        if b == GROUND or size[b] != 1 or b == out_body:
            return None
        return int(np.flatnonzero(body == b)[0])

    # Eliminate nodes with no beam and exactly two joints: compose the two joints.
    while True:
        bare = [
            b
            for b in {x for jt in joints for x in jt.bodies}
            if (node := lone_node(b)) is not None
            and beam_ends[node] == 0
            and sum(b in jt.bodies for jt in joints) == 2
        ]
        pairs = [[jt for jt in joints if b in jt.bodies] for b in bare]
        pick = next(
            ((b, at) for b, at in zip(bare, pairs, strict=True) if not at[0].free & at[1].free),
            None,
        )
        if pick is None:
            break
        b, at = pick
        joints = [jt for jt in joints if b not in jt.bodies]
        first, second = (next(x for x in jt.bodies if x != b) for jt in at)
        if first != second:
            joints.append(
                _Joint(
                    (first, second),
                    at[0].point,
                    at[0].free | at[1].free,
                    at[0].springs + at[1].springs,
                    False,
                )
            )

    degree = Counter(x for jt in joints for x in jt.bodies)
    hub = [_hub_of(jt, degree, out_body) for jt in joints]
    leaf = [
        jt.bodies[1] if h == jt.bodies[0] else jt.bodies[0]
        for jt, h in zip(joints, hub, strict=True)
    ]

    def release_of(k: int) -> tuple[int, int, str] | None:
        """(beam, end, flag) of the end release that can replace joint ``k``, if any."""
        node = lone_node(leaf[k])
        if hub[k] == GROUND or not joints[k].passive_pin or node is None:
            return None
        at = np.argwhere(arr.beams.ends == node)
        if len(at) != 1:
            return None
        beam, end = (int(x) for x in at[0])
        axis = np.eye(3)[min(joints[k].free) - 3]
        local = np.abs(_local_axes(arr, beam) @ axis)
        for flag, row in (("-releasey", 1), ("-releasez", 2)):
            if abs(local[row] - 1) < 1e-12:
                return beam, end, flag
        return None

    # Joints by body in one pass (a scan of all joints per body is quadratic in size).
    own_of: dict[int, list[int]] = {}
    leaf_of: dict[int, list[int]] = {}
    for k, jt in enumerate(joints):
        for b in dict.fromkeys(jt.bodies):
            if hub[k] == b or hub[k] == GROUND:
                own_of.setdefault(b, []).append(k)
        if hub[k] != GROUND:
            leaf_of.setdefault(leaf[k], []).append(k)
    master, released, dropped = {}, {}, set()
    for b in set(body.tolist()) - {GROUND}:
        own = own_of.get(b, [])
        as_leaf = leaf_of.get(b, [])
        if as_leaf:
            master[b] = joints[as_leaf[0]].point
            continue
        if not own:
            master[b] = coords[np.flatnonzero(body == b)[0]]
            continue
        releases = {k: release_of(k) for k in own}
        fixed = [k for k in own if releases[k] is None]
        master[b] = joints[(fixed or own)[0]].point
        for k in own:
            if np.abs(joints[k].point - master[b]).max() <= _POINT_TOL:
                continue
            release = releases[k]
            if release is None:
                raise NotImplementedError(
                    f"the rigid body of node {arr.node_labels[np.flatnonzero(body == b)[0]]!r} "
                    "has joints at several points; the OpenSees bridge cannot express that"
                )
            beam, end, flag = release
            released[beam, end] = (b, flag)
            dropped.add(k)
    keep = [k for k in range(len(joints)) if k not in dropped]
    used = (
        {x for k in keep for x in joints[k].bodies}
        | {out_body}
        | {
            released.get((e, end), (int(body[node]), None))[0]
            for (e, end), node in np.ndenumerate(arr.beams.ends)
        }
    )
    master = {b: xyz for b, xyz in master.items() if b in used}
    return _Plan(body, master, [joints[k] for k in keep], [hub[k] for k in keep], released)


def _build(
    ops: Any, arr: StructureArrays, plan: _Plan, mass: tuple[str, ...] = ()
) -> dict[int, int]:
    """Build the model in the wiped OpenSees domain; returns body -> master node tag.

    ``mass``: extra arguments of every ``elasticBeamColumn`` for its mass (e.g.
    ``("-mass", "-cMass")``: ``-mass`` is followed by the beam's ρA). With a mass, a
    beam end off its body's master gets a node of its own tied to the master by
    ``rigidLink beam`` instead of a ``-jntOffset``: OpenSees 3.7.1 does not carry a
    beam's mass through its joint offsets (a cantilever's tip mass on an offset:
    27.46 Hz, on a rigid link 28.84 Hz, ours 28.84 Hz).
    """
    fixes: dict[int, NDArray[np.bool_]] = {}

    def node(xyz: NDArray[np.float64], fixed: bool | NDArray[np.bool_] = False) -> int:
        tag = len(fixes) + 1
        ops.node(tag, *map(float, xyz))
        fixes[tag] = np.array(np.broadcast_to(fixed, 6))
        return tag

    tags = {b: node(xyz) for b, xyz in plan.master.items()}
    springs = 0
    for jt, hub in zip(plan.joints, plan.hub, strict=True):
        leaf = tags[jt.bodies[1] if hub == jt.bodies[0] else jt.bodies[0]]
        constrained = [d for d in range(6) if d not in jt.free]
        if hub == GROUND:
            fixes[leaf][constrained] = True
            other = node(jt.point, fixed=True) if jt.springs else 0
        else:
            ops.equalDOF(tags[hub], leaf, *(d + 1 for d in constrained))
            other = tags[hub]
        for dof, k in jt.springs:
            springs += 1
            ops.uniaxialMaterial("Elastic", springs, k)
            ops.element(
                "zeroLength",
                len(arr.beams.ends) + springs,
                other,
                leaf,
                "-mat",
                springs,
                "-dir",
                dof + 1,
            )

    leaves = {
        x
        for jt, hub in zip(plan.joints, plan.hub, strict=True)
        if hub != GROUND
        for x in jt.bodies
        if x != hub
    }
    b = arr.beams
    rho = beam_densities(arr)
    for e in range(len(b.ends)):
        nodes, offsets = [], []
        ends: dict[str, set[int]] = {}  # OpenSees moment-release flag -> ends (1: i, 2: j)
        for end, n in enumerate(b.ends[e]):
            body, flag = plan.released.get((e, end), (int(plan.body[n]), None))
            release = b.releases[e, 6 * end : 6 * end + 6]
            for name in [flag] + [f for f, k in (("-releasey", 4), ("-releasez", 5)) if release[k]]:
                if name:
                    ends.setdefault(name, set()).add(end + 1)
            apart = _released_dofs(arr, e, release)  # global DOFs released by a helper node
            if body == GROUND:
                held = np.ones(6, bool)
                held[apart] = False
                nodes.append(node(arr.coords[n], fixed=held))
                offsets.append(np.zeros(3))
            elif apart.size:
                where = f"beam {arr.connection_labels[b.conn[e]]!r}"
                if np.abs(arr.coords[n] - plan.master[body]).max() > _POINT_TOL or body in leaves:
                    raise NotImplementedError(
                        f"{where}: an axial, shear or torsion release away from its body's "
                        "retained node, or on a constrained one; the OpenSees bridge cannot "
                        "express that exactly"
                    )
                nodes.append(node(arr.coords[n]))
                kept = [d + 1 for d in range(6) if d not in apart]
                ops.equalDOF(tags[body], nodes[-1], *kept)
                offsets.append(np.zeros(3))
            elif mass and np.abs(arr.coords[n] - plan.master[body]).max() > _POINT_TOL:
                nodes.append(node(arr.coords[n]))
                ops.rigidLink("beam", tags[body], nodes[-1])
                offsets.append(np.zeros(3))
            else:
                nodes.append(tags[body])
                offsets.append(arr.coords[n] - plan.master[body])
        flags = [x for name, at in ends.items() for x in (name, sum(at))]
        if nodes[0] == nodes[1]:
            raise NotImplementedError(
                f"beam {arr.connection_labels[b.conn[e]]!r} has both ends on one rigid body"
            )
        ops.geomTransf(
            "Linear",
            e + 1,
            *map(float, b.orientation[e]),
            "-jntOffset",
            *map(float, np.concatenate(offsets)),
        )
        density = ("-mass", float(rho[e] * b.A[e]), *mass[1:]) if mass else ()
        ops.element(
            "elasticBeamColumn",
            e + 1,
            *nodes,
            float(b.A[e]),
            float(b.E[e]),
            float(b.G[e]),
            float(b.J[e]),
            float(b.Iy[e]),
            float(b.Iz[e]),
            e + 1,
            *flags,
            *density,
        )
    for tag, mask in fixes.items():
        if mask.any():
            ops.fix(tag, *mask.astype(int).tolist())
    return tags


def opensees_compliance(structure: Structure, node: Hashable) -> NDArray[np.float64]:
    """6x6 compliance at ``node`` computed by OpenSees: six linear static analyses.

    Parameters
    ----------
    structure : msa_core.Structure
        Any structure whose joint and support axes are global axes.
    node : hashable
        Node label.

    Returns
    -------
    ndarray, shape (6, 6)
        Column k is the deflection of ``node`` (global frame, DESIGN.md section 2)
        under the unit wrench e_k there.

    Raises
    ------
    OpenSeesUnavailableError
        openseespy is not installed or does not load.
    NotImplementedError
        A joint axis off the global axes, or a layout of constraints the bridge
        cannot express exactly in OpenSees 3.7.1.
    RuntimeError
        An OpenSees analysis failed (e.g. a mechanism).
    """
    ops = import_opensees()
    arr = structure.arrays()
    out = arr.node_labels.index(node)
    plan = _plan(arr, out)
    if plan.body[out] == GROUND:
        raise ValueError(f"node {node!r} is welded to the ground: its compliance is zero")
    # Loads and deflections move between the node and its body's master rigidly.
    transfer = _transfer(arr.coords[out] - plan.master[int(plan.body[out])])
    compliance = np.zeros((6, 6))
    try:  # one model, six load patterns, each analysed from the unloaded state
        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        master = _build(ops, arr, plan)[int(plan.body[out])]
        ops.timeSeries("Constant", 1)
        _analyze_linear(ops, "UmfPack")
        for k in range(6):
            ops.pattern("Plain", k + 1, 1)
            ops.load(master, *map(float, transfer[k]))
            if ops.analyze(1) != 0:
                raise RuntimeError(f"OpenSees analysis failed for unit wrench e_{k} at {node!r}")
            compliance[:, k] = transfer @ np.array(ops.nodeDisp(master))
            ops.remove("loadPattern", k + 1)
            ops.reset()
    finally:
        ops.wipe()
    return compliance


def opensees_frequencies(
    structure: Structure, k: int = 6, mass: str = "consistent"
) -> NDArray[np.float64]:
    """The ``k`` lowest natural frequencies (Hz) computed by OpenSees' ``eigen``.

    The structure as :func:`opensees_compliance` builds it, with every beam's
    ``elasticBeamColumn -mass ρA`` (``-cMass`` for the consistent mass) and each
    point mass on a node: its master's where they coincide, else a node of its
    own tied to the master by ``rigidLink beam`` (the Transformation handler
    carries the mass to the master rigidly). Solved by ``-fullGenLapack``
    (dense; small models), which ranks the infinite frequencies of massless
    motions last.

    Raises
    ------
    OpenSeesUnavailableError
    NotImplementedError
        A rotational inertia with products of inertia (OpenSees' nodal mass is
        diagonal), a point mass off the master of a body that is itself
        constrained (OpenSees mis-handles chained constraints), or anything
        :func:`opensees_compliance` cannot build.

    Notes
    -----
    Where the bridge replaces a pin by a beam's end release (``-releasey/z``),
    OpenSees puts that beam end's rotational consistent mass on the node it is
    released from: the frequencies then differ from a model with the pin (the
    double pantograph's in-plane modes by up to 6 %). OpenSees 3.7.1's
    consistent mass carries the torsional term as
    ``ρ·J·L/6·[[2, 1], [1, 2]]`` with the torsion constant ``J``, where
    DESIGN.md section 10 has the polar moment ``Ip = Iy + Iz``: the same for a
    circle or a tube, not for a rectangle (``tests/test_modes_opensees.py``).
    """
    ops = import_opensees()
    arr = structure.arrays()
    plan = _plan(arr, 0)
    leaves = {
        jt.bodies[1] if h == jt.bodies[0] else jt.bodies[0]
        for jt, h in zip(plan.joints, plan.hub, strict=True)
        if h != GROUND
    }
    try:
        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        tags = _build(ops, arr, plan, ("-mass", "-cMass") if mass == "consistent" else ("-mass",))
        extra = max(ops.getNodeTags()) + 1
        pm = arr.masses
        for n, m, inertia in zip(pm.node, pm.mass, pm.inertia, strict=True):
            label = arr.node_labels[n]
            if np.abs(inertia - np.diag(np.diag(inertia))).max() > 0:
                raise NotImplementedError(
                    f"mass at node {label!r}: OpenSees' nodal mass has no products of inertia"
                )
            b = int(plan.body[n])
            if b == GROUND:
                continue
            tag = tags[b]
            if np.abs(arr.coords[n] - plan.master[b]).max() > _POINT_TOL:
                if b in leaves:
                    raise NotImplementedError(
                        f"mass at node {label!r}: off the master of a constrained rigid body"
                    )
                ops.node(extra, *map(float, arr.coords[n]))
                ops.rigidLink("beam", tag, extra)
                tag, extra = extra, extra + 1
            ops.mass(tag, m, m, m, *map(float, np.diag(inertia)))
        _analyze_linear(ops, "FullGeneral")
        values = np.array(ops.eigen("-fullGenLapack", k), float)
    finally:
        ops.wipe()
    return np.sqrt(values) / (2 * np.pi)


def opensees_member_forces(
    structure: Structure,
    loads: Mapping[Hashable, ArrayLike],
    gravity: ArrayLike | None = None,
) -> dict[str, NDArray[np.float64]]:
    """Every beam's end forces computed by OpenSees (``eleResponse 'localForce'``).

    One linear static analysis under node wrenches and, with ``gravity``, the
    beams' self-weight as ``eleLoad -beamUniform`` (``rho·A·g`` resolved into
    the local axes, the axial part included) and the point masses' weight as
    node loads.

    Parameters
    ----------
    structure : msa_core.Structure
        Any structure whose joint axes are global axes.
    loads : mapping of node → array_like, shape (6,)
        Wrenches (N, N·m), global frame, as for :meth:`msa_core.Structure.solve`.
    gravity : array_like, shape (3,), optional
        (m/s²), global frame.

    Returns
    -------
    dict of beam label → ndarray, shape (2, 6)
        The wrench the beam receives at end i and at end j, local axes (N, N·m):
        OpenSees' local end forces.

    Raises
    ------
    OpenSeesUnavailableError, NotImplementedError, RuntimeError
        As for :func:`opensees_compliance`; a load on a node that the bridge
        eliminates (a bare node between two joints) is NotImplementedError.
    """
    ops = import_opensees()
    arr = structure.arrays()
    engine = structure.engine()
    f = np.zeros((arr.n_nodes, 6))
    for node, wrench in loads.items():
        f[arr.node_labels.index(node)] += as_vector(wrench, f"load at node {node!r}", 6)
    beam_load = np.zeros((len(arr.beams.conn), 3))
    if gravity is not None:
        members = engine.members()
        nodal, per_length = gravity_loads(arr, members, as_vector(gravity, "gravity"))
        beam_load = to_local(members.rotation, per_length)
        f += nodal
    # The bridge keeps the node it is asked about; any loaded one will do (a node it
    # eliminates could carry no load).
    loaded = np.flatnonzero(np.abs(f).sum(axis=1) > 0)
    plan = _plan(arr, int(loaded[0]) if loaded.size else 0)
    try:
        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        tags = _build(ops, arr, plan)
        ops.timeSeries("Constant", 1)
        ops.pattern("Plain", 1, 1)
        for n in np.flatnonzero(np.abs(f).sum(axis=1) > 0):
            body = int(plan.body[n])
            if body == GROUND:
                continue
            if body not in tags:
                raise NotImplementedError(
                    f"a load on node {arr.node_labels[n]!r}, which the OpenSees bridge eliminates"
                )
            moved = about(f[n : n + 1], (arr.coords[n] - plan.master[body])[None])[0]
            ops.load(tags[body], *map(float, moved))
        for e, (wx, wy, wz) in enumerate(beam_load):
            ops.eleLoad("-ele", e + 1, "-type", "-beamUniform", float(wy), float(wz), float(wx))
        _analyze_linear(ops, "UmfPack", "the loads")
        labels = [arr.connection_labels[c] for c in arr.beams.conn]
        return {
            label: np.array(ops.eleResponse(e + 1, "localForce"), float).reshape(2, 6)
            for e, label in enumerate(labels)
        }
    finally:
        ops.wipe()


def _analyze_linear(ops: Any, system: str, what: str | None = None) -> None:
    """Set up OpenSees' linear static analysis (transformation constraints, RCM numbering,
    the ``system`` solver); with ``what``, run one step of it and raise if it fails."""
    ops.constraints("Transformation")
    ops.numberer("RCM")
    ops.system(system)
    ops.algorithm("Linear")
    ops.integrator("LoadControl", 1.0)
    ops.analysis("Static")
    if what is not None and ops.analyze(1) != 0:
        raise RuntimeError(f"OpenSees analysis failed for {what}")
