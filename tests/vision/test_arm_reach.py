"""The arm condition of active vision (thesis section 6.1.4, eq. 6.15): an arm from
pybullet_data carries the hand from its home configuration, and Lambda_c is the swept
arm + hand volume. No physics here (tests/grasp/test_execution_arm.py runs the engine)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("pybullet_data")
pytest.importorskip("trimesh")
pytest.importorskip("numba")

from mantra import registry  # noqa: E402
from mantra.kinematics.arm import Arm  # noqa: E402
from mantra.motion.arm_reach import plan_arm_reach  # noqa: E402
from mantra.vision.episode import ActiveVisionConfig, SimulatedWorld, voxel_centres  # noqa: E402
from mantra.vision.grasp_geometry import arm_swept_points, swept_points  # noqa: E402
from mantra.vision.nbv import Candidate  # noqa: E402

BASE = [-0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
DOWN = [1.0, 0.0, 0.0, 0.0]  # wrist +z (the approach) pointing down
VOXEL = 0.0025


@pytest.fixture(scope="module")
def hand():
    return registry.create("hand", "wsg50", {})


@pytest.fixture(scope="module")
def arm(hand):
    return Arm.from_pybullet_data("kuka_iiwa", mount=hand.flange_mount_pose(), base=BASE)


def top_grasp(hand, height=0.16, approach=0.1):
    """A top grasp over the origin, pre-grasp ``approach`` m above it."""
    g = np.r_[0.0, 0.0, height, DOWN]
    pre = g.copy()
    pre[2] += approach
    lift = g.copy()
    lift[2] += 0.1
    return SimpleNamespace(wrist_pose=g, trajectory=np.stack([pre, g, lift]),
                           pregrasp_joints=np.asarray(hand.pregrasp_configuration()),
                           joints=np.asarray(hand.grasp_configuration()))


def test_moving_links_leave_out_the_base(arm):
    moving = arm.moving_links()
    assert "lbr_iiwa_link_0" not in moving  # fixed to the root: never moves
    assert "lbr_iiwa_link_7" in moving and len(moving) == 7


def test_link_points_move_rigidly_with_their_links(arm):
    P, li = arm.link_surface()
    q = np.stack([arm.home, np.zeros(arm.n_joints), arm.home + 0.3])
    X = arm.link_points(q)
    assert X.shape == (3, len(P), 3)
    for k in np.unique(li):  # distances within one link are those of its surface samples
        m = np.flatnonzero(li == k)[:50]
        d0 = np.linalg.norm(P[m, None] - P[None, m], axis=-1)
        for b in range(3):
            Xm = X[b][m]
            d = np.linalg.norm(Xm[:, None] - Xm[None], axis=-1)
            np.testing.assert_allclose(d, d0, atol=1e-9)
    # the flange's points follow the flange: their centre is within the link's size of it
    w = arm.wrist_pose(q)
    last = li == arm.tree.link_index("lbr_iiwa_link_7")
    assert np.all(np.linalg.norm(X[:, last].mean(axis=1) - w[:, :3], axis=1) < 0.15)


def test_reach_goes_from_home_to_the_grasp(arm, hand):
    g = top_grasp(hand)
    r = plan_arm_reach(arm, g.trajectory[0], g.trajectory[1], lift_height=0.2)
    assert r.reachable, r.reason
    np.testing.assert_allclose(r.q[0], arm.home)
    assert r.stage[0] == "home" and r.stage[r.i_pregrasp] == "pregrasp"
    assert np.linalg.norm(r.wrist[r.i_pregrasp, :3] - g.trajectory[0, :3]) < 0.005
    assert np.linalg.norm(r.wrist[-1, :3] - g.wrist_pose[:3]) < 0.005
    assert np.max(np.abs(np.diff(r.q, axis=0))) <= 0.5
    lift = arm.wrist_pose(r.q_lift[-1:])[0]
    assert lift[2] - g.wrist_pose[2] == pytest.approx(0.2, abs=0.005)


def test_a_reach_through_the_table_is_refused(arm, hand):
    # the wrist horizontal 3 cm above the table: the flange link would be in the table
    side = np.r_[-0.1, 0.0, 0.03, 0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)]
    pre = side.copy()
    pre[0] -= 0.1
    r = plan_arm_reach(arm, pre, side, lift_height=0.05)
    assert not r.reachable and "below the table" in r.reason
    free = plan_arm_reach(arm, pre, side, lift_height=0.05, table_height=None)
    assert free.reachable, free.reason  # IK alone reaches it: the table check refused it


def test_swept_volume_includes_the_arm_and_grows_with_the_reach(arm, hand):
    g = top_grasp(hand)
    r = plan_arm_reach(arm, g.trajectory[0], g.trajectory[1])
    P, is_arm = arm_swept_points(hand, g, r, voxel=VOXEL)
    V, v_arm = voxel_centres(P, VOXEL, is_arm)
    H = swept_points(hand, g)
    hand_only, _ = voxel_centres(H, VOXEL, np.zeros(len(H), bool))
    assert v_arm.any() and (~v_arm).any()  # arm and hand voxels
    assert len(V) > 2 * len(hand_only)
    # the arm's links are in Lambda_c all along the reach, not only at its end
    A = arm.link_points(r.q[[r.i_pregrasp // 2]], spacing=0.01)[0]
    keys = {tuple(k) for k in np.floor(V / VOXEL).astype(int)}
    hit = np.mean([tuple(k) in keys for k in np.floor(A / VOXEL).astype(int)])
    assert hit > 0.5
    # the reach from home sweeps far more than the approach alone (home at the pre-grasp)
    near = plan_arm_reach(arm, g.trajectory[0], g.trajectory[1], q_home=r.q[r.i_pregrasp])
    assert near.reachable, near.reason
    Pn, fn = arm_swept_points(hand, g, near, voxel=VOXEL)
    Vn, vn_arm = voxel_centres(Pn, VOXEL, fn)
    assert 2 * len(Vn) < len(V) and vn_arm.sum() < v_arm.sum()


class _Views:
    def __init__(self, center):
        self.center = np.asarray(center, dtype=float)

    def __len__(self):
        return 34


def _world(hand, **cfg):
    c = ActiveVisionConfig(hand="wsg50", arm="kuka_iiwa", **cfg)
    return SimulatedWorld(None, _Views([0.0, 0.0, 0.03]), c, None, hand,
                          np.random.default_rng(0))


def _candidate(world, hand):
    g = top_grasp(hand)
    r = plan_arm_reach(world.arm, g.trajectory[0], g.trajectory[1])
    P, is_arm = arm_swept_points(hand, g, r, voxel=VOXEL)
    P, is_arm = voxel_centres(P, VOXEL, is_arm)
    return Candidate(g, 1, None, None, reach=P, motion=r, reach_is_arm=is_arm)


def test_a_reach_through_an_observed_obstacle_is_risky(hand):
    world = _world(hand)
    cand = _candidate(world, hand)
    kept = world._kept(cand.reach)
    # an obstacle where the arm's links pass inside the objects' workspace, observed by a
    # scan from above; the same scan without it leaves those voxels free
    arm_pts = cand.reach[cand.reach_is_arm & kept]
    assert len(arm_pts)
    spot = arm_pts[np.argmin(arm_pts[:, 2])]
    wall = arm_pts[np.linalg.norm(arm_pts - spot, axis=1) < 0.02]  # what the arm sweeps there
    origin = spot + [0.0, 0.0, 0.25]
    below = wall.copy()
    below[:, 2] = 0.0  # rays through the spot down to the table: free on the way
    world.occupancy.insert_cloud(below, origin)
    p_free = world.collision_probability(cand)
    free_est = cand.collision
    world.occupancy.insert_cloud(wall, origin)  # the obstacle on the arm's path
    world.occupancy.insert_cloud(wall, origin)
    p_hit = world.collision_probability(cand)
    assert free_est.n_occupied == 0 and cand.collision.n_occupied >= 10
    # the obstacle is on the arm's links' path: a hand-only Lambda_c would not see it
    hand_pts = cand.reach[~cand.reach_is_arm & kept]
    assert np.sum(world.occupancy.labels(hand_pts) == 1) < cand.collision.n_occupied
    assert p_hit >= 0.5
    assert cand.swept_arm > 0 and cand.swept_outside > 0
    assert p_free <= p_hit


def test_voxels_outside_the_map_never_count_as_free(hand):
    """``arm_clip: none`` counts the swept voxels outside the map as unknown, so the
    estimate cannot be lower than with them left out; the count is always reported."""
    clip = _world(hand, arm_clip="map")
    strict = _world(hand, arm_clip="none")
    cand = _candidate(clip, hand)
    for w in (clip, strict):  # one scan of the object's surroundings
        w.occupancy.insert_cloud(np.array([[0.0, 0.0, 0.0]]), [0.0, 0.0, 0.3])
    p_clip = clip.collision_probability(cand)
    n_out = cand.swept_outside
    p_strict = strict.collision_probability(cand)
    assert n_out > 0 and cand.swept_outside == n_out  # the shoulder leaves the map
    assert p_strict >= p_clip and p_strict == pytest.approx(1.0)


def test_an_episode_without_a_grasp_records_the_unreachable_plans():
    """A full (or nbv) episode whose every plan the arm could not reach says so: the
    metric is recorded with no grasp executed."""
    from mantra.vision.episode import Episode
    from mantra.vision.nbv import Plan

    ep = Episode("mug", "full", Plan(), False, "no grasp", {}, np.zeros((0, 7)), np.zeros(3),
                 np.zeros((0, 3)), None, n_unreachable=2)
    m = ep.metrics()
    assert m["arm_unreachable_plans"] == 2 and np.isnan(m["grasp_views"])
    assert "arm_unreachable_plans" not in Episode(
        "mug", "full", Plan(), False, "no grasp", {}, np.zeros((0, 7)), np.zeros(3),
        np.zeros((0, 3)), None).metrics()
