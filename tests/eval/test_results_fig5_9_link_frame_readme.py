"""The headline numbers of results/fig5_9_link_frame/README.md (the superseded link-frame
run) recompute from its stores: the provenance, the results table with its 95% CIs, the
thesis' t-test, the synthesis times, what optimisation gains per method and per shape, the
failures by reason, the K_Q sweep and the off-manifest table."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers import agrees, markdown_table, outcomes, rate_cell, store_rows
from mantra.eval.stats import paired_tests

ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / "results" / "fig5_9_link_frame"
MANIFEST = ROOT / "framework" / "data" / "objects" / "manifest.yaml"
CONDITIONS = ("noise_opt", "noise_no_opt", "clean_opt", "clean_no_opt")
METHODS = ("gmm", "kde", "gmm_kq15")


def _text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())


@pytest.fixture(scope="module")
def stores() -> dict[str, list[dict]]:
    return {"main": store_rows(FOLDER / "fig5_9.sqlite"),
            "kq30": store_rows(FOLDER / "kq30" / "kq30.sqlite"),
            "off": store_rows(FOLDER / "offmanifest" / "offmanifest.sqlite")}




def _pct(o: dict) -> float:
    return 100 * sum(o.values()) / len(o)




def _per_object(o: dict[tuple[str, int], bool]) -> dict[str, int]:
    out: dict[str, int] = {}
    for (obj, _), v in o.items():
        out[obj] = out.get(obj, 0) + v
    return out


def test_the_provenance_recomputes(stores):
    text = _text()
    code = {}
    for r in stores["main"]:
        code[r["code"][:7]] = code.get(r["code"][:7], 0) + 1
    assert not any(r["dirty"] for rows in stores.values() for r in rows)
    (c1, n1), (c2, n2) = sorted(code.items(), key=lambda kv: -kv[1])
    assert f"{n1:,} trials at commit {c1} and {n2:,} at {c2}, both with clean trees" in text
    assert {r["code"][:7] for r in stores["kq30"]} == {"8e31cd8"}
    assert f"Code: commit {stores['off'][0]['code'][:7]}, clean tree, {len(stores['off'])} trials" in text
    assert {r["code"][:7] for r in stores["off"]} == {"4bc746b"}


def test_the_results_table_and_the_thesis_test_recompute(stores):
    table = markdown_table((FOLDER / "README.md").read_text(), "| method | noise + opt |")
    assert [row[0].split()[0] for row in table] == list(METHODS)
    for name, *cells in table:
        for cond, cell in zip(CONDITIONS, cells, strict=True):
            assert cell == rate_cell(outcomes(stores["main"], name.split()[0], cond)), (name, cond)
    text = _text()
    m = re.search(r"noise \+ opt: ([+-][\d.]+) points, t = ([\d.-]+), p = ([\d.]+)\)", text)
    tests = {c: paired_tests(outcomes(stores["main"], "gmm", c),
                             outcomes(stores["main"], "kde", c))["trials"] for c in CONDITIONS}
    t = tests["noise_opt"]
    assert agrees(100 * t.mean_difference, m[1]) and agrees(t.statistic, m[2]) and agrees(t.p_value, m[3])
    assert all(t.mean_difference < 0 for t in tests.values())  # "the KDE is ahead ... in every"


def test_the_synthesis_times_recompute(stores):
    text = _text()
    synth = {}
    for method in METHODS:
        rs = [r for r in stores["main"] if r["method"] == method and r["condition"] in ("noise_opt", "clean_opt")]
        synth[method] = sum(float(np.mean([r["metrics"][f"time_{s}_s"] for r in rs]))
                            for s in ("query_density", "sampling_ranking", "optimisation"))
    assert (f"GMM {synth['gmm']:.3f} s, KDE {synth['kde']:.3f} s, gmm_kq15 "
            f"{synth['gmm_kq15']:.3f} s") in text
    assert f"by {synth['kde'] / synth['gmm']:.1f}x" in text


def test_what_optimisation_gains_recomputes(stores):
    raw = (FOLDER / "README.md").read_text()
    table = markdown_table(raw, "| method | noise: gain, objects + / - |")
    assert [row[0] for row in table] == list(METHODS)
    for method, *cells in table:
        for noise, cell in zip(("noise", "clean"), cells, strict=True):
            opt = outcomes(stores["main"], method, f"{noise}_opt")
            no = outcomes(stores["main"], method, f"{noise}_no_opt")
            po, pn = _per_object(opt), _per_object(no)
            gain, plus, minus = re.fullmatch(r"([+-][\d.]+) points, (\d+) / (\d+)", cell).groups()
            assert agrees(_pct(opt) - _pct(no), gain), (method, noise)
            # objects that gain or lose at least 2 of their 10 trials
            assert (int(plus), int(minus)) == (sum(po[o] - pn[o] >= 2 for o in po),
                                               sum(pn[o] - po[o] >= 2 for o in po)), (method, noise)
    shape = {o["id"]: o["shape"].replace("nonconvex", "non-convex")
             for o in yaml.safe_load(MANIFEST.read_text())["objects"]}
    for label, *cells in markdown_table(raw, "| shape (objects) |"):
        name, n = re.fullmatch(r"(\S+) \((\d+)\)", label).groups()
        for method, cell in zip(METHODS, cells, strict=True):
            opt = {k: v for k, v in outcomes(stores["main"], method, "noise_opt").items()
                   if shape[k[0]] == name}
            no = {k: v for k, v in outcomes(stores["main"], method, "noise_no_opt").items()
                  if shape[k[0]] == name}
            assert len({o for o, _ in opt}) == int(n), name
            assert cell == f"{_pct(no):.0f} -> {_pct(opt):.0f}", (name, method)
    text = _text()
    for obj in ("box_070_070_070", "box_070_040_030"):
        before = _per_object(outcomes(stores["main"], "gmm", "noise_no_opt"))[obj]
        after = _per_object(outcomes(stores["main"], "gmm", "noise_opt"))[obj]
        assert f"{before}/10 -> {after}/10 on {obj}" in text, obj


def test_the_failures_by_reason_recompute(stores):
    kinds = ("the hand never held the object", "the object slipped out of the hand",
             "the object fell off the table")
    table = markdown_table((FOLDER / "README.md").read_text(), "| method, condition | missed")
    assert len(table) == 5
    for label, *cells in table:
        method, opt = label.split(", ")
        cond = "noise_opt" if opt == "opt" else "noise_no_opt"
        failed = [r["metrics"]["reason"] for r in stores["main"]
                  if r["method"] == method and r["condition"] == cond and not r["success"]]
        got = [sum(x.startswith(k) for x in failed) for k in kinds]
        assert sum(got) == len(failed) and list(map(int, cells)) == got, label


def test_the_k_q_sweep_and_the_off_manifest_table_recompute(stores):
    text = _text()
    main, kq30, off = stores["main"], stores["kq30"], stores["off"]
    on = {m: outcomes(main, m, "noise_opt") for m in METHODS}
    on["gmm_kq30"] = outcomes(kq30, "gmm_kq30", "noise_opt")
    assert (f"{_pct(on['gmm']):.1f}% (K_Q = 5), {_pct(on['gmm_kq15']):.1f}% (15), "
            f"{rate_cell(on['gmm_kq30'])} (30;") in text
    assert f"K_Q = 30 gets {_pct(on['gmm_kq30']):.1f}%" in text
    assert f"K_Q = 30 is {_pct(on['gmm_kq15']) - _pct(on['gmm_kq30']):.0f} point below K_Q = 15" in text
    offo = {m: outcomes(off, m, "noise_opt") for m in (*METHODS, "gmm_kq30")}
    assert (f"Off the manifest the two are equal too ({_pct(offo['gmm_kq15']):.1f}% and "
            f"{_pct(offo['gmm_kq30']):.1f}%)") in text
    table = markdown_table((FOLDER / "README.md").read_text(), "| method | off the manifest")
    assert [row[0].split()[0] for row in table] == [*METHODS, "gmm_kq30"]
    for name, rate, on_cell, change in table:
        method = name.split()[0]
        assert rate == rate_cell(offo[method]), method
        if method != "gmm_kq30":
            assert agrees(_pct(on[method]), on_cell.removesuffix("%")), method
            assert agrees(_pct(offo[method]) - _pct(on[method]), change), (method, change)
    for method, said in (("gmm", " points for K_Q = 5"), ("gmm_kq15", " for K_Q = 15")):
        gap_on, gap_off = _pct(on[method]) - _pct(on["kde"]), _pct(offo[method]) - _pct(offo["kde"])
        assert f"from {gap_on:.1f} to {gap_off:.1f}{said}" in text, method
    t = paired_tests(offo["gmm_kq15"], offo["gmm"])["objects"]
    assert f"(+{100 * t.mean_difference:.1f} points, p = {t.p_value:.2f} over objects)" in text
    d = _pct(offo["gmm_kq30"]) - _pct(offo["gmm_kq15"])
    assert f"K_Q = 30 is no better than 15 here ({d:.1f} points)" in text


def test_the_query_density_diagnostics_recompute(stores):
    """From query_density_diagnostics/per_object.csv (the mean over links of per_link.csv,
    joined with the store's success rates, which recompute from the store too)."""
    import csv

    from scipy.stats import spearmanr

    folder = FOLDER / "query_density_diagnostics"
    per = list(csv.DictReader((folder / "per_object.csv").open(newline="")))
    assert len(per) == 60
    for method in METHODS:
        for cond in CONDITIONS:
            rate = {o: k / 10 for o, k in _per_object(outcomes(stores["main"], method, cond)).items()}
            assert all(float(r[f"{method}.{cond}"]) == pytest.approx(rate[r["object"]]) for r in per)
    col = {k: np.array([float(r[k]) for r in per]) for k in per[0] if k != "object"}
    text = _text()
    for k, label in ((5, "gmm"), (15, "gmm_kq15")):
        ours, sk = col[f"{label}.em_ours_ll"], col[f"{label}.em_sklearn_ll"]
        m = re.search(rf"K = {k}: (?:mean difference )?([+-][\d.]+)(?: nat per sample)? "
                      r"\((?:median )?([\d.]+) vs ([\d.]+)\)", text)
        assert agrees(float(np.mean(ours - sk)), m[1]), k
        assert agrees(float(np.median(ours)), m[2]) and agrees(float(np.median(sk)), m[3]), k
    held = {m: f"{np.median(col[f'{m}.heldout_ll']):.1f}" for m in METHODS}
    assert (f"held-out log-likelihood on fresh Alg. 6 samples is {held['gmm']} nats. The KDE's "
            f"is {held['kde']} and K_Q = 15's is {held['gmm_kq15']}") in text
    gap = {m: col[f"{m}.gap_mm"] for m in METHODS}
    assert (f"land a median {np.median(gap['gmm']):.1f} mm from the Alg. 6 samples they "
            f"approximate. That is {np.median(gap['gmm_kq15']):.1f} mm for K_Q = 15 and "
            f"{np.median(gap['kde']):.1f} mm for the KDE") in text
    largest = int(np.sum((gap["gmm"] > gap["gmm_kq15"]) & (gap["gmm"] > gap["kde"])))
    assert largest == 60 and "K_Q = 5's gap is the largest on every one of the 60 objects" in text
    assert f"K_Q = 15's exceeds the KDE's on {int(np.sum(gap['gmm_kq15'] > gap['kde']))} of them" in text
    rho = spearmanr(col["gmm.noise_opt"] - col["kde.noise_opt"], gap["gmm"])
    m = re.search(r"Spearman rho = ([\d.-]+), p = ([\d.]+)", text)
    assert agrees(rho.statistic, m[1]) and agrees(rho.pvalue, m[2])
