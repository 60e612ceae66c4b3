"""The headline numbers of the index, results/README.md, recompute from the stores of the
folders it describes, one test per folder entry."""

from __future__ import annotations

from collections import defaultdict
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers import object_ci, sign_p, store_rows
from mantra.eval.stats import paired_tests

RESULTS = Path(__file__).resolve().parents[2] / "results"
MANIFEST = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"


def _entry(folder: str) -> str:
    """The bullet of results/README.md about ``folder``, line breaks as spaces."""
    text = (RESULTS / "README.md").read_text()
    entry = text.split(f"\n- `{folder}/`", 1)[1].split("\n- `", 1)[0]
    return " ".join(entry.split())


@cache
def _store(path: str) -> tuple[dict, ...]:
    return tuple(store_rows(RESULTS / path))  # read once per module: fig5_9's has 7,200


@cache
def _height() -> dict[str, float]:
    return {o["id"]: o["extents"][2] for o in yaml.safe_load(MANIFEST.read_text())["objects"]}


def _rows(path: str, **where) -> list[dict]:
    rows = [r for r in _store(path) if all(r[k] == v for k, v in where.items())]
    assert rows, (path, where)
    return rows


def _pct(rows: list[dict]) -> str:
    return f"{100 * sum(r['success'] for r in rows) / len(rows):.1f}%"




def _key(r: dict) -> tuple:
    return (r["object"], r["trial"])


def _won_lost(rows: list[dict], base: list[dict]) -> tuple[int, int]:
    b = {_key(r): r["success"] for r in base}
    assert {_key(r) for r in rows} <= b.keys()
    return (sum(1 for r in rows if r["success"] and not b[_key(r)]),
            sum(1 for r in rows if not r["success"] and b[_key(r)]))




def _low(rows: list[dict], low: bool) -> list[dict]:
    return [r for r in rows if (_height()[r["object"]] <= 0.04) == low]


def _outcomes(rows: list[dict]) -> dict[tuple, bool]:
    return {_key(r): bool(r["success"]) for r in rows}


def test_fig5_9():
    e = _entry("fig5_9")
    store = "fig5_9/fig5_9.sqlite"
    assert len(_rows(store)) == 7200 and "= 7,200 grasp executions" in e
    on = {m: _rows(store, method=m, condition="noise_opt") for m in ("gmm", "kde", "gmm_kq15")}
    off = {m: _rows("fig5_9/offmanifest/offmanifest.sqlite", method=m) for m in on}
    assert (f"Noise + opt: gmm {_pct(on['gmm'])}, kde {_pct(on['kde'])}, gmm_kq15 "
            f"{_pct(on['gmm_kq15'])}; off the manifest {_pct(off['gmm'])}, {_pct(off['kde'])}, "
            f"{_pct(off['gmm_kq15'])}") in e
    t = paired_tests(_outcomes(on["gmm"]), _outcomes(on["kde"]))["trials"]
    assert f"(noise + opt {100 * t.mean_difference:.1f} points, p = {t.p_value:.3f} paired over trials)" in e


