"""Topology files: a structure as JSON, checked against a JSON Schema before it is built.

The format (``"format": "scissor-stiffness/1"``) is one JSON object::

    {
      "format": "scissor-stiffness/1",
      "description": "optional free text",
      "nodes":       [{"name": "a", "xyz": [0, 0, 0]}, ...],
      "beams":       [{"name": "b0", "i": "a", "j": "b",
                       "section": {"A": ..., "Iy": ..., "Iz": ..., "J": ...},
                       "material": {"E": ..., "G": ...},
                       "orientation": [0, 1, 0]}, ...],
      "rigid_links": [{"name": "l0", "i": "b", "j": "c"}, ...],
      "joints":      [{"name": "j0", "i": "c", "j": "d", "kind": "revolute",
                       "axis": [0, 1, 0], "stiffness": null}, ...],
      "supports":    [{"name": "s0", "node": "a", "kind": "fixed",
                       "axis": null, "stiffness": null}, ...],
      "loads":       {"d": [0, 100, 0, 0, 0, 0]}
    }

SI units, global frame (as :class:`~msa_core.Structure`). Node names are JSON
strings or integers and keep their type; ``i``/``j``/``node`` refer to them.
Joint kinds are ``weld``, ``revolute``, ``prismatic``; support kinds ``fixed``,
``revolute``, ``prismatic``. ``axis`` is a unit vector (``null`` for a weld or
a fixed support); ``stiffness`` > 0 makes the joint elastic, ``null`` leaves
it passive. ``loads`` is optional; its keys are node names written as strings
(``"3"`` means the node ``3`` when there is no node ``"3"``). Every other key
is an error. Loading only parses JSON: nothing in a file is ever executed.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Hashable, Iterator, Mapping
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ModelError, MSAError
from .sections import Material, Section
from .structure import GROUND, Structure

__all__ = [
    "FORMAT",
    "SCHEMA",
    "to_dict",
    "from_dict",
    "loads_from_dict",
    "validate",
    "save",
    "load",
    "load_with_loads",
]

FORMAT = "scissor-stiffness/1"
"""Value of the ``format`` field of the files this module reads and writes."""

_NAME: dict[str, Any] = {"type": ["string", "integer"]}
_LABEL: dict[str, Any] = {"type": "string", "minLength": 1}
_POSITIVE: dict[str, Any] = {"type": "number", "exclusiveMinimum": 0}
_STIFFNESS: dict[str, Any] = {"type": ["number", "null"], "exclusiveMinimum": 0}


def _vec(n: int, nullable: bool = False) -> dict[str, Any]:
    return {
        "type": ["array", "null"] if nullable else "array",
        "items": {"type": "number"},
        "minItems": n,
        "maxItems": n,
    }


def _record(**properties: Any) -> dict[str, Any]:
    return {
        "type": "object",
        "properties": properties,
        "required": list(properties),
        "additionalProperties": False,
    }


def _list(item: dict[str, Any]) -> dict[str, Any]:
    return {"type": "array", "items": item}


SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": "https://scissor-stiffness/schemas/topology-1.json",
    "title": "scissor-stiffness topology file, format 1",
    "type": "object",
    "properties": {
        "format": {"const": FORMAT},
        "description": {"type": "string"},
        "nodes": _list(_record(name=_NAME, xyz=_vec(3))),
        "beams": _list(
            _record(
                name=_LABEL,
                i=_NAME,
                j=_NAME,
                section=_record(A=_POSITIVE, Iy=_POSITIVE, Iz=_POSITIVE, J=_POSITIVE),
                material=_record(E=_POSITIVE, G=_POSITIVE),
                orientation=_vec(3),
            )
        ),
        "rigid_links": _list(_record(name=_LABEL, i=_NAME, j=_NAME)),
        "joints": _list(
            _record(
                name=_LABEL,
                i=_NAME,
                j=_NAME,
                kind={"enum": ["weld", "revolute", "prismatic"]},
                axis=_vec(3, nullable=True),
                stiffness=_STIFFNESS,
            )
        ),
        "supports": _list(
            _record(
                name=_LABEL,
                node=_NAME,
                kind={"enum": ["fixed", "revolute", "prismatic"]},
                axis=_vec(3, nullable=True),
                stiffness=_STIFFNESS,
            )
        ),
        "loads": {"type": "object", "additionalProperties": _vec(6)},
    },
    "required": ["format", "nodes", "beams", "rigid_links", "joints", "supports"],
    "additionalProperties": False,
}
"""JSON Schema (Draft 2020-12) of a topology file. Finiteness of every number
is checked separately (JSON has no NaN or infinity, Python's parser accepts them)."""

_VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)

