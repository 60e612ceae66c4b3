"""The headline numbers of results/fig5_9/README.md recompute from its stores: every
success rate of the results table (manifest, 4 conditions) with its 95% CI and of the
off-manifest table, the link-frame rates it compares with, the pairing with the link-frame
stores by seed (won / lost, sign test), the thesis' t-tests, the failures by reason, and
the figures its goals quote."""

import re
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import binomtest

from helpers import agrees, markdown_table, outcomes, rate_cell, store_rows
from mantra.eval.stats import paired_tests

RESULTS = Path(__file__).resolve().parents[2] / "results"
README = RESULTS / "fig5_9" / "README.md"
CONDITIONS = ("noise_opt", "noise_no_opt", "clean_opt", "clean_no_opt")


def rates(store: Path) -> dict[tuple[str, str], float]:
    db = sqlite3.connect(f"file:{store}?mode=ro&immutable=1", uri=True)  # no -wal/-shm
    rows = db.execute("SELECT method, condition, AVG(success) FROM trials "
                      "WHERE status = 'ok' GROUP BY method, condition").fetchall()
    db.close()
    return {(m, c): 100 * r for m, c, r in rows}


def table(section: str) -> dict[str, list[float]]:
    """First numbers of each cell of the Markdown table under ``section``, by method."""
    text = README.read_text().split(section, 1)[1]
    out = {}
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith(("| method", "|---")):
            cells = [c.strip() for c in line.strip("|").split("|")]
            name = cells[0].split()[0]
            out[name] = [float(re.search(r"\d+\.\d", c).group()) for c in cells[1:]
                         if re.search(r"\d+\.\d", c) and " / " not in c]
        elif out and not line.startswith("|"):
            break
    return out


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_results_table_recomputes_from_the_store():
    got = rates(RESULTS / "fig5_9" / "fig5_9.sqlite")
    for method, cells in table("## Results (success rate").items():
        for cond, value in zip(CONDITIONS, cells, strict=True):  # "rate% [CI]" cells
            assert got[(method, cond)] == pytest.approx(value, abs=0.051), (method, cond)


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_off_manifest_table_recomputes_from_its_store_and_the_link_frame_one():
    new = rates(RESULTS / "fig5_9" / "offmanifest" / "offmanifest.sqlite")
    old = rates(RESULTS / "fig5_9_link_frame" / "offmanifest" / "offmanifest.sqlite")
    main = rates(RESULTS / "fig5_9" / "fig5_9.sqlite")
    rows = table("| method | off the manifest")
    assert set(rows) == {"gmm", "kde", "gmm_kq15", "gmm_kq30"}
    for method, cells in rows.items():
        # "rate% [CI]", link frame, (won / lost: skipped), on the manifest ("-": none)
        assert new[(method, "noise_opt")] == pytest.approx(cells[0], abs=0.051), method
        assert old[(method, "noise_opt")] == pytest.approx(cells[1], abs=0.051), method
        if len(cells) > 2:
            assert main[(method, "noise_opt")] == pytest.approx(cells[2], abs=0.051)


# -- the rest of the README's numbers (issue 25): intervals, pairings, tests, failures ----





def _won_lost(a: dict, b: dict) -> tuple[int, int, float]:
    """Trials ``a`` won and lost against ``b`` (paired by object and trial), and the sign
    test's two-tailed p on those discordant trials."""

    assert a.keys() == b.keys()
    won = sum(a[k] and not b[k] for k in a)
    lost = sum(b[k] and not a[k] for k in a)
    return won, lost, binomtest(won, won + lost).pvalue if won + lost else 1.0


def _reasons(rows: list[dict], method: str, condition: str) -> list[int]:
    """Failures by the store's reason: missed (never held), slipped in the lift, fell off."""
    out = [0, 0, 0]
    for r in rows:
        if r["method"] == method and r["condition"] == condition and not r["success"]:
            reason = r["metrics"]["reason"]
            kinds = ("the hand never held the object", "the object slipped out of the hand",
                     "the object fell off the table")
            out[next(i for i, k in enumerate(kinds) if reason.startswith(k))] += 1
    return out


def _norm(text: str) -> str:
    return " ".join(text.split())


@pytest.fixture(scope="module")
def stores() -> dict[str, list[dict]]:
    out = {"new": store_rows(RESULTS / "fig5_9" / "fig5_9.sqlite"),
           "old": store_rows(RESULTS / "fig5_9_link_frame" / "fig5_9.sqlite"),
           "off": store_rows(RESULTS / "fig5_9" / "offmanifest" / "offmanifest.sqlite"),
           "off_old": store_rows(RESULTS / "fig5_9_link_frame" / "offmanifest" / "offmanifest.sqlite")}
    for key in ("new", "off"):  # "Every one of the 7,200 trials ... at commit 1505d25, clean"
        assert {r["code"][:7] for r in out[key]} == {"1505d25"}
        assert not any(r["dirty"] for r in out[key])
    assert len(out["new"]) == 7200 and len(out["off"]) == 480
    return out


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_results_table_intervals_recompute(stores):
    for name, *cells in markdown_rows(README.read_text(), "## Results (success rate"):
        for cond, cell in zip(CONDITIONS, cells, strict=True):
            assert cell.replace("**", "") == rate_cell(outcomes(stores["new"], name, cond))