def test_fig5_9_published_hands():
    e = _entry("fig5_9_published_hands")
    d = "fig5_9_published_hands"
    rob = {m: _rows(f"{d}/fig5_9_robotiq_2f85.sqlite", method=m) for m in ("gmm", "kde")}
    wsg = _rows("fig5_9/fig5_9.sqlite", method="kde", condition="noise_opt")
    won, lost = _won_lost(rob["kde"], wsg)
    assert (f"Robotiq: KDE **{_pct(rob['kde'])}** (level with the WSG 50 on the same trials, "
            f"{won} won / {lost} lost), GMM {_pct(rob['gmm'])}") in e
    allegro = _rows(f"{d}/fig5_9_allegro.sqlite", method="kde")
    low = _low(allegro, True)
    assert len({r["object"] for r in low}) == 24
    assert f"Allegro: KDE **{_pct(allegro)}** (its goal was 85%), " in e
    assert f"{100 * sum(r['success'] for r in low) / len(low):.0f}% on the 24 objects at most 4 cm tall" in e
    var = _rows(f"{d}/allegro_support_plane_36d0b3d.sqlite")
    base = [r for r in allegro if _key(r) in {_key(v) for v in var}]
    won, lost = _won_lost(var, allegro)
    assert (f"the Allegro lifts {_pct(var)} against {_pct(base)} on the same {len(var)} trials "
            f"({won} won / {lost} lost, p = {sign_p(won, lost):.2f})") in e
    level = {m: _rows(f"{d}/fig5_9_allegro_c9d338c.sqlite", method=m) for m in ("gmm", "kde")}
    assert {r["code"][:7] for r in level["kde"] + level["gmm"]} == {"c9d338c"}
    won, lost = _won_lost(level["kde"], allegro)
    assert (f"the Allegro lifts GMM **{_pct(level['gmm'])}**, KDE **{_pct(level['kde'])}** "
            f"({won} won / {lost} lost against the first pre-shape, p = {sign_p(won, lost):.2f})"
            ) in e
    torque = {m: _rows(f"{d}/fig5_9_allegro_c3ac02a.sqlite", method=m) for m in ("gmm", "kde")}
    assert {r["code"][:7] for r in torque["kde"] + torque["gmm"]} == {"c3ac02a"}
    won, lost = _won_lost(torque["kde"], wsg)
    met = min(sum(r["success"] for r in torque[m]) / 600 for m in ("gmm", "kde")) >= 0.85
    assert met and (f"the Allegro lifts GMM **{_pct(torque['gmm'])}**, KDE "
                    f"**{_pct(torque['kde'])}** (its goal of 85% met; KDE {won} won / {lost} "
                    f"lost against the WSG 50 on the same trials)") in e
    var = _rows(f"{d}/fig5_9_robotiq_2f85_plane_contact_4077c7f.sqlite", method="gmm_plane_contact")
    base = _rows(f"{d}/fig5_9_robotiq_2f85_169ed2d.sqlite", method="gmm")
    won, lost = _won_lost(var, base)
    met = sum(r["success"] for r in var) / len(var) >= 0.9
    assert not met and (f"lifts **{_pct(var)}** against {_pct(base)} at 169ed2d ({won} won / "
                        f"{lost} lost).") in e
    pin = {m: _rows(f"{d}/fig5_9_robotiq_2f85_6c5e48e.sqlite", method=m) for m in ("gmm", "kde")}
    pin.update({m: _rows(f"{d}/fig5_9_robotiq_2f85_plane_contact_6c5e48e.sqlite", method=m)
                for m in ("gmm_plane_contact", "gmm_plane_facing")})
    assert {r["code"][:7] for v in pin.values() for r in v} == {"6c5e48e"}
    won, lost = _won_lost(pin["gmm"], base)
    ok = [m for m in pin if sum(r["success"] for r in pin[m]) / 600 >= 0.9 and m != "kde"]
    assert ok == ["gmm_plane_facing"] and (
        f"the Robotiq lifts KDE **{_pct(pin['kde'])}**, the thesis' GMM **{_pct(pin['gmm'])}** "
        f"({won} won / {lost} lost against 169ed2d), the table-aware GMM "
        f"**{_pct(pin['gmm_plane_contact'])}** and with the facing check "
        f"**{_pct(pin['gmm_plane_facing'])}**: the goal of 90% is met at the bound by that "
        "variant only") in e
    one = {m: _rows(f"{d}/fig5_9_robotiq_2f85_c5f26d4.sqlite", method=m) for m in ("gmm", "kde")}
    one.update({m: _rows(f"{d}/fig5_9_robotiq_2f85_plane_contact_c5f26d4.sqlite", method=m)
                for m in ("gmm_plane_contact", "gmm_plane_facing")})
    assert {r["code"][:7] for v in one.values() for r in v} == {"c5f26d4"}

    def held(rows):
        return sum(1 for r in rows if r["success"] and r["metrics"]["slip"] <= 0.01)

    assert (f"Robotiq lifts KDE **{_pct(one['kde'])}**, the thesis' GMM **{_pct(one['gmm'])}**, "
            f"the table-aware GMM **{_pct(one['gmm_plane_contact'])}** and with the facing "
            f"check **{_pct(one['gmm_plane_facing'])}**, and holds far more within 1 cm of slip "
            f"(the KDE {held(one['kde'])} of 600 against {held(pin['kde'])})") in e
    hold = {m: _rows(f"{d}/fig5_9_robotiq_2f85_1d3b5ea.sqlite", method=m) for m in ("gmm", "kde")}
    assert {r["code"][:7] for v in hold.values() for r in v} == {"1d3b5ea"}
    assert (f"(commit 1d3b5ea, clean tree) KDE **{_pct(hold['kde'])}**, the thesis' GMM "
            f"**{_pct(hold['gmm'])}** (still below 90%)") in e
    assert sum(r["success"] for r in hold["gmm"]) / 600 < 0.9


