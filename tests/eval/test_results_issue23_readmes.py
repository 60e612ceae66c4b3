"""The headline numbers of issue 23's result READMEs recompute from their stores: success
counts and rates, the before-run they pair with, and the failure-phase tables."""

from __future__ import annotations

import json
import re
import sqlite3
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from helpers import sign_p

RESULTS = Path(__file__).resolve().parents[2] / "results"
PHASES = ("never_touched", "never_rose", "dropped_in_lift", "dropped_in_hold")


def _rows(path: Path, **where):
    con = sqlite3.connect(f"file:{path}?mode=ro&immutable=1", uri=True)
    try:
        rows = [dict(zip(("key", "method", "condition", "success", "metrics"), r, strict=True))
                for r in con.execute("select key, method, condition, success, metrics "
                                     "from trials where status = 'ok'")]
    finally:
        con.close()
    for r in rows:
        r["metrics"] = json.loads(r["metrics"])
    return [r for r in rows if all(r[k] == v for k, v in where.items())]


def _phases(rows):
    c = Counter()
    for r in rows:
        if r["success"]:
            continue
        c[r["metrics"].get("loss_phase") if "lift_height_achieved" in r["metrics"]
          else "nothing"] += 1
    return [c[p] for p in PHASES] + [c["nothing"]]


@pytest.mark.parametrize("folder, store, earlier", [
    ("offline_dlr_hit2", "offline_dlr_hit2.sqlite",
     ("before_c17d882", "reach_end_to_1_88e797d")),
    ("offline_softhand", "offline_softhand.sqlite",
     ("before_7a3d945", "reach_end_to_1_88e797d", "reach_end_to_half_bd4fe64"))])
def test_offline_readmes(folder, store, earlier):
    text = (RESULTS / folder / "README.md").read_text()
    rows = _rows(RESULTS / folder / store)
    k, n = sum(r["success"] for r in rows), len(rows)
    assert f"**{k} / {n} = {100 * k / n:.1f}%**" in text
    assert "| " + " | ".join(map(str, _phases(rows))) + " |" in text
    assert "## Differences from the thesis" in text
    now = {r["key"]: r["success"] for r in rows}
    for name in earlier:  # the table pairing this run with each earlier store, by seed
        old = {r["key"]: r["success"] for r in _rows(RESULTS / folder / f"{name}.sqlite")}
        assert old.keys() == now.keys()
        ko = sum(old.values())
        won = sum(1 for key in now if now[key] and not old[key])
        lost = sum(1 for key in now if old[key] and not now[key])
        assert (f"| `{name}` | {ko} / {n} = {100 * ko / n:.1f}% | {won} / {lost} |"
                in text), name


def test_online_softhand_readme():
    d = RESULTS / "online_softhand_20x3"
    text = " ".join((d / "README.md").read_text().split())  # line breaks as spaces
    new, old = _rows(d / "online_softhand_20x3.sqlite"), _rows(d / "before_issue23.sqlite")
    k, n = sum(r["success"] for r in new), len(new)
    assert f"**{k} / {n} = {100 * k / n:.1f}%**" in text
    ko = sum(r["success"] for r in old)
    assert f"{ko} / {len(old)} = {100 * ko / len(old):.1f}%" in text
    before = {r["key"]: r["success"] for r in old}
    won = sum(1 for r in new if r["success"] and not before[r["key"]])
    lost = sum(1 for r in new if not r["success"] and before[r["key"]])
    assert f"| {won} / {lost} |" in text
    ph = _phases(new)
    assert (f"{ph[0]} never touched it" in text and f"{ph[1]} touched it and never lifted"
            in text)
    # the variant with projected samples in every round, paired with this run by seed
    var = _rows(d / "online_project_samples_ec19c97.sqlite")
    now = {r["key"]: r["success"] for r in new}
    kv = sum(r["success"] for r in var)
    wv = sum(1 for r in var if r["success"] and not now[r["key"]])
    lv = sum(1 for r in var if not r["success"] and now[r["key"]])
    assert (f"lifted **{kv} / {len(var)} = {100 * kv / len(var):.1f}%**, won {wv} and lost "
            f"{lv}" in text)


