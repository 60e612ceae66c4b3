"""A known table is a hard constraint (issue 23): no hand link below it, in synthesis, in
the expert set every capability's runner uses (offline, online queue, active vision), and
in a recorded demonstration."""

from __future__ import annotations

import numpy as np
import pytest

import mantra
from mantra.geometry.primitives import box_surface
from mantra.grasp import as_object_model, synthesize
from mantra.grasp.pipeline import GraspRunner, expert_specs
from mantra.grasp.synthesis import build_experts, default_experts
from mantra.interfaces.expert import ExpertContext, GraspBatch

DOWN = [1.0, 0.0, 0.0, 0.0]  # wrist rotated pi about x: the WSG 50 approaches along -z


def _plane(**params):
    return mantra.registry.create("expert", "support_plane", params)


def test_support_plane_rejects_a_hand_below_the_table(wsg50):
    q = wsg50.pregrasp_configuration()
    above = GraspBatch(np.array([[0.0, 0.0, 0.25, *DOWN]]), q[None])
    # the fingertips reach 0.1535 m below the wrist: 3 cm into a table at z = 0
    below = GraspBatch(np.array([[0.0, 0.0, 0.1235, *DOWN]]), q[None])
    ctx = ExpertContext(hand=wsg50)
    plane = _plane(table_height=0.0, pregrasp_distance=0.0)
    assert plane.hard
    assert plane.log_value(above, ctx)[0] == 0.0
    assert plane.log_value(below, ctx)[0] == -np.inf
    low = plane.lowest_point(below, ctx)[0]
    assert -0.035 < low < -0.025, low
    # no table: everything accepted; the tolerance admits a finger resting on the table
    assert _plane().log_value(below, ctx)[0] == 0.0
    assert _plane(table_height=0.0, tolerance=0.04,
                  pregrasp_distance=0.0).log_value(below, ctx)[0] == 0.0


def test_support_plane_checks_the_pregrasp_too(wsg50):
    """A grasp from below: the hand at the grasp clears the table, its pre-grasp (10 cm
    back along the approach axis) is under it."""
    q = wsg50.pregrasp_configuration()
    up = [0.0, 0.0, 0.0, 1.0]  # approach along +z: from below
    g = GraspBatch(np.array([[0.0, 0.0, 0.05, *up]]), q[None])
    ctx = ExpertContext(hand=wsg50)
    assert _plane(table_height=0.0, pregrasp_distance=0.0).log_value(g, ctx)[0] == 0.0
    assert _plane(table_height=0.0).log_value(g, ctx)[0] == -np.inf


def test_support_plane_projects_a_rejected_grasp_onto_the_table(wsg50):
    """project() lifts a grasp it rejects straight up until its lowest point is on the
    plane (then it accepts it) and leaves an accepted grasp as it was."""
    q = wsg50.pregrasp_configuration()
    W = np.array([[0.0, 0.0, 0.1235, *DOWN], [0.05, 0.0, 0.25, *DOWN]])
    g = GraspBatch(W.copy(), np.repeat(q[None], 2, axis=0))
    ctx = ExpertContext(hand=wsg50)
    plane = _plane(table_height=0.01, pregrasp_distance=0.0)
    low = plane.lowest_point(GraspBatch(W.copy(), g.joints.copy()), ctx)
    moved = plane.project(g, ctx)
    np.testing.assert_allclose(moved.wrist_poses[0, 2], 0.1235 + 0.01 - low[0], atol=1e-12)
    np.testing.assert_array_equal(moved.wrist_poses[0, 3:], W[0, 3:])
    np.testing.assert_array_equal(moved.wrist_poses[1], W[1])
    np.testing.assert_array_equal(moved.joints, g.joints)
    fresh = GraspBatch(moved.wrist_poses.copy(), moved.joints.copy())  # fk again
    np.testing.assert_allclose(plane.lowest_point(fresh, ctx)[0], 0.01, atol=1e-9)
    np.testing.assert_allclose(moved.link_poses, fresh.world_link_poses(wsg50), atol=1e-12)
    assert list(plane.log_value(fresh, ctx)) == [0.0, 0.0]
    # no table: nothing moves
    np.testing.assert_array_equal(_plane().project(g, ctx).wrist_poses, W)