def test_flat_objects():
    e = _entry("flat_objects")
    parts = []
    for var, base in (("gmm_plane_contact", "gmm"), ("kde_plane_contact", "kde")):
        v = _rows("flat_objects/fig5_9_plane_contact.sqlite", method=var)
        b = _rows("fig5_9/fig5_9.sqlite", method=base, condition="noise_opt")
        assert len(v) == len(b) == 600
        parts.append((v, b))
    (gv, gb), (kv, kb) = parts
    assert (f"GMM {_pct(gb)} -> **{_pct(gv)}** (low objects {_pct(_low(gb, True))} -> "
            f"{_pct(_low(gv, True))}), KDE {_pct(kb)} -> **{_pct(kv)}** (low "
            f"{_pct(_low(kb, True))} -> {_pct(_low(kv, True))}, tall {_pct(_low(kv, False))})") in e
    stopped = _rows("flat_objects/allegro_plane_contact_stopped.sqlite")
    assert f"(stopped after {len(stopped)} trials)" in e
    rounds = {m: _pct(_rows("flat_objects/flat_objects_facing_rounds_7531305.sqlite", method=m))
              for m in ("gmm_plane_facing_rounds", "kde_plane_facing_rounds")}
    thesis = {m: _pct(_rows("flat_objects/flat_objects_facing_4077c7f.sqlite", method=m))
              for m in ("gmm", "kde")}
    assert (f"GMM **{rounds['gmm_plane_facing_rounds']}**, KDE **{rounds['kde_plane_facing_rounds']}** "
            f"(thesis experts {thesis['gmm']}, {thesis['kde']})") in e
    pin = {m: _pct(_rows("flat_objects/flat_objects_robotiq_2f85_6c5e48e.sqlite", method=m))
           for m in ("gmm", "kde", "kde_plane_facing_rounds")}
    was = {m: _pct(_rows("flat_objects/flat_objects_robotiq_2f85_317285b.sqlite", method=m))
           for m in ("kde", "kde_plane_facing_rounds")}
    assert (f"lifts them KDE **{pin['kde']}**, KDE with the facing variant "
            f"**{pin['kde_plane_facing_rounds']}** ({was['kde']} and "
            f"{was['kde_plane_facing_rounds']} before), GMM {pin['gmm']}.") in e


def test_fig5_9_link_frame():
    e = _entry("fig5_9_link_frame")
    g, k = (_rows("fig5_9_link_frame/fig5_9.sqlite", method=m, condition="noise_opt")
            for m in ("gmm", "kde"))
    assert f"GMM {_pct(g)}, KDE {_pct(k)} in noise + opt" in e


def test_fig5_9_query_frame():
    e = _entry("fig5_9_query_frame")
    cells = {}
    for store, where in (("query_frame.sqlite", "on"), ("query_frame_offmanifest.sqlite", "off")):
        for m in ("gmm", "gmm_link", "kde", "kde_link"):
            cells[where, m] = _pct(_rows(f"fig5_9_query_frame/{store}", method=m, condition="noise_opt"))
    assert (f"GMM noise + opt {cells['on', 'gmm_link']} -> {cells['on', 'gmm']} (off the manifest "
            f"{cells['off', 'gmm_link']} -> {cells['off', 'gmm']}), KDE {cells['on', 'kde_link']} -> "
            f"{cells['on', 'kde']} ({cells['off', 'kde_link']} -> {cells['off', 'kde']})") in e


