"""The headline numbers of results/active_vision_table6_1/README.md and
results/active_vision_table6_1_t1/README.md recompute from their stores: the Table 6.1 rows
(success, views per phase, planning views, collision probability, safe reaches, wall time),
the paired t-tests, the per-object table, the trial-0 and trials-1-3 figures and the goals."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from helpers import agrees, markdown_table, store_rows
from mantra.eval.stats import paired_tests

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER, FIRST = RESULTS / "active_vision_table6_1", RESULTS / "active_vision_table6_1_t1"
HANDS = {"DLR/HIT II": "dlr_hit2", "WSG 50": "wsg50"}
STRATEGIES = ("nbv", "random", "full")


def _text(folder: Path) -> str:
    return " ".join((folder / "README.md").read_text().split())


def _cells(rows: list[dict], hand: str, strategy: str) -> list[dict]:
    out = [r for r in rows if r["condition"] == hand and r["method"] == strategy]
    assert out, (hand, strategy)
    return out


def _mean(rows: list[dict], key: str) -> float:
    """Mean of a metric over the episodes that record a finite value (as the report's
    trial-metrics table): the planning views and collision probability of an episode
    that executed no grasp are not recorded."""
    v = [float(r["metrics"][key]) for r in rows
         if isinstance(r["metrics"].get(key), (int, float)) and math.isfinite(r["metrics"][key])]
    return float(np.mean(v))


def _count(cell: str) -> tuple[int, int]:
    k, n = re.match(r"(\d+)/(\d+)", cell).groups()
    return int(k), int(n)


def _outcomes(rows: list[dict], hand: str, strategy: str) -> dict[tuple[str, int], bool]:
    return {(r["object"], r["trial"]): bool(r["success"]) for r in _cells(rows, hand, strategy)}


def test_the_result_table_recomputes_from_the_store():
    rows = store_rows(FOLDER / "table6_1.sqlite")
    assert len(rows) == 336
    assert {r["code"][:7] for r in rows} == {"506f4bf"} and not any(r["dirty"] for r in rows)
    table = markdown_table((FOLDER / "README.md").read_text(), "| hand | strategy | success")
    assert len(table) == 6
    for label, strategy, success, p1, p2, planning, collision, safe, wall in table:
        sub = _cells(rows, HANDS[label], strategy)
        k = sum(r["success"] for r in sub)
        assert success == f"{k}/{len(sub)} = {100 * k / len(sub):.1f}%", (label, strategy)
        for key, printed in (("views_phase1", p1), ("views_phase2", p2),
                             ("grasp_views", planning), ("collision_probability", collision),
                             ("wall_total_s", wall.removesuffix(" s"))):
            assert agrees(_mean(sub, key), printed), (label, strategy, key, printed)
        assert _count(safe) == (sum(bool(r["metrics"]["safe"]) for r in sub), len(sub))


def test_the_paired_t_tests_recompute():
    rows = store_rows(FOLDER / "table6_1.sqlite")
    raw = (FOLDER / "README.md").read_text()
    table = markdown_table(raw, "| hand | comparison | difference")
    assert len(table) == 4
    for label, comparison, diff, t, p in table:
        a, b = comparison.split(" vs ")
        tt = paired_tests(_outcomes(rows, HANDS[label], a), _outcomes(rows, HANDS[label], b))
        obj = tt["objects"]
        assert obj.n_pairs == 14
        assert agrees(100 * obj.mean_difference, diff.removesuffix(" points")), (label, comparison)
        assert agrees(obj.statistic, t) and agrees(obj.p_value, p), (label, comparison)
    # the thesis' pairing, over the 4 trials, nbv against random
    said = re.search(r"the t-tests give p = ([\d.]+) \(DLR/HIT II\) and p = ([\d.]+) \(WSG 50\)",
                     " ".join(raw.split())).groups()
    for hand, printed in zip(("dlr_hit2", "wsg50"), said, strict=True):
        tr = paired_tests(_outcomes(rows, hand, "nbv"), _outcomes(rows, hand, "random"))["trials"]
        assert tr.n_pairs == 4 and agrees(tr.p_value, printed), (hand, printed)


def test_the_per_object_table_recomputes():
    rows = store_rows(FOLDER / "table6_1.sqlite")
    table = markdown_table((FOLDER / "README.md").read_text(), "| object | DLR/HIT II | WSG 50 |")
    assert len(table) == 14
    for obj, *hands in table:
        for hand, cell in zip(("dlr_hit2", "wsg50"), hands, strict=True):
            got = [sum(r["success"] for r in _cells(rows, hand, s) if r["object"] == obj)
                   for s in STRATEGIES]
            assert cell == " / ".join(map(str, got)), (obj, hand)


def test_the_trial_splits_recompute():
    """Trial 0 (the seeds min_link_contacts was picked on), trials 1-3 (nothing tuned) and
    nbv against random trial by trial."""
    rows = store_rows(FOLDER / "table6_1.sqlite")
    text = _text(FOLDER)

    def k(hand, strategy, trials):
        sub = [r for r in _cells(rows, hand, strategy) if r["trial"] in trials]
        return sum(r["success"] for r in sub), len(sub)

    t0 = {(h, s): "{}/{}".format(*k(h, s, {0})) for h in HANDS.values() for s in ("nbv", "full")}
    assert (f"It gives nbv {t0['dlr_hit2', 'nbv']} on the DLR/HIT II and {t0['wsg50', 'nbv']} "
            f"on the WSG 50. Full is {t0['dlr_hit2', 'full']} and {t0['wsg50', 'full']}") in text
    late = {(h, s): k(h, s, {1, 2, 3}) for h in HANDS.values() for s in STRATEGIES}
    pct = {key: f"{100 * a / b:.1f}%" for key, (a, b) in late.items()}
    kn, nn = late["dlr_hit2", "nbv"]
    assert (f"DLR/HIT II: nbv {kn}/{nn} = {pct['dlr_hit2', 'nbv']}, random "
            f"{pct['dlr_hit2', 'random']}, full {pct['dlr_hit2', 'full']}.") in text
    assert (f"WSG 50: nbv {pct['wsg50', 'nbv']}, random {pct['wsg50', 'random']}, full "
            f"{pct['wsg50', 'full']}.") in text
    for label, hand in HANDS.items():
        per = ", ".join(f"{k(hand, 'nbv', {t})[0]}-{k(hand, 'random', {t})[0]}"
                        for t in range(4))
        assert f"{label} {per}" in text, (label, per)


def test_the_goals_and_the_lego_recompute():
    rows = store_rows(FOLDER / "table6_1.sqlite")
    text = _text(FOLDER)

    def rate(hand, strategy):
        sub = _cells(rows, hand, strategy)
        return 100 * sum(r["success"] for r in sub) / len(sub)

    d_dlr = rate("dlr_hit2", "nbv") - rate("dlr_hit2", "random")
    d_wsg = rate("wsg50", "nbv") - rate("wsg50", "random")
    assert (f"It is +{d_dlr:.1f} points with the DLR/HIT II and +{d_wsg:.1f} with the WSG 50"
            in text)
    above = {h: rate(h, "nbv") - rate(h, "full") for h in HANDS.values()}
    assert len({f"{v:.1f}" for v in above.values()}) == 1
    assert f"NBV is {above['wsg50']:.1f} points *above* the full reconstruction" in text
    views = [f"{_mean(_cells(rows, h, 'nbv'), 'grasp_views'):.2f}" for h in HANDS.values()]
    assert f"{views[0]} (DLR/HIT II) and {views[1]} (WSG 50)" in text
    # the nbv episodes counted as not safe: the lego, with nothing executed
    unsafe = [r for r in _cells(rows, "dlr_hit2", "nbv") if not r["metrics"]["safe"]]
    assert {r["object"] for r in unsafe} == {"lego"} and len(unsafe) == 4
    assert not any("lift_height_achieved" in r["metrics"] for r in unsafe)
    assert "The four DLR/HIT II nbv episodes counted as not safe are the lego" in text
    lego = [r["success"] for r in _cells(rows, "dlr_hit2", "full") if r["object"] == "lego"]
    assert f"fails the lego as well ({sum(lego)}/{len(lego)})" in text
    # every executed nbv reach was safe
    assert all(r["metrics"]["safe"] for h in HANDS.values() for r in _cells(rows, h, "nbv")
               if "lift_height_achieved" in r["metrics"])


@pytest.mark.parametrize("hand_label", list(HANDS))
def test_the_first_pass_table_recomputes(hand_label):
    rows = store_rows(FIRST / "table6_1_t1.sqlite")
    assert len(rows) == 84
    assert {r["code"][:7] for r in rows} == {"5c096ac"} and not any(r["dirty"] for r in rows)
    table = markdown_table((FIRST / "README.md").read_text(), "| hand | strategy | success")
    mine = [row for row in table if row[0] == hand_label]
    assert len(mine) == 3
    for _, strategy, success, planning, views, collision, safe in mine:
        sub = _cells(rows, HANDS[hand_label], strategy)
        k = sum(r["success"] for r in sub)
        pct = "100" if k == len(sub) else f"{100 * k / len(sub):.1f}"
        assert success == f"{k}/{len(sub)} = {pct}%", (hand_label, strategy)
        for key, printed in (("grasp_views", planning), ("views_total", views),
                             ("collision_probability", collision)):
            assert agrees(_mean(sub, key), printed), (hand_label, strategy, key, printed)
        assert _count(safe) == (sum(bool(r["metrics"]["safe"]) for r in sub), len(sub))


def test_the_first_pass_wall_times_and_goals_recompute():
    rows = store_rows(FIRST / "table6_1_t1.sqlite")
    text = _text(FIRST)
    for strategy in STRATEGIES:  # the episode's own clock, wall_total_s
        w = [f"{_mean(_cells(rows, h, strategy), 'wall_total_s'):.0f}" for h in HANDS.values()]
        assert f"{strategy}: {w[0]} s / {w[1]} s" in text, (strategy, w)
    # random plans the nbv episode first for its view counts: the trial's wall time
    w = [f"{_mean(_cells(rows, h, 'random'), 'trial_wall_s'):.0f}" for h in HANDS.values()]
    assert f"{w[0]} s / {w[1]} s with the nbv episode it plans first" in text, w

    def rate(hand, strategy):
        sub = _cells(rows, hand, strategy)
        return 100 * sum(r["success"] for r in sub) / len(sub)

    assert (f"It is {rate('dlr_hit2', 'nbv') - rate('dlr_hit2', 'random'):+.1f} points with the "
            f"DLR/HIT II and {rate('wsg50', 'nbv') - rate('wsg50', 'random'):+.1f} with the "
            "WSG 50") in text
    assert (f"The WSG 50 is {rate('wsg50', 'nbv') - rate('wsg50', 'full'):.0f} points above the "
            f"full reconstruction; the DLR/HIT II is "
            f"{rate('dlr_hit2', 'full') - rate('dlr_hit2', 'nbv'):.0f} below it") in text
    views = [f"{_mean(_cells(rows, h, 'nbv'), 'grasp_views'):.1f}" for h in HANDS.values()]
    assert f"{views[0]} and {views[1]} views" in text
    # the unsafe random reaches: 2-3 of 14 per hand, at probabilities 0.998-1
    unsafe = {h: [r["metrics"]["collision_probability"] for r in _cells(rows, h, "random")
                  if not r["metrics"]["safe"]] for h in HANDS.values()}
    lo, hi = min(min(v) for v in unsafe.values()), max(max(v) for v in unsafe.values())
    n = sorted(len(v) for v in unsafe.values())
    assert f"{n[0]}-{n[-1]} of 14 random ones per hand" in text and agrees(lo, "0.998")
    assert hi == 1.0 and "probabilities of 0.998-1" in text
    assert all(r["metrics"]["safe"] for h in HANDS.values() for r in _cells(rows, h, "nbv"))
