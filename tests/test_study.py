"""Tolerance studies and design sweeps: reproducible, equal to per-lift solves."""

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import stats

import models
from models.study import design_sweep, tolerance_study
from msa_core import Material, ModelError, Section

SCATTER = {
    "E": stats.norm(70e9, 3e9),
    "d": stats.uniform(0.029, 0.002),
    "actuator_stiffness": stats.lognorm(0.2, scale=1e6),
    "joint_scatter": stats.norm(0, 2e-4),
}
HEIGHTS = np.array([0.2, 0.5, 0.8])


def study(**kw):
    return tolerance_study(SCATTER, 12, seed=7, heights=HEIGHTS, **kw)


def test_same_seed_same_result_whatever_the_chunk_size():
    ref = study(chunk_size=12)
    for chunk_size in (1, 5):
        other = study(chunk_size=chunk_size)
        assert_allclose(other.samples.joint_offsets, ref.samples.joint_offsets, rtol=0, atol=0)
        assert_allclose(other.deflections, ref.deflections, rtol=1e-12, atol=0)
    assert not np.allclose(study(chunk_size=12).deflections, ref.deflections * 0)


def test_process_pool_equals_serial():
    ref = study(chunk_size=4)
    with ProcessPoolExecutor(2) as pool:
        other = study(chunk_size=4, executor=pool)
    assert_allclose(other.deflections, ref.deflections, rtol=1e-12, atol=0)


def test_sample_without_joint_scatter_equals_the_sparse_path():
    scatter = {k: v for k, v in SCATTER.items() if k != "joint_scatter"}
    r = tolerance_study(scatter, 3, seed=1, heights=HEIGHTS)
    for n in range(3):
        E, d, k_a = r.samples.E[n], r.samples.d[n], r.samples.actuator_stiffness[n]
        material = Material(E=E, G=E * 25.5 / 70)
        for i, h in enumerate(HEIGHTS):
            s = models.scissor_lift(
                2, h, section=Section.circle(d), material=material, actuator_stiffness=k_a
            )
            C = s.compliance("ee")
            ref = np.einsum("ab,mb->ma", C, r.loads)
            assert_allclose(r.deflections[n, i], ref, rtol=0, atol=1e-8 * np.abs(ref).max())


def test_statistics_are_those_of_the_samples():
    r = study()
    assert_allclose(r.mean, r.deflections.mean(0))
    assert r.quantiles.shape == (3, 3, 3, 6)
    assert np.all(r.quantiles[0] <= r.quantiles[2])
    assert r.std.shape == (3, 3, 6) and np.all(r.std[..., 2, 2] > 0)


def test_bad_parameter_is_named():
    with pytest.raises(ModelError, match="unknown parameters \\['G'\\]"):
        tolerance_study({"G": stats.norm(1, 1)}, 4, seed=0)


def test_design_grid_matches_sweeps():
    r = design_sweep({"n_stages": [1, 2], "top": ["roller", "pinned"]}, heights=[0.2, 0.4])
    assert r.deflections.shape == (4, 2, 3, 6)
    for point, d in zip(r.points, r.deflections, strict=True):
        assert_allclose(d, models.sweep([0.2, 0.4], **point).deflections)


def test_a_design_point_the_engine_cannot_certify_is_refused_unless_accepted():
    """A design point with a 5e-5 N/m actuator is beyond what the batched and single paths
    certify (tests/test_certified.py): refused by default; with accept_inaccurate=True its
    deflections are returned with a warning, and the certified design point beside it equals
    its own sweep."""
    import msa_core

    designs = [{"actuator_stiffness": 1e6}, {"actuator_stiffness": 5e-5}]
    with pytest.raises(msa_core.InaccurateError, match="pose"):
        design_sweep(designs, heights=[0.5])
    with pytest.warns(msa_core.IllConditionedWarning, match="may be off by"):
        r = design_sweep(designs, heights=[0.5], accept_inaccurate=True)
    assert_allclose(r.deflections[0], models.sweep([0.5], actuator_stiffness=1e6).deflections)
    with pytest.raises(ModelError, match="accept_inaccurate"):
        design_sweep(designs, heights=[0.5], accept_inaccurate="yes")
