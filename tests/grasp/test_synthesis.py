import json

import numpy as np
import pytest

import mantra
from mantra.errors import ValidationError
from mantra.geometry.primitives import box_cloud, cylinder_cloud, sphere_cloud
from mantra.grasp import (
    OnlineSynthesizer,
    ProductOfExperts,
    SynthesisConfig,
    as_object_model,
    bundled_demo,
    learn,
    save_grasps,
    synthesize,
)
from mantra.interfaces.expert import ExpertContext, GraspBatch

SHAPES = {
    "box": lambda: box_cloud((0.06, 0.05, 0.10), rng=3),
    "cylinder": lambda: cylinder_cloud(0.03, 0.12, rng=4),
    "sphere": lambda: sphere_cloud(0.035, rng=5),
}


@pytest.fixture(scope="module")
def objects():
    return {k: as_object_model(*f()[:1], normals=f()[1]) for k, f in SHAPES.items()}


@pytest.mark.parametrize("shape", list(SHAPES))
def test_best_grasp_touches_without_penetrating(shape, objects, wsg50, wsg_model_gmm,
                                                 min_distances):
    om = objects[shape]
    grasps = synthesize(wsg_model_gmm, om, wsg50, rng=0)
    assert 1 <= len(grasps) <= 10
    vals = [g.log_value for g in grasps]
    assert vals == sorted(vals, reverse=True)
    best = grasps[0]
    d = min_distances(wsg50, best, om.points, wsg_model_gmm.links)
    # the WSG 50's jaws are coupled (one DoA): closing stops when the first jaw touches
    # (within a few mm); the other may be off by the wrist's centring error, which the
    # squeeze takes up in execution. (Moving the jaws independently, an earlier version
    # put both within 4 mm at configurations the gripper cannot reach.)
    assert min(d.values()) < 0.004 and max(d.values()) < 0.012, d
    assert wsg50.coupling_residual(best.joints)[0] < 1e-9
    col = mantra.registry.create("expert", "collision", {"n_per_link": 300})
    ctx = ExpertContext(hand=wsg50, object_model=om)
    pen = col.penetration(GraspBatch(best.wrist_pose[None], best.joints[None]), ctx)
    assert pen.max() < 0.002, pen  # no penetration beyond sampling resolution
    assert set(best.expert_log_values) == {"contact_query", "hand_configuration", "collision",
                                           "support_plane"}
    assert np.isclose(sum(best.expert_log_values.values()), best.log_value)


def test_same_seed_same_grasps(objects, wsg50, wsg_model_gmm):
    cfg = {"n_candidates": 60, "n_iterations": 15, "keep_fraction": 0.1}
    a = synthesize(wsg_model_gmm, objects["box"], wsg50, config=cfg, rng=7)
    b = synthesize(wsg_model_gmm, objects["box"], wsg50, config=cfg, rng=7)
    c = synthesize(wsg_model_gmm, objects["box"], wsg50, config=cfg, rng=8)
    assert [g.to_dict() for g in a] == [g.to_dict() for g in b]
    assert not np.allclose(a[0].wrist_pose, c[0].wrist_pose)


