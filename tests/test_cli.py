"""The scissor-stiffness command line, run in-process (and once as the installed script)."""

from __future__ import annotations

import errno
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import models
from models.cli import main
from msa_core import Material

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def table_rows(text: str) -> np.ndarray:
    """The numeric rows of a sweep table."""
    rows = []
    for line in text.splitlines():
        try:
            rows.append([float(v) for v in line.split()])
        except ValueError:
            continue
    return np.array(rows)


def test_default_sweep_prints_the_library_values(capsys):
    code, out, err = run(capsys, "sweep")
    assert (code, err) == (0, "")
    assert "H (m)" in out and "|d| Fx (mm)" in out and "|d| Fz (mm)" in out
    rows = table_rows(out)
    expected = models.sweep()
    assert rows.shape == (30, 4)
    assert_allclose(rows[:, 0], expected.heights, atol=5e-5)
    assert_allclose(rows[:, 1:], 1e3 * expected.magnitudes, atol=5e-7)  # printed to 1e-6 mm


def test_sweep_options_and_files(capsys, tmp_path):
    csv, js, figs = tmp_path / "s.csv", tmp_path / "out" / "s.json", tmp_path / "figs"
    code, out, _ = run(
        capsys,
        "sweep",
        "--top",
        "pinned",
        "--heights",
        "0.2,0.6",
        "--load=0,0,-100,0,0,0",
        "--load",
        "1,1,0,0,0,0",
        "--csv",
        str(csv),
        "--json-out",
        str(js),
        "--figures",
        str(figs),
    )
    assert code == 0
    assert "|d| Fz (mm)" in out and "|d| W2 (mm)" in out
    expected = models.sweep([0.2, 0.6], [[0, 0, -100, 0, 0, 0], [1, 1, 0, 0, 0, 0]], top="pinned")
    assert_allclose(table_rows(out)[:, 1:], 1e3 * expected.magnitudes, atol=5e-7)
    assert len(csv.read_text().splitlines()) == 1 + 2 * 2
    assert_allclose(json.loads(js.read_text())["magnitudes"], expected.magnitudes)
    assert sorted(p.name for p in figs.iterdir()) == [
        "deflection_pinned_Fz.png",
        "deflection_pinned_W2.png",
    ]


def test_heights_as_linspace(capsys):
    code, out, _ = run(capsys, "sweep", "--heights", "0.2:0.8:4")
    assert code == 0
    assert_allclose(table_rows(out)[:, 0], np.linspace(0.2, 0.8, 4))


@pytest.mark.parametrize("where", ["before", "after"])
def test_sweep_json(capsys, where):
    argv = ["sweep", "--heights", "0.3:0.7:3", "--stages", "3"]
    argv = ["--json", *argv] if where == "before" else [*argv, "--json"]
    code, out, _ = run(capsys, *argv)
    assert code == 0
    data = json.loads(out)
    assert set(data) == {
        "model",
        "heights",
        "loads",
        "deflections",
        "magnitudes",
        "compliance",
        "files",
    }
    expected = models.sweep(np.linspace(0.3, 0.7, 3), n_stages=3)
    assert data["model"] == {"n_stages": 3, "top": "roller"}
    assert np.shape(data["deflections"]) == (3, 3, 6)
    assert_allclose(data["magnitudes"], expected.magnitudes)
    assert_allclose(data["compliance"], expected.compliance)


def test_stiffness_json_matches_the_library(capsys):
    code, out, _ = run(capsys, "--json", "stiffness", "--height", "0.4", "--node", "A1.mid")
    assert code == 0
    data = json.loads(out)
    lift = models.scissor_lift(height=0.4)
    assert (data["height"], data["node"]) == (0.4, "A1.mid")
    assert_allclose(data["stiffness"], lift.stiffness("A1.mid"))
    assert_allclose(data["compliance"], lift.compliance("A1.mid"))


def test_stiffness_text(capsys):
    code, out, _ = run(capsys, "stiffness")
    assert code == 0
    assert "Cartesian stiffness Kc" in out and "compliance C" in out
    kc_row = next(line for line in out.splitlines() if line.startswith("Fx"))
    assert_allclose(
        [float(v) for v in kc_row.split()[1:]],
        models.scissor_lift().stiffness("ee")[0],
        rtol=1e-4,
        atol=1e-6,
    )


