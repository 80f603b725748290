"""Topology files: round trips, and every way a file can be wrong named by its path."""

from __future__ import annotations

import copy
import json
import os

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from structures import MATERIAL, RECT, random_frame

import msa_core
from models import double_pantograph
from msa_core.io import FORMAT, SCHEMA, from_dict, to_dict


def _write(tmp_path, data, name="lift.json"):
    path = tmp_path / name
    path.write_text(json.dumps(data) if not isinstance(data, str) else data, encoding="utf-8")
    return path


def _save(structure, path, **kw):
    msa_core.save(structure, path, **kw)
    if hasattr(structure, "save") and not kw:
        structure.save(str(path) + ".method.json")
        assert json.loads((path.parent / (path.name + ".method.json")).read_text()) == (
            json.loads(path.read_text())
        )


def _cantilever_dict(names=("a", "b", "c")):
    s = msa_core.Structure()
    for k, name in enumerate(names):
        s.add_node(name, (0.5 * k, 0.0, 0.1 * k))
    s.add_beam(names[0], names[1], section=RECT, material=MATERIAL, orientation=(0, 1, 0),
               name="b0")
    s.add_beam(names[1], names[2], section=RECT, material=MATERIAL, orientation=(0, 0.6, 0.8),
               name="b1")
    s.add_support(names[0], name="s0")
    return to_dict(s)


def _lift_dict():
    return to_dict(double_pantograph(0.5, top="pinned"))


@pytest.mark.parametrize("top", ["roller", "pinned"])
def test_double_pantograph_round_trip(tmp_path, top):
    s = double_pantograph(0.5, top=top)
    path = tmp_path / "lift.json"
    _save(s, path)
    back = msa_core.load(path)
    assert back.nodes == s.nodes
    assert sorted(back.connections) == sorted(s.connections)
    assert_array_equal(back.compliance("ee"), s.compliance("ee"))
    assert to_dict(back) == json.loads(path.read_text())


def test_random_frame_round_trip(tmp_path):
    s = random_frame(np.random.default_rng(3), n_nodes=6)
    path = tmp_path / "frame.json"
    _save(s, path)
    back = msa_core.load(path)
    assert back.nodes == s.nodes == list(range(6))
    assert all(type(n) is int for n in back.nodes)
    assert_allclose(back.compliance(5), s.compliance(5), rtol=1e-14, atol=0)


def test_str_and_int_names_keep_their_type(tmp_path):
    s = msa_core.Structure()
    s.add_node(1, (0, 0, 0))
    s.add_node("1", (1, 0, 0))
    s.add_node("x", (1, 0, 0))
    s.add_beam(1, "1", section=RECT, material=MATERIAL)
    s.add_joint("1", "x", kind="prismatic", axis=(1, 0, 0), stiffness=1e6)
    s.add_support(1)
    path = tmp_path / "mixed.json"
    _save(s, path)
    back = msa_core.load(path)
    assert back.nodes == [1, "1", "x"]
    assert [type(n) for n in back.nodes] == [int, str, str]
    assert_array_equal(back.compliance("x"), s.compliance("x"))


def test_loads_round_trip_and_int_keys(tmp_path):
    s = random_frame(np.random.default_rng(1), n_nodes=4)
    path = tmp_path / "frame.json"
    msa_core.save(s, path, loads={3: [0, 0, -100, 0, 0, 1]})
    assert json.loads(path.read_text())["loads"] == {"3": [0.0, 0.0, -100.0, 0.0, 0.0, 1.0]}
    back, loads = msa_core.load_with_loads(path)
    assert list(loads) == [3]
    assert_array_equal(back.solve(loads).deflections, s.solve({3: loads[3]}).deflections)


def test_ambiguous_load_key_is_refused(tmp_path):
    s = msa_core.Structure()
    s.add_node(1, (0, 0, 0))
    s.add_node("1", (0, 0, 0))
    with pytest.raises(msa_core.ModelError, match="both write the key '1'"):
        msa_core.save(s, tmp_path / "x.json", loads={1: [0] * 6})
    data = to_dict(s) | {"loads": {"1": [0] * 6}}
    path = _write(tmp_path, data)
    with pytest.raises(msa_core.ModelError, match=r"lift\.json: loads\.1: ambiguous node"):
        msa_core.load_with_loads(path)


def test_unknown_load_node(tmp_path):
    path = _write(tmp_path, _cantilever_dict() | {"loads": {"zz": [0] * 6}})
    with pytest.raises(msa_core.ModelError, match=r"lift\.json: loads\.zz: unknown node 'zz'"):
        msa_core.load_with_loads(path)


def test_schema_is_draft_2020_12_and_files_validate():
    import jsonschema

    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    jsonschema.Draft202012Validator(SCHEMA).validate(_lift_dict())


def test_save_is_atomic_and_leaves_no_temporary_file(tmp_path):
    path = tmp_path / "lift.json"
    path.write_text("old")
    msa_core.save(double_pantograph(0.5), path)
    assert json.loads(path.read_text())["format"] == FORMAT
    assert os.listdir(tmp_path) == ["lift.json"]


