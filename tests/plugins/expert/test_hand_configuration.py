import numpy as np

from mantra.interfaces.expert import GraspBatch
from mantra.plugins.experts.hand_configuration import HandConfigurationExpert
from mantra.testing import parametrize_with_checks
from mantra.testing.expert_checks import expert_fixture


@parametrize_with_checks([HandConfigurationExpert])
def test_conformance(component, check):
    check(component)


def test_prefers_the_demonstrated_grasp_configuration():
    g, ctx = expert_fixture()
    hc = ctx.query.grasp_model.hand_configuration
    W = np.repeat(g.wrist_poses[:1], 3, axis=0)
    Q = np.stack([hc.grasp, hc.pregrasp, np.array([0.05, -0.003])])
    v = HandConfigurationExpert().log_value(GraspBatch(W, Q), ctx)
    assert v[0] > v[1] and v[0] > v[2]
    assert np.all(np.isfinite(v))


def test_weight_scales_the_log_value():
    g, ctx = expert_fixture()
    a = HandConfigurationExpert().log_value(GraspBatch(g.wrist_poses, g.joints), ctx)
    b = HandConfigurationExpert(weight=2.0).log_value(GraspBatch(g.wrist_poses, g.joints), ctx)
    np.testing.assert_allclose(b, 2 * a)
