"""The ``scissor-stiffness`` command line: sweeps, stiffness matrices and figures of scissor lifts.

Every subcommand takes ``--json`` (also accepted before the subcommand) to
print machine-readable JSON. Bad input exits with code 2 and one line on
stderr, ``scissor-stiffness: error: ...``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from collections.abc import Hashable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
from numpy.typing import NDArray

from msa_core import InaccurateError, Material, ModelError, MSAError, Structure, load
from msa_core.vocabulary import DIRECTIONS
from vjm.compare import compare

from . import figures
from .frequencies import ALUMINIUM_DENSITY
from .loaded import LoadedSweep, loaded_sweep
from .paper import PAPER_LOADS, PAPER_MATERIAL
from .report import write_report
from .scissor import scissor_lift
from .strength import EARTH_GRAVITY, PIN_COMPONENTS, LiftForces, lift_forces
from .strength_figures import strength_figures
from .sweep import SweepResult, sweep

__all__ = ["main", "build_parser", "model_keywords", "load_model", "write_all_figures"]

PROG = "scissor-stiffness"
_STIFFNESS_UNITS = "blocks [[N/m, N/rad], [N, N·m/rad]] (rows force, moment; columns u, r)"
_COMPLIANCE_UNITS = "blocks [[m/N, m/(N·m)], [rad/N, rad/(N·m)]] (rows u, r; columns F, M)"


class UsageError(Exception):
    """Bad command-line input; its message is the one line printed on stderr."""


class OutputError(Exception):
    """An output file could not be written; the message names it."""


@contextmanager
def _writing(path: str | Path) -> Iterator[None]:
    """Turn an OSError while writing ``path`` into an :class:`OutputError` naming it."""
    try:
        yield
    except OSError as err:
        raise OutputError(f"cannot write {path}: {err.strerror or err}") from err


class _Parser(argparse.ArgumentParser):
    """An argument parser that raises :class:`UsageError` instead of printing usage."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message} (see {self.prog} --help)")


# --- argument types ---------------------------------------------------------------------


def _numbers(text: str) -> NDArray[np.float64]:
    try:
        values = np.array([float(v) for v in text.replace(",", " ").split()])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers, got {text!r}") from None
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    return values


def heights_type(text: str) -> NDArray[np.float64]:
    """``start:stop:count`` (``numpy.linspace``) or a list ``0.2,0.5,0.8`` of heights (m)."""
    if ":" not in text:
        return _numbers(text)
    parts = text.split(":")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected start:stop:count, got {text!r}")
    start, stop = _numbers(parts[0]), _numbers(parts[1])
    if start.size != 1 or stop.size != 1 or not parts[2].strip().isdigit() or int(parts[2]) < 1:
        raise argparse.ArgumentTypeError(
            f"expected start:stop:count with an integer count >= 1, got {text!r}"
        )
    return np.linspace(start[0], stop[0], int(parts[2]))


def wrench_type(text: str) -> NDArray[np.float64]:
    """Six numbers ``Fx,Fy,Fz,Mx,My,Mz`` (N, N·m)."""
    values = _numbers(text)
    if values.size != 6:
        raise argparse.ArgumentTypeError(
            f"a wrench is 6 numbers Fx,Fy,Fz,Mx,My,Mz; got {values.size} in {text!r}"
        )
    return values


def number_type(text: str) -> float:
    """One finite number."""
    values = _numbers(text)
    if values.size != 1:
        raise argparse.ArgumentTypeError(f"expected one number, got {text!r}")
    return float(values[0])


def count_type(text: str) -> int:
    """One integer >= 1."""
    if not text.strip().isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return int(text)