def test_save_failure_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "lift.json"
    path.write_text("old")

    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(msa_core.ModelError, match="lift.json: cannot write: No space left"):
        msa_core.save(double_pantograph(0.5), path)
    assert path.read_text() == "old"
    assert os.listdir(tmp_path) == ["lift.json"]


def test_save_into_missing_folder(tmp_path):
    with pytest.raises(msa_core.ModelError, match="cannot write"):
        msa_core.save(double_pantograph(0.5), tmp_path / "no" / "lift.json")


def _set(data, path, value):
    target = data
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    return data


INVALID = {
    "zero Iy": (("beams", 1, "section", "Iy"), 0, r"beams\[1\]\.section\.Iy: must be > 0, got 0"),
    "negative A": (("beams", 0, "section", "A"), -1e-4,
                   r"beams\[0\]\.section\.A: must be > 0, got -0\.0001"),
    "NaN J": (("beams", 0, "section", "J"), float("nan"),
              r"beams\[0\]\.section\.J: must be a finite number, got nan"),
    "inf E": (("beams", 1, "material", "E"), float("inf"),
              r"beams\[1\]\.material\.E: must be a finite number, got inf"),
    "huge int xyz": (("nodes", 2, "xyz", 0), 10**400, r"nodes\[2\]\.xyz\[0\]: must be a finite"),
    "string in number": (("nodes", 0, "xyz", 1), "1.0",
                         r"nodes\[0\]\.xyz\[1\]: must be number, got '1\.0'"),
    "bool in number": (("beams", 0, "section", "A"), True,
                       r"beams\[0\]\.section\.A: must be number, got True"),
    "short vector": (("beams", 0, "orientation"), [0, 1],
                     r"beams\[0\]\.orientation: must have 3 items, got 2"),
    "float node name": (("nodes", 1, "name"), 1.5, r"nodes\[1\]\.name: must be string or integer"),
    "bad support kind": (("supports", 0, "kind"), "hinge",
                         r"supports\[0\]\.kind: must be one of 'fixed', 'revolute', 'prismatic'; "
                         r"got 'hinge'"),
    "negative stiffness": (("supports", 0, "stiffness"), -5.0,
                           r"supports\[0\]\.stiffness: must be > 0, got -5\.0"),
    "empty name": (("beams", 0, "name"), "", r"beams\[0\]\.name: must be a non-empty string"),
    "nodes not a list": (("nodes",), {"a": [0, 0, 0]}, r"nodes: must be array"),
}


@pytest.mark.parametrize("case", INVALID, ids=list(INVALID))
def test_schema_errors_name_the_path(tmp_path, case):
    where, value, message = INVALID[case]
    path = _write(tmp_path, _set(_cantilever_dict(), where, value))
    with pytest.raises(msa_core.ModelError, match=r"^.*lift\.json: " + message):
        msa_core.load(path)


def test_missing_key(tmp_path):
    data = _cantilever_dict()
    del data["beams"][1]["material"]
    message = r"lift\.json: beams\[1\]: missing key 'material'"
    with pytest.raises(msa_core.ModelError, match=message):
        msa_core.load(_write(tmp_path, data))
    del data["supports"]
    with pytest.raises(msa_core.ModelError, match=r"\(top level\): missing key 'supports'"):
        msa_core.load(_write(tmp_path, data))


@pytest.mark.parametrize("where", [(), ("beams", 0), ("beams", 0, "section"), ("nodes", 1)])
def test_extra_unknown_key_rejected(tmp_path, where):
    data = _cantilever_dict()
    target = data
    for key in where:
        target = target[key]
    target["colour"] = "red"
    with pytest.raises(msa_core.ModelError, match=r"unknown key 'colour'"):
        msa_core.load(_write(tmp_path, data))


@pytest.mark.parametrize("version", ["scissor-stiffness/2", "other/1", 1, None])
def test_wrong_format_version(tmp_path, version):
    data = _cantilever_dict() | {"format": version}
    with pytest.raises(msa_core.ModelError, match=r"lift\.json: format: .*'scissor-stiffness/1'"):
        msa_core.load(_write(tmp_path, data))


def test_missing_format(tmp_path):
    data = _cantilever_dict()
    del data["format"]
    message = r"lift\.json: \(top level\): missing key 'format'"
    with pytest.raises(msa_core.ModelError, match=message):
        msa_core.load(_write(tmp_path, data))


