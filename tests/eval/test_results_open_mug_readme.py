"""The numbers of results/open_mug/README.md recompute from its replays and the stores
they replay: per hand and method the lifted and slip-limited counts on the solid and the
open mug, the paired wins and losses, the replays' code, the stored outcomes they
reproduce, and the prose's sums; and the filled fractions it quotes from the objects."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import markdown_table, store_rows

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER = RESULTS / "open_mug"
SLIP = 0.01
#: README label -> (replay prefix, methods, store replayed, its commit, condition)
HANDS = {
    "Robotiq 2F-85, Fig. 5.9 noise + opt": (
        "robotiq_2f85", ["gmm", "kde"],
        "fig5_9_published_hands/fig5_9_robotiq_2f85_c5f26d4.sqlite", "c5f26d4", "noise_opt"),
    "Allegro, Fig. 5.9 noise + opt (joint torque)": (
        "allegro", ["gmm", "kde"], "fig5_9_published_hands/fig5_9_allegro_c3ac02a.sqlite",
        "c3ac02a", "noise_opt"),
    "WSG 50, Fig. 5.9 noise + opt": (
        "wsg50", ["gmm", "kde", "gmm_kq15"], "fig5_9/fig5_9.sqlite", "1505d25", "noise_opt"),
    "DLR/HIT II on the arm, Table 6.1": (
        "dlr_hit2_arm", ["nbv", "nbv_kde", "random"],
        "active_vision_table6_1_arm/dlr_hit2_settle_61d2985.sqlite", "61d2985", "dlr_hit2"),
}


def _text() -> str:
    return (FOLDER / "README.md").read_text()


def _replay(prefix: str, method: str, mug: str) -> dict:
    return json.loads((FOLDER / "replays" / f"{prefix}_{method}_{mug}.json").read_text())


def _ok(t: dict, slip: bool) -> bool:
    return bool(t["success"]) and (not slip or t["slip"] <= SLIP)


def _pairs() -> dict[tuple[str, str], tuple[list, list]]:
    out = {}
    for label, (prefix, methods, *_rest) in HANDS.items():
        for m in methods:
            s, o = (_replay(prefix, m, k)["trials"] for k in ("solid", "open"))
            assert [(t["trial"], t["condition"]) for t in s] == \
                [(t["trial"], t["condition"]) for t in o]
            out[(label, m)] = (s, o)
    return out


def test_the_paired_table_recomputes():
    table = markdown_table(_text(), "| hand, protocol | method |")
    pairs = _pairs()
    assert len(table) == len(pairs)
    label = ""
    for row in table:
        label = row[0] or label
        s, o = pairs[(label, row[1])]
        n = len(s)
        cells = []
        for slip in (False, True):
            a, b = sum(_ok(t, slip) for t in s), sum(_ok(t, slip) for t in o)
            won = sum(_ok(y, slip) and not _ok(x, slip) for x, y in zip(s, o, strict=True))
            lost = sum(_ok(x, slip) and not _ok(y, slip) for x, y in zip(s, o, strict=True))
            cells += [f"{a}/{n}", f"{b}/{n}", f"{won} / {lost}"]
        assert row[2:] == [cells[0], cells[1], cells[2], cells[3], cells[4], cells[5]], row


def test_the_replays_are_of_the_named_stores_on_the_named_code():
    n = 0
    for prefix, methods, store, commit, cond in HANDS.values():
        rows = store_rows(RESULTS / store)
        assert {r["code"][:7] for r in rows} == {commit}
        for m in methods:
            stored = {(r["object"], r["trial"]): (bool(r["success"]), r["metrics"].get("slip"))
                      for r in rows if r["method"] == m and r["condition"] == cond}
            for mug, code in (("solid", {"c5f26d4"}), ("open", {"4a2384d", "ab6f9a0"})):
                rep = _replay(prefix, m, mug)
                assert rep["code_commit"][:7] in code and rep["code_dirty"] is False
                assert rep["settle_max_s"] == 2.0 and rep["objects"] == ["mug"]
                trials = rep["trials"]
                assert {t["object"] for t in trials} == {"mug"}
                # every mug trial of the store that executed a grasp, with its outcome
                assert len(trials) == sum(1 for k in stored if k[0] == "mug")
                for t in trials:
                    assert (t["stored_success"], t["stored_slip"]) == \
                        stored[("mug", t["trial"])]
                    if mug == "solid":  # the solid mug gives the stored outcome back
                        assert t["success"] == t["stored_success"]
                        n += 1
    assert f"outcome, in all {n} trials" in " ".join(_text().split())


def test_the_prose_sums_recompute():
    text = " ".join(_text().split())
    pairs = _pairs()

    def tally(labels, slip):
        won = lost = lifts = held = 0
        for (label, _m), (s, o) in pairs.items():
            if label not in labels:
                continue
            won += sum(_ok(y, slip) and not _ok(x, slip) for x, y in zip(s, o, strict=True))
            lost += sum(_ok(x, slip) and not _ok(y, slip) for x, y in zip(s, o, strict=True))
            lifts += sum(_ok(t, False) for t in o)
            held += sum(_ok(t, True) for t in o)
        return won, lost, lifts, held

    published = ("Robotiq 2F-85, Fig. 5.9 noise + opt",
                 "Allegro, Fig. 5.9 noise + opt (joint torque)")
    won, lost, lifts, held = tally(published, False)
    n = sum(len(pairs[k][0]) for k in pairs if k[0] in published)
    assert f"lift the mug {won} more times in {n}" in text and f"and lose {lost}." in text
    assert f"{held} of their {lifts} lifts on the open mug hold within the limit" in text
    wsg = ("WSG 50, Fig. 5.9 noise + opt",)
    assert "({} won / {} lost over its three methods)".format(*tally(wsg, False)[:2]) in text
    assert "({} won / {} lost within 1 cm)".format(*tally(wsg, True)[:2]) in text
    arm = ("DLR/HIT II on the arm, Table 6.1",)
    assert "slips less on the open mug ({} won / {} lost)".format(*tally(arm, True)[:2]) in text


@pytest.mark.sim
def test_the_filled_fractions_recompute():
    pytest.importorskip("trimesh")
    from mantra.object_import import geometry as geo
    from mantra.object_import.descriptions import read_urdf
    from mantra.objects import load_manifest, resolve_path

    text = " ".join(_text().split())
    vis, solid = read_urdf(resolve_path("pybullet_data:objects/mug.urdf"))
    f = geo.filled_fraction(geo.merge(vis), solid, 0.003)
    assert f"{100 * f:.0f}% of the visual surface lies more than 3 mm inside" in text
    filled = {}
    for s in load_manifest():  # 3 mm at the object's scale
        v, c = read_urdf(Path(s.path))
        filled[s.id] = geo.filled_fraction(geo.merge(v), c, 0.003 / s.scale)
    assert {k for k, v in filled.items() if v > 0} == {"lego", "duck"}
    assert f"the lego ({100 * filled['lego']:.0f}%" in text
    assert f"the duck ({100 * filled['duck']:.0f}%)" in text
    assert f"Of the other {len(filled) - 1} built-in objects only the lego" in text


def test_the_published_hands_readme_quotes_the_allegros_replays():
    text = " ".join((RESULTS / "fig5_9_published_hands" / "README.md").read_text().split())
    n = [sum(t["success"] for t in _replay("allegro", m, "open")["trials"]) for m in ("gmm", "kde")]
    assert f"on the open mug of 4a2384d the same grasps lift {n[0]} and {n[1]} of 10" in text
