"""The numbers of results/friction_anchor/README.md recompute from its replays: both
tables (off, hold, always, paired), the sums of the prose, the share of the off replays
that give the stored outcome, the replays' code and settings, and issue 25's figures."""

from __future__ import annotations

import json
from pathlib import Path

from helpers import markdown_table, sign_p

FOLDER = Path(__file__).resolve().parents[2] / "results" / "friction_anchor"
#: README label -> (replay prefix, methods, trials of the cell)
ROWS = {
    "DLR/HIT II on the arm, Table 6.1": ("dlr_hit2_arm", ["nbv", "nbv_kde", "random"], 56),
    "Robotiq 2F-85, Fig. 5.9 noise + opt, trials 0-1": ("robotiq_2f85", ["gmm", "kde"], 120),
    "WSG 50, Fig. 5.9 noise + opt, trials 0-1": ("wsg50", ["gmm", "kde"], 120),
    "Robotiq 2F-85, the eight flat objects": ("robotiq_2f85_flat", ["gmm", "kde"], 80),
}
CODE = {"off": {"4b41f99", "383a431"}, "always": {"4b41f99", "383a431"}, "hold": {"3bf5697"}}


def _text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())


def _load(prefix: str, method: str, setting: str) -> dict:
    d = json.loads((FOLDER / "replays" / f"{prefix}_{method}_{setting}.json").read_text())
    assert d["code_commit"][:7] in CODE[setting] and d["code_dirty"] is False
    assert d["settle_max_s"] == 2.0
    assert d["backend_params"] == ({"friction_anchor": True} if setting == "always" else {})
    return {(t["object"], t["trial"], t["condition"]): t for t in d["trials"]}


def _ok(t: dict, slip: bool) -> bool:
    return bool(t["success"]) and (not slip or t["slip"] <= 0.01)


def _wl(a: dict, b: dict, slip: bool) -> tuple[int, int]:
    return (sum(_ok(a[k], slip) and not _ok(b[k], slip) for k in a),
            sum(_ok(b[k], slip) and not _ok(a[k], slip) for k in a))


def test_both_tables_recompute():
    raw = (FOLDER / "README.md").read_text()
    totals = {}
    for slip, header in ((False, "Lifted and held:"), (True, "Lifted and held with at most")):
        table = markdown_table(raw.split(header, 1)[1], "| hand, protocol | method |")
        assert len(table) == sum(len(v[1]) for v in ROWS.values())
        label, won, lost = "", 0, 0
        for row in table:
            label = row[0] or label
            prefix, methods, n = ROWS[label]
            assert row[1] in methods
            off, alw, hold = (_load(prefix, row[1], s) for s in ("off", "always", "hold"))
            assert off.keys() == alw.keys() == hold.keys()
            w, lo = _wl(hold, off, slip)
            wa, la = _wl(alw, off, slip)
            c = [sum(_ok(d[k], slip) for k in off) for d in (off, hold, alw)]
            assert row[2:] == [str(len(off)), f"{c[0]}/{n}", f"{c[1]}/{n}",
                               f"{w} / {lo} (p = {sign_p(w, lo):.2g})", f"{c[2]}/{n}",
                               f"{wa} / {la} (p = {sign_p(wa, la):.2g})"], row
            won, lost = won + w, lost + lo
        totals[slip] = (won, lost)
    text = _text()
    assert f"never lost a lift against `off` ({totals[False][0]} won / {totals[False][1]} lost" \
           in text and totals[False][1] == 0
    assert (f"holds {totals[True][0]} more grasps within 1 cm against {totals[True][1]} "
            "fewer") in text


