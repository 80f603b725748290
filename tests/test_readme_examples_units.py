"""The README's scissor-topology examples (issue 9), run exactly as written."""

import pytest

EXAMPLES = {
    "chain": '''
import math
from models.builders import grid, linear_chain, ring
from models.drawing import draw_structure
from models.units import Arm, ScissorUnit

unit = ScissorUnit(Arm(0.5, pivot=0.6), Arm(0.5, pivot=0.6))  # pivots above the arm centres
mast = linear_chain([unit] * 4, span=0.4)   # a tapering 4-unit mast, base ends 0.4 m apart
k = mast.stiffness("platform")              # 6x6 Cartesian stiffness (N/m, N, N·m/rad)
print(f"mast platform: kx = {k[0, 0]:.3e} N/m, kz = {k[2, 2]:.3e} N/m")
draw_structure(mast, path="mast.png")
''',
    "ring": '''
hoop = ring(12, angle=math.radians(60))     # Hoberman ring of 12 angulated units
k = hoop.stiffness("u6.a.mid")              # the pivot opposite the supports
print(f"ring pivot u6: kx = {k[0, 0]:.3e} N/m, kz = {k[2, 2]:.3e} N/m")
draw_structure(hoop, path="ring.png")
''',
    "grid": '''
net = grid(5, 5, angle=math.radians(90))    # 5 x 5 units, square cells
k = net.stiffness("u2,2.a.mid")             # the centre pivot
print(f"grid centre: kx = {k[0, 0]:.3e} N/m, kz = {k[2, 2]:.3e} N/m")
draw_structure(net, path="grid.png")
''',
}


def test_examples_run_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for name, code in EXAMPLES.items():
        exec(compile(code, f"README example {name}", "exec"), namespace)
    printed = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in printed] == ["mast platform", "ring pivot u6",
                                                        "grid centre"]
    for png in ("mast.png", "ring.png", "grid.png"):
        assert (tmp_path / png).stat().st_size > 1000


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_examples_are_short(name):
    assert len(EXAMPLES[name].strip().splitlines()) <= 10