@pytest.mark.parametrize("hand, title", [("dlr_hit2", "## DLR/HIT II"), ("wsg50", "## WSG 50")])
def test_table6_1_issue23_readme(hand, title):
    d = RESULTS / "active_vision_table6_1_issue23"
    text = (d / "README.md").read_text()
    section = text[text.index(title):]
    section = section[:section.index("\n## ", 3)]
    old = {r["key"]: r["success"]
           for r in _rows(RESULTS / "active_vision_table6_1" / "table6_1.sqlite", condition=hand)}
    first = {r["key"]: r["success"] for r in _rows(d / "first_c17d882.sqlite", condition=hand)}
    for strategy in ("nbv", "random", "full"):
        rows = _rows(d / "table6_1.sqlite", condition=hand, method=strategy)
        k, n = sum(r["success"] for r in rows), len(rows)
        line = next(ln for ln in section.splitlines() if ln.startswith(f"| {strategy} |"))
        assert f"{k}/{n} = " in line and f"{100 * k / n:.1f}%" in line, line
        for before in (old, first):  # the 506f4bf baseline, then the first issue-23 run
            ko = sum(before[r["key"]] for r in rows)
            won = sum(1 for r in rows if r["success"] and not before[r["key"]])
            lost = sum(1 for r in rows if not r["success"] and before[r["key"]])
            assert f"| {ko}/{n} = {100 * ko / n:.1f}% | {won} / {lost} |" in line, line
    if hand == "dlr_hit2":  # the failure-phase table
        for strategy in ("nbv", "random", "full"):
            rows = _rows(d / "table6_1.sqlite", condition=hand, method=strategy)
            failed = sum(not r["success"] for r in rows)
            assert (f"| {strategy} | {failed} | " + " | ".join(map(str, _phases(rows))) + " |"
                    in section)


# -- the rest of these READMEs' numbers (issue 25) ------------------------------------------

def _text(folder: str) -> str:
    return " ".join((RESULTS / folder / "README.md").read_text().split())


def _ci(rows) -> str:
    from collections import defaultdict

    from mantra.eval.stats import summarise_rates

    per = defaultdict(list)
    for r in rows:
        per[r["key"].split("/")[2]].append(bool(r["success"]))
    s = summarise_rates(per)
    return f"[{100 * s.ci[0]:.1f}, {100 * s.ci[1]:.1f}]"




def _paired(now, before):
    old = {r["key"]: r["success"] for r in before}
    return (sum(1 for r in now if r["success"] and not old[r["key"]]),
            sum(1 for r in now if not r["success"] and old[r["key"]]))


def _lifted(rows, obj):
    sub = [r for r in rows if r["key"].split("/")[2] == obj]
    return sum(r["success"] for r in sub), len(sub)


@pytest.mark.parametrize("folder, earlier", [("offline_dlr_hit2", "before_c17d882"),
                                             ("offline_softhand", "before_7a3d945")])