def test_the_prose_figures_recompute():
    text = _text()
    n = same = 0
    for prefix, methods, _ in ROWS.values():
        for m in methods:
            for t in _load(prefix, m, "off").values():
                n += 1
                same += t["success"] == t["stored_success"]
    assert f"gave the stored outcome in {same} of {n} trials" in text

    def held(prefix, m, s):
        return sum(_ok(t, True) for t in _load(prefix, m, s).values())

    flat = [held("robotiq_2f85_flat", "kde", s) for s in ("off", "hold", "always")]
    assert f"the flat objects ({flat[0]} -> {flat[1]} of 80)" in text
    assert f"the flat objects' KDE {flat[2]} against `hold`'s {flat[1]}" in text
    fig = [held("robotiq_2f85", "kde", s) for s in ("off", "hold")]
    assert f"in Fig. 5.9 ({fig[0]} -> {fig[1]} of 120)" in text
    nbv, kde, rnd = (held("dlr_hit2_arm", m, "hold") for m in ("nbv", "nbv_kde", "random"))
    assert (f"NBV lifts and holds {nbv} of 56 ({100 * nbv / 56:.1f}%) with the GMM and {kde} "
            f"({100 * kde / 56:.1f}%) with the KDE, random {rnd} ({100 * rnd / 56:.1f}%)") in text
    assert f"NBV is {100 * (nbv - rnd) / 56:.1f} points above random" in text
    assert nbv < 45 and "the 80% goal is **not met**" in text  # 45 of 56 would be 80.4%
    off_nbv = _load("dlr_hit2_arm", "nbv", "off").values()
    assert (f"gave {sum(t['success'] == t['stored_success'] for t in off_nbv)} of its "
            f"{len(off_nbv)} nbv outcomes") in text
    soap = {s: _load("robotiq_2f85_flat", "kde", s)[("soap_bar", 0, "noise_opt")]["slip"]
            for s in ("off", "hold")}
    assert (f"slides {1000 * soap['hold']:.1f} mm with `hold` ({1000 * soap['off']:.1f} mm "
            "`off`)") in text
    always = _load("robotiq_2f85_flat", "kde", "always")[("soap_bar", 0, "noise_opt")]["slip"]
    assert f"the same replay slides {1000 * always:.1f} mm" in text
    assert "13.4 mm in all" in text and abs(1000 * soap["off"] - 13.4) < 0.05  # the trace's


def test_the_table6_1_arm_readme_quotes_the_replays():
    text = " ".join((FOLDER.parent / "active_vision_table6_1_arm" / "README.md").read_text()
                    .split())
    sec = text.split("### Friction anchors on the settled grip", 1)[1].split(" ## ", 1)[0]
    held = {(m, s): sum(_ok(t, True) for t in _load("dlr_hit2_arm", m, s).values())
            for m in ("nbv", "nbv_kde", "random") for s in ("off", "hold")}
    assert (f"nbv (GMM) {held['nbv', 'hold']} of 56 against {held['nbv', 'off']} without "
            f"anchors, nbv (KDE) {held['nbv_kde', 'hold']} against {held['nbv_kde', 'off']}, "
            f"random {held['random', 'hold']} against {held['random', 'off']}") in sec
    lost = sum(_wl(_load("dlr_hit2_arm", m, "hold"), _load("dlr_hit2_arm", m, "off"), False)[1]
               for m in ("nbv", "nbv_kde", "random"))
    assert lost == 0 and "no lift was lost" in sec
    r = held["random", "hold"]
    assert (f"NBV {100 * held['nbv', 'hold'] / 56:.1f}% (GMM) and "
            f"{100 * held['nbv_kde', 'hold'] / 56:.1f}% (KDE), "
            f"{100 * (held['nbv', 'hold'] - r) / 56:.1f} and "
            f"{100 * (held['nbv_kde', 'hold'] - r) / 56:.1f} points above random "
            f"({100 * r / 56:.1f}%)") in sec


