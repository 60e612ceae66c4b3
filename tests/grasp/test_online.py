"""Online grasp synthesis (thesis section 5.8, Alg. 8): refresh trigger, the 10-update
rule, the queue following the object, a simulated episode, bad input."""

import numpy as np
import pytest

from helpers import ONLINE_CFG as CFG
from helpers import ONLINE_EXPERTS as EXPERTS
from mantra.errors import ValidationError
from mantra.grasp.online import (
    CloudProcessing,
    OnlineGraspSynthesizer,
    estimate_planar_motion,
    process_cloud,
)


def _syn(model, hand, rng=0, **proc):
    return OnlineGraspSynthesizer(model, hand, EXPERTS, CFG, proc, rng=rng)


def _yaw(P, deg, about):
    a = np.deg2rad(deg)
    R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    return (P - about) @ R.T + about


def test_refresh_trigger_is_50_points(wsg_model_gmm, wsg50, box):
    syn = _syn(wsg_model_gmm, wsg50, refresh_shift=None)
    syn.update(box)
    assert syn.n_refreshes == 1
    order = np.argsort(box[:, 2])[::-1]  # drop points from the top: the count changes
    syn.update(box[order[49:]])  # 49 points fewer: no refresh
    assert syn.n_refreshes == 1 and not syn.history[-1].refreshed
    syn.update(box[order[50:]])  # 50 fewer than the model's cloud: refresh
    assert syn.n_refreshes == 2 and syn.history[-1].refreshed
    # compared with the model's cloud, not the previous frame: 30 + 30 removed triggers
    syn2 = _syn(wsg_model_gmm, wsg50, refresh_shift=None)
    syn2.update(box)
    syn2.update(box[order[30:]])
    syn2.update(box[order[60:]])
    assert [h.refreshed for h in syn2.history] == [True, False, True]


def test_centroid_trigger_refreshes_a_translation(wsg_model_gmm, wsg50, box):
    syn = _syn(wsg_model_gmm, wsg50)  # refresh_shift 5 mm
    syn.update(box)
    syn.update(box + [0.004, 0, 0])
    syn.update(box + [0.006, 0, 0])
    assert [h.refreshed for h in syn.history] == [True, False, True]
    off = _syn(wsg_model_gmm, wsg50, refresh_shift=None)
    off.update(box)
    off.update(box + [0.02, 0, 0])
    assert off.n_refreshes == 1  # the thesis' count trigger alone misses it


def test_ten_update_stability_rule(wsg_model_gmm, wsg50, box):
    syn = _syn(wsg_model_gmm, wsg50, rng=3)
    out = None
    for _ in range(200):
        out = syn.update(box)
        if out is not None:
            break
    assert out is not None
    counts = [h.top_count for h in syn.history]
    tops = [h.top_id for h in syn.history]
    # the count is the number of successive updates on top, restarting on a change
    for i in range(1, len(tops)):
        assert counts[i] == (counts[i - 1] + 1 if tops[i] == tops[i - 1] else 1)
    assert counts[-1] == 10 and max(counts[:-1], default=0) < 10
    assert len(set(tops[-10:])) == 1
    assert np.array_equal(syn.rank_history(tops[-1])[-10:], np.zeros(10))
    assert np.isfinite(out.log_value)
    # a longer rule needs more updates on the same stream
    slow = OnlineGraspSynthesizer(wsg_model_gmm, wsg50, EXPERTS, {**CFG, "stable_rounds": 15},
                                  rng=3)
    assert slow.run([box] * 200) is not None
    assert slow.history[-1].top_count == 15


@pytest.mark.parametrize("mode", ["rebuild", "move"])
def test_queue_follows_the_object(wsg_model_gmm, wsg50, box, mode):
    syn = _syn(wsg_model_gmm, wsg50, rng=1, shift_refresh=mode)
    for _ in range(3):
        syn.update(box)
    gid = syn.top_id
    before = syn.pose_of(gid)
    d = np.array([0.03, -0.02, 0.0])
    c = box.mean(axis=0)
    moved = _yaw(box, 12.0, c) + d
    syn.update(moved)
    assert syn.history[-1].refreshed
    after = syn.pose_of(gid)
    assert after is not None, "the grasp left the queue"
    expect = _yaw(before[None, :3], 12.0, c)[0] + d
    assert np.linalg.norm(after[:3] - expect) < 3e-3
    # the wrist turned with the object (yaw about z)
    from mantra.geometry import se3

    assert abs(np.rad2deg(se3.quat_angle(before[3:], after[3:])) - 12.0) < 2.0
    # without tracking, the grasp stays where it was
    fixed = _syn(wsg_model_gmm, wsg50, rng=1, track_motion=False)
    for _ in range(3):
        fixed.update(box)
    g2 = fixed.top_id
    b2 = fixed.pose_of(g2)
    fixed.update(moved)
    a2 = fixed.pose_of(g2)
    assert a2 is None or np.allclose(a2, b2)


