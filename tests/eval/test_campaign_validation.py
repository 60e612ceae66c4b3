"""Campaign files are checked up front (issue 10): a typo is one ConfigError, not a store
full of failed trials; `mantra config validate` accepts campaign files."""

import pytest
import yaml

from helpers import ROOT, run_cli
from mantra.errors import ConfigError
from mantra.eval import load_campaign, run_campaign
from mantra.eval.campaign import enumerate_tasks, validate_tasks
from mantra.eval.grasp_trial import synthesis_config


def grasp_spec(method=None, condition=None, settings=None, objects=("box_050_050_050",)):
    return load_campaign({
        "campaign": "v", "trial": "grasp",
        "methods": [{"name": "m", "params": method or {"density": "gmm"}}],
        "conditions": [{"name": "c", "params": condition or {}}],
        "objects": list(objects), "settings": settings or {}})


@pytest.mark.parametrize("kw, match", [
    ({"settings": {"n_candidatez": 3}}, "n_candidatez"),
    ({"settings": {"n_candidates": 0}}, "n_candidates"),
    ({"settings": {"approach_axis": [0, 0, 0]}}, "approach_axis"),
    ({"settings": {"hand": "nohand"}}, "unknown hand 'nohand'"),
    ({"settings": {"backend": "nobackend"}}, "unknown backend"),
    ({"settings": {"demonstration": "nodemo"}}, "nodemo"),
    ({"method": {"density": "gmmx"}}, "unknown density 'gmmx'"),
    ({"method": {"density": "gmm", "density_params": {"bogus": 1}}}, "density_params.*bogus"),
    ({"method": {"density": "gmm", "query_density_params": {"n_components": 0}}},
     "query_density_params.*n_components"),
    ({"condition": {"noize": True}}, "noize"),
    ({"settings": {"experts": ["contact_query", "nosuchexpert"]}}, "nosuchexpert"),
    ({"settings": {"experts": [{"name": "contact_presence", "params": {"max_distance": 0}}]}},
     "max_distance"),
    ({"settings": {"experts": ["contact_query", "support_plane"], "support_plane": False}},
     "support_plane is false"),
    ({"settings": {"experts": []}}, "non-empty list"),
    ({"settings": {"backend_params": {"mimic_drive": "belt"}}}, "backend_params.*mimic_drive"),
    ({"method": {"density": "gmm", "backend_params": {"no_such": 1}}},
     "backend_params.*no_such: unknown parameter"),
    ({"settings": {"backend_params": [1]}}, "backend_params must be a mapping"),
    ({"method": {"density": "gmm", "closing": "gentle"}}, "closing must be one of"),
    ({"method": {"density": "gmm", "closing": "guarded"}},  # the WSG 50's jaws are geared
     "closing: guarded needs fingers that move independently"),
])
def test_bad_grasp_campaigns_rejected_before_running(tmp_path, kw, match):
    spec = grasp_spec(**kw)
    with pytest.raises(ConfigError, match=match):
        validate_tasks(spec, enumerate_tasks(spec))
    with pytest.raises(ConfigError, match=match):
        run_campaign(spec, tmp_path / "r.sqlite", progress=False)
    assert not (tmp_path / "r.sqlite").exists()


def test_duplicate_objects_rejected():
    with pytest.raises(ConfigError, match="repeated"):
        enumerate_tasks(grasp_spec(objects=("box_050_050_050", "box_050_050_050")))


def test_no_optimisation_is_ranking_only():
    cfg = synthesis_config({"close_to_contact": True, "n_iterations": 100}, optimise=False)
    assert cfg.n_iterations == 0 and cfg.close_to_contact is False
    assert synthesis_config({}, optimise=True).n_iterations == 100


def test_thesis_config_is_the_protocol():
    spec = load_campaign(ROOT / "configs" / "campaign_thesis_fig5_9.yaml")
    m = {x.name: x.params for x in spec.methods}
    assert m["gmm"]["query_density_params"] == {"n_components": 5}
    assert m["gmm"]["close_to_contact"] is False and m["kde"]["close_to_contact"] is False
    assert m["gmm_kq15"]["query_density_params"] == {"n_components": 15}
    s = spec.settings
    assert (s["n_candidates"], s["n_iterations"], s["keep_fraction"], s["feature_radius"],
            s["initial_temperature"], s["n_views"]) == (200, 100, 0.05, 0.01, 1.0, 4)
    assert spec.trials == 10 and spec.objects.limit == 60
    assert s["support_plane"] is False  # eq. 5.19's experts, no hard support plane
    tasks = enumerate_tasks(spec)
    validate_tasks(spec, tasks)
    assert len(tasks) == 3 * 4 * 60 * 10


def test_cli_config_validate_campaign(tmp_path):
    r = run_cli("config", "validate", str(ROOT / "configs" / "campaign_quick.yaml"))
    assert r.returncode == 0 and "valid campaign" in r.stdout, r.stderr
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump({"campaign": "x", "trial": "grasp",
                                 "methods": [{"name": "g", "params": {"density": "gmm"}}],
                                 "objects": ["not_an_object"]}))
    r = run_cli("config", "validate", str(f))
    assert r.returncode == 2 and "not_an_object" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_a_campaign_composes_its_product_of_experts():
    """settings.experts is the trial's product of experts (eq. 5.21): the table reaches
    every expert that takes one, a hard support plane joins unless support_plane is false,
    and an expert's own table height is kept."""
    from mantra.eval.grasp_trial import trial_experts
    from mantra.grasp.synthesis import default_experts

    assert trial_experts({}) == default_experts(0.0, True)
    assert trial_experts({"support_plane": False}) == default_experts(0.0, False)
    specs = trial_experts({"experts": ["contact_query", {"name": "collision"},
                                       {"name": "contact_presence", "params": {"at": "surface"}}]})
    assert specs == [
        {"name": "contact_query", "params": {}},
        {"name": "collision", "params": {"table_height": 0.0}},
        {"name": "contact_presence", "params": {"at": "surface"}},
        {"name": "support_plane", "params": {"table_height": 0.0}}]
    thesis = trial_experts({"experts": ["contact_query", "collision", "contact_presence"],
                            "support_plane": False, "table_height": 0.1})
    assert [s["name"] for s in thesis] == ["contact_query", "collision", "contact_presence"]
    assert thesis[1]["params"] == {"table_height": 0.1}
    own = trial_experts({"experts": [{"name": "support_plane",
                                      "params": {"table_height": -0.5, "reach_end": True}}]})
    assert own == [{"name": "support_plane", "params": {"table_height": -0.5, "reach_end": True}}]
