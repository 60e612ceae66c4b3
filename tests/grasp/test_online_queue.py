"""The Alg. 8 core (mantra.grasp.online_queue): one implementation behind both entry
points, per-link sampling in one batch, and the annealing of the queue's top."""

import numpy as np
import pytest

from helpers import ONLINE_CFG as CFG
from helpers import ONLINE_EXPERTS as EXPERTS
from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.grasp import (
    OnlineSynthesizer,
    as_object_model,
    fit_query_densities,
    sample_grasps,
    synthesize_online,
)
from mantra.grasp.online import CloudProcessing, OnlineGraspSynthesizer, process_cloud


def _same(a, b):
    np.testing.assert_array_equal(a.wrist_pose, b.wrist_pose)
    np.testing.assert_array_equal(a.joints, b.joints)
    assert a.log_value == b.log_value


def test_both_entry_points_give_the_same_grasp(wsg_model_gmm, wsg50, box):
    """The raw-frame synthesiser and synthesize_online on the processed cloud run the
    same core: same seed and clouds, the same grasp after the same rounds."""
    cfg = {**CFG, "refine_top": 3, "refine_iterations": 2}
    order = np.argsort(box[:, 2])[::-1]
    frames = [box] * 4 + [box[order[60:]]] * 60  # 60 points fewer: one more refresh
    raw = OnlineGraspSynthesizer(wsg_model_gmm, wsg50, EXPERTS, cfg,
                                 {"refresh_shift": None, "track_motion": False}, rng=4)
    g_raw = raw.run(frames)
    proc = [process_cloud(f, CloudProcessing()) for f in frames]
    core = OnlineSynthesizer(wsg_model_gmm, wsg50, EXPERTS, cfg, rng=4)
    g_core = core.run(proc)
    assert g_raw is not None and g_core is not None
    assert raw.rounds == core.rounds == len(raw.history)
    assert raw.n_refreshes == core.n_refreshes == 2
    assert raw.top_id == core.top_id
    _same(g_raw, g_core)
    # the public function is the same core too
    _same(synthesize_online(wsg_model_gmm, proc, wsg50, EXPERTS, cfg, rng=4), g_core)
    # and a different seed gives a different grasp (the comparison can fail)
    other = synthesize_online(wsg_model_gmm, proc, wsg50, EXPERTS, cfg, rng=5)
    assert other is not None and not np.array_equal(other.wrist_pose, g_core.wrist_pose)


def test_set_object_moves_and_rescores_the_queue(wsg_model_gmm, wsg50, box):
    core = OnlineSynthesizer(wsg_model_gmm, wsg50, EXPERTS, CFG, rng=0)
    for _ in range(3):
        core.step(box)
    ids, W = core.queue.ids.copy(), core.queue.scored.grasps.wrist_poses.copy()
    T = np.array([0.02, -0.01, 0.0, 0.0, 0.0, np.sin(0.1), np.cos(0.1)])
    moved = se3.transform_points(T, box)
    core.set_object(as_object_model(moved), motion=T)
    for gid, w in zip(ids, W, strict=True):
        now = core.pose_of(int(gid))
        if now is not None:
            np.testing.assert_allclose(now, se3.compose(T, w), atol=1e-9)
    # scores are those of the moved grasps on the new model, best first
    v = core.queue.scored.values
    assert np.all(np.diff(v) <= 0)
    vals, _ = core.poe.evaluate(core.queue.scored.grasps, core._context(0))
    np.testing.assert_allclose(vals, v)


def test_refinement_raises_the_queue_scores(wsg_model_gmm, wsg50, box):
    core = OnlineSynthesizer(wsg_model_gmm, wsg50, EXPERTS,
                             {**CFG, "refine_top": 5, "refine_iterations": 4}, rng=1)
    core.step(box)
    core.config = core.config.model_copy(update={"refine_top": 0})
    for _ in range(3):
        core.step(box)  # sampling only
    before = dict(zip(core.queue.ids.tolist(), core.queue.scored.values.tolist(), strict=True))
    top5 = core.queue.ids[:5].tolist()
    core.config = core.config.model_copy(update={"refine_top": 5})
    core._refine()
    after = dict(zip(core.queue.ids.tolist(), core.queue.scored.values.tolist(), strict=True))
    # refined grasps keep their ids and never get worse, some get better
    assert all(after[i] >= before[i] for i in top5 if i in after)
    assert sum(after[i] > before[i] for i in top5 if i in after) >= 2
    assert core.queue.scored.values[0] >= max(before.values())
    assert np.all(np.diff(core.queue.scored.values) <= 0)