def test_planar_motion_estimate(box):
    c = box.mean(axis=0)
    T = estimate_planar_motion(box, _yaw(box, -20.0, c) + [0.01, 0.02, 0])
    from mantra.geometry import se3

    got = se3.transform_points(T, box)
    assert np.abs(got - (_yaw(box, -20.0, c) + [0.01, 0.02, 0])).max() < 2e-3


def test_processing_crops_table_and_voxels(box):
    g = np.random.default_rng(0)
    table = np.c_[g.uniform(-0.5, 0.5, (5000, 2)), g.normal(0, 5e-4, 5000)]
    far = g.uniform(0.6, 0.9, (300, 3))
    dense = np.repeat(box, 3, axis=0) + g.normal(0, 1e-5, (3 * len(box), 3))
    P = process_cloud(np.vstack([dense, table, far]), CloudProcessing())
    assert P[:, 2].min() >= 0.005 and np.abs(P).max() < 0.3
    assert len(P) < len(dense)  # the 3 copies of each point share a voxel
    ran = process_cloud(np.vstack([dense, table]), CloudProcessing(table_removal="ransac"))
    assert ran[:, 2].min() > 0.001


def test_bad_input(wsg_model_gmm, wsg50, box):
    syn = _syn(wsg_model_gmm, wsg50)
    with pytest.raises(ValidationError, match="stream is empty"):
        syn.run([])
    bad = box.copy()
    bad[5] = np.nan
    with pytest.raises(ValidationError, match="NaN"):
        syn.update(bad)
    with pytest.raises(ValidationError, match="object points"):
        syn.update(box + [2.0, 0, 0])  # out of the workspace
    with pytest.raises(ValidationError, match=r"shape \(N, 3\)"):
        syn.update(np.zeros((10, 2)))
    with pytest.raises(ValidationError, match="no update"):
        _syn(wsg_model_gmm, wsg50).best()


@pytest.mark.sim
@pytest.mark.slow
def test_episodes_on_a_box_lift_it(tmp_path):
    """Four consecutive seeds on a moving 5 cm box: every episode converges on a grasp of
    the moved object and executes it, and at least half lift it (the WSG 50 online
    campaign, results/online_20x3, lifts 60%; these seeds lift 3 of 4 today)."""
    from mantra.eval.online_trial import run_online_episode

    runs = [run_online_episode("box_050_050_050", seed=seed, image_size=[320, 240],
                               path_length=0.03, max_updates=60,
                               picture=tmp_path / f"ep{seed}.png" if seed == 0 else None,
                               direction_deg=0.0) for seed in range(4)]
    for res in runs:
        assert res.converged and res.grasp is not None
        assert res.n_refreshes >= 2  # the object moved: the model was rebuilt
        assert res.execution and "lift_height_achieved" in res.execution
        assert res.rank_history[-1] == 0
        # the object moved 3 cm along x
        assert abs(res.object_path[-1, 0] - res.object_path[0, 0]) > 0.02
    assert (tmp_path / "ep0.png").stat().st_size > 0
    lifted = [r.success for r in runs]
    assert sum(lifted) >= 2, [r.reason for r in runs]
    for r in runs:  # a success rose at least half the 0.2 m lift, a failure says why
        if r.success:
            assert r.execution["lift_height_achieved"] >= 0.1
        else:
            assert r.reason


@pytest.mark.parametrize("name", ["campaign_online_20x3", "campaign_online_softhand_20x3",
                                  "campaign_online_moving_20x3",
                                  "campaign_online_moving_untracked_20x3"])
def test_online_campaign_configs(name):
    from pathlib import Path

    from mantra.eval.campaign import enumerate_tasks, load_campaign, resolve_trial_fn
    from mantra.eval.online_trial import online_grasp_trial

    spec = load_campaign(Path(__file__).parents[2] / "configs" / f"{name}.yaml")
    tasks = enumerate_tasks(spec)
    assert len({t.key.object for t in tasks}) >= 20 and len(tasks) >= 60
    assert resolve_trial_fn(spec.trial) is online_grasp_trial


def test_online_trial_rejects_unknown_settings():
    from mantra.eval.online_trial import run_online_episode

    with pytest.raises(ValidationError, match="unknown online-trial settings"):
        run_online_episode("mug", speeed=0.1)
    with pytest.raises(ValidationError, match="online trial: backend_params.*mimic_drive"):
        run_online_episode("mug", backend_params={"mimic_drive": "belt"})
    from mantra import registry

    class NoDefault(registry.get("hand", "kg3")):
        name = "kg3_no_default_test"
        default_demonstration = ""

    registry.add("hand", NoDefault)
    try:
        with pytest.raises(ValidationError, match="declares no default_demonstration"):
            run_online_episode("mug", hand="kg3_no_default_test")
    finally:
        registry.remove("hand", "kg3_no_default_test")


def test_cli_online_bad_object_is_one_line():
    from helpers import run_cli

    r = run_cli("grasp", "online", "--object", "no_such_object", "--hand", "softhand")
    assert r.returncode == 2 and "unknown object 'no_such_object'" in r.stderr
    assert "Traceback" not in r.stderr