def markdown_rows(text: str, section: str) -> list[list[str]]:
    """The body rows of the first Markdown table after ``section``, first cell's first word."""

    rest = text.split(section, 1)[1]
    header = next(ln for ln in rest.splitlines() if ln.startswith("| "))
    return [[row[0].split()[0], *row[1:]] for row in markdown_table(rest, header)]


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_the_pairing_with_the_link_frame_store_recomputes(stores):
    rows = markdown_rows(README.read_text(), "**Against the link-frame store, trial by trial")
    assert [r[0] for r in rows] == ["gmm", "kde", "gmm_kq15"]
    for method, *cells in rows:
        for cond, cell in zip(CONDITIONS, cells, strict=True):
            new, old = outcomes(stores["new"], method, cond), outcomes(stores["old"], method, cond)
            m = re.fullmatch(r"([\d.]+) -> ([\d.]+) \((\d+)(?: won,| /) (\d+)(?: lost)?, "
                             r"p = ([\d.e-]+)\)", cell)
            assert m, cell
            won, lost, p = _won_lost(new, old)
            assert agrees(100 * sum(old.values()) / len(old), m[1]), (method, cond)
            assert agrees(100 * sum(new.values()) / len(new), m[2]), (method, cond)
            assert (int(m[3]), int(m[4])) == (won, lost) and agrees(p, m[5]), (method, cond, p)


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_the_thesis_t_test_table_recomputes(stores):
    table = markdown_table(README.read_text(), "| condition | GMM - KDE |")
    assert len(table) == 4
    for cond, (_, diff, t, p, over_objects) in zip(CONDITIONS, table, strict=True):
        tt = paired_tests(outcomes(stores["new"], "gmm", cond), outcomes(stores["new"], "kde", cond))
        assert tt["trials"].n_pairs == 10 and tt["objects"].n_pairs == 60
        assert agrees(100 * tt["trials"].mean_difference, diff.removesuffix(" points")), cond
        assert agrees(tt["trials"].statistic, t) and agrees(tt["trials"].p_value, p), cond
        assert agrees(tt["objects"].p_value, over_objects.removeprefix("p = ")), cond
    # three of the four significant over trials
    assert sum(float(row[3]) < 0.05 for row in table) == 3


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_the_off_manifest_pairings_recompute(stores):
    rows = markdown_rows(README.read_text(), "## Off the manifest")
    for method, rate, _, won_lost, _ in rows:
        new, old = outcomes(stores["off"], method, "noise_opt"), outcomes(stores["off_old"], method, "noise_opt")
        assert rate.replace("**", "") == rate_cell(new), method
        won, lost, p = _won_lost(new, old)
        m = re.fullmatch(r"(\d+) / (\d+) \(p = ([\d.]+)\)", won_lost)
        assert (int(m[1]), int(m[2])) == (won, lost) and agrees(p, m[3]), (method, p)
    text = _norm(README.read_text())
    for method, said in (("gmm", r"the GMM is ([\d.]+) points below the KDE \(paired over objects "
                                 r"p = ([\d.]+)\)"),
                         ("gmm_kq15", r"K_Q = 15 is ([\d.]+) below \(p = ([\d.]+)\)")):
        tt = paired_tests(outcomes(stores["off"], method, "noise_opt"),
                          outcomes(stores["off"], "kde", "noise_opt"))["objects"]
        m = re.search(said, text)
        assert agrees(-100 * tt.mean_difference, m[1]) and agrees(tt.p_value, m[2]), method


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_the_failures_and_goals_recompute(stores):
    raw = README.read_text()
    for method, *cells in markdown_table(raw, "| method | missed (the jaws closed"):
        assert list(map(int, cells)) == _reasons(stores["new"], method, "noise_opt"), method
    text = _norm(raw)
    miss = {m: _reasons(stores["new"], m, "noise_no_opt")[0] for m in ("gmm", "kde", "gmm_kq15")}
    assert f"Without optimisation the GMM misses {miss['gmm']} times and the KDE {miss['kde']}" in text
    assert f"(fewer misses without optimisation: {miss['gmm']} at K_Q = 5, {miss['gmm_kq15']} at 15)" in text
    old = _reasons(stores["old"], "gmm", "noise_opt")[0]
    assert f"(the link-frame GMM missed {old} times in noise + opt)" in text
    tt = paired_tests(outcomes(stores["new"], "gmm_kq15", "noise_opt"),
                      outcomes(stores["new"], "kde", "noise_opt"))["trials"]
    m = re.search(r"\(([+-][\d.]+) points, p = ([\d.]+) over trials\)", text)
    assert agrees(100 * tt.mean_difference, m[1]) and agrees(tt.p_value, m[2])
    # the store's own synthesis times, optimised trials (a shared machine)
    synth = {}
    for method in ("gmm", "kde"):
        rs = [r for r in stores["new"] if r["method"] == method and r["condition"].endswith("_opt")
              and not r["condition"].endswith("no_opt")]
        synth[method] = sum(float(np.mean([r["metrics"][f"time_{s}_s"] for r in rs]))
                            for s in ("query_density", "sampling_ranking", "optimisation"))
    assert f"({synth['gmm']:.3f} s against {synth['kde']:.3f} s, optimised trials)" in text