def test_refinement_gives_a_better_converged_grasp(wsg_model_gmm, wsg50, box):
    P = process_cloud(box, CloudProcessing())
    plain, refined = [], []
    for seed in range(3):
        plain.append(synthesize_online(wsg_model_gmm, [P], wsg50, EXPERTS,
                                       {**CFG, "close_to_contact": False}, rng=seed))
        refined.append(synthesize_online(
            wsg_model_gmm, [P], wsg50, EXPERTS,
            {**CFG, "close_to_contact": False, "refine_top": 5, "refine_iterations": 3},
            rng=seed))
    assert np.mean([g.log_value for g in refined]) > np.mean([g.log_value for g in plain])


def test_per_link_sampling_is_one_block_per_link(wsg_model_gmm, wsg50, box):
    q = fit_query_densities(wsg_model_gmm, as_object_model(box), 60, rng=0)
    H = sample_grasps(q, wsg50, 7, 3, per_link=True)
    assert len(H) == 7 * len(q.links)
    # replay the draws: block k is anchored on link k, which lands on the Q_k sample
    g = np.random.default_rng(3)
    for k, ln in enumerate(q.links):
        S = q.from_query_frame(ln, q.densities[ln].sample(7, g)[:, :7])
        blk = H.link_poses[7 * k: 7 * (k + 1), list(wsg50.link_names).index(ln)]
        np.testing.assert_allclose(blk[:, :3], S[:, :3], atol=1e-9)
        assert np.all(se3.quat_angle(blk[:, 3:], S[:, 3:]) < 1e-6)
    with pytest.raises(ValidationError, match="not both"):
        sample_grasps(q, wsg50, 3, 0, link=q.links[0], per_link=True)


def test_round_needs_an_object(wsg_model_gmm, wsg50):
    core = OnlineSynthesizer(wsg_model_gmm, wsg50, EXPERTS, CFG, rng=0)
    with pytest.raises(ValidationError, match="no object model yet"):
        core.round()
    with pytest.raises(ValidationError, match="stream is empty"):
        core.run([])


def test_move_object_moves_the_queue_and_keeps_its_scores(wsg_model_gmm, wsg50, box):
    core = OnlineSynthesizer(wsg_model_gmm, wsg50, EXPERTS,
                             {**CFG, "close_to_contact": False}, rng=0)
    for _ in range(3):
        core.step(box)
    gid, W, v = int(core.queue.ids[0]), core.pose_of(core.top_id), core.queue.scored.values.copy()
    T = np.array([0.03, 0.01, 0.0, 0.0, 0.0, np.sin(0.2), np.cos(0.2)])
    core.move_object(T)
    np.testing.assert_allclose(core.pose_of(gid), se3.compose(T, W), atol=1e-12)
    g = core.grasp(gid)
    np.testing.assert_allclose(g.wrist_pose, se3.compose(T, W), atol=1e-12)
    np.testing.assert_array_equal(core.queue.scored.values, v)
    # the moved grasp scored on the moved object is the queued score (rigid invariance)
    moved = as_object_model(se3.transform_points(T, box))
    from mantra.interfaces.expert import ExpertContext, GraspBatch

    q = fit_query_densities(wsg_model_gmm, moved, 60, rng=0)
    ctx = ExpertContext(hand=wsg50, object_model=moved, query=q)
    val, per = core.poe.evaluate(GraspBatch(g.wrist_pose[None], g.joints[None]), ctx)
    # up to the interpolation of the 3 mm penetration-depth grid, which is not rigidly
    # invariant: 0.1 mm of summed penetration (penalty 5000 / m)
    assert per["collision"][0] == pytest.approx(g.expert_log_values["collision"], abs=0.5)
    # a rebuild without a motion keeps the grasps where they are in the world
    core.set_object(moved)
    np.testing.assert_allclose(core.pose_of(gid), se3.compose(T, W), atol=1e-12)
    with pytest.raises(ValidationError, match="not in the queue"):
        core.grasp(-5)


def test_online_rounds_project_their_samples_only_when_asked(wsg_model_gmm, wsg50):
    """``online_project_samples`` sends Alg. 8's samples through the support plane's
    projection before they are queued (as offline synthesis does), so on a flat box every
    queued grasp is one the plane accepts; by default (it measured worse online) they
    are only rejected, and most of them are."""
    from mantra.geometry.primitives import box_surface

    pts, _ = box_surface([0.12, 0.08, 0.025], 3000, np.random.default_rng(0))
    om = as_object_model(pts + [0.0, 0.0, 0.0125])
    plane = {"name": "support_plane", "params": {"table_height": 0.0}}
    cfg = {**CFG, "refine_top": 0}
    core = OnlineSynthesizer(wsg_model_gmm, wsg50, [*EXPERTS, plane],
                             {**cfg, "online_project_samples": True}, rng=1)
    core.set_object(om)
    core.round()
    assert len(core.queue.ids) and np.isfinite(core.queue.scored.values).all()
    bare = OnlineSynthesizer(wsg_model_gmm, wsg50, [*EXPERTS, plane], cfg, rng=1)
    bare.set_object(om)
    bare.round()
    assert np.mean(np.isfinite(bare.queue.scored.values)) < 0.5
