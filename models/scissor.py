"""Scissor lifts (DESIGN.md section 4) as msa_core structures, and the one chain builder.

:func:`build_chain` builds a stack of scissor units on given coordinates;
:func:`scissor_lift` gives it the lift's closed-form coordinates
(:func:`lift_positions`, also used by batched sweeps) and adds the carriage,
and :func:`models.linear_chain` gives it the coordinates of any units.

Node names: ``A{k}.bot``, ``A{k}.mid``, ``A{k}.top`` and the same for ``B{k}``
(stage ``k``, arm A rising from −a to +a, arm B from +a to −a), ``carriage``
(the actuator's slider under ``B0.bot``), the platform ``ee`` (its centre, the
end-effector) with ends ``P-`` and ``P+``, and ``roller`` (the slider under the
top arm end at +a when ``top="roller"``).
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from msa_core import Material, ModelError, Section, Structure

from .kinematics import inverse_kinematics
from .paper import PAPER_MATERIAL, PAPER_SECTION

__all__ = [
    "TopKind",
    "PAPER_SECTION",
    "PAPER_MATERIAL",
    "PAPER_NODES",
    "scissor_lift",
    "double_pantograph",
    "lift_positions",
    "check_lift_keywords",
    "ChainNames",
    "LIFT_NAMES",
    "Join",
    "PIN",
    "build_chain",
]

TopKind = Literal["roller", "pinned"]

PAPER_NODES: dict[str, str] = {
    "0": "ground",
    "1": "ground",
    "2": "carriage",
    "3": "A0.bot",
    "4": "B0.bot",
    "5": "A0.mid",
    "6": "B0.mid",
    "7": "B0.mid",
    "8": "A0.mid",
    "9": "B0.top",
    "10": "A0.top",
    "11": "A1.bot",
    "12": "B1.bot",
    "13": "A1.mid",
    "14": "B1.mid",
    "15": "B1.mid",
    "16": "A1.mid",
    "17": "B1.top",
    "18": "A1.top",
    "19": "P-",
    "e": "P+",
}
"""The paper's Table 2 nodes (0..19, e) → this model's nodes, for n = 2, top="pinned".

