"""The physical lift: kinematics, paper node map, and statics that virtual work predicts."""

import numpy as np
import pytest

import models
from msa_core import ModelError


@pytest.mark.parametrize("n_stages", [1, 2, 3])
def test_actuator_force_is_what_virtual_work_predicts(n_stages):
    """Roller top, statically determinate: F_a = F n sqrt(l² − h²) / h for a vertical load F."""
    arm, F = 0.5, 100.0
    H = 0.9 * n_stages * arm
    h = H / n_stages
    s = models.scissor_lift(n_stages, H, top="roller")
    force = s.solve({"ee": [0, 0, -F, 0, 0, 0]}).wrench("actuator")[0, 0]
    assert abs(force) == pytest.approx(F * n_stages * np.sqrt(arm**2 - h**2) / h, rel=1e-6)


def test_inverse_and_forward_kinematics_agree_with_the_paper():
    pose = models.inverse_kinematics(np.linspace(0.1, 0.9, 30))
    # eq. 2: q1 = atan2(sqrt(l² − dx²), dx) with dx the stroke; eqs. 3, 4
    assert np.allclose(pose.q1, np.arctan2(np.sqrt(0.25 - pose.stroke**2), pose.stroke))
    assert np.allclose(pose.q3, np.pi - pose.q1)
    assert np.allclose(pose.q2, pose.q3 - pose.q1)
    back = models.forward_kinematics(pose.stroke)
    assert np.allclose(back.height, pose.height, rtol=1e-12)


@pytest.mark.parametrize("height", [0.05, 0.95, np.nan])
def test_height_outside_the_safe_range_names_the_range(height):
    with pytest.raises(ModelError, match=r"safe range \[0.1, 0.9\] m"):
        models.double_pantograph(height)


def test_paper_nodes_sit_where_table_2_puts_them():
    s = models.double_pantograph(0.5, top="pinned")
    nodes = models.PAPER_NODES
    for paper_i, paper_j in [("3", "5"), ("4", "6"), ("11", "13"), ("15", "17")]:
        i, j = nodes[paper_i], nodes[paper_j]
        assert np.linalg.norm(s.position(i) - s.position(j)) == pytest.approx(0.25)
    for paper_i, paper_j in [("9", "11"), ("10", "12"), ("17", "19"), ("18", "e"), ("5", "6")]:
        assert np.allclose(s.position(nodes[paper_i]), s.position(nodes[paper_j]))