_LIST_KEYS = ("beams", "rigid_links", "joints", "supports")


# --- writing ------------------------------------------------------------------------------


def _floats(v: ArrayLike) -> list[float]:
    return [float(x) for x in np.asarray(v, dtype=float).ravel()]


def _stiffness_out(k: float) -> float | None:
    return float(k) if k else None


def to_dict(
    structure: Structure, loads: Mapping[Hashable, ArrayLike] | None = None
) -> dict[str, Any]:
    """The structure (and optionally a load case) as a topology-file dictionary.

    Parameters
    ----------
    structure : Structure
    loads : mapping of node → array_like, shape (6,), optional
        Wrenches ``[Fx, Fy, Fz, Mx, My, Mz]`` (N, N·m) to store with it.

    Returns
    -------
    dict
        JSON-ready (only str, int, float, list, dict and None), valid against :data:`SCHEMA`.

    Examples
    --------
    >>> import msa_core
    >>> s = msa_core.Structure()
    >>> s.add_node("a", (0, 0, 0)); s.add_node("b", (1, 0, 0))
    >>> s.add_support("a")
    'support0'
    >>> d = to_dict(s)
    >>> d["format"], d["nodes"][1], d["supports"]
    ('scissor-stiffness/1', {'name': 'b', 'xyz': [1.0, 0.0, 0.0]}, \
[{'name': 'support0', 'node': 'a', 'kind': 'fixed', 'axis': None, 'stiffness': None}])
    """
    if not isinstance(structure, Structure):
        raise ModelError(f"expected a msa_core.Structure, got {structure!r}")
    out: dict[str, Any] = {
        "format": FORMAT,
        "nodes": [{"name": n, "xyz": _floats(structure.position(n))} for n in structure.nodes],
    }
    lists: dict[str, list[dict[str, Any]]] = {key: [] for key in _LIST_KEYS}
    edges = {key: data for _, _, key, data in structure.graph.edges(keys=True, data=True)}
    for label in structure.connections:
        d = edges[label]
        i, j = d["ends"]
        kind = d["kind"]
        if kind == "beam":
            sec, mat = d["section"], d["material"]
            lists["beams"].append(
                {
                    "name": label,
                    "i": i,
                    "j": j,
                    "section": {k: float(getattr(sec, k)) for k in ("A", "Iy", "Iz", "J")},
                    "material": {"E": float(mat.E), "G": float(mat.G)},
                    "orientation": _floats(d["orientation"]),
                }
            )
        elif kind == "rigid_link":
            lists["rigid_links"].append({"name": label, "i": i, "j": j})
        else:
            weld = d["joint"] == "weld"
            axis = None if weld else _floats(d["axis"])
            if kind == "joint":
                item = {"name": label, "i": i, "j": j, "kind": d["joint"]}
            else:
                node = j if i == GROUND else i
                item = {"name": label, "node": node, "kind": "fixed" if weld else d["joint"]}
            item.update(axis=axis, stiffness=_stiffness_out(d["stiffness"]))
            lists[kind + "s"].append(item)
    out.update(lists)
    if loads is not None:
        out["loads"] = _loads_out(structure, loads)
    return out


def _loads_out(structure: Structure, loads: Mapping[Hashable, ArrayLike]) -> dict[str, Any]:
    if not isinstance(loads, Mapping):
        raise ModelError(f"loads must be a mapping of node → 6 numbers, got {loads!r}")
    nodes = set(structure.nodes)
    out: dict[str, list[float]] = {}
    for node, wrench in loads.items():
        if node not in nodes:
            raise ModelError(f"loads: unknown node {node!r}")
        key = str(node)
        if key in out or (isinstance(node, int) and key in nodes):
            raise ModelError(
                f"loads: nodes {key!r} and {int(key)} both write the key {key!r}; "
                "rename one to store the loads"
            )
        w = np.asarray(wrench, dtype=float)
        if w.shape != (6,) or not np.all(np.isfinite(w)):
            raise ModelError(f"loads.{key}: expected 6 finite numbers, got {wrench!r}")
        out[key] = _floats(w)
    return out