The paper splits nodes that this model keeps as one: its rigid joints
(0,1), (5,8), (6,7), (13,16), (14,15) weld coincident nodes, so 0 and 1 are
the ground and 5/8, 6/7, 13/16, 14/15 are one arm midpoint each. Its ``e`` is
the platform corner pinned to the arm top 18, here ``P+``; this model's
end-effector ``ee`` is the platform centre, rigidly linked to both corners.
"""

_Y = (0.0, 1.0, 0.0)
_X = (1.0, 0.0, 0.0)


def scissor_lift(
    n_stages: int = 2,
    height: float = 0.5,
    arm_length: float = 0.5,
    section: Section | None = None,
    material: Material | None = None,
    actuator_stiffness: float | None = 1e6,
    top: TopKind = "roller",
    payload_mass: float | None = None,
    payload_inertia: ArrayLike | None = None,
    segments: int = 1,
) -> Structure:
    """An n-stage scissor lift at platform height ``height`` (m), per DESIGN.md section 4.

    Parameters
    ----------
    n_stages : int
        Number of scissor stages (2 is the paper's double pantograph).
    height : float
        Platform height H (m), within the safe range ``h/l ∈ [0.1, 0.9]``.
    arm_length : float
        Arm length pin to pin, l (m).
    section, material : optional
        Of every arm; ``None`` = the paper's (d = 0.03 m circle, aluminium).
    actuator_stiffness : float or None
        Spring of the carriage's prismatic joint along x (N/m); None leaves the
        carriage free (the lift is then a mechanism: its height moves freely).
    top : {"roller", "pinned"}
        ``roller``: the top arm end at +a slides along x on the platform (a real
        lift); ``pinned``: both top ends pinned (the paper's Table 2 topology).

    Returns
    -------
    msa_core.Structure
        With end-effector node ``"ee"`` at (0, 0, H).

    Raises
    ------
    ModelError
        An argument of the wrong type or out of range (the message names it),
        checked before anything is built.

    Examples
    --------
    >>> s = scissor_lift(2, 0.5)
    >>> s.compliance("ee").shape
    (6, 6)
    """
    check_lift_keywords(
        {
            "n_stages": n_stages,
            "height": height,
            "arm_length": arm_length,
            "section": section,
            "material": material,
            "actuator_stiffness": actuator_stiffness,
            "top": top,
            "payload_mass": payload_mass,
            "payload_inertia": payload_inertia,
            "segments": segments,
        }
    )
    pose = inverse_kinematics(height, n_stages, arm_length)
    a, h = float(pose.half_span), float(pose.stage_height)
    section = PAPER_SECTION if section is None else section
    material = PAPER_MATERIAL if material is None else material

    # (arm, end, stage, xyz) -> each stage's A.bot, A.mid, A.top, B.bot, B.mid, B.top
    points = _arm_ends(n_stages, np.asarray(a), np.asarray(h)).transpose(2, 0, 1, 3)
    points = points.reshape(n_stages, 6, 3)
    s = build_chain(
        points, [(section, material)] * n_stages, [PIN] * n_stages, PIN, top, LIFT_NAMES, segments
    )
    s.add_support("A0.bot", kind="revolute", axis=_Y, name="base pin")
    s.add_node("carriage", (a, 0.0, 0.0))  # under B0.bot
    s.add_joint("B0.bot", "carriage", kind="revolute", axis=_Y, name="carriage pin")
    s.add_support(
        "carriage", kind="prismatic", axis=_X, stiffness=actuator_stiffness, name="actuator"
    )
    if payload_mass is not None:
        s.add_mass("ee", payload_mass, payload_inertia)
    return s


@dataclass(frozen=True)
class ChainNames:
    """The names :func:`build_chain` gives; ``{k}`` in a pattern is the unit's index.

    Attributes
    ----------
    arms : (str, str)
        Patterns of arm ``a`` and arm ``b`` of unit k. An arm's nodes are
        ``<arm>.bot``, ``<arm>.mid`` and ``<arm>.top``, its beams ``<arm>.bot-mid``
        and ``<arm>.mid-top``.
    hinge : str
        Pattern of the joint at unit k's pivot.
    platform : (str, str, str, str)
        The platform's centre node, its left and right end nodes, and the
        roller node under its right end.
    """

    arms: tuple[str, str]
    hinge: str
    platform: tuple[str, str, str, str]


LIFT_NAMES = ChainNames(("A{k}", "B{k}"), "pivot{k}", ("ee", "P-", "P+", "roller"))
"""The lift's names (see the module docstring)."""

Join = Callable[..., object]
"""Adds joints between lists of nodes, called ``join(structure, i, j, names=labels)``.

E.g. a :func:`functools.partial` of :meth:`msa_core.Structure.add_joints`.
"""

PIN: Join = functools.partial(Structure.add_joints, kind="revolute", axis=_Y)
"""A revolute joint about y, the lift's every joint."""

_ENDS = ("bot", "mid", "top")


def build_chain(
    points: NDArray[np.float64],
    arms: Sequence[tuple[Section, Material]],
    hinges: Sequence[Join],
    join: Join,
    top: TopKind | None,
    names: ChainNames,
    segments: int = 1,
) -> Structure:
    """A chain of scissor units stacked along z, on given node coordinates; no supports.

    The one builder of lifts (:func:`scissor_lift`) and chains
    (:func:`models.linear_chain`), which compute the coordinates and hold the
    base. Each unit's arms cross at their pivot; unit k's top arm ends are
    joined (``join``) to unit k+1's bottom ends, crossed as in a lift:
    ``a.top`` of unit k to ``b.bot`` of unit k+1 (joint ``stage{k+1}+``) and
    ``b.top`` to ``a.bot`` (``stage{k+1}-``).

    Parameters
    ----------
    points : ndarray, shape (n, 6, 3)
        Global coordinates (m) of each unit's ``a.bot, a.mid, a.top, b.bot,
        b.mid, b.top``; the two ``mid`` coincide, as do the ends that joints join.
    arms : sequence of (Section, Material), length n
        Of both arms of each unit.
    hinges : sequence of Join, length n
        The joint at each unit's pivot.
    join : Join
        Between units, and from the top arm ends to the platform.
    top : {"roller", "pinned"} or None
        A rigid platform on the last unit: its centre between its ends, the
        left one joined to the last ``b.top``, the right one to the last
        ``a.top`` (``pinned``) or to a roller node that slides along the
        platform (``roller``, a prismatic joint ``roller slide``); None: no platform.
    names : ChainNames
    segments : int
        Beams per half-arm. Beyond 1, the interior nodes of an arm's lower half
        are ``<arm>.bot+1`` … ``<arm>.bot+{segments-1}`` (evenly spaced from
        ``bot`` to ``mid``), of its upper half ``<arm>.mid+1`` …, and its beams
        ``<arm>.bot-mid.0`` … and ``<arm>.mid-top.0`` … from the bottom up.

    Returns
    -------
    msa_core.Structure
        Beams are grouped by (section, material) and joints by Join, so that
        long chains are built by a few array calls.
    """
    n = len(points)
    arm_labels = [[pattern.format(k=k) for pattern in names.arms] for k in range(n)]
    s = Structure()
    s.add_nodes(
        [f"{arm}.{end}" for pair in arm_labels for arm in pair for end in _ENDS],
        points.reshape(-1, 3),
    )
    groups: dict[tuple[Section, Material], list[str]] = {}
    for pair, properties in zip(arm_labels, arms, strict=True):
        groups.setdefault(properties, []).extend(pair)
    if segments > 1:
        fraction = np.arange(1, segments)[:, None] / segments
        interior = [
            (
                f"{arm}.{start}+{k}",
                points[unit, 3 * side + half] * (1 - f) + points[unit, 3 * side + half + 1] * f,
            )
            for unit, pair in enumerate(arm_labels)
            for side, arm in enumerate(pair)
            for half, start in enumerate(_ENDS[:2])
            for k, f in enumerate(fraction[:, 0], 1)
        ]
        s.add_nodes([name for name, _ in interior], np.array([xyz for _, xyz in interior]))
    for (section, material), group in groups.items():
        i, j, labels = [], [], []
        for start, end in zip(_ENDS[:2], _ENDS[1:], strict=True):
            for k in range(segments):
                i += [f"{arm}.{start}" + (f"+{k}" if k else "") for arm in group]
                j += [
                    f"{arm}." + (f"{start}+{k + 1}" if k + 1 < segments else end) for arm in group
                ]
                labels += [
                    f"{arm}.{start}-{end}" + (f".{k}" if segments > 1 else "") for arm in group
                ]
        s.add_beams(i, j, section=section, material=material, orientation=_Y, names=labels)
    by_hinge: dict[Join, list[int]] = {}
    for k, hinge in enumerate(hinges):
        by_hinge.setdefault(hinge, []).append(k)
    for hinge, units in by_hinge.items():
        hinge(
            s,
            [f"{arm_labels[k][0]}.mid" for k in units],
            [f"{arm_labels[k][1]}.mid" for k in units],
            names=[names.hinge.format(k=k) for k in units],
        )
    if n > 1:
        below, above = arm_labels[:-1], arm_labels[1:]
        join(
            s,
            [f"{a}.top" for a, _ in below] + [f"{b}.top" for _, b in below],
            [f"{b}.bot" for _, b in above] + [f"{a}.bot" for a, _ in above],
            names=[f"stage{k}+" for k in range(1, n)] + [f"stage{k}-" for k in range(1, n)],
        )
    if top is not None:
        _platform(
            s,
            f"{arm_labels[-1][0]}.top",
            f"{arm_labels[-1][1]}.top",
            points[-1, 2],
            points[-1, 5],
            join,
            top,
            names,
        )
    return s


def _platform(
    s: Structure,
    a_top: str,
    b_top: str,
    right: NDArray[np.float64],
    left: NDArray[np.float64],
    join: Join,
    top: TopKind,
    names: ChainNames,
) -> None:
    centre, left_end, right_end, roller = names.platform
    s.add_nodes([centre, left_end, right_end], [(left + right) / 2, left, right])
    s.add_rigid_link(centre, left_end, name="platform-")
    s.add_rigid_link(centre, right_end, name="platform+")
    join(s, [b_top], [left_end], names=["top pin"])
    if top == "pinned":
        join(s, [a_top], [right_end], names=["top pin+"])
    else:
        s.add_node(roller, right)
        join(s, [a_top], [roller], names=["roller pin"])
        s.add_joint(
            roller,
            right_end,
            kind="prismatic",
            axis=(right - left) / np.linalg.norm(right - left),
            name="roller slide",
        )


_LIFT_PARAMETERS = tuple(inspect.signature(scissor_lift).parameters)


def _real(name: str, value: object, positive: bool = True) -> None:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ModelError(f"{name} must be a real number, got {value!r}")
    if positive and not (math.isfinite(number := float(value)) and number > 0):
        raise ModelError(f"{name} must be a finite number > 0, got {value!r}")


def check_lift_keywords(keywords: Mapping[str, Any]) -> None:
    """Refuse keywords of :func:`scissor_lift` of the wrong name, type or range.

    Parameters
    ----------
    keywords : mapping of str → value
        Any subset of the parameters of :func:`scissor_lift`.

    Raises
    ------
    ModelError
        Naming the first bad keyword (the height's range is checked by
        :func:`models.inverse_kinematics`, with the lift's other keywords).
    """
    unknown = sorted(set(keywords) - set(_LIFT_PARAMETERS))
    if unknown:
        raise ModelError(
            f"unknown lift keyword(s) {unknown}; scissor_lift takes {list(_LIFT_PARAMETERS)}"
        )
    n_stages = keywords.get("n_stages", 2)
    if isinstance(n_stages, bool) or not isinstance(n_stages, Integral) or n_stages < 1:
        raise ModelError(f"n_stages must be an integer >= 1, got {n_stages!r}")
    if "height" in keywords:  # its range is the lift's safe range, see inverse_kinematics
        _real("height", keywords["height"], positive=False)
    if "arm_length" in keywords:
        _real("arm_length", keywords["arm_length"])
    if keywords.get("actuator_stiffness") is not None:
        _real("actuator_stiffness", keywords["actuator_stiffness"])
    for name, kind in (("section", Section), ("material", Material)):
        value = keywords.get(name)
        if value is not None and not isinstance(value, kind):
            raise ModelError(f"{name} must be a msa_core.{kind.__name__} or None, got {value!r}")
    top = keywords.get("top", "roller")
    if not (isinstance(top, str) and top in ("roller", "pinned")):
        raise ModelError(f"top must be 'roller' or 'pinned', got {top!r}")
    if keywords.get("payload_mass") is not None:
        _real("payload_mass", keywords["payload_mass"])
    elif keywords.get("payload_inertia") is not None:
        raise ModelError("payload_inertia needs a payload_mass (kg)")
    segments = keywords.get("segments", 1)
    if isinstance(segments, bool) or not isinstance(segments, Integral) or segments < 1:
        raise ModelError(f"segments must be an integer >= 1, got {segments!r}")


def lift_positions(
    n_stages: int,
    half_span: ArrayLike,
    stage_height: ArrayLike,
    top: TopKind = "roller",
    segments: int = 1,
) -> dict[str, NDArray[np.float64]]:
    """Coordinates of every node of a lift, over any number of poses.

    Parameters
    ----------
    n_stages : int
    half_span, stage_height : array_like, shape (P,) or scalar
        ``a`` and ``h`` of each pose (m), see :func:`models.inverse_kinematics`.
    top : {"roller", "pinned"}
    segments : int
        Beams per half-arm (the interior nodes of :func:`build_chain`).

    Returns
    -------
    dict of node name → ndarray, shape (P, 3) (or (3,) for scalars)
    """
    a, h = np.broadcast_arrays(np.asarray(half_span, float), np.asarray(stage_height, float))
    points = _arm_ends(n_stages, a, h)
    out: dict[str, NDArray[np.float64]] = {
        f"{arm}{stage}.{where}": points[side, e, stage]
        for side, arm in enumerate("AB")
        for e, where in enumerate(_ENDS)
        for stage in range(n_stages)
    }
    for stage in range(n_stages if segments > 1 else 0):  # interior nodes of split half-arms
        for arm in "AB":
            for start, end in (("bot", "mid"), ("mid", "top")):
                p, q = out[f"{arm}{stage}.{start}"], out[f"{arm}{stage}.{end}"]
                out.update(
                    {
                        f"{arm}{stage}.{start}+{k}": p + (q - p) * k / segments
                        for k in range(1, segments)
                    }
                )

    names = ["carriage", "ee", "P-", "P+"] + (["roller"] if top == "roller" else [])
    others = np.zeros((len(names), *a.shape, 3))  # at x = {a, 0, -a, a, a}, z = {0, H, …}
    others[..., 0] = (
        np.array([1.0, 0.0, -1.0, 1.0, 1.0])[: len(names)].reshape(-1, *[1] * a.ndim) * a
    )
    others[1:, ..., 2] = n_stages * h
    out.update(zip(names, others, strict=True))
    return out


def _arm_ends(n_stages: int, a: NDArray[np.float64], h: NDArray[np.float64]) -> NDArray[np.float64]:
    """Every arm end of a lift, shape (arm, end, stage, *poses, 3): arms A, B; ends bot,
    mid, top; ``a`` and ``h`` of the poses, of one shape. Arm A starts at -a, B at +a."""
    level = np.arange(n_stages)[:, None] + np.array([0.0, 0.5, 1.0])  # (stage, end), in h
    ends_x = np.array([[-1.0, 0.0, 1.0], [1.0, 0.0, -1.0]])  # (arm, end), in a
    points = np.zeros((2, 3, n_stages, *a.shape, 3))
    points[..., 0] = ends_x[:, :, None].reshape(2, 3, 1, *([1] * a.ndim)) * a
    points[..., 2] = level.T.reshape(1, 3, n_stages, *([1] * a.ndim)) * h
    return points


def double_pantograph(height: float = 0.5, **kw: object) -> Structure:
    """The paper's double pantograph: :func:`scissor_lift` with ``n_stages=2``."""
    return scissor_lift(n_stages=2, height=height, **kw)  # type: ignore[arg-type]
