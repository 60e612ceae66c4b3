"""Campaign trials in 3-D: a store's trial re-sensed and drawn, and the report's links."""

import re

import pytest

from mantra.errors import ValidationError
from mantra.eval import ResultStore, load_campaign, run_campaign
from mantra.eval.report import build_report
from mantra.eval.trial_scene import pick_record, trial_scene_data

pytestmark = [pytest.mark.sim, pytest.mark.slow]
pytest.importorskip("viser")


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    path = tmp_path_factory.mktemp("camp") / "s.sqlite"
    spec = load_campaign({
        "campaign": "pages", "trial": "grasp",
        "methods": [{"name": "gmm", "params": {"density": "gmm"}}],
        "conditions": [{"name": "noise_no_opt", "params": {"noise": True, "optimise": False}}],
        "objects": ["box_050_050_050", "cylinder_030_090"], "trials": 1, "seed": 5,
        "executor": {"name": "local", "params": {"workers": 0}},
        "settings": {"n_candidates": 50, "hold_s": 0.5}})
    run_campaign(spec, path, progress=False)
    return path


def test_the_stored_trial_is_sensed_again_exactly(store):
    rec, spec = pick_record(store)
    assert rec.status == "ok", rec.error
    data = trial_scene_data(rec, spec)
    # the re-sensed cloud is the trial's own: same seed, same engine, same points
    assert len(data.cloud) == rec.metrics["n_points"] and not data.notes
    assert len(rec.metrics["pregrasp_pose"]) == 7 and data.hand.name == "wsg50"
    with pytest.raises(ValidationError, match="no trial 'x/y/z/0'"):
        pick_record(store, "x/y/z/0")


def test_report_links_each_object_to_its_trial_page(store, tmp_path):
    paths = build_report(store, tmp_path / "rep", trial_pages=True)
    html = paths["html"].read_text()
    links = re.findall(r'<a href="(trials/[^"]+\.html)">([^<]+)</a>', html)
    assert sorted(o for _h, o in links) == ["box_050_050_050", "cylinder_030_090"]
    client = tmp_path / "rep" / "trials" / "viser-client.js"
    assert client.is_file()
    for href, _o in links:
        page = (tmp_path / "rep" / href).read_text()
        assert '<script src="viser-client.js"></script>' in page
        assert len(page) < 2e6  # the client is shared, not copied into every page
    with ResultStore(store) as st:
        assert st.count() == 2  # reading the store for pages does not write to it