def test_final_experts_score_the_results_only_and_rank_them_again(objects, wsg50,
                                                                  wsg_model_gmm):
    """``final_experts`` leave Alg. 7 as it was (the same samples, chains and grasps, with
    the same seed) and add their log-values to the results, which are ranked again."""
    cfg = {"n_candidates": 60, "n_iterations": 15, "keep_fraction": 0.2}
    fc = {"name": "force_closure", "params": {"kappa": 100.0, "target": 0.01}}
    timings: dict[str, float] = {}
    a = synthesize(wsg_model_gmm, objects["box"], wsg50, config=cfg, rng=7)
    b = synthesize(wsg_model_gmm, objects["box"], wsg50, config={**cfg, "final_experts": [fc]},
                   rng=7, timings=timings)
    key = lambda g: (tuple(np.round(g.wrist_pose, 9)), tuple(np.round(g.joints, 9)))  # noqa: E731
    before = {key(g): g for g in a}
    assert {key(g) for g in b} == set(before)  # the same grasps ...
    ctx = ExpertContext(hand=wsg50, object_model=objects["box"])
    expert = mantra.registry.create("expert", "force_closure", fc["params"])
    for g in b:  # ... each with the final expert's log-value added
        v = float(expert.log_value(GraspBatch(g.wrist_pose[None], g.joints[None]), ctx)[0])
        assert g.expert_log_values["force_closure"] == pytest.approx(v)
        assert g.log_value == pytest.approx(before[key(g)].log_value + v)
        assert "force_closure" not in before[key(g)].expert_log_values
    vals = [g.log_value for g in b]
    assert vals == sorted(vals, reverse=True) and timings["final_experts_s"] > 0
    with pytest.raises(Exception, match="final_experts.*no_such"):
        SynthesisConfig(final_experts=["no_such"])
    with pytest.raises(Exception, match="final_experts.*kappa"):
        SynthesisConfig(final_experts=[{"name": "force_closure", "params": {"kappa": -1}}])


def test_hard_expert_rejects_everything_out_of_reach(objects, wsg50, wsg_model_gmm):
    pytest.importorskip("pybullet_data")
    cfg = {"n_candidates": 40, "n_iterations": 3, "keep_fraction": 0.1}
    far = {"name": "kinematic_feasibility", "params": {"base_pose": [20.0, 0, 0, 0, 0, 0, 1]}}
    experts = ["contact_query", "hand_configuration", "collision", far]
    assert synthesize(wsg_model_gmm, objects["box"], wsg50, experts, cfg, rng=0) == []
    near = dict(far, params={"base_pose": [-0.55, 0, 0, 0, 0, 0, 1]})
    got = synthesize(wsg_model_gmm, objects["box"], wsg50,
                     ["contact_query", "hand_configuration", "collision", near], cfg, rng=0)
    assert got and all(g.expert_log_values["kinematic_feasibility"] == 0.0 for g in got)


def test_sampling_rounds_run_alg7_again_only_while_everything_is_rejected(
        objects, wsg50, wsg_model_gmm, monkeypatch):
    """Beyond the thesis: with sampling_rounds > 1, Alg. 7 runs again on fresh samples while
    a hard expert rejects every grasp, and stops at the first round that accepts one."""
    pytest.importorskip("pybullet_data")
    import mantra.grasp.synthesis as syn

    cfg = {"n_candidates": 40, "n_iterations": 3, "keep_fraction": 0.1, "sampling_rounds": 3}
    far = {"name": "kinematic_feasibility", "params": {"base_pose": [20.0, 0, 0, 0, 0, 0, 1]}}
    t: dict = {}
    assert synthesize(wsg_model_gmm, objects["box"], wsg50,
                      ["contact_query", "hand_configuration", "collision", far], cfg, rng=0,
                      timings=t) == []
    assert t["sampling_rounds"] == 3.0
    t1: dict = {}
    got = synthesize(wsg_model_gmm, objects["box"], wsg50, config=cfg, rng=0, timings=t1)
    assert got and t1["sampling_rounds"] == 1.0
    # one round that finds a grasp: the same grasps as without rounds
    once = synthesize(wsg_model_gmm, objects["box"], wsg50,
                      config=dict(cfg, sampling_rounds=1), rng=0, timings=(t2 := {}))
    assert [g.to_dict() for g in got] == [g.to_dict() for g in once]
    assert "sampling_rounds" not in t2
    # the first two rounds reject everything, the third does not
    real = syn._offline_round
    calls = []

    def fake(query, poe, context, config, rng, timings=None):
        out = real(query, poe, context, config, rng, timings)
        calls.append(1)
        if len(calls) < 3:
            out = syn.ScoredGrasps(out.grasps, np.full(len(out.values), -np.inf), out.per_expert)
        return out

    monkeypatch.setattr(syn, "_offline_round", fake)
    t3: dict = {}
    got = synthesize(wsg_model_gmm, objects["box"], wsg50, config=dict(cfg, sampling_rounds=5),
                     rng=0, timings=t3)
    assert got and len(calls) == 3 and t3["sampling_rounds"] == 3.0