def test_draw_writes_the_drawing_and_graph(capsys, tmp_path):
    lift, graph = tmp_path / "lift.png", tmp_path / "graph.png"
    code, out, _ = run(
        capsys,
        "draw",
        "--json",
        "--height",
        "0.3",
        "--load=0,0,-100,0,0,0",
        "--scale",
        "50",
        "-o",
        str(lift),
        "--graph",
        str(graph),
    )
    assert code == 0
    assert json.loads(out) == {"scale": 50.0, "files": [str(lift), str(graph)]}
    assert lift.read_bytes().startswith(PNG_SIGNATURE)
    assert graph.read_bytes().startswith(PNG_SIGNATURE)


def test_figures_writes_every_figure(capsys, tmp_path):
    code, out, _ = run(capsys, "figures", str(tmp_path), "--json")
    assert code == 0
    files = [Path(f) for f in json.loads(out)["files"]]
    names = {f.name for f in files}
    for top in ("roller", "pinned"):
        assert {f"deflection_{top}_{n}.png" for n in ("Fx", "Fy", "Fz")} <= names
        assert {f"lift_{top}.png", f"graph_{top}.png"} <= names
    assert all(f.read_bytes().startswith(PNG_SIGNATURE) for f in files)


BAD_INPUTS = [
    (["stiffness", "--height", "1.2"], "outside the safe range [0.1, 0.9] m"),
    (["sweep", "--heights", "0.1:1.2:5"], "outside the safe range"),
    (["stiffness", "--node", "nowhere"], "unknown node 'nowhere'"),
    (["stiffness", "--height", "abc"], "argument --height"),
    (["sweep", "--heights", "0.1:0.5:x"], "start:stop:count"),
    (["sweep", "--load", "1,2,3"], "6 numbers"),
    (["sweep", "--stages", "0"], "argument --stages: expected an integer >= 1, got '0'"),
    (["sweep", "--stages", "2.5"], "argument --stages: expected an integer >= 1"),
    (["sweep", "--stages", "3"], "the default heights (the paper's, 0.1..0.9 m) do not fit"),
    (["sweep", "--top", "floating"], "argument --top"),
    (["sweep", "--load=1e400,0,0,0,0,0"], "expected finite numbers"),
    (["sweep", "--load=nan,0,0,0,0,0"], "expected finite numbers"),
    (["draw", "--scale", "0"], "> 0"),
    (["compare", "--stages", "3"], "unrecognized arguments: --stages 3"),
    (["figures", "--top", "pinned"], "unrecognized arguments: --top"),
    (["figures", "--stages", "3"], "unrecognized arguments: --stages"),
    (["report", "--repeats", "0"], "argument --repeats: expected an integer >= 1, got '0'"),
    (["report", "--repeats", "-1"], "argument --repeats: expected an integer >= 1"),
    (
        ["stiffness", "--model", "lift.json", "--stages", "3"],
        "--stages: options of the built-in lift, not of a --model file (lift.json)",
    ),
    (
        ["draw", "--model", "lift.json", "--top", "pinned", "--height", "0.4"],
        "--top, --height: options of the built-in lift",
    ),
    (["stiffness", "--node", "5"], "unknown node '5'; the structure's nodes are 'A0.bot', "),
    (["modes", "--payload-mass", "0"], "argument --payload-mass: expected a number > 0"),
    (["modes", "--mass", "diagonal"], "argument --mass: invalid choice: 'diagonal'"),
    (["modes", "--modes", "500"], "k=500 modes asked for, but the structure moves in only 40"),
    (
        ["modes", "--model", "lift.json", "--payload-mass", "20"],
        "--payload-mass: options of the built-in lift, not of a --model file (lift.json)",
    ),
    (["modes", "--model", "lift.json", "--density", "7850"], "--density: options of the built-in"),
    (["frobnicate"], "invalid choice"),
    ([], "required"),
]


@pytest.mark.parametrize(("argv", "message"), BAD_INPUTS)
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("scissor-stiffness: error: ")
    assert message in err and "Traceback" not in err


