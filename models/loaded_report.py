"""The comparator of REPORT.md's loaded-mode section: Klimchik's enhanced VJM against MSA.

:func:`vjm_loaded_section` runs :func:`vjm.compare_loaded` (MSA's and the
loaded VJM's lift under fractions of MSA's critical payload) and
:func:`vjm.loaded_compare.mesh_refinement` (both with more beams per half-arm)
and returns the subsection's Markdown, which :func:`models.report.write_report`
places at the end of the loaded-mode section.
"""

from __future__ import annotations

import numpy as np

import vjm
from msa_core import NoEquilibriumError
from vjm.loaded_compare import mesh_refinement

from .markdown import table
from .scissor import scissor_lift

__all__ = ["VJM_LOADED_TEMPLATE", "COMPARED_HEIGHTS", "vjm_loaded_section"]

COMPARED_HEIGHTS = (0.1, 0.3, 0.5, 0.7, 0.9)
FRACTIONS = (0.25, 0.5)
REFINED_HEIGHT = 0.7
SEGMENTS = (1, 2, 4)

VJM_LOADED_TEMPLATE = """\
### The comparator: Klimchik's enhanced VJM under the payload

`vjm.equilibrium`, `vjm.loaded_stiffness` and `vjm.critical_load` (`vjm.loaded`)
load the loop-closed VJM of section 3 with finite motion: the same virtual
springs (one per beam, the beam's end stiffness K22 at its far end) and the same
passive and elastic joints, each connection's relation exact (a spring's
translations in its link's frame, its rotation a rotation vector; joint axes
carried by their bodies). Newton's method finds its equilibrium under the dead
payload, and its tangent has the load-dependent terms: the connections'
multipliers times their Hessians, Klimchik's H_θθ, H_qθ and H_qq (exact to the
central differences of the VJM's own equilibrium, `tests/test_vjm_loaded.py`).
At zero load it is the loop-closed VJM, which equals MSA. The same roller-top
lift, one beam per half-arm, at {fractions} of MSA's critical payload:

{comparison_table}

k_zz is the tangent vertical stiffness (the inverse of the tangent compliance's
zz entry), its softening the change from the unloaded pose, where VJM and MSA
agree; the 6x6 gap is max |C_VJM − C_MSA| / max |C_MSA| of the tangent
compliances. The two sags agree within {sag_gap} %, the tangents within {gap} %,
and the payload softens k_zz in the VJM by {soft_low}-{soft_high} times what it
does in MSA. Critical payloads (first instability from zero load; the VJM's by
load steps and bisection to 1e-6):

{critical_table}

{excluded}The differences come from the lumping: the VJM puts each beam's compliance
into the spring at its far end, whose translations lie in the frame of the
beam's first node. So a beam's own axial force does no second-order work on its
spring (a single beam has no P-Δ of its own in the VJM, where MSA's corotational
beam turns its chord and softens by about P/L), and the rotation of a beam's
first node, not of its chord, turns the levers beyond it. At H = 0.1 m the lift
snaps through as a mechanism on its actuator spring and the arms' bending hardly
enters: the critical payloads agree to {low_gap:.1e}. The steeper the arms, the
larger their axial forces and the more this matters: at H = {refined:g} m the
VJM's critical payload is {refined_ratio:.2f} of MSA's. More beams per half-arm
(`models.scissor_lift(segments=k)`) shorten the lumped beams, and the VJM comes
to MSA; the tangents at {refined_payload:.0f} N at H = {refined:g} m:

{refinement_table}
"""


def _confirmed(height: float, critical: float) -> bool:
    """Whether MSA's ``critical`` payload at ``height`` holds on MSA's own load-controlled
    path: no stable equilibrium 2 % above it."""
    try:
        scissor_lift(height=height).equilibrium({"ee": [0.0, 0.0, -1.02 * critical, 0, 0, 0]})
    except NoEquilibriumError:
        return True
    return False


