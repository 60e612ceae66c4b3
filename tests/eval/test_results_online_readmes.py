"""The online READMEs' headline numbers recompute from their stores: success, the
slip-limited success and the median slip, convergence and the failure reasons."""

from __future__ import annotations

import statistics
from pathlib import Path

import pytest

from helpers import store_rows

RESULTS = Path(__file__).resolve().parents[2] / "results"


def _text(folder):
    return " ".join((RESULTS / folder / "README.md").read_text().split())


def test_online_wsg50_readme():
    rows = store_rows(RESULTS / "online_20x3" / "online_20x3.sqlite")
    text = _text("online_20x3")
    n, ok = len(rows), [r for r in rows if r["success"]]
    assert f"**{len(ok)} / {n} = {100 * len(ok) / n:.1f}%** lifted and held" in text
    conv = sum(r["metrics"]["converged"] for r in rows)
    upd = statistics.mean(r["metrics"]["n_updates"] for r in rows)
    ref = statistics.mean(r["metrics"]["n_refreshes"] for r in rows)
    assert (f"{conv} / {n} episodes converged, after {upd:.1f} updates on average with "
            f"{ref:.1f} object-model refreshes") in text
    held = sum(r["metrics"]["slip"] <= 0.01 for r in ok)
    med = 100 * statistics.median(r["metrics"]["slip"] for r in ok)
    assert f"**With a 1 cm slip limit: {held} / {n} = {100 * held / n:.1f}%.**" in text
    assert f"The median slip of the {len(ok)} successes is {med:.2f} cm" in text
    fails = [r["metrics"]["reason"] for r in rows if not r["success"]]
    beside = sum(f.startswith("the hand never held") for f in fails)
    slipped = sum(f.startswith("the object slipped out") for f in fails)
    assert beside + slipped == len(fails)
    assert f"{beside} closed beside the object (no contact after closing), {slipped} slipped" \
        in text
    assert {r["code"][:7] for r in rows} == {"d407899"} and not any(r["dirty"] for r in rows)
    report = (RESULTS / "online_20x3" / "report.md").read_text()
    assert f"| {100 * len(ok) / n:.1f}% |" in report and f"| {100 * held / n:.1f}% |" in report


def test_online_softhand_slip_paragraph():
    rows = store_rows(RESULTS / "online_softhand_20x3" / "online_softhand_20x3.sqlite")
    text = _text("online_softhand_20x3")
    n, ok = len(rows), [r for r in rows if r["success"]]
    held = sum(r["metrics"]["slip"] <= 0.01 for r in ok)
    med = 100 * statistics.median(r["metrics"]["slip"] for r in ok)
    assert f"**{held} / {n} = {100 * held / n:.1f}%**" in text
    assert f"(median {med:.2f} cm over the {len(ok)} successes)" in text


@pytest.mark.parametrize("folder", ["online_20x3", "online_softhand_20x3"])
def test_online_readmes_state_the_static_execution(folder):
    text = _text(folder)
    # static here; the moving execution is its own folder, which both point to
    assert "executed on" in text and "at rest" in text and "../online_moving_20x3/" in text
