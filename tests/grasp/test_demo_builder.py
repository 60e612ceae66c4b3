"""Kinematic demonstration building (mantra.grasp.demo_builder)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mantra
from mantra.geometry.hand_surface import link_surface
from mantra.geometry.primitives import box_cloud, cylinder_cloud
from mantra.grasp.demo_builder import (
    adaptive_close,
    approach_demonstration,
    close_hand,
    top_down_demonstration,
)
from mantra.interfaces.expert import ExpertContext, GraspBatch


class _Cloud:
    def __init__(self, points, normals):
        self.points, self.normals = points, normals


def _links_touching(hand, P, wrist, q, within=0.003):
    """Links whose collision surface comes within ``within`` m of the cloud."""
    from scipy.spatial import cKDTree

    surf = link_surface(hand, None, n_per_link=96)
    X = surf.world_points(GraspBatch(wrist[None], q[None]).world_link_poses(hand))[0]
    d = cKDTree(P).query(X)[0]
    return {ln for k, ln in enumerate(surf.links) if d[surf.owner == k].min() < within}


def _penetration(hand, P, N, wrist, q):
    col = mantra.registry.create("expert", "collision", {"n_per_link": 96})
    ctx = ExpertContext(hand=hand, object_model=_Cloud(P, N))
    return col.penetration(GraspBatch(wrist[None], q[None]), ctx)[0]


@pytest.fixture(scope="module")
def softhand():
    return mantra.registry.create("hand", "softhand", {})


# side grasp of a standing cylinder: palm towards world +x, thumb up, fingers along -y
SIDE = np.r_[-0.028, 0.065, 0.075, Rotation.from_matrix(np.stack(
    [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]], axis=1)).as_quat()]


def test_adaptive_closure_wraps_where_a_one_doa_closure_stops_at_first_contact(softhand):
    P, N = cylinder_cloud(0.025, 0.12, n=2000, rng=3)
    a = close_hand(softhand, SIDE, P, N, np.array([0.0]), np.array([1.0]))
    q_stop = softhand.actuation_to_joints(a)[0]
    q_wrap = adaptive_close(softhand, SIDE, P, N, np.array([0.0]), np.array([1.0]))
    for q in (q_stop, q_wrap):
        assert _penetration(softhand, P, N, SIDE, q).max() <= 5e-4 + 1e-9  # within tolerance
    stop = _links_touching(softhand, P, SIDE, q_stop)
    wrap = _links_touching(softhand, P, SIDE, q_wrap)
    assert stop < wrap and len(wrap) >= len(stop) + 2  # more links reach the cylinder
    lim = softhand.joint_limits
    assert np.all((q_wrap >= lim[:, 0] - 1e-12) & (q_wrap <= lim[:, 1] + 1e-12))


def test_approach_demonstration_retreats_along_the_approach_axis(softhand):
    P, N = cylinder_cloud(0.025, 0.12, n=2000, rng=3)
    wrist = SIDE
    d = approach_demonstration(softhand, P, N, wrist, retreat=0.1, adaptive=True,
                               preshape_margin=0.2)
    np.testing.assert_allclose(d.wrist_poses[1], wrist)
    np.testing.assert_allclose(d.wrist_poses[0][:3], wrist[:3] - [0.1, 0.0, 0.0], atol=1e-12)
    # pre-shaped: the approach configuration is already partly closed, short of the grasp
    s = softhand.synergy_matrix[:, 0]
    a_pre = float(np.dot(d.joints[1] - softhand.q_open, s) / np.dot(s, s))
    assert 0.2 < a_pre < 0.8
    assert np.all(np.abs(d.joints[2] - d.joints[1]) <= np.abs(
        softhand.grasp_configuration() - d.joints[1]) + 1e-9)


def test_top_down_demonstration_is_the_approach_from_above():
    wsg = mantra.registry.create("hand", "wsg50", {})
    P, N = box_cloud((0.05, 0.07, 0.12), n=2000, rng=0)
    d = top_down_demonstration(wsg, P, N, height=0.2435)
    ref = approach_demonstration(wsg, P, N, d.wrist_poses[1], retreat=0.1)
    np.testing.assert_allclose(d.wrist_poses, ref.wrist_poses)
    np.testing.assert_allclose(d.joints, ref.joints)
    assert d.wrist_poses[0][2] == pytest.approx(0.2435 + 0.1)
    assert link_surface(wsg, None, n_per_link=96).links  # the collision surface exists