def test_offline_readmes_rest(folder, earlier):
    text = _text(folder)
    rows = _rows(RESULTS / folder / f"{folder}.sqlite")
    old = _rows(RESULTS / folder / f"{earlier}.sqlite")
    k, n = sum(r["success"] for r in rows), len(rows)
    assert f"= {100 * k / n:.1f}%** lifted and held, 95% CI over objects {_ci(rows)}" in text
    failed = [r for r in rows if not r["success"]]
    procedural = [r for r in failed if r["key"].split("/")[2].startswith("random_")]
    n_random = len({r["key"].split("/")[2] for r in rows if r["key"].split("/")[2].startswith("random_")})
    assert (f"{len(procedural)} of the {len(failed)} {'failures ' if 'softhand' in folder else ''}"
            f"are on the {n_random} procedural `random_*` meshes") in text
    won, lost = _paired(rows, old)
    ph = _phases(rows)
    assert all(r["metrics"]["n_grasps"] == 10 for r in rows)
    if folder == "offline_dlr_hit2":
        assert f"(sign test of {won} against {lost}: p = {sign_p(won, lost):.2f})" in text
        assert f"Most of the {won + lost} changed trials" in text
        grasps = [r["metrics"]["n_grasps"] for r in old]
        assert (f"With rejection alone a trial had {np.mean(grasps):.1f} grasps on average: fewer "
                f"than 10 in {sum(g < 10 for g in grasps)} of the {len(old)} trials, mostly on low "
                f"objects, and none in {'one' if grasps.count(0) == 1 else grasps.count(0)}. Now "
                "every trial has 10") in text
        # no trial executes nothing now; before, one trial of box_080_050_025 had no grasp
        none = [r["key"] for r in old if "lift_height_achieved" not in r["metrics"]]
        assert ph[4] == 0 and none == [r["key"] for r in old if r["metrics"]["n_grasps"] == 0]
        trial, obj = none[0].split("/")[3], none[0].split("/")[2]
        assert len(none) == 1 and f"before, trial {trial} of the 2.5 cm `{obj}` had no grasp" in text
        b0, b1 = (_lifted(old, o)[0] for o in ("box_080_050_025", "box_070_040_030"))
        a0, a1 = (_lifted(rows, o)[0] for o in ("box_080_050_025", "box_070_040_030"))
        assert f"`box_080_050_025` {b0} -> {a0} of 3, `box_070_040_030` {b1} -> {a1}" in text
        assert f"the lego still lifts {_lifted(rows, 'lego')[0]} of 3" in text
        assert f"never touched and never rose make {ph[0] + ph[1]} of {len(failed)}" in text
        var = _rows(RESULTS / folder / "reach_end_to_1_88e797d.sqlite")
        vw, vl = _paired(var, rows)
        assert f"It lifts the same {sum(r['success'] for r in var)} ({vl} won, {vw} lost)" in text
    else:
        assert f"({won} won, {lost} lost; sign test p = {sign_p(won, lost):.2f})" in text
        assert f"**The projection gains {k - sum(r['success'] for r in old)} grasps**" in text
        nothing = [r["key"] for r in old if "lift_height_achieved" not in r["metrics"]]
        assert all("lift_height_achieved" in r["metrics"] for r in rows if r["key"] in nothing)
        assert f"The {len(nothing)} trials that executed nothing before" in text
        assert (f"The jenga lifts {_lifted(rows, 'jenga')[0]} of 3 (was "
                f"{_lifted(old, 'jenga')[0]})") in text
        spheres = sum(_lifted(rows, o)[0] for o in ("sphere_015", "sphere_020"))
        assert f"`sphere_015` and `sphere_020` lift {spheres} of 6" in text
        assert f"rare** ({ph[2] + ph[3]} of {len(failed)})" in text
        half = _rows(RESULTS / folder / "reach_end_to_half_bd4fe64.sqlite")
        hw, hl = _paired(rows, half)
        assert f"{hw} / {hl} with at most halfway (p = {sign_p(hw, hl):.2f})" in text


def test_online_softhand_readme_rest():
    d = "online_softhand_20x3"
    text = _text(d)
    new, old = _rows(RESULTS / d / "online_softhand_20x3.sqlite"), _rows(RESULTS / d / "before_issue23.sqlite")
    k, n = sum(r["success"] for r in new), len(new)
    assert f"= {100 * k / n:.1f}%** lifted and held, 95% CI over objects {_ci(new)}." in text

    def converged(rows):
        return sum(bool(r["metrics"]["converged"]) for r in rows)

    def below(rows):  # the executed wrist below 3 cm: a grasp from below the table
        return sum(1 for r in rows if r["metrics"].get("wrist_pose")
                   and r["metrics"]["wrist_pose"][2] < 0.03)

    def knocked(rows):
        return sum(r["metrics"]["reason"].startswith("the object fell off the table") for r in rows)

    assert f"{converged(new)} / {n} episodes converged" in text
    assert f"| converged | {converged(old)} / {len(old)} | {converged(new)} / {n} |" in text
    assert (f"| executed grasps with the wrist below 3 cm (from below the table) | {below(old)} "
            f"| {below(new)} |") in text
    assert f"| objects knocked off the table | {knocked(old)} | {knocked(new)} |" in text
    assert not any(r["success"] for r in old if r["metrics"].get("wrist_pose")
                   and r["metrics"]["wrist_pose"][2] < 0.03)  # "and none of them lifted"
    assert f"Before, {below(old)} of the 60 executed grasps had the wrist below 3 cm" in text
    ph = _phases(new)
    assert (f"When the {n - k} failed episodes lost the object: {ph[0]} never touched it "
            f"(closed beside it), {ph[1]} touched it and never lifted it 2 cm, {ph[2]} dropped "
            f"it in the lift, {ph[3]} dropped it in the hold.") in text
    var = _rows(RESULTS / d / "online_project_samples_ec19c97.sqlite")
    vw, vl = _paired(var, new)
    from helpers import agrees

    assert agrees(sign_p(vw, vl), re.search(r"against this run \(sign test p = ([\d.]+)\)", text)[1])


