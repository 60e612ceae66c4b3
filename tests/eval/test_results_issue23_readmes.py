"""The headline numbers of issue 23's result READMEs recompute from their stores: success
counts and rates, the before-run they pair with, and the failure-phase tables."""

from __future__ import annotations

import json
import sqlite3
from collections import Counter
from pathlib import Path

import pytest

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