#: the stores of each folder made with friction anchors (at or after 3bf5697)
ANCHORED = {
    "fig5_9_published_hands": ["fig5_9_robotiq_2f85_1d3b5ea.sqlite",
                               "fig5_9_robotiq_2f85_kq15_b83ab33.sqlite",
                               "fig5_9_robotiq_2f85_force_closure_58095e3.sqlite",
                               "fig5_9_robotiq_2f85_force_closure_offmanifest_b5961b3.sqlite",
                               "fig5_9_robotiq_2f85_gmm_plane_contact_offmanifest_23e1e65.sqlite"],
    "flat_objects": ["flat_objects_robotiq_2f85_force_closure_f7a4133.sqlite"],
    "active_vision_table6_1_arm": ["dlr_hit2_anchor_3c20890.sqlite",
                                   "dlr_hit2_force_closure_b537463.sqlite",
                                   "dlr_hit2_guarded_376e38f.sqlite",
                                   "dlr_hit2_torsion_bf494bf.sqlite"],
}


def test_the_stores_readmes_say_which_stores_ran_without_anchors():
    """Each folder's differences name the stores made with anchors (their code is at or
    after 3bf5697) and say the others ran without them."""
    import sqlite3

    for folder, anchored in ANCHORED.items():
        text = " ".join((FOLDER.parent / folder / "README.md").read_text().split())
        line = text.split("## Differences from the thesis", 1)[1].split("- Friction: ", 1)[1]
        line = line.split(" - ", 1)[0]
        assert "ran before 3bf5697, with PyBullet's friction anchors off" in line, folder
        for store in sorted((FOLDER.parent / folder).glob("*.sqlite")):
            con = sqlite3.connect(f"file:{store}?mode=ro&immutable=1", uri=True)
            codes = {r[0][:7] for r in con.execute("select distinct code_commit from trials")
                     if r[0]}
            con.close()
            named = f"`{store.name}`" in line
            assert named == (store.name in anchored), (folder, store.name, codes)


def test_the_mujoco_noslip_replays_recompute():
    """The MuJoCo table: the WSG 50's MuJoCo grasps replayed with noslip 0 and 5."""
    runs = {}
    for n in (0, 5):
        d = json.loads((FOLDER / "replays" / f"wsg50_mujoco_noslip{n}.json").read_text())
        assert d["code_commit"][:7] == "414b3e9" and d["code_dirty"] is False
        assert d["settle_max_s"] == 2.0 and d["method"] == "gmm"
        assert d["backend_params"] == ({"noslip_iterations": 5} if n else {})
        runs[n] = {(t["object"], t["trial"]): t for t in d["trials"]}
    a, b = runs[0], runs[5]
    assert a.keys() == b.keys() and len(a) == 60
    table = markdown_table((FOLDER / "README.md").read_text(), "| MuJoCo, WSG 50 |")
    assert [r[0] for r in table] == ["lifted and held", "slip <= 1 cm"]
    for (label, off, on, wl), slip in zip(table, (False, True), strict=True):
        w, lo = _wl(b, a, slip)
        assert off == f"{sum(_ok(t, slip) for t in a.values())}/60", label
        assert on == f"{sum(_ok(t, slip) for t in b.values())}/60", label
        assert wl == f"{w} / {lo} (p = {sign_p(w, lo):.2g})", label
    same = sum(t["success"] == t["stored_success"] for t in a.values())
    assert f"gave the stored outcome in {same} of 60 trials" in _text()


def test_the_campaigns_with_anchors_are_quoted_as_measured():
    from helpers import held, store_rows

    rows = [r for r in store_rows(FOLDER.parent / "active_vision_table6_1_arm"
                                  / "dlr_hit2_anchor_3c20890.sqlite")
            if r["method"] == "nbv"]
    assert len(rows) == 56  # all four trials (the campaign was resumed)
    rep = _load("dlr_hit2_arm", "nbv", "hold")
    k = sum(held(r, True) for r in rows)
    keys = [(r["object"], r["trial"], r["condition"]) for r in rows]
    assert k == sum(_ok(rep[x], True) for x in keys if x in rep)  # no replay: nothing executed
    assert f"nbv {k} of {len(rows)} within 1 cm, as replayed here" in _text()