ENGINE = {
    "unknown node in a beam": (("beams", 1, "j"), "zz",
                               r"beams\[1\]: beam 'b1': unknown node 'zz'"),
    "int vs str node": (("beams", 0, "i"), 0, r"beams\[0\]: beam 'b0': unknown node 0"),
    "duplicate node": (("nodes", 1, "name"), "a", r"nodes\[1\]: duplicate node 'a'"),
    "duplicate connection": (("supports", 0, "name"), "b1",
                             r"supports\[0\]: duplicate connection 'b1'"),
    "reserved node": (("nodes", 2, "name"), "ground",
                      r"nodes\[2\]: node name 'ground' is reserved"),
    "parallel orientation": (("beams", 0, "orientation"), [5, 0, 1],
                             r"beams\[0\]: beam 'b0': orientation .* is parallel"),
    "non-unit axis": (("supports", 0), {"name": "s0", "node": "a", "kind": "revolute",
                                        "axis": [0, 2, 0], "stiffness": None},
                      r"supports\[0\]: support 's0' axis: must be a unit vector"),
    "revolute without axis": (("supports", 0), {"name": "s0", "node": "a", "kind": "revolute",
                                                "axis": None, "stiffness": 1.0},
                              r"supports\[0\]: support 's0': a revolute joint needs an axis"),
    "stiff weld": (("supports", 0, "stiffness"), 1e3,
                   r"supports\[0\]: support 's0': a weld has no free motion"),
}


@pytest.mark.parametrize("case", ENGINE, ids=list(ENGINE))
def test_engine_errors_get_file_and_path(tmp_path, case):
    where, value, message = ENGINE[case]
    path = _write(tmp_path, _set(_cantilever_dict(), where, value))
    with pytest.raises(msa_core.ModelError, match=r"^.*lift\.json: " + message):
        msa_core.load(path)


def test_bad_joint_kind_and_non_unit_joint_axis(tmp_path):
    data = _lift_dict()
    k = next(k for k, j in enumerate(data["joints"]) if j["kind"] == "revolute")
    bad = copy.deepcopy(data)
    bad["joints"][k]["kind"] = "ball"
    message = rf"joints\[{k}\]\.kind: must be one of 'weld', 'revolute', 'prismatic'"
    with pytest.raises(msa_core.ModelError, match=message):
        msa_core.load(_write(tmp_path, bad))
    bad = copy.deepcopy(data)
    bad["joints"][k]["axis"] = [0.0, 0.9, 0.0]
    name = data["joints"][k]["name"]
    with pytest.raises(msa_core.ModelError,
                       match=rf"joints\[{k}\]: joint '{name}' axis: must be a unit vector"):
        msa_core.load(_write(tmp_path, bad))


def test_non_coincident_joint(tmp_path):
    data = _lift_dict()
    data["nodes"][1]["xyz"][0] += 0.01  # A0.mid, pivoted to B0.mid
    with pytest.raises(msa_core.ModelError, match=r"lift\.json: joints\[\d+\]: .*not coincident"):
        msa_core.load(_write(tmp_path, data))


@pytest.mark.parametrize(
    "text, where",
    [('{"format": "scissor-stiffness/1",\n  "nodes": [,]}', "line 2, column 13"),
     ("", "line 1, column 1"),
     ('{"a": 1} trailing', "line 1, column 10")],
)
def test_invalid_json_gives_line_and_column(tmp_path, text, where):
    path = _write(tmp_path, text)
    with pytest.raises(msa_core.ModelError, match=rf"lift\.json: invalid JSON at {where}"):
        msa_core.load(path)


def test_not_an_object(tmp_path):
    with pytest.raises(msa_core.ModelError, match=r"lift\.json: \(top level\): must be object"):
        msa_core.load(_write(tmp_path, [1, 2, 3]))


def test_deeply_nested_json(tmp_path):
    path = _write(tmp_path, "[" * 100_000 + "]" * 100_000)
    with pytest.raises(msa_core.ModelError, match="lift.json"):
        msa_core.load(path)


def test_binary_file(tmp_path):
    path = tmp_path / "lift.json"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(msa_core.ModelError, match="lift.json: not a UTF-8"):
        msa_core.load(path)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(msa_core.ModelError, match=r"nope\.json: cannot read: No such file"):
        msa_core.load(tmp_path / "nope.json")
    with pytest.raises(msa_core.ModelError, match="cannot read"):
        msa_core.load(tmp_path)


def test_a_file_cannot_execute_code(tmp_path):
    marker = tmp_path / "pwned"
    payload = f"__import__('os').system('touch {marker}')"
    data = _set(_cantilever_dict(), ("beams", 0, "section", "A"), payload)
    with pytest.raises(msa_core.ModelError, match=r"beams\[0\]\.section\.A: must be number"):
        msa_core.load(_write(tmp_path, data))
    for where in [("nodes", 0, "name"), ("beams", 0, "name"), ("description",)]:
        data = _set(_cantilever_dict(), where, payload)
        if where == ("nodes", 0, "name"):
            with pytest.raises(msa_core.ModelError, match="unknown node 'a'"):
                msa_core.load(_write(tmp_path, data))
        else:
            assert msa_core.load(_write(tmp_path, data)).nodes == ["a", "b", "c"]
    assert not marker.exists()


def test_from_dict_without_source_and_non_structure():
    with pytest.raises(msa_core.ModelError, match=r"^nodes\[0\]\.xyz: must have 3 items"):
        from_dict(_set(_cantilever_dict(), ("nodes", 0, "xyz"), []))
    with pytest.raises(msa_core.ModelError, match="expected a msa_core.Structure"):
        to_dict({"nodes": []})
