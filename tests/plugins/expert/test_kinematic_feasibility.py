import numpy as np
import pytest

from mantra.interfaces.expert import GraspBatch
from mantra.plugins.experts.kinematic_feasibility import KinematicFeasibilityExpert
from mantra.testing import parametrize_with_checks
from mantra.testing.expert_checks import expert_fixture

pytest.importorskip("pybullet_data")


@parametrize_with_checks([KinematicFeasibilityExpert])
def test_conformance(component, check):
    check(component)


def test_really_rejects_unreachable_and_accepts_reachable():
    g, ctx = expert_fixture()
    e = KinematicFeasibilityExpert()
    W = np.concatenate([g.wrist_poses[:1], g.wrist_poses[-2:]])  # demo grasp, 5 m, 4 m away
    Q = np.concatenate([g.joints[:1], g.joints[-2:]])
    v = e.log_value(GraspBatch(W, Q), ctx)
    assert v[0] == 0.0
    assert np.all(v[1:] == -np.inf)


def test_reach_trajectory_matters():
    g, ctx = expert_fixture()
    batch = GraspBatch(g.wrist_poses[:1], g.joints[:1])
    assert KinematicFeasibilityExpert().log_value(batch, ctx)[0] == 0.0
    # a lift of 3 m takes the last waypoint out of the arm's reach
    assert KinematicFeasibilityExpert(lift_height=3.0).log_value(batch, ctx)[0] == -np.inf