def test_unwritable_output_exits_2_naming_the_path(capsys, tmp_path):
    code, _, err = run(capsys, "sweep", "--heights", "0.5", "--csv", str(tmp_path))
    assert code == 2
    assert err == f"scissor-stiffness: error: cannot write {tmp_path}: Is a directory\n"


@pytest.mark.parametrize("command", [[], ["sweep"], ["stiffness"], ["draw"], ["figures"]])
def test_help_exits_0(capsys, command):
    code, out, _ = run(capsys, *command, "--help")
    assert code == 0
    assert out.startswith("usage: scissor-stiffness")


def test_installed_script():
    script = shutil.which("scissor-stiffness", path=str(Path(sys.executable).parent))
    script = script or shutil.which("scissor-stiffness")
    assert script, "the console script is missing: pip install -e ."
    ok = subprocess.run(
        [script, "sweep", "--heights", "0.5", "--json"], capture_output=True, text=True, timeout=60
    )
    assert ok.returncode == 0, ok.stderr
    assert_allclose(json.loads(ok.stdout)["magnitudes"], models.sweep([0.5]).magnitudes)
    bad = subprocess.run(
        [script, "stiffness", "--height", "1.2"], capture_output=True, text=True, timeout=60
    )
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr


def test_stiffness_of_a_topology_file_equals_the_library(tmp_path, capsys):
    structure = models.double_pantograph(0.4, top="pinned")
    path = tmp_path / "lift.json"
    structure.save(path)
    assert main(["stiffness", "--model", str(path), "--node", "ee", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    expected = structure.stiffness("ee")
    np.testing.assert_allclose(
        data["stiffness"], expected, rtol=0, atol=1e-12 * np.abs(expected).max()
    )


def test_compare_prints_msa_and_both_vjm(capsys):
    assert main(["compare", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    msa = models.sweep(loads=[0, 100, 0, 0, 0, 0]).magnitudes[:, 0]
    np.testing.assert_allclose(data["msa"], msa, rtol=1e-10)
    np.testing.assert_allclose(data["loop"], msa, rtol=1e-8)
    assert set(data["seconds"]) == {"msa", "classic", "loop"}


def test_draw_a_topology_file_loaded_at_any_node(tmp_path, capsys):
    from structures import portal

    model = tmp_path / "portal.json"
    portal().save(model)
    out = tmp_path / "portal.png"
    assert (
        main(
            [
                "draw",
                "--model",
                str(model),
                "--node",
                "tl",
                "--load=100,0,0,0,0,0",
                "-o",
                str(out),
                "--json",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["files"] == [str(out)]
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- every option of every subcommand is used ------------------------------------------------

MODEL = "MODEL"  # replaced by a topology file of a pinned lift at H = 0.4 m
SOFT = "SOFT"  # replaced by a topology file of two beams on a 1e-8 N·m/rad pin (inaccurate)
BASELINES = {
    "": ["sweep", "--heights", "0.5"],
    "sweep": ["sweep", "--heights", "0.5"],
    "stiffness": ["stiffness"],
    "compare": ["compare"],
    "forces": ["forces"],
    "draw": ["draw"],
    "modes": ["modes"],
    "figures": ["figures"],
    "report": ["report"],
    "loaded": ["loaded", "--payload", "300"],
}
"""A cheap run of each subcommand ("" is the top-level parser)."""

OPTION_USES = {
    ("", "--json"): ["--json", "sweep", "--heights", "0.5"],
    ("sweep", "--json"): ["sweep", "--heights", "0.5", "--json"],
    ("sweep", "--stages"): ["sweep", "--heights", "0.5", "--stages", "3"],
    ("sweep", "--top"): ["sweep", "--heights", "0.5", "--top", "pinned"],
    ("sweep", "--heights"): ["sweep", "--heights", "0.6"],
    ("sweep", "--load"): ["sweep", "--heights", "0.5", "--load=0,0,-100,0,0,0"],
    ("sweep", "--csv"): ["sweep", "--heights", "0.5", "--csv", "s.csv"],
    ("sweep", "--json-out"): ["sweep", "--heights", "0.5", "--json-out", "s.json"],
    ("sweep", "--figures"): ["sweep", "--heights", "0.5", "--figures", "maps"],
    ("stiffness", "--json"): ["stiffness", "--json"],
    ("stiffness", "--stages"): ["stiffness", "--stages", "3"],
    ("stiffness", "--top"): ["stiffness", "--top", "pinned"],
    ("stiffness", "--height"): ["stiffness", "--height", "0.4"],
    ("stiffness", "--node"): ["stiffness", "--node", "A1.mid"],
    ("stiffness", "--model"): ["stiffness", "--model", MODEL],
    ("stiffness", "--accept-inaccurate"): [
        "stiffness",
        "--model",
        SOFT,
        "--node",
        "c",
        "--accept-inaccurate",
    ],
    ("forces", "--json"): ["forces", "--json"],
    ("forces", "--stages"): ["forces", "--stages", "3"],
    ("forces", "--top"): ["forces", "--top", "pinned"],
    ("forces", "--height"): ["forces", "--height", "0.3"],
    ("forces", "--payload"): ["forces", "--payload", "2500"],
    ("forces", "--gravity"): ["forces", "--gravity"],
    ("compare", "--json"): ["compare", "--json"],
    ("compare", "--top"): ["compare", "--top", "pinned"],
    ("draw", "--json"): ["draw", "--json"],
    ("draw", "--stages"): ["draw", "--stages", "3"],
    ("draw", "--top"): ["draw", "--top", "pinned"],
    ("draw", "--height"): ["draw", "--height", "0.4"],
    ("draw", "--load"): ["draw", "--load=0,0,-100,0,0,0"],
    ("draw", "--scale"): ["draw", "--scale", "50"],
    ("draw", "--output"): ["draw", "-o", "other.png"],
    ("draw", "--graph"): ["draw", "--graph", "graph.png"],
    ("draw", "--node"): ["draw", "--node", "A1.mid"],
    ("draw", "--model"): ["draw", "--model", MODEL],
    ("modes", "--json"): ["modes", "--json"],
    ("modes", "--stages"): ["modes", "--stages", "3"],
    ("modes", "--top"): ["modes", "--top", "pinned"],
    ("modes", "--height"): ["modes", "--height", "0.3"],
    ("modes", "--payload-mass"): ["modes", "--payload-mass", "20"],
    ("modes", "--density"): ["modes", "--density", "7850"],
    ("modes", "--modes"): ["modes", "--modes", "3"],
    ("modes", "--mass"): ["modes", "--mass", "lumped"],
    ("modes", "--model"): ["modes", "--model", MODEL],
    ("figures", "--json"): ["figures", "--json"],
    ("figures", "folder"): ["figures", "elsewhere"],
    ("figures", "--height"): ["figures", "--height", "0.3"],
    ("report", "--json"): ["report", "--json"],
    ("report", "folder"): ["report", "elsewhere"],
    ("report", "--figures-dir"): ["report", "--figures-dir", "pictures"],
    ("report", "--repeats"): ["report", "--repeats", "2"],
    ("report", "--no-opensees"): ["report", "--no-opensees"],
    ("loaded", "--json"): ["loaded", "--payload", "300", "--json"],
    ("loaded", "--stages"): ["loaded", "--payload", "300", "--stages", "3"],
    ("loaded", "--top"): ["loaded", "--payload", "300", "--top", "pinned"],
    ("loaded", "--height"): ["loaded", "--payload", "300", "--height", "0.4"],
    ("loaded", "--payload"): ["loaded", "--payload", "400"],
    ("loaded", "--segments"): ["loaded", "--payload", "300", "--segments", "2"],
    ("loaded", "--heights"): ["loaded", "--payload", "300", "--heights", "0.5,0.6"],
}
"""Each option of the parser -> a run that uses it; it must change what the run does.

Refusals of options in combinations that cannot work are in BAD_INPUTS.
"""


def parser_options() -> set[tuple[str, str]]:
    """(subcommand, longest option string or positional name) of every argument but --help."""
    import argparse

    from models.cli import build_parser

    def names(parser: argparse.ArgumentParser) -> list[str]:
        return [
            max(a.option_strings, key=len) if a.option_strings else a.dest
            for a in parser._actions
            if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))
        ]

    parser = build_parser()
    options = {("", name) for name in names(parser)}
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for command, subparser in sub.choices.items():
        options |= {(command, name) for name in names(subparser)}
    return options


def test_every_option_has_a_use_in_the_table():
    options = parser_options()
    assert set(OPTION_USES) == options, (
        f"options without a use in OPTION_USES: {sorted(options - set(OPTION_USES))}; "
        f"uses of options that do not exist: {sorted(set(OPTION_USES) - options)}"
    )


def soft_pin():
    """Two beams joined by a pin of 1e-8 N·m/rad, fixed at ``a``: its compliance at ``c`` loses
    more than the tolerance to round-off (tests/test_errors.py)."""
    from msa_core import Section, Structure

    s = Structure()
    for name, x in (("a", 0.0), ("b", 0.5), ("b'", 0.5), ("c", 1.0)):
        s.add_node(name, (x, 0, 0))
    s.add_beam("a", "b", section=Section.circle(0.02), material=Material(70e9, 25.5e9))
    s.add_beam("b'", "c", section=Section.circle(0.02), material=Material(70e9, 25.5e9))
    s.add_joint("b", "b'", kind="revolute", axis=(0, 1, 0), stiffness=1e-8)
    s.add_support("a")
    return s


def test_an_inaccurate_answer_is_refused_unless_accepted(tmp_path, capsys):
    """Without --accept-inaccurate: exit 2 and one line saying by how much and how to opt in;
    with it: the matrices, and a warning on stderr with the estimated error."""

    path = tmp_path / "soft.json"
    soft_pin().save(path)
    assert main(["stiffness", "--model", str(path), "--node", "c"]) == 2
    err = capsys.readouterr().err.strip()
    assert (
        len(err.splitlines()) == 1 and "estimated error is" in err and "--accept-inaccurate" in err
    )
    assert main(["stiffness", "--model", str(path), "--node", "c", "--accept-inaccurate"]) == 0
    out = capsys.readouterr()
    assert "compliance" in out.out
    (warned,) = out.err.strip().splitlines()  # one line, as the errors
    assert warned.startswith("scissor-stiffness: warning: ") and "may be off by" in warned


@pytest.fixture
def observe(tmp_path, monkeypatch, capsys):
    """Run the CLI in a fresh folder; what it did: exit code, stdout, stderr, files, calls.

    The figure set and the report (minutes of work) are replaced by recorders
    of the arguments the CLI gives them.
    """
    import models.cli as cli
    from models import figures

    calls: list[tuple] = []

    def paper_figures(folder, **kw):
        calls.append(("paper_figures", str(folder), kw))
        return []

    def write_report(folder, figures_dir, **kw):
        calls.append(("write_report", str(folder), str(figures_dir), kw))
        return Path(folder) / "REPORT.md"

    monkeypatch.setattr(figures, "paper_figures", paper_figures)
    monkeypatch.setattr(cli, "write_report", write_report)
    model = tmp_path / "lift.json"
    models.double_pantograph(
        0.4, top="pinned", material=Material(70e9, 25.5e9, rho=2700.0), payload_mass=5.0
    ).save(model)  # masses for modes; no stiffness
    soft = tmp_path / "soft.json"
    soft_pin().save(soft)
    runs = iter(range(100))

    def observe_run(argv: list[str]) -> tuple:
        folder = tmp_path / f"run{next(runs)}"
        folder.mkdir()
        monkeypatch.chdir(folder)
        calls.clear()
        code = main([{MODEL: str(model), SOFT: str(soft)}.get(a, a) for a in argv])
        out, err = capsys.readouterr()
        files = {
            str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*"))
            if p.is_file()
        }
        return code, out.replace(str(model), MODEL), err, files, list(calls)

    return observe_run


@pytest.mark.parametrize("option", sorted(OPTION_USES), ids="{0[0]}:{0[1]}".format)
def test_every_option_changes_what_the_command_does(observe, option):
    command, _ = option
    baseline, used = observe(BASELINES[command]), observe(OPTION_USES[option])
    assert baseline[0] == 0 and used[0] == 0, (baseline[2], used[2])
    assert used != baseline


def test_the_lift_options_default_to_the_paper_values(observe):
    explicit = ["stiffness", "--stages", "2", "--top", "roller", "--height", "0.5"]
    assert observe(explicit) == observe(["stiffness"])


# --- failures as one line, exit 2 --------------------------------------------------------------


class FullDisk(io.StringIO):
    """A stdout on a full disk: every write raises ENOSPC."""

    def write(self, text: str) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("argv", [["sweep", "--heights", "0.5"], ["stiffness", "--json"]])
def test_stdout_on_a_full_disk_is_one_line(monkeypatch, capsys, argv):
    monkeypatch.setattr(sys, "stdout", FullDisk())
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err == (
        "scissor-stiffness: error: cannot write standard output: No space left on device\n"
    )


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_dev_full_as_stdout_is_one_line():
    with open("/dev/full", "w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "models.cli", "stiffness"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=60,
            cwd=Path(models.__file__).parents[1],
        )
    assert done.returncode == 2
    assert done.stderr == (
        "scissor-stiffness: error: cannot write standard output: No space left on device\n"
    )


def test_ctrl_c_is_one_line(monkeypatch, capsys):
    import models.cli as cli

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "sweep", interrupted)
    try:
        code = main(["sweep"])
    except KeyboardInterrupt:  # not let through: it would stop pytest, not fail the test
        pytest.fail("Ctrl-C escaped main")
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("scissor-stiffness: error: interrupted") and err.count("\n") == 1


def test_ctrl_c_in_a_long_sweep_is_one_line():
    """SIGINT half a second into a sweep of a million heights (minutes of work)."""
    script = (
        "import os, signal, sys, threading\n"
        "from models.cli import main\n"
        "threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()\n"
        "sys.exit(main(['sweep', '--heights', '0.1:0.9:1000000']))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=Path(models.__file__).parents[1],
    )
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr.startswith("scissor-stiffness: error: interrupted")
    assert done.stderr.count("\n") == 1


def test_memory_error_is_one_line(monkeypatch, capsys):
    import models.cli as cli

    def exhausted(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(cli, "sweep", exhausted)
    assert main(["sweep"]) == 2
    assert capsys.readouterr().err.startswith("scissor-stiffness: error: out of memory")


def test_json_is_strict_and_huge_loads_finite(capsys):
    """1e200 N: |d| = 1e200 |d(1 N)|, finite, and JSON without Infinity or NaN."""
    code, out, _ = run(capsys, "sweep", "--heights", "0.5", "--load=1e200,0,0,0,0,0", "--json")
    assert code == 0

    def refuse(token: str) -> None:
        raise AssertionError(f"not JSON: {token}")

    data = json.loads(out, parse_constant=refuse)
    unit = models.sweep([0.5], [1, 0, 0, 0, 0, 0]).magnitudes[0, 0]
    assert data["magnitudes"][0][0] == pytest.approx(1e200 * unit, rel=1e-12)


# --- integer-named nodes -----------------------------------------------------------------------


@pytest.fixture
def integer_nodes(tmp_path):
    """A cantilever whose nodes are the integers 0, 1, 2, saved as a topology file."""
    from msa_core import Material, Section, Structure

    s = Structure()
    s.add_nodes([0, 1, 2], [(0, 0, 0), (0.5, 0, 0), (1, 0, 0)])
    s.add_beams([0, 1], [1, 2], section=Section.circle(0.03), material=Material(70e9, 25.5e9))
    s.add_support(0)
    path = tmp_path / "cantilever.json"
    s.save(path)
    return s, path


def test_the_cli_addresses_integer_named_nodes(capsys, integer_nodes):
    structure, path = integer_nodes
    code, out, err = run(capsys, "stiffness", "--model", str(path), "--node", "2", "--json")
    assert (code, err) == (0, "")
    data = json.loads(out)
    assert data["node"] == 2 and data["model"] == str(path) and data["height"] is None
    assert_allclose(data["compliance"], structure.compliance(2), rtol=1e-12)


def test_an_unknown_node_lists_the_known_ones(capsys, integer_nodes):
    _, path = integer_nodes
    code, _, err = run(capsys, "stiffness", "--model", str(path), "--node", "7")
    assert code == 2
    assert err == "scissor-stiffness: error: unknown node '7'; the structure's nodes are 0, 1, 2\n"