def test_product_of_experts_runs_hard_experts_last_on_survivors(objects, wsg50, wsg_model_gmm):
    from mantra.grasp import fit_query_densities, sample_grasps

    q = fit_query_densities(wsg_model_gmm, objects["box"], 100, 0)
    ctx = ExpertContext(hand=wsg50, object_model=objects["box"], query=q)
    H = sample_grasps(q, wsg50, 12, 0)
    poe = ProductOfExperts(["collision", "axis_alignment", "collision"])
    total, per = poe.evaluate(H, ctx)
    assert list(per) == ["collision", "axis_alignment", "collision#2"]
    np.testing.assert_allclose(total, sum(per.values()))
    with pytest.raises(ValidationError, match="cannot build an expert"):
        ProductOfExperts([3])


def test_several_models_ranked_together(objects, wsg50, wsg_model_gmm, wsg_model_kde):
    cfg = {"n_candidates": 40, "n_iterations": 10, "keep_fraction": 0.25, "n_results": 30}
    wide = learn(bundled_demo("wsg50_box_wide"), "gmm")
    got = synthesize([wsg_model_gmm, wide, wsg_model_kde], objects["box"], wsg50, config=cfg,
                     rng=0)
    assert {g.model_index for g in got} == {0, 1, 2}
    assert [g.log_value for g in got] == sorted((g.log_value for g in got), reverse=True)
    kg3 = learn(bundled_demo("kg3_cylinder"), "gmm")
    with pytest.raises(ValidationError, match="same hand"):
        synthesize([wsg_model_gmm, kg3], objects["cylinder"])


def test_output_json_and_trajectory(tmp_path, objects, wsg50, wsg_model_gmm):
    cfg = SynthesisConfig(n_candidates=30, n_iterations=5, keep_fraction=0.2)
    got = synthesize(wsg_model_gmm, objects["sphere"], "wsg50", config=cfg, rng=1)
    g = got[0]
    assert g.trajectory.shape == (3, 7)
    np.testing.assert_allclose(g.trajectory[1], g.wrist_pose)
    assert g.trajectory[2, 2] == pytest.approx(g.wrist_pose[2] + cfg.lift_height)
    # the pre-grasp is retreated against the approach axis (hand +z)
    from mantra.geometry import se3

    back = se3.transform_points(se3.inverse(g.wrist_pose), g.trajectory[0, :3])
    np.testing.assert_allclose(back, [0, 0, -cfg.pregrasp_distance], atol=1e-9)
    p = save_grasps(tmp_path / "grasps.json", got, {"object": "sphere"})
    doc = json.loads(p.read_text())
    assert doc["object"] == "sphere" and len(doc["grasps"]) == len(got)
    assert set(doc["grasps"][0]["trajectory"]) == {"pregrasp", "grasp", "lift"}
    assert doc["grasps"][0]["expert_log_values"]["collision"] <= 0


def test_png(tmp_path, objects, wsg50, wsg_model_gmm):
    pytest.importorskip("matplotlib")
    from mantra.grasp import plot_grasps

    cfg = {"n_candidates": 30, "n_iterations": 3, "keep_fraction": 0.2}
    got = synthesize(wsg_model_gmm, objects["box"], wsg50, config=cfg, rng=0)
    p = plot_grasps(tmp_path / "g.png", objects["box"], wsg_model_gmm, got, wsg50)
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_online_synthesis_converges_and_refreshes_only_on_change(objects, wsg50,
                                                                 wsg_model_gmm):
    P, N = SHAPES["box"]()
    cfg = {"n_query_samples": 100, "samples_per_link": 10, "queue_size": 20}
    online = OnlineSynthesizer(wsg_model_gmm, wsg50, config=cfg, rng=0)
    got = online.run(iter([(P, N)] * 3))  # a static scene, the stream re-used when it ends
    assert got is not None and online.rounds >= 10 and online.top_count >= 10
    assert online.n_refreshes == 1
    online.step((P[:-10], N[:-10]))  # 10 points fewer: same object model
    assert online.n_refreshes == 1
    online.step((P[:-60], N[:-60]))  # 60 points fewer: rebuilt
    assert online.n_refreshes == 2
    assert np.isfinite(online.best().log_value)