def _query_with_pregrasp(ht):
    """The part of a query the support plane reads: the demonstrated pre-grasp h^t."""
    from types import SimpleNamespace

    return SimpleNamespace(grasp_model=SimpleNamespace(
        hand_configuration=SimpleNamespace(pregrasp=np.asarray(ht, dtype=float))))


def test_reach_end_opens_the_pregrasp_hand_only_as_far_as_the_table_allows():
    """The DLR/HIT II approaching 45 degrees downwards, at a height where the grasp h^f
    clears the table but the wide-open h^t would be 1 cm or more inside it at the end of
    the reach. By default that is allowed (the open fingers meet the table there). With
    ``reach_end`` the plan opens the hand less (h(g) on the h^t-h^f line, eq. 5.14, at
    most halfway) and is accepted; with h^t only it is rejected, and a plan no g clears is
    rejected and projected up."""
    from mantra.grasp import bundled_demo, learn

    hand = mantra.registry.create("hand", "dlr_hit2", {})
    hc = learn(bundled_demo("dlr_hit2_tripod"), "gmm").hand_configuration
    ht, hf = (hand.project_to_coupling(q)[0] for q in (hc.pregrasp, hc.grasp))
    grasp_only = _plane(table_height=0.0, pregrasp_distance=0.0)
    ctx0 = ExpertContext(hand=hand)

    tilt = [0.0, 0.9238795325, 0.0, 0.3826834324]  # 135 degrees about y

    def low(z, q):
        return grasp_only.lowest_point(GraspBatch(np.array([[0.0, 0.0, z, *tilt]]), q[None]),
                                       ctx0)[0]

    half = 0.5 * (ht + hf)
    zf, zt, zh = low(0.3, hf), low(0.3, ht), low(0.3, half)
    assert zt < min(zf, zh) - 0.01, (zt, zf, zh)  # the open hand reaches lowest
    z = 0.3 - min(zf, zh) + 0.001  # h^f and h(0.5) clear the table, h^t is 9+ mm in it
    g = GraspBatch(np.array([[0.0, 0.0, z, *tilt]]), hf[None])
    ctx = ExpertContext(hand=hand, query=_query_with_pregrasp(ht))
    default = _plane(table_height=0.0)
    assert default.log_value(g, ctx)[0] == 0.0
    np.testing.assert_allclose(default.pregrasp_joints(g, ctx)[0], ht, atol=1e-12)
    plane = _plane(table_height=0.0, reach_end=True)
    assert plane.params.pregrasp_closing == [0.0, 0.25, 0.5]  # at most halfway closed
    assert plane.log_value(g, ctx)[0] == 0.0
    pre = plane.pregrasp_joints(g, ctx)[0]
    gam = np.dot(pre - ht, hf - ht) / np.dot(hf - ht, hf - ht)
    np.testing.assert_allclose(pre, (1 - gam) * ht + gam * hf, atol=1e-12)
    assert 0.0 < gam <= 0.5 + 1e-12
    assert low(z, pre) >= -0.002  # the end of the reach clears the table
    assert plane.lowest_point(g, ctx)[0] >= -0.002
    # the demonstrated h^t only: rejected
    assert _plane(table_height=0.0, reach_end=True,
                  pregrasp_closing=[0.0]).log_value(g, ctx)[0] == -np.inf
    # 8 mm lower the grasp itself is inside: no g helps; rejected, and lifted until the
    # best plan's lowest point is on the table
    deep = GraspBatch(np.array([[0.0, 0.0, z - 0.008, *tilt]]), hf[None])
    assert plane.log_value(deep, ctx)[0] == -np.inf
    up = plane.project(deep, ctx)
    lifted = GraspBatch(up.wrist_poses.copy(), up.joints.copy())
    np.testing.assert_allclose(plane.lowest_point(lifted, ctx)[0], 0.0, atol=1e-9)
    assert plane.log_value(lifted, ctx)[0] == 0.0


