"""The headline numbers of results/fig5_9_query_frame/README.md recompute from its stores
(issue 22): the results table, contact frame against link frame and GMM against KDE paired
by seed (won / lost, sign test, t-test over objects), the GMM's failures, the synthesis
times and the idle bench (bench_grasp.json). The SAPIEN agreement is in
test_results_sapien_readme.py."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from helpers import agrees, markdown_table, outcomes, sign_p, store_rows
from mantra.eval.stats import paired_tests

FOLDER = Path(__file__).resolve().parents[2] / "results" / "fig5_9_query_frame"
COLUMNS = (("manifest", "noise_opt"), ("manifest", "noise_no_opt"), ("off", "noise_opt"))
NEVER_HELD = "the hand never held the object"


def _text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())


@pytest.fixture(scope="module")
def stores() -> dict[str, list[dict]]:
    out = {"manifest": store_rows(FOLDER / "query_frame.sqlite"),
           "off": store_rows(FOLDER / "query_frame_offmanifest.sqlite")}
    for rows in out.values():
        assert {r["code"][:7] for r in rows} == {"1505d25"} and not any(r["dirty"] for r in rows)
        assert {r["trial"] for r in rows} == {0, 1}
    return out




def _pct(o: dict) -> float:
    return 100 * sum(o.values()) / len(o)




def test_the_results_table_recomputes(stores):
    table = markdown_table((FOLDER / "README.md").read_text(), "| method | manifest, noise + opt |")
    assert [row[0].split()[0] for row in table] == ["gmm", "gmm_link", "kde", "kde_link"]
    for name, *cells in table:
        method = name.split()[0]
        for (store, cond), cell in zip(COLUMNS, cells, strict=True):
            o = outcomes(stores[store], method, cond)
            assert len(o) == (120 if store == "manifest" else 80)
            assert cell == f"{_pct(o):.1f}% ({sum(o.values())}/{len(o)})", (method, store, cond)
    text = _text()
    base = [f"{_pct(outcomes(stores['manifest'], m, 'noise_opt')):.1f}%" for m in ("gmm_link", "kde_link")]
    assert f"on these seeds exactly ({base[0]} and {base[1]} in noise + opt)" in text


def _pairing(stores, store, cond, a, b):
    oa, ob = outcomes(stores[store], a, cond), outcomes(stores[store], b, cond)
    assert oa.keys() == ob.keys()
    won = sum(oa[k] and not ob[k] for k in oa)
    lost = sum(ob[k] and not oa[k] for k in oa)
    return _pct(oa) - _pct(ob), won, lost, paired_tests(oa, ob)["objects"]


@pytest.mark.parametrize("label, density, store, cond", [
    ("GMM, manifest, noise + opt:", "gmm", "manifest", "noise_opt"),
    ("GMM, manifest, noise without optimisation:", "gmm", "manifest", "noise_no_opt"),
    ("GMM, off the manifest:", "gmm", "off", "noise_opt"),
    ("KDE, manifest, noise + opt:", "kde", "manifest", "noise_opt"),
    ("KDE, off the manifest:", "kde", "off", "noise_opt")])
def test_the_frame_paired_by_seed(stores, label, density, store, cond):
    said = _text().split(f"- {label} ", 1)[1].split(" - ", 1)[0]
    diff, won, lost, obj = _pairing(stores, store, cond, density, f"{density}_link")
    m = re.match(r"([+-][\d.]+) points, (\d+) (?:trials )?won and (\d+) lost \((?:sign test )?p = ([\d.e-]+)", said)
    assert m, said
    assert agrees(diff, m[1]) and (int(m[2]), int(m[3])) == (won, lost), said
    assert agrees(sign_p(won, lost), m[4]), said
    t = re.search(r"over (?:the 60 )?objects t = ([\d.]+), p = ([\d.e-]+)\)", said)
    if t:
        assert agrees(obj.statistic, t[1]) and agrees(obj.p_value, t[2]), said
    if density == "kde" and store == "manifest":  # and without optimisation: no difference
        d0, w0, l0, _ = _pairing(stores, "manifest", "noise_no_opt", "kde", "kde_link")
        assert d0 == 0 and f"without optimisation: 0 ({w0} won, {l0} lost)" in said


@pytest.mark.parametrize("label, store, cond", [
    ("Manifest, noise + opt:", "manifest", "noise_opt"),
    ("Manifest, without optimisation:", "manifest", "noise_no_opt"),
    ("Off the manifest:", "off", "noise_opt")])
def test_gmm_against_kde_in_the_contact_frame(stores, label, store, cond):
    section = _text().split("**GMM against KDE, both in the contact frame:**", 1)[1]
    said = section.split(f"- {label} ", 1)[1].split(" - ", 1)[0]
    _, won, lost, _ = _pairing(stores, store, cond, "gmm", "kde")
    g = _pct(outcomes(stores[store], "gmm", cond))
    k = _pct(outcomes(stores[store], "kde", cond))
    m = re.match(r"([\d.]+)% against ([\d.]+)%, (?:the GMM winning )?(\d+) (?:trials )?"
                 r"(?:won|and losing) (?:and )?(\d+)(?: lost)? \(p = ([\d.]+)\)", said)
    assert m, said
    assert agrees(g, m[1]) and agrees(k, m[2]) and (int(m[3]), int(m[4])) == (won, lost), said
    assert agrees(sign_p(won, lost), m[5]), said


def test_where_the_gmm_still_fails(stores):
    text = _text()
    rows = [r for r in stores["manifest"] if r["method"] == "gmm" and r["condition"] == "noise_opt"]
    failed = [r for r in rows if not r["success"]]
    assert f"The {len(failed)} failures:" in text
    held = sorted(r["object"] for r in failed if r["metrics"]["reason"].startswith(NEVER_HELD))
    others = [r for r in failed if not r["metrics"]["reason"].startswith(NEVER_HELD)]
    assert all("slipped out of the hand during the lift" in r["metrics"]["reason"] for r in others)
    names = {o: held.count(o) for o in held}
    listed = ", ".join(o + (" twice" if names[o] == 2 else "") for o in sorted(names))
    assert f"{len(held)} are \"the hand never held the object\" ({listed})" in text
    said = re.search(r"By object: (.*?)\. - ", text)[1]
    objs = set(re.findall(r"\b(?:cylinder|sphere|box)_\w+|duck|lego|teddy", said))
    objs |= {f"random_{i}" for i in re.search(r"random_([\d/]+)", said)[1].split("/")}
    assert objs == {r["object"] for r in failed}
    link = outcomes(stores["manifest"], "gmm_link", "noise_opt")
    now = outcomes(stores["manifest"], "gmm", "noise_opt")
    both = sorted({o for (o, _), v in now.items() if not v} & {o for (o, _), v in link.items() if not v})
    assert f"{len(both)} objects fail with both frames: {', '.join(both)}." in text
    lost = sorted(o for (o, t), v in now.items() if link[(o, t)] and not v)
    assert f"The contact frame lost {len(lost)} trials to the link frame: {', '.join(lost)}" in text
    won = {o for (o, t), v in now.items() if v and not link[(o, t)]}
    assert f"It won {len(won)} objects' trials" in text
    named = re.search(r"It won \d+ objects' trials, among them (.*?)\. ## ", text)[1]
    for obj in re.findall(r"; (\w+) was lifted in both frames", named):
        assert all(now[(obj, t)] and link[(obj, t)] for t in (0, 1)), obj
    named = re.sub(r"; \w+ was lifted in both frames", "", named)
    for obj in re.findall(r"\b(?:box|cube|sphere)_\w+|jenga|teddy", named):
        assert obj in won, obj
    for size in re.findall(r"sphere_(\d+)/(\d+)/(\d+)", named):
        assert {f"sphere_{s}" for s in size} <= won


def test_the_synthesis_times_recompute(stores):
    table = markdown_table((FOLDER / "README.md").read_text(), "| method | query density |")
    assert len(table) == 4
    for method, *cells in table:
        rows = [r for r in stores["manifest"] if r["method"] == method and r["condition"] == "noise_opt"]
        got = [float(np.mean([r["metrics"][f"time_{s}_s"] for r in rows]))
               for s in ("query_density", "sampling_ranking", "optimisation")]
        for value, cell in zip([*got, sum(got)], cells, strict=True):
            assert agrees(value, cell.removesuffix(" s")), (method, cell)


def test_the_idle_bench_is_bench_grasp_json():
    bench = json.loads((FOLDER / "bench_grasp.json").read_text())["metrics"]
    table = markdown_table((FOLDER / "README.md").read_text(), "| stage | GMM | KDE |")
    stages = {"query density": "query_density", "sampling + ranking": "sampling_ranking",
              "optimisation": "optimisation", "synthesis total": "total"}
    assert [row[0] for row in table] == list(stages)
    for stage, gmm, kde, faster in table:
        key = stages[stage]
        g, k = bench[f"gmm_{key}_s"], bench[f"kde_{key}_s"]
        assert agrees(g, gmm.removesuffix(" s")) and agrees(k, kde.removesuffix(" s")), stage
        assert agrees(k / g, faster.removesuffix("x")), stage
        assert g <= k


def test_the_goals_recompute(stores):
    goals = _text().split("## Against the issue's goals", 1)[1].split("## ", 1)[0]
    r = {(s, m): f"{_pct(outcomes(stores[s], m, 'noise_opt')):.1f}%"
         for s in ("manifest", "off") for m in ("gmm", "kde")}
    n = len(outcomes(stores["manifest"], "gmm", "noise_opt"))
    assert f"({r['manifest', 'gmm']} on these {n} trials;" in goals
    assert f"The KDE makes it ({r['manifest', 'kde']})" in goals
    assert f"({r['off', 'gmm']}); the KDE makes it ({r['off', 'kde']})" in goals
    _, won, lost, _ = _pairing(stores, "off", "noise_opt", "gmm", "kde")
    assert agrees(sign_p(won, lost), re.search(r"\(p = ([\d.]+)\)", goals)[1])