def _table6_1(store: str) -> dict[tuple[str, str], list[dict]]:
    out = defaultdict(list)
    for r in _rows(store):
        out[r["condition"], r["method"]].append(r)
    return out


def test_active_vision_table6_1():
    e = _entry("active_vision_table6_1")
    t = _table6_1("active_vision_table6_1/table6_1.sqlite")
    assert sum(map(len, t.values())) == 336 and "= 336 active grasp episodes" in e
    assert (f"DLR/HIT II: nbv {_pct(t['dlr_hit2', 'nbv'])}, random {_pct(t['dlr_hit2', 'random'])}, "
            f"full {_pct(t['dlr_hit2', 'full'])}; WSG 50: nbv {_pct(t['wsg50', 'nbv'])}, random "
            f"{_pct(t['wsg50', 'random'])}, full {_pct(t['wsg50', 'full'])}") in e
    views = [r["metrics"]["grasp_views"] for h in ("dlr_hit2", "wsg50") for r in t[h, "nbv"]
             if isinstance(r["metrics"].get("grasp_views"), (int, float))
             and np.isfinite(r["metrics"]["grasp_views"])]
    assert f"{np.mean(views):.1f} views for grasp planning, every executed NBV reach safe" in e
    assert all(r["metrics"]["safe"] for h in ("dlr_hit2", "wsg50") for r in t[h, "nbv"]
               if "lift_height_achieved" in r["metrics"])
    assert f"its README compares with the thesis (80.4% vs {_pct(t['dlr_hit2', 'full'])})" in e


def test_active_vision_table6_1_issue23():
    e = _entry("active_vision_table6_1_issue23")
    d = "active_vision_table6_1_issue23"
    now = _table6_1(f"{d}/table6_1.sqlite")
    old = _table6_1("active_vision_table6_1/table6_1.sqlite")
    first = _table6_1(f"{d}/first_c17d882.sqlite")
    assert sum(map(len, now.values())) == 336 and "all 336 episodes" in e
    rows = [r for v in now.values() for r in v]
    assert {r["code"][:7] for r in rows} == {"ec19c97"} and not any(r["dirty"] for r in rows)
    assert (f"DLR/HIT II: nbv **{_pct(now['dlr_hit2', 'nbv'])}** ({_pct(old['dlr_hit2', 'nbv'])} "
            f"before issue 23, {_pct(first['dlr_hit2', 'nbv'])} in its first run at c17d882") in e
    assert (f"random {_pct(now['dlr_hit2', 'random'])}, full **{_pct(now['dlr_hit2', 'full'])}**") in e
    w = {s: (_pct(now["wsg50", s]), _pct(old["wsg50", s])) for s in ("nbv", "random", "full")}
    assert (f"WSG 50: nbv **{w['nbv'][0]}** ({w['nbv'][1]}), random {w['random'][0]} "
            f"({w['random'][1]}), full {w['full'][0]} ({w['full'][1]})") in e


def test_active_vision_table6_1_t1():
    e = _entry("active_vision_table6_1_t1")
    t = _table6_1("active_vision_table6_1_t1/table6_1_t1.sqlite")
    assert sum(map(len, t.values())) == 84 and "= 84 active grasp episodes" in e

    def k(h, s):
        return f"{sum(r['success'] for r in t[h, s])}/{len(t[h, s])}"

    assert (f"WSG 50: nbv {k('wsg50', 'nbv')}, random {k('wsg50', 'random')}, full "
            f"{k('wsg50', 'full')}; DLR/HIT II: nbv {k('dlr_hit2', 'nbv')}, random "
            f"{k('dlr_hit2', 'random')}, full {k('dlr_hit2', 'full')}") in e
    views = sorted(f"{np.mean([r['metrics']['grasp_views'] for r in t[h, 'nbv']]):.1f}"
                   for h in ("dlr_hit2", "wsg50"))
    assert f"with {views[0]}-{views[1]} planning views and only safe NBV reaches" in e
    assert all(r["metrics"]["safe"] for h in ("dlr_hit2", "wsg50") for r in t[h, "nbv"])


