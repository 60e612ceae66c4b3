"""The active_grasp campaign trial: registration, config, and the report's Table 6.1 columns."""

from __future__ import annotations

from pathlib import Path

import pytest

from mantra.errors import ValidationError
from mantra.eval.campaign import TrialKey, TrialTask, load_campaign, resolve_trial_fn
from mantra.eval.report import build_report
from mantra.eval.store import ResultStore

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def test_trial_is_registered_and_the_table6_1_config_loads():
    from mantra.eval.active_grasp_trial import active_grasp_trial

    assert resolve_trial_fn("active_grasp") is active_grasp_trial
    spec = load_campaign(CONFIGS / "campaign_active_vision_table6_1.yaml")
    assert [m.name for m in spec.methods] == ["nbv", "random", "full"]
    assert {c.params["hand"] for c in spec.conditions} == {"dlr_hit2", "wsg50"}
    assert len(spec.objects) >= 14 and spec.trials >= 4


def test_the_arm_config_is_table6_1_with_the_arm():
    """The arm condition runs the floating hand's protocol, with only the arm added."""
    from mantra.eval.active_grasp_trial import episode_config

    floating = load_campaign(CONFIGS / "campaign_active_vision_table6_1.yaml")
    arm = load_campaign(CONFIGS / "campaign_active_vision_table6_1_arm.yaml")
    assert arm.methods == floating.methods and arm.conditions == floating.conditions
    assert arm.objects == floating.objects and arm.trials == floating.trials
    assert arm.seed == floating.seed
    extra = {k: v for k, v in arm.settings.items() if k not in floating.settings}
    assert {k: arm.settings[k] for k in floating.settings} == floating.settings
    assert extra["arm"] == "kuka_iiwa" and set(extra) <= {
        "arm", "arm_base", "arm_clip", "workspace_height"}
    assert episode_config(arm.settings).arm == "kuka_iiwa"
    assert episode_config(floating.settings).arm is None


def test_bad_settings_are_one_clear_error():
    from mantra.eval.active_grasp_trial import active_grasp_trial

    task = TrialTask(TrialKey("nbv", "c", "mug", 0), 0, {"strategy": "nbv"}, {},
                     {"voxel_size": 0}, "x")
    with pytest.raises(ValidationError, match="invalid active_grasp settings.*voxel_size"):
        active_grasp_trial(task)
    task = TrialTask(TrialKey("nbv", "c", "mug", 0), 0, {"strategy": "nbv"}, {},
                     {"backend_params": {"mimic_drive": "belt"}}, "x")
    with pytest.raises(ValidationError, match="backend_params of backend 'pybullet'.*"
                                              "mimic_drive"):
        active_grasp_trial(task)


def test_a_bad_expert_stops_the_campaign_before_any_episode(tmp_path):
    """An unknown expert in a method is one clear error naming the method, before any
    trial runs, and nothing is written."""
    from mantra.errors import ConfigError
    from mantra.eval.campaign import run_campaign

    spec = load_campaign({
        "campaign": "c", "trial": "active_grasp", "objects": ["mug"], "trials": 1,
        "methods": [{"name": "nbv", "params": {"strategy": "nbv"}},
                    {"name": "nbv_typo", "params": {"strategy": "nbv",
                                                    "experts": ["contact_qurey"]}}],
        "conditions": [{"name": "dlr_hit2", "params": {"hand": "dlr_hit2"}}]})
    store = tmp_path / "s.sqlite"
    with pytest.raises(ConfigError, match="nbv_typo.*unknown expert 'contact_qurey'"):
        run_campaign(spec, store)
    assert not store.exists()


def test_report_shows_the_trial_metrics(tmp_path):
    store = tmp_path / "s.sqlite"
    with ResultStore(store) as st:
        st.set_meta("campaign", "t")
        st.set_meta("spec", {"trial": "active_grasp", "methods": [{"name": "nbv"},
                                                                  {"name": "random"}]})
        for i, (m, ok, v1, p) in enumerate([("nbv", True, 2, 0.0), ("nbv", False, 4, 0.5),
                                            ("random", False, 3, 1.0)]):
            st.add(TrialKey(m, "wsg50", f"o{i}", 0), i, "ok", ok,
                   {"views_phase1": v1, "views_phase2": 1, "grasp_views": v1,
                    "collision_probability": p, "wall_phase1_s": 1.0}, None)
    md = Path(build_report(store, tmp_path / "r")["markdown"]).read_text()
    assert "## Trial metrics" in md
    row = next(ln for ln in md.splitlines() if ln.startswith("| nbv | wsg50 | 2 |"))
    assert "| 3 | 1 | 3 | 0.25 |" in row  # means of views_phase1, views_phase2, grasp_views, p