def test_synthesis_executes_the_pregrasp_the_support_plane_accepted():
    """With ``reach_end`` the grasps synthesis returns carry the support plane's pre-grasp
    hand (what the execution reaches with), not the demonstrated one, where the table
    needs it; by default they carry h^t."""
    from mantra.grasp import bundled_demo, learn

    hand = mantra.registry.create("hand", "dlr_hit2", {})
    model = learn(bundled_demo("dlr_hit2_tripod"), "gmm")
    pts, nrm = box_surface([0.032, 0.032, 0.023], 2000, np.random.default_rng(0))
    om = as_object_model((pts + [0.0, 0.0, 0.0115], nrm))
    cfg = {"n_candidates": 200, "n_iterations": 10, "n_results": 10}
    ht = hand.project_to_coupling(model.hand_configuration.pregrasp)[0]
    plain = synthesize(model, om, hand, default_experts(0.0), cfg, rng=2)
    assert len(plain) == 10 and all(np.allclose(g.pregrasp_joints, ht, atol=1e-12)
                                    for g in plain)
    experts = [e if not (isinstance(e, dict) and e["name"] == "support_plane")
               else {"name": "support_plane", "params": {**e["params"], "reach_end": True}}
               for e in default_experts(0.0)]
    grasps = synthesize(model, om, hand, experts, cfg, rng=2)
    assert len(grasps) == 10
    plane = _plane(table_height=0.0, reach_end=True)
    grasp_only = _plane(table_height=0.0, pregrasp_distance=0.0)
    ctx0 = ExpertContext(hand=hand)
    shaped = 0
    for g in grasps:
        W = np.asarray(g.wrist_pose)[None]
        # the reach ends with the wrist at the grasp pose and the pre-grasp hand
        assert grasp_only.lowest_point(GraspBatch(W, np.asarray(g.pregrasp_joints)[None]),
                                       ctx0)[0] >= -0.002
        shaped += not np.allclose(g.pregrasp_joints, ht)
    assert shaped > 0  # the 2.3 cm box needs it for some grasps
    assert plane.params.pregrasp_closing[0] == 0.0


def test_the_product_of_experts_projects_with_every_hard_expert_that_can(wsg50):
    """ProductOfExperts.project applies the experts that declare ``project`` (an
    out-of-tree one too) and refuses one that returns a different number of grasps."""
    from mantra.grasp.synthesis import ProductOfExperts
    from mantra.interfaces.expert import BaseExpert

    class Shift(BaseExpert):
        name = "test_shift_x"
        hard = True

        def log_value(self, grasps, context):
            return np.where(grasps.wrist_poses[:, 0] >= 1.0, 0.0, -np.inf)

        def project(self, grasps, context):
            W = grasps.wrist_poses.copy()
            W[:, 0] = np.maximum(W[:, 0], 1.0)
            return GraspBatch(W, grasps.joints.copy())

    class Broken(Shift):
        name = "test_broken_projection"

        def project(self, grasps, context):
            return grasps.subset(np.arange(len(grasps) - 1))

    q = wsg50.pregrasp_configuration()
    g = GraspBatch(np.array([[0.0, 0.0, 0.1235, *DOWN]]), q[None])
    ctx = ExpertContext(hand=wsg50)
    poe = ProductOfExperts([Shift(), _plane(table_height=0.0, pregrasp_distance=0.0)])
    out = poe.project(g, ctx)
    assert out.wrist_poses[0, 0] == 1.0 and out.wrist_poses[0, 2] > 0.1235
    assert np.isfinite(poe.evaluate(out, ctx)[0]).all()
    assert not np.isfinite(poe.evaluate(g, ctx)[0]).any()
    with pytest.raises(mantra.errors.ValidationError, match="test_broken_projection"):
        ProductOfExperts([Broken()]).project(g, ctx)


