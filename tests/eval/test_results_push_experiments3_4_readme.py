"""results/push_experiments3_4/README.md recomputes from its committed store and models:
the table and the paired sign tests (through experiments_table, into a temporary folder,
and directly from the store's rows), the headline sentences, the lesion measures (Fig.
7.4 in numbers) and the index entry in results/README.md."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from helpers import agrees, markdown_table, sign_p, store_rows

HERE = Path(__file__).resolve().parents[2] / "results" / "push_experiments3_4"
RUN_COMMIT = "b164883"
TRIALS = 30
METHODS = ("Exp3-thesis-gamma0", "Exp3-thesis-gamma115", "Exp4-thesis", "Exp4-beta0.1",
           "Exp3-ours-gamma0", "Exp3-ours-gamma10", "Exp3-synthetic-gamma0",
           "Exp3-synthetic-gamma115", "Exp3-fulldata-gamma0", "Exp3-fulldata-gamma115")
#: (a, b) of the README's paired comparisons, as scripts/push_experiments3_4.sh writes them
COMPARISONS = (("Exp3-thesis-gamma115", "Exp3-thesis-gamma0"),
               ("Exp4-thesis", "Exp3-thesis-gamma0"), ("Exp4-beta0.1", "Exp3-thesis-gamma0"),
               ("Exp3-ours-gamma10", "Exp3-ours-gamma0"),
               ("Exp3-synthetic-gamma115", "Exp3-synthetic-gamma0"),
               ("Exp3-fulldata-gamma115", "Exp3-fulldata-gamma0"))


@pytest.fixture(scope="module")
def readme():
    return (HERE / "README.md").read_text()


@pytest.fixture(scope="module")
def text(readme):
    return " ".join(readme.split())


@pytest.fixture(scope="module")
def rows():
    return store_rows(HERE / "store.sqlite")


def _by(rows, method):
    out = {r["trial"]: r["metrics"] for r in rows if r["method"] == method}
    assert len(out) == TRIALS, (method, len(out))
    return out


def test_every_run_is_in_the_store_from_the_clean_run_commit(rows):
    assert len(rows) == len(METHODS) * TRIALS
    assert {r["method"] for r in rows} == set(METHODS)
    assert {r["code"][:7] for r in rows} == {RUN_COMMIT}
    assert not any(r["dirty"] for r in rows)
    # the store's success flag is the pose criterion: 2 cm and 10 degrees, final state
    for r in rows:
        m = r["metrics"]
        pos = np.linalg.norm(np.asarray(m["states"])[-1, :2] - np.asarray(m["goal"])[:2])
        ang = abs(math.remainder(m["states"][-1][2] - m["goal"][2], 2 * math.pi))
        assert bool(r["success"]) == (pos <= 0.02 and ang <= math.radians(10))


def test_the_committed_table_matches_the_store(rows, readme):
    md = (HERE / "experiments3_4.md").read_text()
    table = markdown_table(md, "| Method |")
    assert [t[0] for t in table] == list(METHODS)
    for t in table:
        by = _by(rows, t[0])
        reached = sum(m["reached_pose"] for m in by.values())
        assert t[3] == f"{reached:.0f}/{TRIALS}"
        assert agrees(np.mean([m["n_pushes"] for m in by.values()]), t[4].split()[0])
        assert agrees(100 * np.mean([m["position_error"] for m in by.values()]),
                      t[5].split()[0])
        assert agrees(math.degrees(np.mean([m["orientation_error"] for m in by.values()])),
                      t[6].split()[0])
        assert agrees(np.mean([m["fraction_in_lesion"] for m in by.values()]), t[7].split()[0])
        assert agrees(np.mean([m["path_length"] for m in by.values()]), t[9].split()[0])
    # the README carries the table and the sign tests as the command wrote them
    for line in md.splitlines():
        if line.startswith("| Exp"):
            assert line in readme, line


def test_the_sign_tests_recompute(rows):
    md = (HERE / "experiments3_4.md").read_text()
    table = markdown_table(md, "| a | b |")
    assert len(table) == 4 * len(COMPARISONS)
    for a, b, metric, pairs, won, lost, ties, p in table:
        key = metric.split()[0]
        hi = "higher wins" in metric
        ma, mb = _by(rows, a), _by(rows, b)
        va = {t: (-1 if hi else 1) * float(m[key]) for t, m in ma.items()}
        vb = {t: (-1 if hi else 1) * float(m[key]) for t, m in mb.items()}
        w = sum(va[t] < vb[t] for t in va)
        lo = sum(va[t] > vb[t] for t in va)
        assert (int(pairs), int(won), int(lost), int(ties)) == (TRIALS, w, lo, TRIALS - w - lo)
        assert agrees(sign_p(w, lo), p) or float(p) == pytest.approx(sign_p(w, lo), rel=1e-2)


def test_the_headline_sentences(rows, text):
    for a, b in (("Exp3-thesis-gamma115", "Exp3-thesis-gamma0"),
                 ("Exp3-synthetic-gamma115", "Exp3-synthetic-gamma0")):
        ma, mb = _by(rows, a), _by(rows, b)
        ra = sum(m["reached_pose"] for m in ma.values())
        rb = sum(m["reached_pose"] for m in mb.values())
        w = sum(ma[t]["reached_pose"] > mb[t]["reached_pose"] for t in ma)
        lo = sum(ma[t]["reached_pose"] < mb[t]["reached_pose"] for t in ma)
        ea = math.degrees(np.mean([m["orientation_error"] for m in ma.values()]))
        eb = math.degrees(np.mean([m["orientation_error"] for m in mb.values()]))
        s = (f"{a} reached the pose in {ra:.0f}/{TRIALS} runs, {b} in {rb:.0f}/{TRIALS} "
             f"(paired: {w} won, {lo} lost, sign test p = {sign_p(w, lo):.2g}); mean final "
             f"orientation error {ea:.1f} against {eb:.1f} degrees")
        assert s in text, s


def test_the_lesion_numbers(text):
    data = json.loads((HERE / "lesion_check.json").read_text())
    for name, label in (("lesioned", "Lesioned"), ("full", "Full-data")):
        d = data[name]
        s = (f"{label} E-MDN: mean predicted sigma {d['sigma_in']:.4f} over the lesioned "
             f"disc against {d['sigma_out']:.4f} farther than 5 cm from it "
             f"({d['ratio_in_out']:.2f} times; {100 * d['fraction_out_below_in']:.0f} % of "
             f"the outside grid below the inside mean); members' spread "
             f"{1e3 * d['spread_in']:.3f} against {1e3 * d['spread_out']:.3f} mm "
             f"({d['spread_ratio_in_out']:.2f} times)")
        assert s in text, s


@pytest.mark.slow
def test_the_lesion_measures_recompute_from_the_models():
    from mantra.control.friction_patch import FrictionPatchWorld
    from mantra.control.patch_experiments import lesion_measures, member_spread_measures
    from mantra.control.push_pipeline import load_model, push_dynamics

    data = json.loads((HERE / "lesion_check.json").read_text())
    w = FrictionPatchWorld(patch_centre=(0.3, 0.0), patch_radius=0.1)
    for name in ("lesioned", "full"):
        m = load_model(HERE / "models" / f"emdn_{name}.npz")
        got = {**lesion_measures(push_dynamics(m), w), **member_spread_measures(m, w)}
        for k, v in got.items():
            assert v == pytest.approx(data[name][k], rel=1e-4), (name, k)


@pytest.mark.slow
def test_the_table_recomputes(tmp_path, monkeypatch):
    from mantra.eval.push_experiments import experiments_table

    shutil.copy(HERE / "store.sqlite", tmp_path / "store.sqlite")
    # the campaign ran with OUT=runs/push_experiments3_4: its model paths point there
    (tmp_path / "runs" / "push_experiments3_4").mkdir(parents=True)
    (tmp_path / "runs" / "push_experiments3_4" / "models").symlink_to(HERE / "models")
    monkeypatch.chdir(tmp_path)
    experiments_table(tmp_path / "store.sqlite", tmp_path / "out", list(COMPARISONS))
    new = (tmp_path / "out" / "experiments3_4.md").read_text().splitlines()
    old = (HERE / "experiments3_4.md").read_text().splitlines()
    assert [ln for ln in new if ln.startswith("| Exp")] == \
        [ln for ln in old if ln.startswith("| Exp")]


def test_the_index_entry(rows):
    index = " ".join((HERE.parent / "README.md").read_text().split())
    entry = index.split("- `push_experiments3_4/`", 1)[1].split(" - `", 1)[0]
    g0, g115 = _by(rows, "Exp3-thesis-gamma0"), _by(rows, "Exp3-thesis-gamma115")
    r0 = sum(m["reached_pose"] for m in g0.values())
    r1 = sum(m["reached_pose"] for m in g115.values())
    assert f"gamma = 115 reached the pose in {r1:.0f}/{TRIALS} runs, gamma = 0 in " \
           f"{r0:.0f}/{TRIALS}" in entry
    assert RUN_COMMIT in entry