def test_the_per_hand_arm_configs_split_the_arm_campaign():
    """The two halves (and the DLR/HIT II's extra rows) are the arm campaign's trials:
    same seed, objects, trials and settings, one hand each."""
    whole = load_campaign(CONFIGS / "campaign_active_vision_table6_1_arm.yaml")
    for name, hand in (("dlr_hit2", "dlr_hit2"), ("wsg50", "wsg50"), ("dlr_hit2_more", "dlr_hit2")):
        half = load_campaign(CONFIGS / f"campaign_active_vision_table6_1_arm_{name}.yaml")
        assert (half.seed, half.objects, half.trials, half.settings) == (
            whole.seed, whole.objects, whole.trials, whole.settings), name
        assert [c.params["hand"] for c in half.conditions] == [hand]
        if name != "dlr_hit2_more":
            assert half.methods == whole.methods


def test_an_ungated_random_baseline_copies_the_gated_nbv_views(monkeypatch):
    """nbv_plan: the random episode runs without the gate, its view counts come from the
    nbv plan with it."""
    from mantra.eval import active_grasp_trial as t

    seen = {}

    def counts(object_id, cfg, seed, manifest=None):
        seen["plan"] = cfg
        return [(3, 1)]

    def episode(object_id, cfg, **kw):
        seen["episode"] = cfg
        return "ran"

    monkeypatch.setattr(t, "nbv_view_counts", counts)
    monkeypatch.setattr(t, "run_episode", episode)
    cfg = t.episode_config({"hand": "dlr_hit2"}, strategy="random", min_link_contacts=0,
                           nbv_plan={"min_link_contacts": 20})
    assert t.run_active_episode("mug", cfg, seed=3) == "ran"
    assert seen["plan"].min_link_contacts == 20 and seen["plan"].hand == "dlr_hit2"
    assert seen["episode"].min_link_contacts == 0
    assert seen["episode"].views_per_phase == [(3, 1)]
    # without nbv_plan the plan runs with the episode's own settings
    t.run_active_episode("mug", cfg.model_copy(update={"nbv_plan": {}}), seed=3)
    assert seen["plan"].min_link_contacts == 0
    for bad in ({"strategy": "nbv"}, {"min_link_contact": 1}):
        with pytest.raises(ValidationError, match="nbv_plan"):
            t.episode_config({}, strategy="random", nbv_plan=bad)
    with pytest.raises(ValidationError, match="min_link_contacts"):
        t.episode_config({}, strategy="random", nbv_plan={"min_link_contacts": -1})


def test_a_guarded_close_on_geared_jaws_stops_the_campaign(tmp_path):
    """closing: guarded on the WSG 50 (one belt drives both jaws) is one error naming the
    method, before any episode; the guarded DLR/HIT II config pairs with the anchored nbv."""
    from mantra.errors import ConfigError
    from mantra.eval.campaign import run_campaign

    spec = load_campaign({
        "campaign": "c", "trial": "active_grasp", "objects": ["mug"], "trials": 1,
        "methods": [{"name": "nbv_guarded", "params": {"strategy": "nbv",
                                                       "closing": "guarded"}}],
        "conditions": [{"name": "wsg50", "params": {"hand": "wsg50"}}]})
    store = tmp_path / "s.sqlite"
    with pytest.raises(ConfigError, match="nbv_guarded.*move independently"):
        run_campaign(spec, store)
    assert not store.exists()
    guarded = load_campaign(CONFIGS / "campaign_active_vision_table6_1_arm_dlr_hit2_guarded.yaml")
    anchor = load_campaign(CONFIGS / "campaign_active_vision_table6_1_arm_dlr_hit2_anchor.yaml")
    assert (guarded.seed, guarded.objects, guarded.trials, guarded.settings,
            guarded.conditions) == (anchor.seed, anchor.objects, anchor.trials,
                                    anchor.settings, anchor.conditions)
    assert [m.params for m in guarded.methods] == [{"strategy": "nbv", "closing": "guarded"}]


def test_the_torsion_config_pairs_with_the_anchored_campaign():
    """campaign_..._torsion.yaml differs from the anchored campaign by the objects'
    torsional friction alone (and runs nbv and random only), so its episodes pair by seed."""
    from mantra.eval.campaign import enumerate_tasks

    torsion = load_campaign(CONFIGS / "campaign_active_vision_table6_1_arm_dlr_hit2_torsion.yaml")
    anchor = load_campaign(CONFIGS / "campaign_active_vision_table6_1_arm_dlr_hit2_anchor.yaml")
    settings = dict(torsion.settings)
    assert settings.pop("backend_params") == {"torsional_friction": 0.005}
    assert (torsion.seed, torsion.objects, torsion.trials, settings, torsion.conditions) == (
        anchor.seed, anchor.objects, anchor.trials, anchor.settings, anchor.conditions)
    seeds = {(t.key.method, t.key.object, t.key.trial): t.seed for t in enumerate_tasks(anchor)}
    tasks = list(enumerate_tasks(torsion))
    assert {t.key.method for t in tasks} == {"nbv", "random"}
    assert all(seeds[(t.key.method, t.key.object, t.key.trial)] == t.seed for t in tasks)
