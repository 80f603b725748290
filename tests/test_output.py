"""Result files are written atomically: an interrupted write leaves the old file whole."""

import os
import stat

import pytest

import models
from models.output import atomic_path, atomic_write


def test_interrupted_write_leaves_the_previous_file(tmp_path):
    target = tmp_path / "result.csv"
    target.write_text("old, complete\n")

    def half_then_fail(tmp):
        with open(tmp, "w") as f:
            f.write("new, half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_path(target, half_then_fail)
    assert target.read_text() == "old, complete\n"
    assert os.listdir(tmp_path) == ["result.csv"]


def test_written_files_get_the_usual_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        atomic_write(tmp_path / "a.json", "{}")
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "a.json").stat().st_mode) == 0o644


def test_sweep_outputs_replace_files_whole(tmp_path):
    result = models.sweep(heights=[0.3, 0.6])
    for write, name in ((result.to_csv, "s.csv"), (result.to_json, "s.json")):
        path = tmp_path / name
        path.write_text("stale")
        write(path)
        assert "stale" not in path.read_text()
    assert sorted(os.listdir(tmp_path)) == ["s.csv", "s.json"]
