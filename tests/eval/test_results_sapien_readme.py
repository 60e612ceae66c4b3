"""The SAPIEN results recompute from their stores: sapien_noise_opt (no README of its own:
its report.md and its `mantra campaign compare` output) and the agreement of SAPIEN with
PyBullet that results/fig5_9_query_frame/README.md (and results/fig5_9/README.md) state,
recomputed trial by trial from both stores as `mantra campaign compare` does."""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from helpers import agrees, markdown_table, store_rows
from mantra.eval.stats import summarise_rates
from mantra.geometry.se3 import quat_angle

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER = RESULTS / "sapien_noise_opt"
QUERY_FRAME = RESULTS / "fig5_9_query_frame"


def _by_trial(rows: list[dict]) -> dict[tuple, dict]:
    return {(r["method"], r["condition"], r["object"], r["trial"]): r for r in rows}


def _compare(a: dict[tuple, dict], b: dict[tuple, dict]) -> dict[str, float]:
    """``mantra.eval.report.compare_stores`` on rows read without writing to the stores
    (ResultStore opens its file for writing): same tolerances, same counts."""
    common = sorted(set(a) & set(b))
    both = only_a = only_b = neither = same_grasp = agree_same = 0
    for k in common:
        ra, rb = a[k], b[k]
        both += ra["success"] and rb["success"]
        only_a += ra["success"] and not rb["success"]
        only_b += rb["success"] and not ra["success"]
        neither += not ra["success"] and not rb["success"]
        pa = np.asarray(ra["metrics"]["wrist_pose"], float)
        pb = np.asarray(rb["metrics"]["wrist_pose"], float)
        same = bool(np.linalg.norm(pa[:3] - pb[:3]) <= 1e-3 and quat_angle(pa[3:], pb[3:]) <= 1e-2)
        same_grasp += same
        agree_same += same and ra["success"] == rb["success"]
    n = len(common)
    return {"trials": n, "agreement": (both + neither) / n, "both_success": both,
            "only_a_success": only_a, "only_b_success": only_b, "both_failed": neither,
            "success_rate_a": (both + only_a) / n, "success_rate_b": (both + only_b) / n,
            "same_grasp": same_grasp, "agreement_same_grasp": agree_same / same_grasp}


def test_sapien_noise_opt_report_recomputes_from_the_store():
    rows = store_rows(FOLDER / "sapien_noise_opt.sqlite")
    assert len(rows) == 600 and {(r["method"], r["condition"]) for r in rows} == {("gmm", "noise_opt")}
    per = defaultdict(list)
    for r in rows:
        per[r["object"]].append(bool(r["success"]))
    s = summarise_rates(per)
    raw = (FOLDER / "report.md").read_text()
    (method, cond, rate, ci, objects, trials), = markdown_table(raw, "| method | condition |")
    assert (method, cond) == ("gmm", "noise_opt")
    assert agrees(100 * s.mean, rate.removesuffix("%"))
    assert ci == f"[{100 * s.ci[0]:.1f}, {100 * s.ci[1]:.1f}]"
    assert (int(objects), int(trials)) == (60, 600)
    table = markdown_table(raw, "| object | gmm/noise_opt |")
    assert {o for o, _ in table} == set(per)
    for obj, cell in table:
        assert cell == f"{sum(per[obj])}/{len(per[obj])}", obj


def test_sapien_noise_opt_comparison_matches_its_sapien_side():
    """compare_with_pybullet.json is `mantra campaign compare PYBULLET SAPIEN`; the PyBullet
    store it was compared with is not committed (its success, 81.0%, is none of the
    committed gmm noise + opt stores'), so only the SAPIEN side recomputes."""
    rows = store_rows(FOLDER / "sapien_noise_opt.sqlite")
    cmp = json.loads((FOLDER / "compare_with_pybullet.json").read_text())
    n, k = len(rows), sum(r["success"] for r in rows)
    assert cmp["trials"] == n
    assert cmp["both_success"] + cmp["only_b_success"] == k
    assert cmp["both_failed"] + cmp["only_a_success"] == n - k
    assert cmp["success_rate_b"] == pytest.approx(k / n)
    assert cmp["agreement"] == pytest.approx((cmp["both_success"] + cmp["both_failed"]) / n)


def test_the_query_frame_sapien_agreement_recomputes_from_both_stores():
    sapien = store_rows(QUERY_FRAME / "sapien" / "sapien_noise_opt_t2.sqlite")
    assert {r["code"][:7] for r in sapien} == {"1505d25"} and not any(r["dirty"] for r in sapien)
    pybullet = [r for r in store_rows(QUERY_FRAME / "query_frame.sqlite") if r["method"] == "gmm"]
    got = _compare(_by_trial(sapien), _by_trial(pybullet))
    assert got["trials"] == 120
    cmp = json.loads((QUERY_FRAME / "sapien" / "compare_with_pybullet.json").read_text())
    assert cmp == pytest.approx(got)
    text = " ".join((QUERY_FRAME / "README.md").read_text().split())
    n = got["trials"]
    assert f"the two agree on **{100 * got['agreement']:.1f}%** of {n} trials" in text
    assert (f"both succeed {got['both_success']}, both fail {got['both_failed']}, only SAPIEN "
            f"{got['only_a_success']}, only PyBullet {got['only_b_success']}") in text
    assert (f"success is {100 * got['success_rate_a']:.1f}% in SAPIEN against "
            f"{100 * got['success_rate_b']:.1f}%") in text
    assert (f"{got['same_grasp']} of the {n} trials executed the same grasp, and those agree "
            f"on {100 * got['agreement_same_grasp']:.1f}%. The other {n - got['same_grasp']}") in text
    fig5_9 = " ".join((RESULTS / "fig5_9" / "README.md").read_text().split())
    assert f"met, {100 * got['agreement']:.1f}% over {n} trials on the new code" in fig5_9