def test_push_table7_1():
    e = _entry("push_table7_1")
    rows = _rows("push_table7_1/store.sqlite")
    assert {r["code"][:7] for r in rows} == {"147dd4f"} and not any(r["dirty"] for r in rows)

    def pushes(method):
        return " / ".join(f"{np.mean([r['metrics']['n_pushes'] for r in rows if r['method'] == method and r['condition'] == p]):.1f}"
                          for p in ("pose1", "pose2"))

    assert (f"Pushes pose 1 / pose 2: physics {pushes('MPPI-physics')}, E-MDN {pushes('MPPI-E-MDN')}, "
            f"GP {pushes('MPPI-GP')}; all {len(rows)} trials reached the goal") in e
    assert all(r["metrics"]["reached"] == 1.0 for r in rows)
    # the rectangular box: the learnt models' store and the physics rows' (the same seeds)
    box = _rows("push_table7_1/box/store.sqlite") + _rows("push_table7_1/box/physics/store.sqlite")

    def reached(method):
        return f"{sum(r['success'] for r in box if r['method'] == method)}/20"

    h = [reached(f"MPPI-{m}") for m in ("E-MDN", "GP", "physics")]
    eq = [reached(f"MPPI-{m}-eq7.8") for m in ("E-MDN", "GP", "physics")]
    assert (f"the pose was reached in {h[0]} (E-MDN), {h[1]} (GP) and {h[2]} (physics) runs, "
            f"with eq. 7.8 (lambda = 0.01) in {eq[0]}, {eq[1]} and {eq[2]}") in e


def test_online_softhand_20x3():
    e = _entry("online_softhand_20x3")
    d = "online_softhand_20x3"
    now, before = _rows(f"{d}/online_softhand_20x3.sqlite"), _rows(f"{d}/before_issue23.sqlite")
    assert {r["code"][:7] for r in now} == {"7a3d945"} and not any(r["dirty"] for r in now)
    conv = sum(bool(r["metrics"]["converged"]) for r in now)
    k, n, kb = sum(r["success"] for r in now), len(now), sum(r["success"] for r in before)
    assert (f"{conv}/{n} converged; **{k}/{n} = {_pct(now)}** lifted {object_ci(now)}, against "
            f"{kb}/{len(before)} in the previous run") in e
    won, lost = _won_lost(now, before)
    assert f"Paired by seed: {won} won, {lost} lost." in e

    def below(rows):  # the executed grasp's wrist below 3 cm: from below the table
        return sum(1 for r in rows if r["metrics"].get("wrist_pose") and r["metrics"]["wrist_pose"][2] < 0.03)

    def knocked(rows):
        return sum(1 for r in rows if r["metrics"]["reason"].startswith("the object fell off the table"))

    assert below(now) == 0 and knocked(now) == 0
    assert (f"No executed grasp comes from below the table any more ({below(before)} before) and "
            f"no object is knocked off it ({knocked(before)} before)") in e
    var = _rows(f"{d}/online_project_samples_ec19c97.sqlite")
    won, lost = _won_lost(var, now)
    assert (f"lifted {sum(r['success'] for r in var)}/{len(var)} ({won} won, {lost} lost), so it "
            "is off") in e


@pytest.mark.parametrize("folder, label, store, earlier, commit", [
    ("offline_dlr_hit2", "DLR/HIT II", "offline_dlr_hit2", "before_c17d882", "c17d882"),
    ("offline_softhand", "SoftHand", "offline_softhand", "before_7a3d945", "7a3d945")])
