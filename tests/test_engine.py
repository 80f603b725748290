"""The one engine path: the plan (elimination or Lagrange, and why), node maps, pose routing."""

import functools
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from structures import cantilever, portal, uniform_lift

import models
from msa_core import IllConditionedWarning, InaccurateError, MechanismError, ModelError
from msa_core.batch import BATCH_LIMIT, PoseSolver
from msa_core.elements import rigid_transfer
from msa_core.elimination import elimination, node_maps


def test_the_plan_says_which_method_and_why():
    lift = models.double_pantograph(0.5)
    assert lift.plan().method == "elimination"
    info = lift.solve({"ee": [0, 0, -100, 0, 0, 0]}).info
    assert (info.method, info.reason) == ("elimination", lift.plan().reason)
    info = lift.solve({"ee": [0, 0, -100, 0, 0, 0]}, method="lagrange").info
    assert info.method == "lagrange" and "asked for" in info.reason
    info = lift.solve({"ee": [0, 0, -100, 0, 0, 0]}, solver="pinv").info
    assert info.method == "lagrange" and "saddle-point" in info.reason

    looped = portal()
    looped.add_rigid_link("tl", "tr")
    looped.add_rigid_link("tl", "tr'")
    assert looped.plan().method == "lagrange" and "close a loop" in looped.plan().reason


def test_a_structure_the_elimination_cannot_certify_is_answered_by_the_saddle_point_system():
    """A mechanism's eliminated stiffness is singular; the fallback diagnoses it by name."""
    free = models.double_pantograph(0.5, actuator_stiffness=None)
    assert free.plan().method == "elimination"
    with pytest.raises(MechanismError, match="zero-stiffness mode"):
        free.solve({"ee": [100, 0, 0, 0, 0, 0]})


@pytest.mark.parametrize(
    "call",
    [
        lambda s: s.solve({"tip": [0, 0, 1, 0, 0, 0]}, foo=1),
        lambda s: s.compliance("tip", iter_lim=5),  # lsqr's option, not direct's
        lambda s: s.stiffness("tip", method="penalty"),
        lambda s: s.stiffness("tip", solver="lu"),
        lambda s: s.compliance("tip", solver="pinv", method="elimination"),
    ],
)
def test_unknown_options_and_names_are_refused_before_any_work(call):
    with pytest.raises(ModelError):
        call(cantilever())


def test_node_maps_of_many_poses_are_those_of_each_pose():
    """One call over poses gives each pose's maps, and a rigid link carries D(r) exactly."""
    lift = models.scissor_lift(3, 0.9)
    arrays = lift.arrays()
    e = elimination(arrays)
    rng = np.random.default_rng(7)
    poses = arrays.coords + rng.normal(scale=0.01, size=(4, *arrays.coords.shape))
    many = node_maps(e, poses)
    for p in range(4):
        one = node_maps(e, poses[p])
        assert_array_equal(many.cols, one.cols)
        assert_array_equal(many.T[p], one.T)
    # The platform's end points hang from ee by rigid links: T_end = D(x_end - x_ee) T_ee.
    labels = list(arrays.node_labels)
    link = arrays.links.ends[0]
    parent, child = link if labels[link[0]] == "ee" else link[::-1]
    lever = poses[2, child] - poses[2, parent]
    assert_allclose(
        many.T[2, child], rigid_transfer(lever[None])[0] @ many.T[2, parent], rtol=0, atol=1e-15
    )


def test_large_structures_are_swept_one_pose_at_a_time_by_the_sparse_path():
    """Above BATCH_LIMIT reduced coordinates the dense batch would cost O(r³) a pose (a
    60-stage lift took 24 s): the poses go to the single structure's engine instead."""
    lift = uniform_lift(40)
    arrays = lift.arrays()
    ee = arrays.node_labels.index("ee")
    solver = PoseSolver(arrays, ee)
    assert elimination(arrays).n_reduced > BATCH_LIMIT and solver.batch is None
    C = solver.compliance(arrays.coords[None])
    assert_allclose(C[0], lift.compliance("ee"), rtol=1e-12, atol=0)


def test_small_structures_are_batched_and_agree_with_the_single_path():
    arrays = models.double_pantograph(0.5).arrays()
    solver = PoseSolver(arrays, arrays.node_labels.index("ee"))
    assert solver.batch is not None
    C = solver.compliance(arrays.coords[None])[0]
    single = models.double_pantograph(0.5).compliance("ee")
    assert_allclose(C, single, rtol=0, atol=1e-9 * np.abs(single).max())


def test_the_batched_path_refuses_where_the_single_path_does():
    """A soft actuator leaves a near-mechanism (issue 14, finding 4: at 1e-3 N/m it was
    2.5e-4 off, silently). Both paths estimate the error: at 1e-3 N/m both answer exactly
    (refined on the elements' sums, tests/test_certified.py), silently, as with a stiff
    actuator; at 5e-5 N/m the factor cannot resolve it and both refuse the saddle-point
    answer, and both return it with a warning on request."""
    for k, inaccurate in ((1e6, False), (1e-3, False), (5e-5, True)):
        arrays = models.double_pantograph(0.5, actuator_stiffness=k).arrays()
        solver = PoseSolver(arrays, arrays.node_labels.index("ee"))
        lift = models.double_pantograph(0.5, actuator_stiffness=k)
        calls = (
            functools.partial(solver.compliance, arrays.coords[None]),
            functools.partial(lift.compliance, "ee"),
        )
        for call in calls:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                if inaccurate:
                    with pytest.raises(InaccurateError, match="accept_inaccurate=True"):
                        call()
                else:
                    call()
                call(accept_inaccurate=True)
            warned = any(w.category is IllConditionedWarning for w in caught)
            assert warned is inaccurate, k


def test_a_batched_mechanism_is_named_with_its_pose():
    arrays = models.double_pantograph(0.5).arrays()
    solver = PoseSolver(arrays, arrays.node_labels.index("ee"))
    springs = np.stack([arrays.joints.stiffness, 0 * arrays.joints.stiffness])
    with pytest.raises(MechanismError, match="pose 1: the structure is a mechanism"):
        solver.compliance(np.stack([arrays.coords] * 2), joint_stiffness=springs)