def positive_type(text: str) -> float:
    """One finite number > 0."""
    value = number_type(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


# --- the model source -------------------------------------------------------------------


LIFT_DEFAULTS = {"stages": 2, "top": "roller", "height": 0.5}
"""The built-in lift's options and their defaults (the parser leaves them None when not given)."""


def resolve_model_options(args: argparse.Namespace) -> None:
    """Apply :data:`LIFT_DEFAULTS`, or refuse them next to ``--model`` (a file has its own).

    Raises
    ------
    UsageError
        ``--stages``, ``--top`` or ``--height`` given with ``--model``.
    """
    given = [f"--{name}" for name in LIFT_DEFAULTS if getattr(args, name, None) is not None]
    if getattr(args, "model", None):
        if given:
            raise UsageError(
                f"{', '.join(given)}: options of the built-in lift, not of a "
                f"--model file ({args.model}), which has its own"
            )
        return
    for name, default in LIFT_DEFAULTS.items():
        if hasattr(args, name) and getattr(args, name) is None:
            setattr(args, name, default)


def model_keywords(args: argparse.Namespace) -> dict[str, Any]:
    """Keywords of :func:`models.scissor_lift` given on the command line."""
    return {"n_stages": args.stages, "top": args.top}


def load_model(args: argparse.Namespace, height: float) -> Structure:
    """The structure the command works on, at platform height ``height`` (m).

    The one place a model comes from: a topology file given with ``--model``
    (see :mod:`msa_core.io`), else the built-in lift.
    """
    if getattr(args, "model", None):
        return load(args.model)
    return scissor_lift(height=height, **model_keywords(args))


def node_label(structure: Structure, text: str) -> Hashable:
    """The node of ``structure`` that the command-line name ``text`` means.

    The name itself, else the integer it spells when the structure has such a
    node (topology files may name nodes by integers).

    Raises
    ------
    ModelError
        No such node; the message lists the structure's nodes.
    """
    nodes = structure.nodes
    if text in nodes:
        return text
    if text.strip().lstrip("-").isdigit() and int(text) in nodes:
        return int(text)
    shown = ", ".join(repr(n) for n in nodes[:12])
    more = f" and {len(nodes) - 12} more" if len(nodes) > 12 else ""
    raise ModelError(f"unknown node {text!r}; the structure's nodes are {shown}{more}")


# --- output -----------------------------------------------------------------------------


def _print(text: str, file: Any = None) -> None:
    """Write a line of output and flush it, so that a write error is raised here."""
    stream = sys.stdout if file is None else file
    try:
        print(text, file=stream, flush=True)
    except BrokenPipeError:
        raise
    except OSError as err:
        name = "standard output" if stream is sys.stdout else getattr(stream, "name", "output")
        raise OutputError(f"cannot write {name}: {err.strerror or err}") from err


def _print_json(data: Any) -> None:
    """Print ``data`` as strict JSON (RFC 8259: no NaN or Infinity)."""
    try:
        text = json.dumps(data, indent=1, allow_nan=False)
    except ValueError as err:
        raise ModelError(f"the result holds a number that is not finite ({err})") from err
    _print(text)


def _check_finite(what: str, values: NDArray[np.float64]) -> None:
    if not np.all(np.isfinite(values)):
        raise ModelError(f"the {what} holds numbers that are not finite: {values.tolist()}")


def _matrix_text(matrix: NDArray[np.float64], rows: Sequence[str], cols: Sequence[str]) -> str:
    head = " " * 4 + "".join(f"{c:>13}" for c in cols)
    body = [
        f"{r:<4}" + "".join(f"{v + 0.0:13.4e}" for v in row)  # + 0.0: no "-0"
        for r, row in zip(rows, matrix, strict=True)
    ]
    return "\n".join([head, *body])


def sweep_table(result: SweepResult) -> str:
    """The sweep as text: one row per height, |ee translation| (mm) per wrench."""
    names = figures.load_names(result.loads)
    lines = [f"ee deflection |d| of a {figures.describe_model(result.model)} (MSA)"]
    lines += [
        f"  {n}: W = {figures.format_wrench(w)} N, N·m"
        for n, w in zip(names, result.loads, strict=True)
    ]
    lines.append(f"{'H (m)':>8}" + "".join(f"{'|d| ' + n + ' (mm)':>16}" for n in names))
    for h, row in zip(result.heights, 1e3 * result.magnitudes, strict=True):
        lines.append(f"{h:8.4f}" + "".join(f"{v:16.6f}" for v in row))
    return "\n".join(lines)


def _files_out(files: Sequence[Path], as_json: bool, extra: dict[str, Any] | None = None) -> None:
    if as_json:
        _print_json({**(extra or {}), "files": [str(f) for f in files]})
    else:
        _print("\n".join(f"wrote {f}" for f in files))


# --- subcommands ------------------------------------------------------------------------


def run_sweep(args: argparse.Namespace) -> None:
    """``sweep``: |ee deflection| per height and wrench; optional CSV, JSON file, figures."""
    result = sweep(heights=args.heights, loads=args.load, **model_keywords(args))
    written: list[Path] = []
    if args.csv:
        with _writing(args.csv):
            result.to_csv(args.csv)
        written.append(Path(args.csv))
    if args.json_out:
        with _writing(args.json_out):
            result.to_json(args.json_out)
        written.append(Path(args.json_out))
    if args.figures:
        with _writing(args.figures):
            written += figures.deflection_maps(result, args.figures, stem=f"deflection_{args.top}")
    if args.json:
        _print_json({**result.as_dict(), "files": [str(f) for f in written]})
        return
    _print(sweep_table(result))
    if written:
        _print("\n".join(f"wrote {f}" for f in written), file=sys.stderr)


def _source(args: argparse.Namespace) -> str:
    """What the command's model is, for titles: the file, or the lift and its height."""
    if getattr(args, "model", None):
        return str(args.model)
    return f"{figures.describe_model(model_keywords(args))}, H = {args.height:g} m"


def run_stiffness(args: argparse.Namespace) -> None:
    """``stiffness``: the 6x6 Cartesian stiffness and compliance at one node."""
    structure = load_model(args, args.height)
    node = node_label(structure, args.node)
    stiffness = structure.stiffness(node, accept_inaccurate=args.accept_inaccurate)
    compliance = structure.compliance(node, accept_inaccurate=args.accept_inaccurate)
    _check_finite(f"stiffness at node {node!r}", stiffness)
    _check_finite(f"compliance at node {node!r}", compliance)
    if args.json:
        model = str(args.model) if args.model else model_keywords(args)
        _print_json(
            {
                "model": model,
                "height": args.height,
                "node": node,
                "stiffness": stiffness.tolist(),
                "compliance": compliance.tolist(),
                "stiffness_units": _STIFFNESS_UNITS,
                "compliance_units": _COMPLIANCE_UNITS,
            }
        )
        return
    forces = figures.WRENCH_COMPONENTS
    _print(
        "\n".join(
            [
                f"node {node!r} of {_source(args)}",
                f"Cartesian stiffness Kc, {_STIFFNESS_UNITS}:",
                _matrix_text(stiffness, forces, DIRECTIONS),
                f"compliance C, {_COMPLIANCE_UNITS}:",
                _matrix_text(compliance, DIRECTIONS, forces),
            ]
        )
    )


def run_modes(args: argparse.Namespace) -> None:
    """``modes``: the lowest natural frequencies, dominant directions and effective masses."""
    if args.model and (args.payload_mass is not None or args.density is not None):
        given = [
            o
            for o, v in (("--payload-mass", args.payload_mass), ("--density", args.density))
            if v is not None
        ]
        raise UsageError(
            f"{', '.join(given)}: options of the built-in lift, not of a --model "
            f"file ({args.model}), which has its own masses"
        )
    if args.model:
        structure = load(args.model)
    else:
        rho = ALUMINIUM_DENSITY if args.density is None else args.density
        material = Material(PAPER_MATERIAL.E, PAPER_MATERIAL.G, rho=rho)
        structure = scissor_lift(
            height=args.height,
            material=material,
            payload_mass=args.payload_mass,
            **model_keywords(args),
        )
    found = structure.modes(k=args.modes, mass=args.mass)
    _check_finite("frequencies", found.frequencies)
    if args.json:
        model = (
            str(args.model)
            if args.model
            else {**model_keywords(args), "density": rho, "payload_mass": args.payload_mass}
        )
        _print_json({"model": model, "height": args.height, **found.as_dict()})
        return
    payload = (
        ""
        if args.model or args.payload_mass is None
        else (f", payload {args.payload_mass:g} kg at ee")
    )
    arms = "" if args.model else f", arms {rho:g} kg/m³"
    lines = [
        f"natural frequencies of {_source(args)}{arms}{payload} ({args.mass} mass)",
        f"{'mode':>4}{'f (Hz)':>12}{'dominant':>10}"
        + "".join(f"{'m_eff ' + d + ' (kg)':>16}" for d in DIRECTIONS[:3]),
    ]
    for i, (f, d, m) in enumerate(
        zip(found.frequencies, found.dominant, found.effective_mass, strict=True)
    ):
        lines.append(f"{i + 1:>4}{f:12.4f}{d:>10}" + "".join(f"{v:16.5g}" for v in m[:3]))
    lines.append(f"{'total':>26}" + "".join(f"{v:16.5g}" for v in found.total_mass[:3]))
    _print("\n".join(lines))


RESULTANTS = ("N", "Vy", "Vz", "T", "My", "Mz")
"""Names of the section resultants ``[N, Vy, Vz, T, My, Mz]`` (DESIGN.md section 9)."""


def forces_text(result: LiftForces, source: str, points: int = 5) -> str:
    """The ``forces`` report: actuator, pins in their axes, a table per beam, the worst."""
    sol = result.solution
    fy = {
        b: m.yield_strength
        for b, (_, m) in zip(
            sol.members.labels,
            (sol.members.properties[p] for p in sol.members.property_of),
            strict=True,
        )
    }
    weight = "with self-weight" if result.gravity.any() else "without self-weight"
    lines = [
        f"{source}, payload {result.payload:g} N down at ee, {weight}",
        f"actuator: {result.actuator:.1f} N on the carriage along its axis",
        "pins and supports in their axes: along, across (N); moment across, torque about (N·m)",
    ]
    lines += [
        f"  {pin:<14}" + "".join(f"{v + 0.0:12.1f}" for v in values)
        for pin, values in zip(result.pins, result.pin_forces, strict=True)
    ]
    head = f"{'x (m)':>9}" + "".join(f"{n:>11}" for n in RESULTANTS) + f"{'VM (MPa)':>11}"
    for beam in sol.members.labels:
        x, S = sol.member_forces(beam, points)
        vm = sol.member_stresses(beam, points).von_mises
        lines += [f"beam {beam}: resultants (N, N·m, local axes) and von Mises stress", head]
        lines += [
            f"{xi:9.4f}" + "".join(f"{v + 0.0:11.2f}" for v in row) + f"{s / 1e6:11.3f}"
            for xi, row, s in zip(x, S, vm, strict=True)
        ]
    u = sol.utilisation()
    worst = u.beams.index(u.worst)
    lines.append(
        f"worst: beam {u.worst} at x = {u.station:.4f} m, utilisation {u.value:.4f} "
        f"(von Mises {u.von_mises[worst] / 1e6:.2f} MPa, yield "
        f"{fy[u.worst] / 1e6:g} MPa)"
    )
    return "\n".join(lines)


def run_forces(args: argparse.Namespace) -> None:
    """``forces``: actuator, pin and member forces, stresses and utilisation at one height."""
    gravity = EARTH_GRAVITY if args.gravity else None
    result = lift_forces(args.height, args.payload, gravity, **model_keywords(args))
    if args.json:
        _print_json(
            {
                "model": model_keywords(args),
                "pin_components": list(PIN_COMPONENTS),
                **result.as_dict(),
            }
        )
        return
    _print(forces_text(result, _source(args)))


def loaded_table(result: LoadedSweep) -> str:
    """The loaded sweep as text: one row per height."""
    lines = [
        f"the {figures.describe_model(result.model)} under the payload {result.payload:g} N "
        "(dead, along -z)",
        f"{'H (m)':>8}{'sag (mm)':>12}{'ux (mm)':>12}{'critical (N)':>14}  {'kind':<12}"
        f"{'buckling (N)':>14}",
    ]
    for h, d, c, kind, b in zip(
        result.heights,
        1e3 * result.deflections,
        result.critical,
        result.kinds,
        result.buckling,
        strict=True,
    ):
        shown = ("    beyond" + " " * 14) if np.isnan(d[2]) else f"{-d[2]:12.3f}{d[0]:12.3f}"
        lines.append(f"{h:8.4f}{shown}{c:14.6g}  {kind:<12}{b:14.6g}")
    return "\n".join(lines)


def run_loaded(args: argparse.Namespace) -> None:
    """``loaded``: the lift under its payload: sag, tangent 6x6, critical payload and margin."""
    if args.heights is not None:
        if hasattr(args, "height"):
            raise UsageError("--height and --heights: give one height or a sweep, not both")
        result = loaded_sweep(
            args.payload, heights=args.heights, segments=args.segments, **model_keywords(args)
        )
        if args.json:
            _print_json(
                {
                    "model": {**model_keywords(args), "segments": args.segments},
                    "payload": result.payload,
                    "heights": result.heights.tolist(),
                    "deflections": [
                        None if np.isnan(d[0]) else d.tolist() for d in result.deflections
                    ],
                    "critical_payload": result.critical.tolist(),
                    "critical_kind": list(result.kinds),
                    "buckling": result.buckling.tolist(),
                }
            )
        else:
            _print(loaded_table(result))
        return
    args.height = getattr(args, "height", LIFT_DEFAULTS["height"])
    structure = scissor_lift(height=args.height, segments=args.segments, **model_keywords(args))
    down: dict[Hashable, list[float]] = {"ee": [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]}
    critical = structure.critical_load(down)
    if args.payload >= critical.factor:
        raise ModelError(
            f"payload {args.payload:g} N is beyond the critical payload {critical.factor:.6g} N "
            f"({critical.kind}) of the {_source(args)}"
        )
    state = structure.equilibrium({"ee": [0.0, 0.0, -args.payload, 0.0, 0.0, 0.0]}).final
    deflection = state.deflection("ee")
    stiffness, compliance = state.stiffness("ee"), state.compliance("ee")
    for what, values in (("deflection", deflection), ("tangent stiffness", stiffness)):
        _check_finite(f"{what} at ee", values)
    margin = critical.factor / args.payload
    if args.json:
        _print_json(
            {
                "model": {**model_keywords(args), "segments": args.segments},
                "height": args.height,
                "payload": args.payload,
                "deflection": deflection.tolist(),
                "sag": float(-deflection[2]),
                "stiffness": stiffness.tolist(),
                "compliance": compliance.tolist(),
                "critical_payload": critical.factor,
                "critical_kind": critical.kind,
                "margin": margin,
                "stiffness_units": _STIFFNESS_UNITS,
                "compliance_units": _COMPLIANCE_UNITS,
            }
        )
        return
    forces = figures.WRENCH_COMPONENTS
    u = 1e3 * deflection[:3]
    _print(
        "\n".join(
            [
                f"ee of the {_source(args)} under the payload {args.payload:g} N (dead, along -z)",
                f"sag {1e3 * -deflection[2]:.3f} mm; ee moves "
                f"[{u[0]:.3f}, {u[1]:.3f}, {u[2]:.3f}] mm and turns "
                f"[{', '.join(f'{v:.4g}' for v in 1e3 * deflection[3:])}] mrad",
                f"critical payload {critical.factor:.6g} N ({critical.kind}); margin "
                f"{margin:.4g}x the payload",
                f"tangent Cartesian stiffness Kc, {_STIFFNESS_UNITS}:",
                _matrix_text(stiffness, forces, DIRECTIONS),
            ]
        )
    )


def run_draw(args: argparse.Namespace) -> None:
    """``draw``: the lift with its deformed shape under a wrench at ee, and its graph."""
    structure = load_model(args, args.height)
    node = node_label(structure, args.node)
    solution = structure.solve({node: args.load})
    scale = figures.default_scale(solution) if args.scale is None else args.scale
    title = f"{_source(args)}, W = {figures.format_wrench(args.load)} N, N·m at {node}"
    with _writing(args.output):
        files = [figures.draw_structure(structure, solution, scale, path=args.output, title=title)]
    if args.graph:
        with _writing(args.graph):
            files.append(figures.draw_graph(structure, args.graph))
    _files_out(files, args.json, {"scale": scale})


def write_all_figures(folder: Path, args: argparse.Namespace) -> list[Path]:
    """Every figure of the ``figures`` command; extend here with new figure sets."""
    return figures.paper_figures(folder, height=args.height) + strength_figures(
        folder, height=args.height
    )


def run_figures(args: argparse.Namespace) -> None:
    """``figures``: regenerate every figure into a folder."""
    with _writing(args.folder):
        files = write_all_figures(Path(args.folder), args)
    _files_out(files, args.json)


def run_compare(args: argparse.Namespace) -> None:
    """``compare``: MSA vs classic VJM vs loop-closed VJM under a y load (paper section VIII)."""
    result = compare(top=args.top)
    if args.json:
        _print_json(
            {
                "heights": result.heights.tolist(),
                "wrench": result.wrench.tolist(),
                "top": result.top,
                "msa": result.msa.tolist(),
                "classic": result.classic.tolist(),
                "loop": result.loop.tolist(),
                "classic_difference": result.classic_difference.tolist(),
                "loop_difference": result.loop_difference.tolist(),
                "seconds": {
                    "msa": result.msa_seconds,
                    "classic": result.classic_seconds,
                    "loop": result.loop_seconds,
                },
            }
        )
        return
    _print(result.format_table())


def run_report(args: argparse.Namespace) -> None:
    """``report``: regenerate REPORT.md and its figures from this project's runs."""
    with _writing(args.folder):
        report = write_report(
            args.folder, args.figures_dir, opensees=not args.no_opensees, repeats=args.repeats
        )
    _files_out([report], args.json)


# --- parser -----------------------------------------------------------------------------


JSON_HELP = "print JSON instead of text"


def _common(stages: bool = True, top: bool = True) -> _Parser:
    """``--json`` and the built-in lift's ``--stages`` and ``--top`` (each when asked for).

    The lift's options default to None, so that :func:`resolve_model_options`
    can tell them given from not given.
    """
    common = _Parser(add_help=False)
    common.add_argument("--json", action="store_true", default=argparse.SUPPRESS, help=JSON_HELP)
    model = common.add_argument_group("model")
    if stages:
        model.add_argument(
            "--stages",
            type=count_type,
            metavar="N",
            help="number of scissor stages (default 2, the double pantograph)",
        )
    if top:
        model.add_argument(
            "--top",
            choices=("roller", "pinned"),
            help="platform support: roller (a real lift, default) or pinned "
            "(the paper's Table 2 topology)",
        )
    return common


MODEL_HELP = "a topology file (msa_core.save) instead of the built-in lift"
ACCEPT_HELP = (
    "print answers whose estimated error is above the tolerance (1e-6) with a warning "
    "saying how far off they may be, instead of refusing them"
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``scissor-stiffness``."""
    parser = _Parser(
        prog=PROG,
        description="Stiffness of scissor mechanisms by sparse matrix "
        "structural analysis (MSA). SI units; x horizontal, z up.",
    )
    parser.add_argument("--json", action="store_true", help=JSON_HELP)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    common = [_common()]
    load_help = (
        "wrench at ee: six numbers Fx,Fy,Fz,Mx,My,Mz (N, N·m); "
        "write --load=-100,0,0,0,0,0 for a leading minus"
    )

    p = sub.add_parser(
        "sweep",
        parents=common,
        help="ee deflection over platform heights",
        description="Print |ee translation| per height for each wrench (default: "
        "the paper's 30 heights 0.1..0.9 m, 100 N along x, y and z). JSON keys: "
        "model, heights, loads, deflections, magnitudes, compliance, files.",
    )
    p.add_argument(
        "--heights",
        type=heights_type,
        metavar="SPEC",
        help="start:stop:count (linspace) or a list 0.2,0.5,0.8 (m)",
    )
    p.add_argument(
        "--load",
        type=wrench_type,
        action="append",
        metavar="W",
        help=f"{load_help}; repeat for several (replaces the default three)",
    )
    p.add_argument("--csv", metavar="PATH", help="also write the full table as CSV")
    p.add_argument("--json-out", metavar="PATH", help="also write the full result as JSON")
    p.add_argument("--figures", metavar="DIR", help="also write the deflection maps as PNG")
    p.set_defaults(run=run_sweep)

    p = sub.add_parser(
        "stiffness",
        parents=common,
        help="6x6 stiffness and compliance at a node",
        description="Cartesian stiffness Kc and compliance (6x6) at one node. "
        "JSON keys: model, height, node, stiffness, compliance, stiffness_units, "
        "compliance_units.",
    )
    p.add_argument("--height", type=number_type, help="platform height (m, default 0.5)")
    p.add_argument("--node", default="ee", help="node label (default ee, the platform centre)")
    p.add_argument("--model", metavar="FILE.json", help=MODEL_HELP)
    p.add_argument("--accept-inaccurate", action="store_true", help=ACCEPT_HELP)
    p.set_defaults(run=run_stiffness)

    p = sub.add_parser(
        "forces",
        parents=common,
        help="actuator, pin and member forces, stresses",
        description="Forces in a lift of 6061-T6 aluminium (yield 276 MPa) under "
        "a payload at ee: the actuator force, every pin's wrench in its axes, "
        "each beam's resultants N, Vy, Vz, T, My, Mz and von Mises stress along "
        "it, and the worst utilisation. JSON keys: model, pin_components, height, "
        "payload, gravity, actuator, pins, beams, resultant_names, units, "
        "utilisation.",
    )
    p.add_argument("--height", type=number_type, help="platform height (m, default 0.5)")
    p.add_argument(
        "--payload",
        type=number_type,
        default=1000.0,
        metavar="N",
        help="payload, downwards at ee (N, default 1000)",
    )
    p.add_argument(
        "--gravity", action="store_true", help="add the arms' self-weight (g = 9.81 m/s² along -z)"
    )
    p.set_defaults(run=run_forces)

    p = sub.add_parser(
        "loaded",
        parents=common,
        help="the lift under its payload (nonlinear)",
        description="Geometrically nonlinear equilibrium of the lift under a "
        "dead payload at ee: its sag, the tangent 6x6 stiffness there, the "
        "critical payload (the first instability on the way) and the margin to "
        "it. A payload at or beyond the critical one is an error (exit code 2). "
        "JSON keys: model, height, payload, deflection, sag, stiffness, "
        "compliance, critical_payload, critical_kind, margin, stiffness_units, "
        "compliance_units. With --heights, a table over heights (a payload "
        "beyond the critical one is marked there); JSON keys: model, payload, "
        "heights, deflections (null beyond), critical_payload, critical_kind, "
        "buckling.",
    )
    p.add_argument(
        "--height",
        type=number_type,
        default=argparse.SUPPRESS,
        help="platform height (m, default 0.5)",
    )
    p.add_argument(
        "--payload",
        type=positive_type,
        required=True,
        metavar="P",
        help="payload at ee, downward (N)",
    )
    p.add_argument(
        "--heights",
        type=heights_type,
        metavar="SPEC",
        help="a loaded sweep instead: start:stop:count (linspace) or a list (m)",
    )
    p.add_argument(
        "--segments",
        type=count_type,
        default=1,
        metavar="K",
        help="beams per half-arm (default 1, the paper's model)",
    )
    p.set_defaults(run=run_loaded)

    p = sub.add_parser(
        "compare",
        parents=[_common(stages=False)],
        help="MSA vs classic and loop-closed VJM",
        description="The paper's section VIII from our runs: |ee deflection| "
        "of the paper's double pantograph (2 stages: the classic VJM is of that "
        "lift only) under 100 N along y at the paper's 30 heights by MSA, the "
        "paper's classic VJM and the loop-closed VJM, their differences (%%) and "
        "the time of each method. JSON keys: heights, wrench, top, msa, classic, "
        "loop, classic_difference, loop_difference, seconds.",
    )
    p.set_defaults(run=run_compare)

    p = sub.add_parser(
        "draw",
        parents=common,
        help="draw the lift and its deformed shape",
        description="Draw the lift in the x-z plane with its deformed shape "
        "under a wrench at ee. JSON keys: scale, files.",
    )
    p.add_argument("--height", type=number_type, help="platform height (m, default 0.5)")
    p.add_argument(
        "--load",
        type=wrench_type,
        default=PAPER_LOADS[0],
        metavar="W",
        help=f"{load_help} (default 100,0,0,0,0,0)",
    )
    p.add_argument(
        "--scale",
        type=positive_type,
        metavar="FACTOR",
        help="displacement magnification (default: largest drawn at 10 %% of the size)",
    )
    p.add_argument(
        "-o", "--output", default="lift.png", metavar="PATH", help="PNG file (default lift.png)"
    )
    p.add_argument("--graph", metavar="PATH", help="also draw the structure graph into PATH")
    p.add_argument("--node", default="ee", help="node the wrench is applied at (default ee)")
    p.add_argument("--model", metavar="FILE.json", help=MODEL_HELP)
    p.set_defaults(run=run_draw)

    p = sub.add_parser(
        "modes",
        parents=common,
        help="natural frequencies and mode shapes",
        description="The lowest natural frequencies (Hz) of the lift (arms of "
        "the paper's aluminium with a density, an optional payload at ee) or "
        "of a topology file, with each mode's dominant direction and effective "
        "masses. JSON keys: model, height, format, mass, solver, reference, "
        "frequencies, dominant, participation, effective_mass, kinetic, "
        "total_mass, nodes, shapes.",
    )
    p.add_argument("--height", type=number_type, help="platform height (m, default 0.5)")
    p.add_argument(
        "--payload-mass",
        type=positive_type,
        metavar="KG",
        help="a point mass at ee (kg; default none)",
    )
    p.add_argument(
        "--density",
        type=positive_type,
        metavar="RHO",
        help=f"arm density (kg/m³, default {ALUMINIUM_DENSITY:g}, aluminium)",
    )
    p.add_argument(
        "--modes",
        type=count_type,
        default=6,
        metavar="K",
        help="number of modes, the lowest first (default 6)",
    )
    p.add_argument(
        "--mass",
        choices=("consistent", "lumped"),
        default="consistent",
        help="beam mass matrix (default consistent)",
    )
    p.add_argument("--model", metavar="FILE.json", help=MODEL_HELP)
    p.set_defaults(run=run_modes)

    p = sub.add_parser(
        "figures",
        parents=[_common(stages=False, top=False)],
        help="regenerate every figure into a folder",
        description="Deflection maps (paper Figs. 7-12) and the lift drawing and "
        "structure graph of the paper's double pantograph, for both top "
        "variants; its member force diagrams and utilisation under 1000 N and "
        "its own weight (6061-T6), and its actuator force and worst utilisation "
        "over height. JSON keys: files.",
    )
    p.add_argument("folder", nargs="?", default="figures", help="output folder (default figures)")
    p.add_argument(
        "--height", type=number_type, help="platform height of the drawings (m, default 0.5)"
    )
    p.set_defaults(run=run_figures)

    p = sub.add_parser(
        "report",
        help="regenerate REPORT.md and its figures",
        description="Re-run the paper's results (MSA maps, classic and "
        "loop-closed VJM, MSA/VJM comparison, times, OpenSees check, the "
        "paper's literal MSA system) and write REPORT.md with its figures. "
        "JSON keys: files.",
    )
    p.add_argument("--json", action="store_true", default=argparse.SUPPRESS, help=JSON_HELP)
    p.add_argument("folder", nargs="?", default=".", help="folder of REPORT.md (default .)")
    p.add_argument(
        "--figures-dir",
        default="figures",
        metavar="DIR",
        help="figure folder, relative to FOLDER (default figures)",
    )
    p.add_argument(
        "--repeats",
        type=count_type,
        default=5,
        metavar="N",
        help="runs per timing, median reported (default 5)",
    )
    p.add_argument("--no-opensees", action="store_true", help="skip the OpenSees cross-check")
    p.set_defaults(run=run_report)
    return parser


def _one_line(err: BaseException) -> str:
    line = " ".join(str(err).split()) or type(err).__name__
    if isinstance(err, InaccurateError):  # the library's keyword is the command's flag here
        line = line.replace(
            "pass accept_inaccurate=True",
            "pass --accept-inaccurate (to stiffness; accept_inaccurate=True in Python)",
        )
    return line


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``scissor-stiffness`` with ``argv`` (default ``sys.argv[1:]``); returns the exit code.

    Every failure, Ctrl-C included, is one line on stderr and exit code 2; a
    reader that goes away (``| head``) ends the run quietly with code 1.
    """
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as done:  # --help
        return int(done.code or 0)
    except UsageError as err:
        return _fail(str(err))
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warn  # one line on stderr, as the errors
            resolve_model_options(args)
            args.run(args)
    except BrokenPipeError:  # the reader went away: stop quietly
        _silence_stdout()
        return 1
    except (UsageError, MSAError, OutputError, OSError) as err:
        return _fail(_one_line(err))
    except MemoryError:
        return _fail("out of memory; try a smaller model or fewer heights")
    except KeyboardInterrupt:
        return _fail("interrupted (Ctrl-C)")
    return 0


def _warn(message: Warning | str, *_: object, **__: object) -> None:
    print(f"{PROG}: warning: {_one_line(Exception(message))}", file=sys.stderr)


def _fail(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2


def _silence_stdout() -> None:
    """Point stdout at devnull so that the interpreter's final flush does not fail."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (captured in tests)
        return
    os.dup2(os.open(os.devnull, os.O_WRONLY), fd)


if __name__ == "__main__":
    sys.exit(main())