def test_offline(folder, label, store, earlier, commit):
    e = _entry("offline_dlr_hit2")  # one entry for both folders
    now, old = _rows(f"{folder}/{store}.sqlite"), _rows(f"{folder}/{earlier}.sqlite")
    assert {r["code"][:7] for r in now} == {"2473f71"} and not any(r["dirty"] for r in now)
    assert len(now) == 180 and len({r["object"] for r in now}) == 60
    won, lost = _won_lost(now, old)
    said = f"{label} **{_pct(now)}** {object_ci(now)} ("
    assert said in e, said
    tail = e.split(said, 1)[1]
    assert tail.startswith(f"{_pct(old)} ") and f"{commit}: {won} won, {lost} lost" in tail[:90], tail[:90]
    if label == "SoftHand":
        assert f"{won} won, {lost} lost, p = {sign_p(won, lost):.2f})" in tail[:90]
        assert f"({_pct(old)} at {commit}:" in e


def test_online_20x3():
    e = _entry("online_20x3")
    rows = _rows("online_20x3/online_20x3.sqlite")
    assert {r["code"][:7] for r in rows} == {"d407899"} and not any(r["dirty"] for r in rows)
    assert "Commit d407899, clean tree" in e
    n = len(rows)
    assert n == 60 and len({r["object"] for r in rows}) == 20 and "20 objects x 3 trials" in e
    conv = sum(bool(r["metrics"]["converged"]) for r in rows)
    updates = np.mean([r["metrics"]["n_updates"] for r in rows])
    rebuilds = np.mean([r["metrics"]["n_refreshes"] for r in rows])
    assert (f"{conv}/{n} episodes converged (mean {updates:.1f} updates, {rebuilds:.1f} "
            "object-model rebuilds)") in e
    k = sum(r["success"] for r in rows)
    assert f"**{k}/{n} = {100 * k / n:.1f}%** lifted the object {object_ci(rows)}" in e
    reasons = [r["metrics"]["reason"] for r in rows if not r["success"]]
    beside = sum(x.startswith("the hand never held the object") for x in reasons)
    slipped = sum(x.startswith("the object slipped out of the hand during the lift")
                  for x in reasons)
    assert beside + slipped == n - k
    assert (f"(failures: {beside} closed beside the object, {slipped} slipped out during the "
            "lift)") in e
    held = sum(1 for r in rows if r["success"] and r["metrics"]["slip"] <= 0.01)
    assert f"; {held}/{n} = {100 * held / n:.1f}% with a 1 cm slip limit" in e


def test_online_moving_20x3():
    e = _entry("online_moving_20x3")
    path = "online_moving_20x3/online_moving_20x3.sqlite"
    assert f"commit {_rows(path)[0]['code'][:7]}, clean tree" in e
    med, pairs = [], set()
    for cond in ("carry", "carry_on"):
        st = _rows(path, method="wsg50_static", condition=cond)
        mv = _rows(path, method="wsg50_moving", condition=cond)
        k, n = sum(r["success"] for r in st), len(st)
        assert k == sum(r["success"] for r in mv)
        assert f"both lift **{k}/{n} = {_pct(st)}**" in e, cond
        pairs.add(_won_lost(mv, st))
        moving = sum(r["metrics"]["moving_at_convergence"] for r in st)
        assert f"{moving}/{n}" in e
        med.append(float(np.median([r["metrics"]["tracking_error"] for r in mv
                                    if r["metrics"]["converged"]])))
    (won, lost), = pairs  # the same in both conditions, as the entry says
    assert f"({won} won, {lost} lost in both)" in e
    if "Every pair agrees" in e:
        assert won == lost == 0
    assert f"{100 * med[0]:.2f} / {100 * med[1]:.2f} cm" in e
    abl = _rows("online_moving_20x3/online_moving_untracked_20x3.sqlite",
                condition="carry_on")
    assert f"commit {abl[0]['code'][:7]}, the same seeds" in e
    mv = _rows(path, method="wsg50_moving", condition="carry_on")
    err = float(np.median([r["metrics"]["tracking_error"] for r in abl
                           if r["metrics"]["converged"]]))
    won, lost = _won_lost(abl, mv)
    assert (f"misses a carried-on object by {100 * err:.2f} cm (median) and lifts "
            f"**{sum(r['success'] for r in abl)}/{len(abl)}** ({won} won, {lost} lost, "
            f"p = {sign_p(won, lost):.3f})") in e


