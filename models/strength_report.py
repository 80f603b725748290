"""The strength section of REPORT.md: where the double pantograph is weakest, when it yields.

:func:`strength_section` runs the strength sweeps of :mod:`models.strength`
(6061-T6 aluminium, the paper's geometry) and the OpenSees check of member
forces, writes the strength figures and returns the section's Markdown, which
:func:`models.report.write_report` places in REPORT.md.
"""

from __future__ import annotations

from collections.abc import Hashable
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from msa_core.members import to_local
from msa_core.opensees import OpenSeesUnavailableError, import_opensees, opensees_member_forces

from .markdown import table as _table
from .paper import PAPER_HEIGHTS
from .scissor import TopKind
from .strength import ALUMINIUM_6061_T6, EARTH_GRAVITY, lift_forces, strength_sweep, yield_payload
from .strength_figures import strength_figures

__all__ = ["STRENGTH_TEMPLATE", "REPORT_PAYLOAD", "strength_section"]

REPORT_PAYLOAD = 1000.0
"""The payload of the report's strength tables and figures (N, down at ee)."""
TABLE_HEIGHTS = (0.1, 0.3, 0.5, 0.7, 0.9)
TOPS: tuple[TopKind, ...] = ("roller", "pinned")

STRENGTH_TEMPLATE = """\
The lift of sections 1-6 in 6061-T6 aluminium (E = 70 GPa and G = 25.5 GPa as
in the paper, ρ = {rho:g} kg/m³, yield strength {yield_mpa:g} MPa), solid circular
arms d = 0.03 m, under a payload P pushing down on the platform centre `ee`
and the arms' own weight (g = 9.81 m/s² along −z, `s.solve(..., gravity=...)`).
Every beam's resultants N, Vy, Vz, T, My, Mz follow exactly from its end wrenches
and its uniform weight (DESIGN.md section 9); the stress at the critical fibre
is the von Mises bound of `Section.von_mises`, and a beam's utilisation its peak
von Mises stress over the yield strength. Heights are solved together by the
batched pose solver (`models.strength.strength_sweep`).

Under P = {payload:g} N with self-weight, the most utilised beam and where along
it (x from its lower node), the actuator force and the largest pin force:

{worst_table}

Where it is weakest: with the roller top, the bottom stage's arms A0 and B0
(equal by symmetry) at their middle pivot, where the pivot's force bends each
arm most; with the pinned top the platform ties the top arm ends together, the
upper stage carries the bending and its arms A1 and B1 are weakest, at the
pivot too. Every force grows as the lift closes: the actuator force is
(n·P + n²·W_arm)·2a/h by virtual work (checked to 1e-9 in tests/test_strength.py),
{actuator_low:.3g} kN at H = {h_low:g} m against {actuator_high:.3g} kN at
H = {h_high:g} m, so the lift is weakest at its lowest height.

At what payload the worst arm yields (the smallest P with utilisation 1;
without self-weight the stresses are proportional to P, with it found by
bisection), over the paper's {n_heights} heights:

{yield_table}

So the double pantograph of the paper's dimensions first yields at
P = {yield_min:.4g} N (about {yield_kg:.0f} kg), at its lowest height
H = {h_low:g} m with the roller top, in arm {yield_arm} (and equally its mirror
image); its own weight
({weight:.3g} N for the four arms) lowers that by {weight_share:.2g} %.

{figures}

{opensees_text}
"""


def _opensees_text(run: bool) -> str:
    if not run:
        return "The OpenSees check of the member forces was skipped in this run."
    try:
        import_opensees()
    except OpenSeesUnavailableError as err:
        return f"The OpenSees check of the member forces was skipped: {err}."
    rows = []
    for top in TOPS:
        for h in (0.1, 0.5, 0.9):
            result = lift_forces(h, REPORT_PAYLOAD, EARTH_GRAVITY, top=top)
            sol = result.solution
            loads: dict[Hashable, ArrayLike] = {"ee": [0.0, 0.0, -REPORT_PAYLOAD, 0, 0, 0]}
            theirs = opensees_member_forces(result.structure, loads, EARTH_GRAVITY)
            m = sol.members
            ours = {
                b: to_local(m.rotation[k], sol.end_wrenches[m.conn[k]])
                for k, b in enumerate(m.labels)
            }
            scale = max(np.abs(v).max() for v in theirs.values())
            worst = max(np.abs(ours[b] - theirs[b]).max() for b in m.labels) / scale
            rows.append([top, f"{h:g}", f"{worst:.1e}"])
    return (
        "OpenSees (`eleResponse 'localForce'` with the self-weight as "
        "`eleLoad -beamUniform`, `msa_core.opensees.opensees_member_forces`) gives the same "
        "end forces of every beam, to the largest difference over the largest end force:\n\n"
        + _table(["top", "H (m)", "largest difference"], rows)
    )


