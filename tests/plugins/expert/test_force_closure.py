import numpy as np

from mantra.interfaces.expert import GraspBatch
from mantra.plugins.experts.force_closure import (
    ForceClosureExpert,
    epsilon_quality,
    friction_cone_wrenches,
)
from mantra.testing import parametrize_with_checks
from mantra.testing.expert_checks import expert_fixture


@parametrize_with_checks([ForceClosureExpert])
def test_conformance(component, check):
    check(component)


def test_epsilon_of_antipodal_patches_vs_one_side():
    # two opposing 4-point patches on a unit cube: force closure
    patch = np.array([[0, -0.2, -0.2], [0, 0.2, -0.2], [0, -0.2, 0.2], [0, 0.2, 0.2]])
    left, right = patch + [-0.5, 0, 0], patch + [0.5, 0, 0]
    P = np.concatenate([left, right])
    n_in = np.concatenate([np.tile([1.0, 0, 0], (4, 1)), np.tile([-1.0, 0, 0], (4, 1))])
    W = friction_cone_wrenches(P, n_in, np.zeros(3), 0.87, 0.5, 8)
    eps = epsilon_quality(W)
    assert eps > 0.05
    # both patches pushing the same way: no force closure
    W1 = friction_cone_wrenches(P, np.tile([1.0, 0, 0], (8, 1)), np.zeros(3), 0.87, 0.5, 8)
    assert epsilon_quality(W1) == 0.0
    # more friction never lowers the quality
    W2 = friction_cone_wrenches(P, n_in, np.zeros(3), 0.87, 0.8, 8)
    assert epsilon_quality(W2) >= eps


def test_demonstrated_grasp_has_force_closure_and_far_grasps_do_not():
    g, ctx = expert_fixture()
    e = ForceClosureExpert()
    eps = e.epsilon(GraspBatch(g.wrist_poses, g.joints), ctx)
    assert eps[0] > 0.0
    assert eps[-1] == 0.0 and eps[-2] == 0.0
    v = e.log_value(GraspBatch(g.wrist_poses, g.joints), ctx)
    assert v[-1] == -e.params.kappa and v[0] > v[-1]