def save(
    structure: Structure,
    path: str | os.PathLike[str],
    loads: Mapping[Hashable, ArrayLike] | None = None,
) -> None:
    """Write ``structure`` (and optionally ``loads``) to the topology file ``path``, atomically.

    The file is written to a temporary file in the same folder, then renamed
    over ``path``: an interrupted save leaves any previous file intact.
    Floats are written with ``repr`` precision, so :func:`load` rebuilds the
    same numbers exactly.

    Parameters
    ----------
    structure : Structure
    path : str or path-like
    loads : mapping of node → array_like, shape (6,), optional

    Raises
    ------
    ModelError
        The folder cannot be written, or bad ``loads``.

    Examples
    --------
    >>> import os, tempfile, msa_core
    >>> s = msa_core.Structure()
    >>> s.add_node("a", (0, 0, 0)); s.add_node("b", (1, 0, 0))
    >>> s.add_beam("a", "b", section=msa_core.Section.circle(0.03),
    ...            material=msa_core.Material(E=70e9, G=25.5e9))
    'beam0'
    >>> s.add_support("a")
    'support0'
    >>> path = os.path.join(tempfile.mkdtemp(), "cantilever.json")
    >>> save(s, path, loads={"b": [0, 0, -100, 0, 0, 0]})
    >>> load(path).connections
    ['beam0', 'support0']
    """
    text = json.dumps(to_dict(structure, loads), indent=2, allow_nan=False) + "\n"
    target = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=".tmp", dir=target.parent or Path(".")
        )
    except OSError as err:
        raise ModelError(f"{target}: cannot write: {err.strerror or err}") from err
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, target)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise ModelError(f"{target}: cannot write: {err.strerror or err}") from err
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


# --- reading ------------------------------------------------------------------------------


def _where(path: Any) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _message(error: jsonschema.ValidationError) -> str:
    v, value, instance = error.validator, error.validator_value, error.instance
    if v == "type":
        kinds = value if isinstance(value, list) else [value]
        return f"must be {' or '.join(kinds)}, got {_describe(instance)}"
    if v == "exclusiveMinimum":
        return f"must be > {value}, got {_describe(instance)}"
    if v == "required":
        missing = [k for k in value if k not in instance]
        return f"missing key {missing[0]!r}" if missing else error.message
    if v == "additionalProperties" and value is False:
        extra = sorted(set(instance) - set(error.schema.get("properties", {})))
        return f"unknown key {extra[0]!r}" if extra else error.message
    if v == "const":
        return f"must be {value!r}, got {_describe(instance)}"
    if v == "enum":
        return f"must be one of {', '.join(map(repr, value))}; got {_describe(instance)}"
    if v in ("minItems", "maxItems"):
        n = error.schema.get("minItems")
        return f"must have {n} items, got {len(instance)}"
    if v == "minLength":
        return "must be a non-empty string"
    return error.message


def _non_finite(value: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], Any]]:
    if isinstance(value, bool):
        return
    if isinstance(value, float) and not math.isfinite(value):
        yield path, value
    elif isinstance(value, int) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:
            yield path, value
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _non_finite(v, (*path, k))
    elif isinstance(value, list):
        for k, v in enumerate(value):
            yield from _non_finite(v, (*path, k))