def test_config_from_pipeline_settings():
    from mantra.config import DensitySpec, ExpertSpec
    from mantra.grasp.pipeline import GraspPipeline
    from mantra.grasp.synthesis import build_experts

    p = GraspPipeline(pipeline="grasp", hand={"name": "wsg50"},
                      query_density=DensitySpec(name="kde"))
    cfg = p.synthesis_config()
    assert (cfg.n_candidates, cfg.n_iterations, cfg.n_results) == (200, 100, 10)
    assert cfg.selection_steps == [0] and cfg.keep_fraction == pytest.approx(10 / 200)
    assert cfg.query_density == "kde" and cfg.n_query_samples == 300
    cfg3 = GraspPipeline(pipeline="grasp", hand={"name": "wsg50"},
                         synthesis={"selection_steps": [0, 30, 60], "n_iterations": 90}
                         ).synthesis_config()
    assert cfg3.selection_steps == [0, 30, 60] and cfg3.query_density is None
    with pytest.raises(ValueError, match="top-level 'query_density"):
        GraspPipeline(pipeline="grasp", hand={"name": "wsg50"},
                      synthesis={"query_density": "kde"})
    ex = build_experts([ExpertSpec(name="collision", params={"penalty": 10.0})])
    assert ex[0].name == "collision" and ex[0].params.penalty == 10.0
    assert [e.name for e in build_experts([])] == ["contact_query", "hand_configuration",
                                                   "collision", "support_plane"]


@pytest.mark.parametrize("name", ["grasp_wsg50_box", "grasp_multi_demo"])
def test_bundled_configs_validate(name):
    from pathlib import Path

    from mantra.grasp.synthesis import build_experts

    root = Path(__file__).resolve().parents[2]
    p = mantra.load_pipeline(root / "configs" / f"{name}.yaml")
    assert p.synthesis_config().n_candidates == 200
    assert build_experts(p.experts)
    from mantra.grasp.demonstration import demonstration_path as demo_path

    for d in p.demonstrations:  # bundled names or files relative to the config
        assert Path(demo_path(d)).is_file()


def test_config_paths_are_relative_to_the_config_file(tmp_path, monkeypatch):
    """A config names its demonstration beside itself; loaded from another folder."""
    import shutil

    from mantra.grasp.demonstration import demonstration_path as demo_path

    d = tmp_path / "cfgs"
    d.mkdir()
    shutil.copy(demo_path("wsg50_box"), d / "my_demo.yaml")
    (d / "g.yaml").write_text("pipeline: grasp\nhand: {name: wsg50}\n"
                              "demonstrations: [my_demo.yaml, wsg50_box]\n")
    monkeypatch.chdir(tmp_path.parent)
    p = mantra.load_pipeline(d / "g.yaml")
    assert p.demonstrations == [str(d / "my_demo.yaml"), "wsg50_box"]


def test_synthesize_from_a_cloud_file(tmp_path, wsg50, wsg_model_gmm):
    P, N = SHAPES["cylinder"]()
    np.savez(tmp_path / "cyl.npz", points=P, normals=N)
    got = synthesize(wsg_model_gmm, tmp_path / "cyl.npz", wsg50,
                     config={"n_candidates": 30, "n_iterations": 3, "keep_fraction": 0.2})
    assert got and np.isfinite(got[0].log_value)