def test_mimic_drive():
    e = _entry("mimic_drive")
    assert "(commit 1cf5da2)" in e

    def ok(rows, slip=False):
        return sum(1 for r in rows if r["success"] and (not slip or r["metrics"]["slip"] <= 0.01))

    def cell(store, method):
        return _rows(f"mimic_drive/{store}.sqlite", method=method)

    rigid, servo = cell("wsg50", "gmm_rigid"), cell("wsg50", "gmm_servo")
    n = len(rigid)
    assert n == len(servo) == 120
    assert (f"lifts {ok(rigid)}/{n} rigid against {ok(servo)}/{n} with servos, and "
            f"**{ok(rigid, True)}/{n}** against {ok(servo, True)}/{n} within the slip "
            "limit") in e
    on_r, on_s = cell("online_wsg50", "wsg50_rigid"), cell("online_wsg50", "wsg50_servo")
    assert f"online {ok(on_r, True)}/{len(on_r)} against {ok(on_s, True)}/{len(on_s)}" in e
    dr, ds = cell("dlr_hit2", "gmm_rigid"), cell("dlr_hit2", "gmm_servo")
    assert f"DLR/HIT II {ok(dr, True)} against {ok(ds, True)} of {len(dr)} within" in e
    rr, rs = cell("robotiq_2f85", "kde_rigid"), cell("robotiq_2f85", "kde_servo")
    assert f"Robotiq {ok(rr)} against {ok(rs)} of {len(rr)} lifted" in e
    issue23 = _rows("active_vision_table6_1_issue23/table6_1.sqlite", method="nbv",
                    condition="wsg50")
    lifted = [r for r in issue23 if r["success"]]
    within = sum(1 for r in lifted if r["metrics"]["slip"] <= 0.01)
    assert f"({within} of {len(lifted)} NBV lifts in Table 6.1)" in e


def test_open_mug():
    import json

    e = _entry("open_mug")
    assert "commit 4a2384d" in e

    def lifted(prefix, method, mug):
        f = RESULTS / "open_mug" / "replays" / f"{prefix}_{method}_{mug}.json"
        return sum(t["success"] for t in json.loads(f.read_text())["trials"])

    cells = [f"{lifted(p, m, 'solid')} -> {lifted(p, m, 'open')}"
             for p in ("robotiq_2f85", "allegro") for m in ("gmm", "kde")]
    assert (f"the Robotiq lifts {cells[0]} (GMM) and {cells[1]} (KDE) of 10, the Allegro "
            f"{cells[2]} and {cells[3]}") in e
    wsg = [sum(lifted("wsg50", m, k) for m in ("gmm", "kde", "gmm_kq15"))
           for k in ("solid", "open")]
    assert f"{wsg[0]} -> {wsg[1]} of 30" in e


def test_friction_anchor():
    import json

    e = _entry("friction_anchor")
    assert "commit 3bf5697" in e
    d = RESULTS / "friction_anchor" / "replays"

    def trials(name):
        return {(t["object"], t["trial"], t["condition"]): t
                for t in json.loads((d / f"{name}.json").read_text())["trials"]}

    def held(t):
        return t["success"] and t["slip"] <= 0.01

    won = lost = lost_lift = 0
    for f in sorted(d.glob("*_hold.json")):
        hold, off = trials(f.stem), trials(f.stem[:-5] + "_off")
        won += sum(held(hold[k]) and not held(off[k]) for k in hold)
        lost += sum(held(off[k]) and not held(hold[k]) for k in hold)
        lost_lift += sum(off[k]["success"] and not hold[k]["success"] for k in hold)
    assert lost_lift == 0 and f"holds {won} more grasps within 1 cm against {lost} fewer" in e
    flat = [sum(held(t) for t in trials(f"robotiq_2f85_flat_kde_{s}").values())
            for s in ("off", "hold")]
    assert f"flat objects {flat[0]} -> {flat[1]} of 80" in e
    nbv = sum(held(t) for t in trials("dlr_hit2_arm_nbv_hold").values())
    assert f"holds {nbv} of 56 ({100 * nbv / 56:.1f}%), short of the 80% goal" in e