def strength_section(folder: Path, fig_folder: Path, opensees: bool = True) -> str:
    """Run the strength analyses, write the strength figures into ``fig_folder`` and return
    the report section's Markdown (figure links relative to ``folder``)."""
    heights = np.array(TABLE_HEIGHTS)
    rows = []
    for top in TOPS:
        r = strength_sweep(heights, REPORT_PAYLOAD, EARTH_GRAVITY, top=top)
        biggest = int(np.argmax(r.pin_forces[..., 1].max(axis=0)))
        for k, h in enumerate(heights):
            beam = r.worst_beam[k]
            x = r.stations[k, r.beams.index(beam)]
            rows.append(
                [
                    top,
                    f"{h:g}",
                    beam,
                    f"{x:.3g}",
                    f"{r.worst[k]:.3f}",
                    f"{abs(r.actuator[k]) / 1e3:.3g}",
                    f"{r.pins[biggest]} {r.pin_forces[k, biggest, 1] / 1e3:.3g}",
                ]
            )
    roller = strength_sweep(PAPER_HEIGHTS, REPORT_PAYLOAD, EARTH_GRAVITY)
    yields = {}
    for top in TOPS:
        with_weight, arms = yield_payload(PAPER_HEIGHTS, EARTH_GRAVITY, top=top)
        bare, _ = yield_payload(PAPER_HEIGHTS, top=top)
        yields[top] = (with_weight, bare, arms)
    yield_rows = []
    for top in TOPS:
        with_weight, bare, arms = yields[top]
        for k in (0, len(PAPER_HEIGHTS) // 2, len(PAPER_HEIGHTS) - 1):
            yield_rows.append(
                [top, f"{PAPER_HEIGHTS[k]:.3g}", f"{bare[k]:.4g}", f"{with_weight[k]:.4g}", arms[k]]
            )
    with_weight, bare, arms = yields["roller"]
    low = int(np.argmin(with_weight))
    section = ALUMINIUM_6061_T6
    arm_weight = section.rho * np.pi * 0.03**2 / 4 * 0.5 * 9.81  # type: ignore[operator]
    files = strength_figures(fig_folder, height=0.4, payload=REPORT_PAYLOAD)
    figure_links = "\n\n".join(
        f"![{f.stem}]({f.relative_to(folder).as_posix()})"
        if f.is_relative_to(folder)
        else f"![{f.stem}]({f})"
        for f in files
    )
    return STRENGTH_TEMPLATE.format(
        rho=section.rho,
        yield_mpa=section.yield_strength / 1e6,  # type: ignore[operator]
        payload=REPORT_PAYLOAD,
        worst_table=_table(
            [
                "top",
                "H (m)",
                "worst beam",
                "at x (m)",
                "utilisation",
                "actuator (kN)",
                "largest pin force (kN)",
            ],
            rows,
        ),
        actuator_low=abs(roller.actuator[0]) / 1e3,
        h_low=float(PAPER_HEIGHTS[0]),
        actuator_high=abs(roller.actuator[-1]) / 1e3,
        h_high=float(PAPER_HEIGHTS[-1]),
        n_heights=len(PAPER_HEIGHTS),
        yield_table=_table(
            [
                "top",
                "H (m)",
                "P at yield, no self-weight (N)",
                "P at yield, with self-weight (N)",
                "yielding arm",
            ],
            yield_rows,
        ),
        yield_min=with_weight[low],
        yield_kg=with_weight[low] / 9.81,
        yield_arm=arms[low],
        weight=4 * arm_weight,
        weight_share=100 * (1 - with_weight[low] / bare[low]),
        figures=figure_links,
        opensees_text=_opensees_text(opensees),
    )
