import numpy as np

from mantra.interfaces.expert import GraspBatch
from mantra.plugins.experts.collision import CollisionExpert
from mantra.testing import parametrize_with_checks
from mantra.testing.expert_checks import expert_fixture


@parametrize_with_checks([CollisionExpert])
def test_conformance(component, check):
    check(component)


def test_penalises_penetration_exponentially_in_depth():
    g, ctx = expert_fixture()
    base = g.wrist_poses[0].copy()  # the demonstrated grasp: touching, not penetrating
    W = np.repeat(base[None], 4, axis=0)
    W[:, 2] -= np.array([0.0, 0.055, 0.06, 0.065])  # push the palm down into the box top
    Q = np.repeat(g.joints[:1], 4, axis=0)
    e = CollisionExpert(n_per_link=400)
    v = e.log_value(GraspBatch(W, Q), ctx)
    assert v[0] > -e.params.penalty * 0.001  # demonstrated grasp: closed to contact, < 1 mm
    assert v[1] < v[0] and v[2] < v[1] and v[3] < v[2]
    depth = e.penetration(GraspBatch(W, Q), ctx).sum(axis=1)
    np.testing.assert_allclose(v, -e.params.penalty * depth)


def test_closing_fingers_into_the_object_is_penalised():
    g, ctx = expert_fixture()
    W = np.repeat(g.wrist_poses[:1], 2, axis=0)
    Q = np.stack([g.joints[0], g.joints[0] + 0.01])  # 10 mm further closed: 10 mm inside
    v = CollisionExpert().log_value(GraspBatch(W, Q), ctx)
    assert v[1] < v[0] - 10


def test_far_grasps_and_table():
    g, ctx = expert_fixture()
    far = GraspBatch(g.wrist_poses[-2:], g.joints[-2:])
    assert np.all(CollisionExpert().log_value(far, ctx) == 0.0)
    # the second far grasp is 4 m below the table
    v = CollisionExpert(table_height=0.0).log_value(far, ctx)
    assert v[0] == 0.0 and v[1] < -1000


def test_grid_and_point_methods_agree():
    g, ctx = expert_fixture()
    W = np.repeat(g.wrist_poses[:1], 3, axis=0)
    Q = np.stack([g.joints[0], g.joints[0] + 0.003, g.joints[0] + 0.006])  # 3, 6 mm deeper
    a = CollisionExpert(n_per_link=300).penetration(GraspBatch(W, Q), ctx)
    b = CollisionExpert(method="points", n_per_link=300).penetration(GraspBatch(W, Q), ctx)
    np.testing.assert_allclose(a, b, atol=0.0015)
    assert np.all(np.diff(a[:, 1]) > 0.002)  # the left finger goes deeper
