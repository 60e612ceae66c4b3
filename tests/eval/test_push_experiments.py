"""Experiments 3 and 4 as a campaign on the friction-patch world: the trial, the table,
the pairing and the figures, with the synthetic model (no training)."""

from __future__ import annotations

import json

import pytest

from mantra.control.friction_patch import FrictionPatchWorld
from mantra.control.patch_experiments import (
    controller_dynamics,
    lesion_measures,
    run_experiment3,
    thesis_mppi,
)
from mantra.errors import MantraError
from mantra.eval.campaign import load_campaign, run_campaign
from mantra.eval.push_experiments import experiments_table, paired

WORLD = {"patch_centre": [0.3, 0.0], "patch_radius": 0.1, "push_length": 0.03}


def _spec(methods, trials=2):
    return load_campaign({
        "campaign": "exp34_test", "trial": "push_experiment",
        "methods": methods, "objects": ["box_070_040_030"], "trials": trials, "seed": 3,
        "executor": {"name": "local", "params": {"workers": 1}},
        "settings": {"world": WORLD, "task": {"max_pushes": 200, "tol": 0.03}}})


def test_the_synthetic_map_is_high_over_the_patch_and_gamma_steers_around_it():
    world = FrictionPatchWorld(**WORLD, seed=0)
    dyn = controller_dynamics("synthetic", world)
    m = lesion_measures(dyn, world)
    assert m["ratio_in_out"] > 5 and m["fraction_out_below_in"] == 1.0
    straight = run_experiment3(dyn, FrictionPatchWorld(**WORLD, seed=0), thesis_mppi(0.0, 0),
                               gamma_pushes=150, max_pushes=200, tol=0.03)
    around = run_experiment3(dyn, FrictionPatchWorld(**WORLD, seed=0), thesis_mppi(115.0, 0),
                             gamma_pushes=150, max_pushes=200, tol=0.03)
    assert straight.reached and around.reached
    on = world.on_patch
    assert on(straight.states).any() and not on(around.states).any()
    # off the patch a push through the centre never turns the box
    assert around.states[-1, 2] == pytest.approx(0.0, abs=1e-9)


def test_the_campaign_pairs_by_trial_and_the_table_reads_the_store(tmp_path):
    spec = _spec([
        {"name": "g0", "params": {"experiment": 3, "model": "synthetic", "gamma": 0.0}},
        {"name": "g115", "params": {"experiment": 3, "model": "synthetic", "gamma": 115.0}},
        {"name": "alg15", "params": {"experiment": 4, "model": "synthetic", "beta": 0.1}}])
    s = run_campaign(spec, tmp_path / "s.sqlite", progress=False)
    assert (s.ran, s.failed) == (6, 0)
    data = experiments_table(tmp_path / "s.sqlite", tmp_path / "out",
                             [("g115", "g0"), ("alg15", "g0")])
    rows = {r["method"]: r for r in data["rows"]}
    assert set(rows) == {"g0", "g115", "alg15"} and all(r["trials"] == 2 for r in rows.values())
    assert rows["g0"]["fraction_in_lesion"]["mean"] > 0.1
    assert rows["g115"]["fraction_in_lesion"]["mean"] == 0.0
    assert rows["g115"]["path_length"]["mean"] > rows["g0"]["path_length"]["mean"]
    comp = {(c["a"], c["metric"]): c for c in data["comparisons"]}
    assert comp[("g115", "fraction_in_lesion")]["won"] == 2
    assert comp[("g115", "reached_pose")]["higher_wins"]
    md = (tmp_path / "out" / "experiments3_4.md").read_text()
    assert "| g115 | 3 | 2 |" in md and "sign test p" in md
    assert json.loads((tmp_path / "out" / "experiments3_4.json").read_text())["rows"]
    pngs = sorted(p.name for p in (tmp_path / "out").glob("*.png"))
    assert pngs == ["fig7_5_g115.png", "fig7_6_alg15.png"]


def test_paired_counts_wins_losses_and_ties():
    class R:
        def __init__(self, trial, v):
            self.trial, self.metrics = trial, {"x": v}

    a = [R(0, 1.0), R(1, 2.0), R(2, 3.0), R(3, 0.0)]
    b = [R(0, 2.0), R(1, 2.0), R(2, 1.0), R(3, 5.0)]
    c = paired(a, b, "x")
    assert (c["won"], c["lost"], c["ties"], c["pairs"]) == (2, 1, 1, 4)
    c = paired(a, b, "x", higher_wins=True)
    assert (c["won"], c["lost"]) == (1, 2)
    assert 0 < c["p"] <= 1


def test_a_method_needs_exactly_one_model(tmp_path):
    spec = _spec([{"name": "bad", "params": {"experiment": 3}}], trials=1)
    s = run_campaign(spec, tmp_path / "s.sqlite", progress=False)
    assert s.failed == 1
    from mantra.eval.store import ResultStore

    with ResultStore(tmp_path / "s.sqlite") as st:
        rec = st.records()[0]
    assert rec.status != "ok" and "model_file" in (rec.error or "")
    with pytest.raises(MantraError, match="no push_experiment trials"):
        experiments_table(tmp_path / "s.sqlite", tmp_path / "out")
