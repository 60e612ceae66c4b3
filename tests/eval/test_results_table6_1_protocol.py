"""results/active_vision_table6_1/README.md's "Every difference from the thesis' protocol"
recomputes from its store: the slip-limited successes, the random baseline's episodes
that executed nothing, and the view counts."""

from __future__ import annotations

import statistics
from pathlib import Path

import pytest

from helpers import store_rows

FOLDER = Path(__file__).resolve().parents[2] / "results" / "active_vision_table6_1"
HANDS = {"dlr_hit2": "DLR/HIT II", "wsg50": "WSG 50"}


@pytest.fixture(scope="module")
def rows():
    return store_rows(FOLDER / "table6_1.sqlite")


@pytest.fixture(scope="module")
def text():
    return " ".join((FOLDER / "README.md").read_text().split())


def _cell(rows, method, hand):
    return [r for r in rows if r["method"] == method and r["condition"] == hand]


@pytest.mark.parametrize("hand", HANDS)
@pytest.mark.parametrize("method", ["nbv", "random", "full"])
def test_the_slip_table(rows, text, method, hand):
    ok, held, n = _slip_row(_cell(rows, method, hand), text, method, hand)
    # the report's slip-limited column is the same count
    report = (FOLDER / "report.md").read_text()
    assert f"| {method} | {hand} | {100 * len(ok) / n:.1f}% |" in report
    assert f"| {100 * held / n:.1f}% |" in report


def _slip_row(cell, text, method, hand):
    """Check a README's slip-table row of one cell; returns (successes, held, n)."""
    ok = [r for r in cell if r["success"]]
    held = sum(r["metrics"]["slip"] <= 0.01 for r in ok)
    med = 100 * statistics.median(r["metrics"]["slip"] for r in ok)
    n = len(cell)
    assert (f"| {HANDS[hand]} | {method} | {len(ok)}/{n} | {held}/{n} = "
            f"{100 * held / n:.1f}% | {med:.2f} cm |") in text
    return ok, held, n


def test_random_episodes_that_executed_nothing(rows, text):
    for hand, total, after2 in (("dlr_hit2", 19, 11), ("wsg50", 10, None)):
        cell = _cell(rows, "random", hand)
        idle = [r for r in cell if "lift_height_achieved" not in r["metrics"]]
        assert len(idle) == total and not any(r["success"] for r in idle)
        assert all(r["metrics"]["reason"].startswith("no grasp found") for r in idle)
        if after2 is not None:
            assert sum(r["metrics"]["reason"] == "no grasp found in 2 views"
                       for r in idle) == after2
    assert "19 of 56 DLR/HIT II episodes (11 after 2 views) and 10 of 56 WSG 50" in text


def test_the_view_counts(rows, text):
    exceed = {h: sum(r["metrics"]["grasp_views"] > r["metrics"]["views_phase1"]
                     for r in _cell(rows, "nbv", h)) for h in HANDS}
    assert (f"It exceeds the phase-1 count in {exceed['dlr_hit2']} of 56 nbv episodes with "
            f"the DLR/HIT II and {exceed['wsg50']} of 56 with the WSG 50") in text
    first = {h: sum(r["metrics"]["cycles"] == 1 and r["metrics"]["safe"]
                    for r in _cell(rows, "nbv", h)) for h in HANDS}
    assert f"{first['dlr_hit2']}/56 and {first['wsg50']}/56 nbv episodes accept" in text
    ex = {h: [r for r in _cell(rows, "nbv", h) if "lift_height_achieved" in r["metrics"]]
          for h in HANDS}
    total = {h: statistics.mean(r["metrics"]["views_total"] for r in ex[h]) for h in HANDS}
    assert (f"nbv used {total['dlr_hit2']:.2f} views with the DLR/HIT II and "
            f"{total['wsg50']:.2f} with the WSG 50 (over the {len(ex['dlr_hit2'])} and "
            f"{len(ex['wsg50'])} episodes that executed a grasp)") in text


