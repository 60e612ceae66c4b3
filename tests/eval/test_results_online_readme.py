"""The headline numbers of online_20x3 recompute from its store. The folder has no README
of its own: its numbers are in the index, results/README.md (episodes converged, mean
updates and object-model rebuilds, the success count with its 95% CI over objects, the
failures by kind), and in its report.md (the success table and the per-object table)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from helpers import agrees, markdown_table, store_rows
from mantra.eval.stats import summarise_rates

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER = RESULTS / "online_20x3"


def _index_entry(folder: str) -> str:
    """The bullet of results/README.md about ``folder``, line breaks as spaces."""
    text = (RESULTS / "README.md").read_text()
    entry = text.split(f"\n- `{folder}/`", 1)[1].split("\n- `", 1)[0]
    return " ".join(entry.split())


def _rows() -> list[dict]:
    rows = store_rows(FOLDER / "online_20x3.sqlite")
    assert {r["code"][:7] for r in rows} == {"d407899"} and not any(r["dirty"] for r in rows)
    return rows


def _per_object(rows: list[dict]) -> dict[str, list[bool]]:
    per = defaultdict(list)
    for r in rows:
        per[r["object"]].append(bool(r["success"]))
    return per


def test_the_index_entry_recomputes_from_the_store():
    rows = _rows()
    entry = _index_entry("online_20x3")
    assert "Commit d407899, clean tree" in entry
    n = len(rows)
    assert n == 60 and len({r["object"] for r in rows}) == 20
    assert {r["trial"] for r in rows} == {0, 1, 2} and "20 objects x 3 trials" in entry
    conv = sum(bool(r["metrics"]["converged"]) for r in rows)
    updates = np.mean([r["metrics"]["n_updates"] for r in rows])
    rebuilds = np.mean([r["metrics"]["n_refreshes"] for r in rows])
    assert f"{conv}/{n} episodes converged (mean {updates:.1f} updates, {rebuilds:.1f} object-model rebuilds)" in entry
    k = sum(r["success"] for r in rows)
    s = summarise_rates(_per_object(rows))
    assert (f"**{k}/{n} = {100 * k / n:.1f}%** lifted the object "
            f"[{100 * s.ci[0]:.1f}, {100 * s.ci[1]:.1f}]") in entry
    reasons = [r["metrics"]["reason"] for r in rows if not r["success"]]
    beside = sum(x.startswith("the hand never held the object") for x in reasons)
    slipped = sum(x.startswith("the object slipped out of the hand during the lift")
                  for x in reasons)
    assert beside + slipped == n - k
    assert f"(failures: {beside} closed beside the object, {slipped} slipped out during the lift)" in entry


def test_the_report_tables_recompute_from_the_store():
    rows = _rows()
    raw = (FOLDER / "report.md").read_text()
    (method, cond, rate, ci, objects, trials), = markdown_table(raw, "| method | condition |")
    assert (method, cond) == ("wsg50", "carry")
    s = summarise_rates(_per_object(rows))
    assert agrees(100 * s.mean, rate.removesuffix("%"))
    assert ci == f"[{100 * s.ci[0]:.1f}, {100 * s.ci[1]:.1f}]"
    assert (int(objects), int(trials)) == (s.n_objects, s.n_trials)
    per = _per_object(rows)
    table = markdown_table(raw, "| object | wsg50/carry |")
    assert {o for o, _ in table} == set(per)
    for obj, cell in table:
        assert cell == f"{sum(per[obj])}/{len(per[obj])}", obj