def vjm_loaded_section() -> str:
    """The subsection's Markdown, every number from this run."""
    everywhere = vjm.compare_loaded(COMPARED_HEIGHTS, FRACTIONS)
    kept = [
        a
        for a, h in enumerate(everywhere.heights)
        if _confirmed(float(h), float(everywhere.msa_critical[a]))
    ]
    excluded = "".join(
        f"H = {h:g} m is left out: MSA's critical payload there ({p:.0f} N) is not confirmed "
        "by MSA's own load-controlled path, which finds stable states beyond it, so its "
        "fractions would not mean the same there.\n\n"
        for a, (h, p) in enumerate(zip(everywhere.heights, everywhere.msa_critical, strict=True))
        if a not in kept
    )
    c = everywhere.select(kept)
    k_msa, k_vjm, k0 = c.stiffness_zz()
    soft_msa, soft_vjm = k_msa / k0[:, None] - 1, k_vjm / k0[:, None] - 1
    sag_msa, sag_vjm = -1e3 * c.msa_deflection[..., 2], -1e3 * c.vjm_deflection[..., 2]
    gap = c.difference()
    rows = [
        [
            f"{h:g}",
            f"{c.payloads[a, b]:.4g} ({f:g})",
            f"{sag_msa[a, b]:.4g}",
            f"{sag_vjm[a, b]:.4g}",
            f"{k_msa[a, b] / 1e3:.4g}",
            f"{k_vjm[a, b] / 1e3:.4g}",
            f"{100 * soft_msa[a, b]:.1f}",
            f"{100 * soft_vjm[a, b]:.1f}",
            f"{100 * gap[a, b]:.2g}",
        ]
        for a, h in enumerate(c.heights)
        for b, f in enumerate(c.fractions)
    ]
    critical_rows = [
        [
            f"{h:g}",
            f"{c.msa_critical[a]:.5g} ({c.msa_kinds[a]})",
            f"{c.vjm_critical[a]:.5g} ({c.vjm_kinds[a]})",
            f"{c.vjm_critical[a] / c.msa_critical[a]:.4f}",
        ]
        for a, h in enumerate(c.heights)
    ]
    at, low = list(c.heights).index(REFINED_HEIGHT), list(c.heights).index(0.1)
    payload = 0.5 * float(c.msa_critical[at])
    r = mesh_refinement(REFINED_HEIGHT, payload, SEGMENTS[1:])
    refinement_rows = [
        [
            str(k),
            f"{msa:.5g}",
            f"{loaded:.5g}",
            f"{loaded / msa:.4f}",
            f"{100 * difference:.2g}",
        ]
        for k, msa, loaded, difference in zip(
            SEGMENTS,
            [c.msa_critical[at], *r.msa_critical],
            [c.vjm_critical[at], *r.vjm_critical],
            [gap[at, list(c.fractions).index(0.5)], *r.difference],
            strict=True,
        )
    ]
    ratio = soft_vjm / soft_msa
    return VJM_LOADED_TEMPLATE.format(
        fractions=" and ".join(f"{f:g}" for f in FRACTIONS),
        comparison_table=table(
            [
                "H (m)",
                "payload (N) (of critical)",
                "sag MSA (mm)",
                "sag VJM (mm)",
                "k_zz MSA (kN/m)",
                "k_zz VJM (kN/m)",
                "softening MSA (%)",
                "softening VJM (%)",
                "6x6 gap (%)",
            ],
            rows,
        ),
        sag_gap=f"{100 * np.abs(sag_vjm / sag_msa - 1).max():.2g}",
        gap=f"{100 * gap.max():.2g}",
        soft_low=f"{ratio.min():.2f}",
        soft_high=f"{ratio.max():.2f}",
        critical_table=table(
            ["H (m)", "critical MSA (N)", "critical VJM (N)", "VJM / MSA"], critical_rows
        ),
        excluded=excluded,
        low_gap=abs(c.vjm_critical[low] / c.msa_critical[low] - 1),
        refined=REFINED_HEIGHT,
        refined_ratio=c.vjm_critical[at] / c.msa_critical[at],
        refined_payload=payload,
        refinement_table=table(
            [
                "beams per half-arm",
                "critical MSA (N)",
                "critical VJM (N)",
                "VJM / MSA",
                "6x6 gap (%)",
            ],
            refinement_rows,
        ),
    )
