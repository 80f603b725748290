"""Natural frequencies against OpenSeesPy's ``eigen`` (``msa_core.opensees.opensees_frequencies``).

Same structures, same masses: beams with ``elasticBeamColumn -mass ρA`` (``-cMass``
for the consistent mass), point masses as OpenSees nodal masses. Both codes solve
small symmetric eigenproblems in double precision, so agreement is to RTOL = 1e-9;
any difference in the mass (a missing term, a wrong transfer) shows far above it.

Findings (OpenSees 3.7.1):
- its consistent mass carries the torsional term, with the torsion constant J
  where DESIGN.md section 10 has the polar moment Ip = Iy + Iz: a rectangle's
  torsional frequencies differ by exactly √(Ip/J), every other mode agrees;
- it does not carry a beam's mass through ``-jntOffset`` rigid end offsets (the
  bridge ties such ends by ``rigidLink beam`` instead, see ``_build``);
- where the bridge turns a pin into a beam end release (``-releasez``: the
  lift's top arm ``A1.mid-top`` or ``B1.mid-top``), OpenSees puts that end's
  rotational consistent mass on the node it is released from, not on the free
  end: the double pantograph's in-plane modes then differ by up to 1.3 %
  (pinned top) and 6 % (roller top). With that one beam massless in both
  models, or with the lumped mass, everything agrees to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_modes import frame

import models
from msa_core import Material, Section, Structure
from msa_core.io import from_dict, to_dict
from msa_core.opensees import opensees_frequencies

pytestmark = pytest.mark.opensees

RTOL = 1e-9
STEEL = Material(E=210e9, G=80e9, rho=7850.0)
ALUMINIUM = Material(70e9, 25.5e9, rho=2700.0)


@pytest.mark.parametrize("mass", ["consistent", "lumped"])
@pytest.mark.parametrize(
    "column", [Section.circle(0.07), Section.tube(0.08, 0.005)], ids=["circle", "tube"]
)
def test_3d_frame(mass, column):
    s = frame(column)
    ours = s.modes(k=12, mass=mass).frequencies
    np.testing.assert_allclose(opensees_frequencies(s, 12, mass), ours, rtol=RTOL)


def test_opensees_consistent_torsion_uses_the_torsion_constant():
    """A clamped rectangular rod: bending and stretching agree; each torsional frequency
    of OpenSees is ours times √(Ip/J) (its torsional mass ρJ against our ρIp)."""
    section = Section.rectangle(0.08, 0.05)
    s = Structure()
    x = np.linspace(0.0, 1.0, 21)
    s.add_nodes(list(range(21)), np.c_[x, 0 * x, 0 * x])
    s.add_beams(range(20), range(1, 21), section=section, material=STEEL)
    s.add_support(0)
    ours = s.modes(k=12)
    theirs = opensees_frequencies(s, 12)
    twist = np.array(ours.dominant) == "rx"
    assert twist.sum() == 2
    ratio = np.sqrt((section.Iy + section.Iz) / section.J)
    expected = np.sort(np.where(twist, ours.frequencies * ratio, ours.frequencies))
    np.testing.assert_allclose(np.sort(theirs), expected[: len(theirs)], rtol=RTOL)


@pytest.mark.parametrize("payload", [None, 20.0])
@pytest.mark.parametrize("height", [0.2, 0.5, 0.8])
@pytest.mark.parametrize("top", ["roller", "pinned"])
def test_the_lift_lumped(top, height, payload):
    inertia = None if payload is None else np.diag([0.2, 0.1, 0.3])
    s = models.double_pantograph(
        height, top=top, material=ALUMINIUM, payload_mass=payload, payload_inertia=inertia
    )
    ours = s.modes(k=8, mass="lumped").frequencies
    np.testing.assert_allclose(opensees_frequencies(s, 8, "lumped"), ours, rtol=RTOL)


RELEASED = {"roller": "B1.mid-top", "pinned": "A1.mid-top"}
"""The beam whose end the OpenSees bridge releases instead of a pin, per top."""


@pytest.mark.parametrize("top", ["roller", "pinned"])
def test_the_lift_consistent(top):
    """With the released beam massless in both models the consistent mass agrees to
    round-off; with its mass only the in-plane modes differ (the release, see the
    module docstring), by more than 1e-3: a change either way is seen."""
    s = models.double_pantograph(
        0.5,
        top=top,
        material=ALUMINIUM,
        payload_mass=20.0,
        payload_inertia=np.diag([0.2, 0.1, 0.3]),
    )
    data = to_dict(s)
    for beam in data["beams"]:
        if beam["name"] == RELEASED[top]:
            beam["material"]["rho"] = 0.0
    light = from_dict(data)
    np.testing.assert_allclose(
        opensees_frequencies(light, 10), light.modes(k=10).frequencies, rtol=RTOL
    )
    ours = s.modes(k=10)
    theirs = opensees_frequencies(s, 10)
    out = np.array(ours.dominant) == "uy"
    assert out.sum() >= 3
    np.testing.assert_allclose(theirs[out], ours.frequencies[out], rtol=RTOL)
    assert np.abs(theirs[~out] / ours.frequencies[~out] - 1).max() > 1e-3