def test_the_eq_6_15_table(text):
    rows = store_rows(FOLDER / "eq6_15" / "eq6_15.sqlite")
    assert len(rows) == 28 and {(r["code"][:7], r["dirty"]) for r in rows} == {("4d2d091", 0)}
    for hand, name in HANDS.items():
        for method, label in (("nbv", "ours (free = 0)"), ("nbv_eq6_15_as_printed",
                                                           "as printed")):
            cell = _cell(rows, method, hand)
            ex = [r["metrics"] for r in cell if "swept_free" in r["metrics"]]
            free = [m["swept_free"] for m in ex]
            printed = [m["collision_probability_as_printed"] for m in ex]
            assert printed == [1.0] * len(ex)
            views = statistics.mean(r["metrics"]["views_total"] for r in cell)
            cycles = statistics.mean(r["metrics"]["cycles"] for r in cell)
            row = (f"| {name} | {label} | {sum(r['success'] for r in cell)}/7 | "
                   f"{sum(r['metrics']['safe'] for r in cell)}/7 | {views:.2f} | {cycles:.2f} | "
                   f"{min(free):,}-{max(free):,} | 1.0 in {len(ex)} of {len(ex)} |")
            assert row in text, row
    # the bound quoted: the fewest free voxels at the clamp already give p = 1 in doubles
    fewest = min(r["metrics"]["swept_free"] for r in rows if "swept_free" in r["metrics"])
    assert f"1 - 0.88^{fewest}" in text and 1 - 0.88 ** fewest == 1.0
    assert 0.88 ** 5 > 0.5 > 0.88 ** 6  # "fewer than 6 swept voxels"


def test_the_wsg50_half_repeats_trial_by_trial():
    a = {(r["method"], r["object"]): r for r in store_rows(FOLDER / "eq6_15" / "eq6_15.sqlite")
         if r["condition"] == "wsg50"}
    b = {(r["method"], r["object"]): r
         for r in store_rows(FOLDER / "eq6_15" / "eq6_15_wsg50.sqlite")}
    assert set(a) == set(b) and len(b) == 14
    assert {r["code"][:7] for r in b.values()} == {"09e380f"}
    for k in a:
        assert a[k]["success"] == b[k]["success"]
        for m in ("views", "slip", "swept_free", "collision_probability", "wrist_pose"):
            assert a[k]["metrics"].get(m) == b[k]["metrics"].get(m), (k, m)


@pytest.mark.parametrize("hand", HANDS)
@pytest.mark.parametrize("method", ["nbv", "random", "full"])
def test_the_issue23_slip_table(method, hand):
    folder = FOLDER.parent / "active_vision_table6_1_issue23"
    text = " ".join((folder / "README.md").read_text().split())
    _, held, n = _slip_row(_cell(store_rows(folder / "table6_1.sqlite"), method, hand), text,
                           method, hand)
    assert f"| {100 * held / n:.1f}% |" in (folder / "report.md").read_text()


def test_the_wsg50_nbv_cell_on_todays_code():
    from scipy.stats import binomtest

    folder = FOLDER.parent / "active_vision_table6_1_issue23"
    text = " ".join((folder / "README.md").read_text().split())
    new = {(r["object"], r["trial"]): r
           for r in store_rows(folder / "wsg50_nbv_today" / "wsg50_nbv.sqlite")}
    old = {(r["object"], r["trial"]): r for r in store_rows(folder / "table6_1.sqlite")
           if r["method"] == "nbv" and r["condition"] == "wsg50"}
    assert set(new) == set(old) and len(new) == 56
    assert {(r["code"][:7], r["dirty"]) for r in new.values()} == {("0fae5d0", 0)}
    k_new = sum(r["success"] for r in new.values())
    k_old = sum(r["success"] for r in old.values())
    won = sum(new[k]["success"] and not old[k]["success"] for k in new)
    lost = sorted(k for k in new if old[k]["success"] and not new[k]["success"])
    p = binomtest(won, won + len(lost)).pvalue
    assert (f"**{k_new}/56 = {100 * k_new / 56:.1f}%** against {k_old}/56 here, paired by "
            f"seed {won} won and {len(lost)} lost") in text and f"p = {p:.2f}" in text
    assert lost == [("duck", 0), ("jenga", 1), ("teddy", 0)]
    same = sum(new[k]["metrics"]["views"] == old[k]["metrics"]["views"] for k in new)
    assert f"{same} of the 56 episodes take exactly the same views" in text
    held = sum(r["metrics"]["slip"] <= 0.01 for r in new.values() if r["success"])
    assert f"Within 1 cm of slip: {held}/56" in text