def _metric_mean(rows, key):
    import math

    v = [float(r["metrics"][key]) for r in rows
         if isinstance(r["metrics"].get(key), (int, float)) and math.isfinite(r["metrics"][key])]
    return float(np.mean(v))


@pytest.mark.parametrize("hand, title", [("dlr_hit2", "## DLR/HIT II"), ("wsg50", "## WSG 50")])
def test_table6_1_issue23_readme_rest(hand, title):
    """The views, collision probability, safe reaches and wall time columns (the trial's
    wall time, trial_wall_s), and the episodes that executed nothing."""
    from helpers import agrees, markdown_table

    d = RESULTS / "active_vision_table6_1_issue23"
    raw = (d / "README.md").read_text()
    section = raw[raw.index(title):]
    section = section[:section.index("\n## ", 3)]
    rows = _rows(d / "table6_1.sqlite", condition=hand)
    table = markdown_table(section, "| strategy | success (now) |")
    assert [row[0] for row in table] == ["nbv", "random", "full"]
    for strategy, *_, p1, p2, planning, collision, safe, wall in table:
        sub = [r for r in rows if r["method"] == strategy]
        for key, printed in (("views_phase1", p1), ("views_phase2", p2), ("grasp_views", planning),
                             ("collision_probability", collision),
                             ("trial_wall_s", wall.removesuffix(" s"))):
            assert agrees(_metric_mean(sub, key), printed), (hand, strategy, key, printed)
        assert safe == f"{sum(bool(r['metrics']['safe']) for r in sub)}/{len(sub)}"
    text = " ".join(section.split())
    # the column is the trial's wall time: random's includes the nbv episode it plans first
    own = _metric_mean([r for r in rows if r["method"] == "random"], "wall_total_s")
    assert f"(its own clock, `wall_total_s`: {own:.1f} s)" in text
    nothing = {s: [r for r in rows if r["method"] == s and "lift_height_achieved" not in r["metrics"]]
               for s in ("nbv", "random")}
    assert f"Random's {len(nothing['random'])} episodes without an execution" in text
    if hand == "dlr_hit2":
        rate = {s: 100 * sum(r["success"] for r in rows if r["method"] == s) / 56
                for s in ("nbv", "random")}
        assert f"NBV is {rate['nbv'] - rate['random']:.1f} points above random" in text
        objs = Counter(r["key"].split("/")[2] for r in nothing["nbv"])
        assert objs == {"lego": 4, "jenga": 1}
        assert len(nothing["nbv"]) == 5
        assert "**NBV's five episodes without an execution** are the lego (4/4) and one jenga" in text
        assert all(r["metrics"]["grasps_without_contacts"] == 9 and
                   r["metrics"]["reason"] == "no grasp found in 9 views" for r in nothing["nbv"])
        assert "`grasps_without_contacts` is 9 in all five episodes" in text


