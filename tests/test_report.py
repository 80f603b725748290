"""REPORT.md generation (models.report.write_report): sections present, figures linked exist."""

from __future__ import annotations

import re

from models.cli import main
from models.report import write_report

SECTIONS = (
    "## 1. MSA deflection maps",
    "## 2. Classic VJM",
    "## 3. MSA against VJM under the y load",
    "## 4. Computation times",
    "## 5. Independent check: OpenSees",
    "## 6. Replication of the paper's literal MSA system",
    "## 7. Strength: where the double pantograph is weakest",
    "## 8. Natural frequencies with a 20 kg payload",
    "## 9. The lift under its payload",
)


def test_report_sections_and_figures(tmp_path):
    report = write_report(tmp_path, "figs", opensees=False, repeats=1)
    text = report.read_text(encoding="utf-8")
    for section in SECTIONS:
        assert section in text
    assert "rank 3 of 6" in text and "ux, uz, ry" in text
    assert "skipped in this run" in text
    assert "{" not in text, "a template field was left unfilled"
    assert "### The comparator: Klimchik's enhanced VJM under the payload" in text
    assert "Not done yet" not in text
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(links) == 20  # 6 maps, 2 comparisons, 2 lifts, 2 graphs, 3 strength, 2 modes,
    # 3 loaded mode
    for link in links:
        assert not link.startswith("/") and (tmp_path / link).is_file(), link


def test_report_command_rejects_a_file_as_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["report", str(blocker / "sub"), "--no-opensees", "--repeats", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("scissor-stiffness: error: cannot write") and err.count("\n") == 1
