"""online_20x3's report.md and the interval its README states recompute from its store:
the success and slip-limited success with their 95% CIs over objects, and the per-object
table (the README's other numbers: test_results_online_readmes.py; its index entry:
test_results_index_readme.py)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from types import SimpleNamespace

from helpers import agrees, markdown_table, store_rows
from mantra.eval.report import within_slip
from mantra.eval.stats import summarise_rates

FOLDER = Path(__file__).resolve().parents[2] / "results" / "online_20x3"


def _rows() -> list[dict]:
    rows = store_rows(FOLDER / "online_20x3.sqlite")
    assert {r["code"][:7] for r in rows} == {"d407899"} and not any(r["dirty"] for r in rows)
    return rows


def _per_object(rows: list[dict], outcome=lambda r: r["success"]) -> dict[str, list[bool]]:
    per = defaultdict(list)
    for r in rows:
        per[r["object"]].append(bool(outcome(r)))
    return per


def _slip_ok(r: dict) -> bool:
    """The report's slip-limited success (mantra.eval.report.within_slip)."""
    return within_slip(SimpleNamespace(success=r["success"], metrics=r["metrics"]))


def _ci(s) -> str:
    return f"[{100 * s.ci[0]:.1f}, {100 * s.ci[1]:.1f}]"


def test_the_readme_interval_recomputes():
    rows = _rows()
    s = summarise_rates(_per_object(rows))
    text = " ".join((FOLDER / "README.md").read_text().split())
    k, n = sum(r["success"] for r in rows), len(rows)
    assert f"**{k} / {n} = {100 * k / n:.1f}%** lifted and held, 95% CI over objects {_ci(s)}." in text


def test_the_report_tables_recompute_from_the_store():
    rows = _rows()
    raw = (FOLDER / "report.md").read_text()
    (method, cond, rate, ci, objects, trials, slip_rate, slip_ci), = markdown_table(
        raw, "| method | condition |")
    assert (method, cond) == ("wsg50", "carry")
    s = summarise_rates(_per_object(rows))
    assert agrees(100 * s.mean, rate.removesuffix("%")) and ci == _ci(s)
    assert (int(objects), int(trials)) == (s.n_objects, s.n_trials)
    sl = summarise_rates(_per_object(rows, _slip_ok))
    assert agrees(100 * sl.mean, slip_rate.removesuffix("%")) and slip_ci == _ci(sl)
    per = _per_object(rows)
    table = markdown_table(raw, "| object | wsg50/carry |")
    assert {o for o, _ in table} == set(per)
    for obj, cell in table:
        assert cell == f"{sum(per[obj])}/{len(per[obj])}", obj
