"""The thesis grasping campaign on a few objects: the CI profile of issue 6."""

import json

import pytest
import yaml

from helpers import ROOT, run_cli
from mantra.eval import ResultStore, load_campaign, run_campaign

pytestmark = pytest.mark.sim


def test_quick_profile_runs_and_reports(tmp_path):
    store = tmp_path / "quick.sqlite"
    r = run_cli("campaign", "run", str(ROOT / "configs" / "campaign_quick.yaml"),
                "--store", str(store), "--no-progress")
    assert r.returncode == 0, r.stderr
    with ResultStore(store) as s:
        recs = s.records()
    assert len(recs) == 6 and all(x.status == "ok" for x in recs), [x.error for x in recs]
    assert sum(x.success for x in recs) >= 3  # the protocol's grasps mostly hold
    for x in recs:
        assert {"time_sensing_s", "time_query_density_s", "time_sampling_ranking_s",
                "time_optimisation_s", "time_contact_closure_s",
                "time_execution_s"} <= set(x.metrics)
        assert x.metrics["worker_peak_rss_bytes"] < 2 * 2**30
        # what was executed, for the trial's 3-D page
        assert len(x.metrics["pregrasp_pose"]) == 7 and len(x.metrics["grasp_joints"]) == 2
        assert len(x.metrics["pregrasp_joints"]) == 2
    r = run_cli("campaign", "report", str(store), "--out", str(tmp_path / "rep"))
    assert r.returncode == 0, r.stderr
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "| gmm | noise_opt |" in md and "Grasp synthesis runtime (Fig. 5.11)" in md


def test_bad_objects_are_recorded_as_failed_trials(tmp_path):
    src = yaml.safe_load((ROOT / "framework" / "data" / "objects" / "manifest.yaml")
                         .read_text())
    good = next(o for o in src["objects"] if o["id"] == "box_050_050_050")
    good["path"] = str(ROOT / "framework" / "data" / "objects" /
                       good["path"].split(":", 1)[1])
    geomless = tmp_path / "nogeom.urdf"
    geomless.write_text('<robot name="g"><link name="base"><inertial><mass value="0.1"/>'
                        '<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>'
                        '</inertial></link></robot>')
    missing = dict(good, id="missing", path=str(tmp_path / "nowhere.urdf"))
    nogeom = dict(good, id="nogeom", path=str(geomless))
    manifest = tmp_path / "manifest.yaml"
    manifest.write_text(yaml.safe_dump({"version": 1, "objects": [good, missing, nogeom]}))
    spec = load_campaign({
        "campaign": "bad_objects", "trial": "grasp",
        "methods": [{"name": "gmm", "params": {"density": "gmm"}}],
        "conditions": [{"name": "clean_no_opt", "params": {"noise": False, "optimise": False}}],
        "objects": {"manifest": str(manifest)}, "trials": 1,
        "executor": {"name": "local", "params": {"workers": 0}},
        "settings": {"n_candidates": 50, "hold_s": 0.5}})
    s = run_campaign(spec, tmp_path / "r.sqlite", progress=False)
    assert s.ran == 3 and s.failed == 2
    with ResultStore(tmp_path / "r.sqlite") as st:
        rec = {r.object: r for r in st.records()}
    assert rec["box_050_050_050"].status == "ok"
    assert rec["missing"].status == "failed" and "does not exist" in rec["missing"].error
    assert rec["nogeom"].status == "failed" and "collision" in rec["nogeom"].error
    json.dumps([r.metrics for r in rec.values()])  # metrics stay JSON