def test_every_capability_s_expert_set_has_the_table_as_a_hard_constraint(wsg50):
    """Offline synthesis, the online queue (online_trial: runner.expert_set()) and the
    active-vision episode (SimulatedWorld's GraspRunner) all take the runner's set; a
    config's own expert list gets the support plane when a table is known."""
    runner = GraspRunner(wsg50, table_height=0.01)
    (sp,) = [e for e in build_experts(runner.expert_set()) if e.name == "support_plane"]
    assert sp.hard and sp.params.table_height == 0.01
    specs = expert_specs(["contact_query", "collision"], 0.01)
    assert [s["name"] for s in specs] == ["contact_query", "collision", "support_plane"]
    assert specs[-1]["params"]["table_height"] == 0.01
    assert [s["name"] for s in expert_specs(["contact_query"], None)] == ["contact_query"]
    assert all(e.params.table_height is None for e in build_experts(default_experts())
               if e.name == "support_plane")
    # the thesis' Fig. 5.9 protocol: eq. 5.19's experts alone (support_plane: false)
    thesis = build_experts(default_experts(0.0, support_plane=False))
    assert [e.name for e in thesis] == ["contact_query", "hand_configuration", "collision"]
    assert thesis[-1].params.table_height == 0.0


@pytest.mark.slow
def test_synthesised_grasps_stay_above_the_table(wsg50, wsg_model_gmm):
    """On a flat box (2.5 cm tall) the soft table term of the collision expert alone lets
    jaws 6-11 mm into the table; with the support plane every ranked grasp keeps each link
    above it, at the grasp and its pre-grasp."""
    pts, nrm = box_surface([0.12, 0.08, 0.025], 3000, np.random.default_rng(0))
    om = as_object_model((pts + [0.0, 0.0, 0.0125], nrm))
    cfg = {"n_candidates": 200, "n_iterations": 20, "n_results": 10}
    plane = _plane(table_height=0.0)
    ctx = ExpertContext(hand=wsg50)

    def lowest(grasps):
        W = np.array([g.wrist_pose for g in grasps])
        Q = np.array([g.joints for g in grasps])
        return plane.lowest_point(GraspBatch(W, Q), ctx)

    soft = [e for e in default_experts(0.0) if not (isinstance(e, dict)
                                                    and e["name"] == "support_plane")]
    assert "support_plane" not in soft
    free = synthesize(wsg_model_gmm, om, wsg50, soft, cfg, rng=1)
    assert lowest(free).min() < -0.004  # the constraint binds on this object
    grasps = synthesize(wsg_model_gmm, om, wsg50, default_experts(0.0), cfg, rng=1)
    assert grasps
    assert np.all(lowest(grasps) >= -0.002)
    assert np.isfinite([g.log_value for g in grasps]).all()
    # the samples are projected onto the plane before the ranking, so the rejection does
    # not thin the results out
    assert len(grasps) == len(free) == 10


def test_support_plane_sees_a_links_exact_lowest_point():
    """Issue 24: a link's lowest point is a vertex of its hull, which 64 random surface
    samples per link miss by millimetres (Robotiq 2F-85 in 200 random orientations: by
    2.2 mm at the median, 4.5 mm at the 90th percentile, against the plane's 2 mm
    tolerance); the plane checks every link's hull vertices too."""
    from scipy.spatial.transform import Rotation

    from mantra.geometry.hand_surface import link_extreme_surface, link_hull_points, link_surface
    from mantra.kinematics.urdf_geometry import shape_mesh

    hand = mantra.registry.create("hand", "robotiq_2f85", {})
    q = Rotation.random(200, random_state=0).as_quat()
    W = np.c_[np.zeros((200, 2)), np.full(200, 0.2), q]
    lp = GraspBatch(W, np.repeat(hand.pregrasp_configuration()[None], 200, 0)
                    ).world_link_poses(hand)
    sampled = link_surface(hand, None, 64).world_points(lp)[..., 2].min(axis=1)
    exact = link_hull_points(hand).world_points(lp)[..., 2].min(axis=1)
    both = link_extreme_surface(hand, 64).world_points(lp)[..., 2].min(axis=1)
    assert np.all(exact <= sampled + 1e-12) and np.allclose(both, exact)
    assert np.percentile(sampled - exact, 90) > 0.003
    # exact: the housing's own mesh vertices, moved by the same poses, go no lower
    base = hand.link_index(hand.base_link)
    V, _ = shape_mesh(hand.collision_geometry(hand.base_link)[0])
    low = [(Rotation.from_quat(p[base, 3:]).apply(V) + p[base, :3])[:, 2].min() for p in lp]
    assert np.all(exact <= np.array(low) + 1e-9)