def test_the_offline_guarded_close_replays_recompute():
    """results/offline_dlr_hit2/guarded_close/: the 180 plans replayed with each close on
    the same clean code; the table and the claim about the linear replay."""
    from helpers import markdown_table

    folder = RESULTS / "offline_dlr_hit2"
    runs = {}
    for close in ("linear", "guarded"):
        d = json.loads((folder / "guarded_close" / f"{close}_23e1e65.json").read_text())
        assert d["code_commit"][:7] == "23e1e65" and d["code_dirty"] is False
        assert d["closing"] == close and d["settle_max_s"] == 2.0 and d["method"] == "gmm"
        runs[close] = {(t["object"], t["trial"]): t for t in d["trials"]}
    lin, gua = runs["linear"], runs["guarded"]
    assert lin.keys() == gua.keys() and len(lin) == 180

    def ok(t, slip):
        return t["success"] and (not slip or t["slip"] <= 0.01)

    table = markdown_table((folder / "README.md").read_text(), "| close | lifted and held |")
    assert [r[0] for r in table] == ["linear (the thesis')", "guarded (mantra's)",
                                     "guarded against linear: won / lost"]
    cells = []
    for slip in (False, True):
        w = sum(ok(gua[k], slip) and not ok(lin[k], slip) for k in lin)
        lo = sum(ok(lin[k], slip) and not ok(gua[k], slip) for k in lin)
        cells.append(f"{w} / {lo} (p = {sign_p(w, lo):.2g})")
    assert table[0][1:] == [f"{sum(ok(t, s) for t in lin.values())} / 180" for s in (False, True)]
    assert table[1][1:] == [f"{sum(ok(t, s) for t in gua.values())} / 180" for s in (False, True)]
    assert table[2][1:] == cells
    text = " ".join((folder / "README.md").read_text().split())
    stored = sum(bool(t["stored_success"]) for t in lin.values())
    same = sum(bool(t["stored_success"]) == t["success"] for t in lin.values())
    assert (f"The linear replay lifts {sum(ok(t, False) for t in lin.values())} (the stored "
            f"{stored}:") in text
    assert f"gives the stored outcome in {same} of the 180" in text
    top = " ".join((RESULTS.parent / "README.md").read_text().split())
    assert (f"the guarded close lifts {sum(ok(t, False) for t in gua.values())} against "
            f"{sum(ok(t, False) for t in lin.values())} (`results/offline_dlr_hit2/`)") in top


def _replay_runs(folder, stem: str, commit: str, method: str) -> dict[float, dict]:
    runs = {}
    for v in (0.001, 0.005):
        d = json.loads((folder / "torsional_friction" / f"{stem}{v}_{commit}.json").read_text())
        assert d["code_commit"][:7] == commit and d["code_dirty"] is False
        assert d["backend_params"] == {"torsional_friction": v}
        assert d["settle_max_s"] == 2.0 and d["method"] == method and d["closing"] == "linear"
        runs[v] = {(t["object"], t["trial"]): t for t in d["trials"]}
    assert runs[0.001].keys() == runs[0.005].keys()
    return runs


def _paired_cells(base: dict, variant: dict) -> list[list[str]]:
    """The README rows of two replays of the same plans (trial key -> outcome): each
    one's lifted and within-1 cm counts, then the variant's won / lost against the base."""
    def ok(t, slip):
        return t["success"] and (not slip or t["slip"] <= 0.01)

    n = len(base)
    rows = [[f"{sum(ok(t, s) for t in r.values())} / {n}" for s in (False, True)]
            for r in (base, variant)]
    cells = []
    for slip in (False, True):
        w = sum(ok(variant[k], slip) and not ok(base[k], slip) for k in base)
        lo = sum(ok(base[k], slip) and not ok(variant[k], slip) for k in base)
        cells.append(f"{w} / {lo} (p = {sign_p(w, lo):.2g})")
    return [*rows, cells]


def test_the_offline_torsional_friction_replays_recompute():
    """results/offline_dlr_hit2/torsional_friction/: the 180 plans replayed with the
    objects' torsional friction at 0.001 m and 0.005 m on the same clean code."""
    from helpers import markdown_table

    folder = RESULTS / "offline_dlr_hit2"
    runs = _replay_runs(folder, "torsion_", "bf494bf", "gmm")
    assert len(runs[0.001]) == 180
    table = markdown_table((folder / "README.md").read_text(),
                           "| torsional friction | lifted and held |")
    assert [r[0] for r in table] == ["0.001 m (the default)", "0.005 m",
                                     "0.005 against 0.001: won / lost"]
    assert [r[1:] for r in table] == _paired_cells(runs[0.001], runs[0.005])
    lin = json.loads((folder / "guarded_close" / "linear_23e1e65.json").read_text())["trials"]
    assert all((runs[0.001][t["object"], t["trial"]]["success"], runs[0.001][t["object"], t["trial"]]["slip"])
               == (t["success"], t["slip"]) for t in lin)
    assert "(the same outcome and slip in all 180)" in " ".join((folder / "README.md").read_text().split())