def validate(data: Any, source: str = "") -> None:
    """Check ``data`` against :data:`SCHEMA` and for non-finite numbers.

    Raises
    ------
    ModelError
        Naming ``source`` and the path of the first error inside the data,
        e.g. ``lift.json: beams[3].section.Iy: must be > 0, got -1.0``.
    """
    prefix = f"{source}: " if source else ""
    if isinstance(data, dict) and "format" in data and data["format"] != FORMAT:
        raise ModelError(
            f"{prefix}format: this is {_describe(data['format'])}; "
            f"only {FORMAT!r} files can be read"
        )
    for path, value in _non_finite(data):
        raise ModelError(f"{prefix}{_where(path)}: must be a finite number, got {value!r}")
    errors = sorted(_VALIDATOR.iter_errors(data), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        error = jsonschema.exceptions.best_match(errors)
        more = f" (and {len(errors) - 1} more errors)" if len(errors) > 1 else ""
        raise ModelError(f"{prefix}{_where(error.absolute_path)}: {_message(error)}{more}")


def from_dict(data: Any, source: str = "") -> Structure:
    """Build a :class:`~msa_core.Structure` from a topology-file dictionary.

    The data is validated against :data:`SCHEMA` first, then built through the
    Structure API, so that every check of the engine applies; any error names
    ``source`` and the item, e.g. ``lift.json: beams[2]: beam 'b2': unknown node 'x'``.

    Raises
    ------
    ModelError

    Examples
    --------
    >>> s = from_dict({"format": "scissor-stiffness/1", "nodes": [{"name": 0, "xyz": [0, 0, 0]}],
    ...                "beams": [], "rigid_links": [], "joints": [],
    ...                "supports": [{"name": "s", "node": 0, "kind": "fixed",
    ...                              "axis": None, "stiffness": None}]})
    >>> s.nodes, s.connections
    ([0], ['s'])
    """
    validate(data, source)
    s = Structure()
    for where, item in _items(data):
        try:
            _add(s, where[0], item)
        except MSAError as err:
            prefix = f"{source}: " if source else ""
            raise type(err)(f"{prefix}{_where(where)}: {err}") from err
    return s


def _items(data: dict[str, Any]) -> Iterator[tuple[tuple[str, int], dict[str, Any]]]:
    for key in ("nodes", *_LIST_KEYS):
        for k, item in enumerate(data[key]):
            yield (key, k), item


def _add(s: Structure, key: str, item: dict[str, Any]) -> None:
    if key == "nodes":
        s.add_node(item["name"], item["xyz"])
    elif key == "beams":
        s.add_beam(
            item["i"],
            item["j"],
            section=Section(**item["section"]),
            material=Material(**item["material"]),
            orientation=item["orientation"],
            name=item["name"],
        )
    elif key == "rigid_links":
        s.add_rigid_link(item["i"], item["j"], name=item["name"])
    elif key == "joints":
        s.add_joint(
            item["i"],
            item["j"],
            kind=item["kind"],
            axis=item["axis"],
            stiffness=item["stiffness"],
            name=item["name"],
        )
    else:
        s.add_support(
            item["node"],
            kind=item["kind"],
            axis=item["axis"],
            stiffness=item["stiffness"],
            name=item["name"],
        )


def loads_from_dict(
    structure: Structure, data: Mapping[str, Any], source: str = ""
) -> dict[Hashable, NDArray[np.float64]]:
    """The ``loads`` of a (validated) topology-file dictionary, keyed by node of ``structure``.

    A key names the string node of that name, or else the integer node it spells.
    """
    prefix = f"{source}: " if source else ""
    nodes = set(structure.nodes)
    out: dict[Hashable, NDArray[np.float64]] = {}
    for key, wrench in data.get("loads", {}).items():
        candidates = [key] if key in nodes else []
        try:
            number = int(key)
        except ValueError:
            number = None
        if number is not None and str(number) == key and number in nodes:
            candidates.append(number)
        if len(candidates) != 1:
            problem = "unknown node" if not candidates else "ambiguous node (both str and int)"
            raise ModelError(f"{prefix}loads.{key}: {problem} {key!r}")
        out[candidates[0]] = np.asarray(wrench, dtype=float)
    return out


def _read(path: str | os.PathLike[str]) -> tuple[Any, str]:
    source = os.fspath(path)
    try:
        with open(source, encoding="utf-8") as f:
            text = f.read()
    except OSError as err:
        raise ModelError(f"{source}: cannot read: {err.strerror or err}") from err
    except UnicodeDecodeError as err:
        raise ModelError(f"{source}: not a UTF-8 text file ({err.reason})") from err
    try:
        return json.loads(text), source
    except json.JSONDecodeError as err:
        raise ModelError(
            f"{source}: invalid JSON at line {err.lineno}, column {err.colno}: {err.msg}"
        ) from err
    except RecursionError as err:
        raise ModelError(f"{source}: invalid topology file: nested too deeply") from err


def load(path: str | os.PathLike[str]) -> Structure:
    """Read a topology file (see the module docstring for the format).

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    Structure

    Raises
    ------
    ModelError
        A missing or unreadable file, invalid JSON (with line and column), a
        file that does not match the schema, or a structure that the engine
        refuses; the message names the file and the item, e.g.
        ``lift.json: beams[3].section.Iy: must be > 0, got 0``.

    Examples
    --------
    >>> import json, os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "bad.json")
    >>> with open(path, "w") as f:
    ...     json.dump({"format": "scissor-stiffness/1", "nodes": [{"name": "a", "xyz": [0, 0]}],
    ...                "beams": [], "rigid_links": [], "joints": [], "supports": []}, f)
    >>> try:
    ...     load(path)
    ... except ModelError as err:
    ...     print(str(err).replace(path, "bad.json"))
    bad.json: nodes[0].xyz: must have 3 items, got 2
    """
    data, source = _read(path)
    return from_dict(data, source)


def load_with_loads(
    path: str | os.PathLike[str],
) -> tuple[Structure, dict[Hashable, NDArray[np.float64]]]:
    """Read a topology file and its ``loads`` (empty when the file has none).

    Returns
    -------
    structure : Structure
    loads : dict of node → ndarray, shape (6,)
        Ready for :meth:`Structure.solve`.
    """
    data, source = _read(path)
    structure = from_dict(data, source)
    return structure, loads_from_dict(structure, data, source)