def test_shift_refresh_moves_the_model_without_rescoring(wsg_model_gmm, wsg50, box):
    """A centroid-shift refresh moves the model and the queue (scores kept); the
    point-count rule, or shift_refresh="rebuild", rebuilds and re-scores."""
    c = box.mean(axis=0)
    moved = _yaw(box, 8.0, c) + [0.02, 0.01, 0.0]
    for mode in ("move", "rebuild"):
        syn = _syn(wsg_model_gmm, wsg50, rng=2, shift_refresh=mode)
        for _ in range(3):
            syn.update(box)
        ids = syn.queue.ids.copy()
        vals = dict(zip(ids.tolist(), syn.queue.scored.values.tolist(), strict=True))
        syn.refresh(process_cloud(moved, syn.processing), rebuild=syn.needs_rebuild(moved))
        assert syn.n_refreshes == 2
        now = dict(zip(syn.queue.ids.tolist(), syn.queue.scored.values.tolist(),
                       strict=True))
        same = [now[i] == vals[i] for i in ids.tolist() if i in now]
        if mode == "move":
            assert all(same) and len(same) == len(ids)
            # the model itself moved: a grasp's pose is the moved one, and the centroid
            # trigger compares with the moved model (no new refresh on the same cloud)
            assert not syn.needs_refresh(process_cloud(moved, syn.processing))
        else:
            assert not all(same)
    # a change of >= 50 points rebuilds even in move mode
    syn = _syn(wsg_model_gmm, wsg50, rng=2, shift_refresh="move")
    syn.update(box)
    order = np.argsort(box[:, 2])[::-1]
    assert syn.needs_rebuild(box[order[50:]]) and not syn.needs_rebuild(box + [0.01, 0, 0])


def test_cli_online_bad_shift_refresh_is_one_line():
    from helpers import run_cli

    r = run_cli("grasp", "online", "--object", "mug", "--shift-refresh", "teleport")
    assert r.returncode == 2 and "choose one of rebuild, move" in r.stderr
    assert "Traceback" not in r.stderr


def test_shift_refresh_default_is_the_hands():
    """An episode's refresh mode is its hand's declaration (``online_shift_refresh``) unless
    the settings name one."""
    from mantra import registry
    from mantra.eval.online_trial import _settings

    for name in ("softhand", "wsg50"):
        declared = registry.get("hand", name).online_shift_refresh
        assert _settings({"hand": name})[0]["shift_refresh"] == declared
        other = "rebuild" if declared == "move" else "move"
        assert _settings({"hand": name, "shift_refresh": other})[0]["shift_refresh"] == other
    # the knowledge is the hand's: an out-of-tree hand declares its own
    WSG = registry.get("hand", "wsg50")

    class MovingWSG(WSG):
        name = "wsg50_moving_test"
        online_shift_refresh = "move"
        default_demonstration = "wsg50_box_wide"

    registry.add("hand", MovingWSG)
    try:
        s = _settings({"hand": "wsg50_moving_test"})[0]
        assert s["shift_refresh"] == "move" and s["demonstration"] == "wsg50_box_wide"
    finally:
        registry.remove("hand", "wsg50_moving_test")


@pytest.mark.sim
@pytest.mark.slow
def test_softhand_episode_moves_its_model_and_executes():
    from mantra.eval.online_trial import run_online_episode

    res = run_online_episode("cylinder_030_090", seed=1, hand="softhand",
                             image_size=[320, 240], path_length=0.06, max_updates=60,
                             refresh_shift=0.01, direction_deg=0.0)
    assert res.converged and res.grasp is not None and res.execution
    assert res.refreshed.sum() >= 1 and res.rank_history[-1] == 0
    assert res.success, res.reason  # it lifts the cylinder it followed
    # the executed grasp is the converged one, moved with the object: near the object
    d = np.linalg.norm(res.grasp.wrist_pose[:2] - res.object_path[-1, :2])
    assert d < 0.15


@pytest.mark.sim
@pytest.mark.parametrize("bad", [{"speed": -0.05}, {"speed": float("nan")},
                                 {"path_length": -0.1}, {"camera_hz": 0}])
def test_moving_object_rejects_bad_motion(bad):
    import mantra
    from mantra.eval.online_trial import DEFAULTS, MovingObject
    from mantra.objects import get_object

    spec = get_object("box_050_050_050")
    backend = mantra.registry.create("backend", "pybullet", {})
    try:
        oid = backend.load_object(spec)
        with pytest.raises(ValidationError, match="speed|camera_hz"):
            MovingObject(backend, oid, spec, {**DEFAULTS, **bad}, np.random.default_rng(0))
        still = MovingObject(backend, oid, spec, {**DEFAULTS, "speed": 0.0},
                             np.random.default_rng(0))  # a static object: never moved
        assert not still.moving
    finally:
        backend.close()