def test_the_hands_torsional_friction_replays_recompute():
    """results/fig5_9_published_hands/torsional_friction/: the Robotiq's, the Allegro's and
    the WSG 50's stored plans replayed with each torsional friction."""
    from helpers import markdown_table

    folder = RESULTS / "fig5_9_published_hands"
    table = markdown_table((folder / "README.md").read_text(), "| plans | torsional friction |")
    runs = {"Robotiq, gmm": ("offmanifest_gmm_torsion_", "bf494bf", "gmm"),
            "Robotiq, kde": ("offmanifest_kde_torsion_", "bf494bf", "kde"),
            "Allegro, gmm": ("allegro_offmanifest_gmm_torsion_", "91e6bc0", "gmm"),
            "WSG 50, gmm": ("wsg50_fig5_9_gmm_trials0-1_torsion_", "91e6bc0", "gmm")}
    assert [r[:2] for r in table] == [
        [m, c] for m in runs for c in ("0.001 m (the default)", "0.005 m",
                                        "0.005 against 0.001: won / lost")]
    n_same, lost, won = 0, 0, 0
    for i, (name, (stem, commit, method)) in enumerate(runs.items()):
        r = _replay_runs(folder, stem, commit, method)
        assert len(r[0.001]) == 120
        assert [row[2:] for row in table[3 * i: 3 * i + 3]] == _paired_cells(r[0.001], r[0.005]), name
        if name.startswith("Robotiq"):
            n_same += sum(t["stored_success"] == t["success"] for t in r[0.001].values())
            hard, soft = r[0.001], r[0.005]
            won += sum(soft[k]["success"] and soft[k]["slip"] <= 0.01
                       and not (hard[k]["success"] and hard[k]["slip"] <= 0.01) for k in hard)
            lost += sum(hard[k]["success"] and hard[k]["slip"] <= 0.01
                        and not (soft[k]["success"] and soft[k]["slip"] <= 0.01) for k in hard)
    text = " ".join((folder / "README.md").read_text().split())
    assert f"the 0.001 m replays give the stored outcome in all {n_same};" in text
    assert n_same == 240
    assert (f"within 1 cm, {won} won / {lost} lost over both methods, p = "
            f"{sign_p(won, lost):.2g})") in text
    wsg = json.loads((folder / "torsional_friction" /
                      "wsg50_fig5_9_gmm_trials0-1_torsion_0.001_91e6bc0.json").read_text())
    assert wsg["conditions"] == ["noise_opt"] and wsg["store"].endswith("fig5_9/fig5_9.sqlite")
    assert sorted({t["trial"] for t in wsg["trials"]}) == [0, 1]


def test_the_allegro_guarded_close_replays_recompute():
    """results/fig5_9_published_hands/guarded_close/: the Allegro's off-manifest plans
    replayed with each close on the same clean code."""
    from helpers import markdown_table

    folder = RESULTS / "fig5_9_published_hands"
    runs = {}
    for close in ("linear", "guarded"):
        d = json.loads((folder / "guarded_close" /
                        f"allegro_offmanifest_gmm_{close}_dbcd773.json").read_text())
        assert d["code_commit"][:7] == "dbcd773" and d["code_dirty"] is False
        assert d["closing"] == close and d["settle_max_s"] == 2.0 and d["method"] == "gmm"
        assert d["store"].endswith("fig5_9_allegro_offmanifest_7109398.sqlite")
        runs[close] = {(t["object"], t["trial"]): t for t in d["trials"]}
    lin, gua = runs["linear"], runs["guarded"]
    assert lin.keys() == gua.keys() and len(lin) == 120
    table = markdown_table((folder / "README.md").read_text(), "| Allegro close |")
    assert [r[0] for r in table] == ["linear (the thesis')", "guarded (mantra's)",
                                     "guarded against linear: won / lost"]
    assert [r[1:] for r in table] == _paired_cells(lin, gua)
    same = sum(t["stored_success"] == t["success"] for t in lin.values())
    text = " ".join((folder / "README.md").read_text().split())
    assert f"The linear replay gives the stored outcome in {same} of the 120." in text
