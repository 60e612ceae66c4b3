"""results/push_table7_1/README.md's rectangular-box section recomputes from box/'s
stores: the table (through push_table, into a temporary folder), the pose-reached counts
and the sign tests pairing eq. 7.8 with the PI2 reading of h by seed, and the lambda
choice."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest

from helpers import store_rows

BOX = Path(__file__).resolve().parents[2] / "results" / "push_table7_1" / "box"


@pytest.fixture(scope="module")
def text():
    return " ".join((BOX.parent / "README.md").read_text().split())


def _reached(m, tol=0.03, tol_angle=math.radians(10)):
    from mantra.eval.push_campaign import pose_errors

    return pose_errors(m["states"], m["goal"], tol, tol_angle)["reached_pose"] == 1.0


def _table_recomputes(folder: Path, tmp_path: Path, text: str, commit: str) -> list[str]:
    """``push_table`` of ``folder``'s store, into a temporary folder: its rows, each in the
    committed table7_1.md and in the README, which ran at ``commit`` on a clean tree."""
    from mantra.eval.push_campaign import push_table

    shutil.copy(folder / "store.sqlite", tmp_path / "store.sqlite")  # push_table opens it
    push_table(tmp_path / "store.sqlite", tmp_path / "out")
    md = (tmp_path / "out" / "table7_1.md").read_text()
    rows = [ln for ln in md.splitlines() if ln.startswith("| MPPI")]
    committed = (folder / "table7_1.md").read_text()
    for ln in rows:
        assert ln in committed and " ".join(ln.split()) in text
    data = json.loads((folder / "table7_1.json").read_text())
    assert {c["commit"][:7] for c in data["code"]} == {commit}
    assert not any(c["dirty"] for c in data["code"])
    return rows


@pytest.mark.slow
def test_the_table_recomputes(tmp_path, text):
    assert len(_table_recomputes(BOX, tmp_path, text, "91fa1b0")) == 8


def test_pose_reached_and_the_pairing(text):
    from scipy.stats import binomtest

    rows = store_rows(BOX / "store.sqlite")
    by = {(r["method"], r["condition"], r["trial"]): r for r in rows}
    assert len(rows) == 80 and {r["code"][:7] for r in rows} == {"91fa1b0"}
    counts = {}
    for model in ("E-MDN", "GP"):
        a, b = f"MPPI-{model}", f"MPPI-{model}-eq7.8"
        keys = [(c, t) for c in ("pose1", "pose2") for t in range(10)]
        ra = [_reached(by[(a, *k)]["metrics"]) for k in keys]
        rb = [_reached(by[(b, *k)]["metrics"]) for k in keys]
        # the store's own success flag is the run's reached (position and orientation)
        assert ra == [bool(by[(a, *k)]["success"]) for k in keys]
        won = sum(y and not x for x, y in zip(ra, rb, strict=True))
        lost = sum(x and not y for x, y in zip(ra, rb, strict=True))
        p = binomtest(won, won + lost).pvalue
        counts[model] = (sum(ra), sum(rb), won, lost, p)
    e, g = counts["E-MDN"], counts["GP"]
    assert (f"With h = 1 the pose was reached in {e[0]} of 20 E-MDN runs and {g[0]} of 20 GP "
            f"runs") in text
    assert f"With eq. 7.8 it was reached in {e[1]} of 20 E-MDN runs and {g[1]} of 20 GP" in text
    assert f"E-MDN {e[2]} won, {e[3]} lost (sign test p = {e[4]:.0e})".replace("e-05", "e-5") \
        in text
    assert f"GP {g[2]} won, {g[3]} lost (p = {g[4]:.3f})" in text
    from mantra.eval.push_campaign import pose_errors

    every = all(pose_errors(r["metrics"]["states"], r["metrics"]["goal"], 0.03,
                            math.radians(10))["reached_position"] == 1.0 for r in rows)
    assert every and "Every run brought the box within 3 cm of the goal at some push" in text


def test_the_lambda_choice(text):
    rows = store_rows(BOX / "lambda_choice" / "store.sqlite")
    reached = {}
    for r in rows:
        reached.setdefault(r["method"], []).append(_reached(r["metrics"]))
    assert {m: sum(v) for m, v in reached.items()} == {
        "h1": 2, "l0.001": 4, "l0.003": 3, "l0.01": 4, "l0.03": 4, "l0.1": 1}
    assert all(len(v) == 4 for v in reached.values())
    assert ("pose reached in 4/4 trials at lambda = 0.001, 0.01 and 0.03, 3/4 at 0.003, 1/4 "
            "at 0.1, and 2/4 with h = 1") in text
    assert {r["code"][:7] for r in rows} == {"d2bba0a"}


PHYSICS = BOX / "physics"


@pytest.mark.slow
def test_the_physics_table_recomputes(tmp_path, text):
    rows = _table_recomputes(PHYSICS, tmp_path, text, "ba341d8")
    assert len(rows) == 4 and all(ln.startswith("| MPPI-physics") for ln in rows)


def test_the_physics_rows_pair_with_the_learnt_models(text):
    """The physics campaign shares the box campaign's seeds; its claims recompute."""
    import numpy as np
    from scipy.stats import binomtest

    from mantra.eval.push_campaign import pose_errors

    phys, box = store_rows(PHYSICS / "store.sqlite"), store_rows(BOX / "store.sqlite")
    assert len(phys) == 40 and {r["code"][:7] for r in phys} == {"ba341d8"}
    assert not any(r["dirty"] for r in phys)
    by = {(r["method"], r["condition"], r["trial"]): r for r in phys + box}
    keys = [(c, t) for c in ("pose1", "pose2") for t in range(10)]
    reached = {m: [_reached(by[(m, *k)]["metrics"]) for k in keys]
               for m in ("MPPI-physics", "MPPI-physics-eq7.8", "MPPI-E-MDN-eq7.8",
                         "MPPI-GP-eq7.8")}

    def won_lost(a, b):  # runs b reached and a did not, and the other way
        won = sum(y and not x for x, y in zip(reached[a], reached[b], strict=True))
        lost = sum(x and not y for x, y in zip(reached[a], reached[b], strict=True))
        return won, lost, binomtest(won, won + lost).pvalue

    h, eq = sum(reached["MPPI-physics"]), sum(reached["MPPI-physics-eq7.8"])
    won, lost, p = won_lost("MPPI-physics", "MPPI-physics-eq7.8")
    assert (f"With h = 1 the pose was reached in {h} of 20 physics runs, with eq. 7.8 in "
            f"{eq} of 20 ({won} won, {lost} lost, sign test p = {p:.2g})") in text
    e = won_lost("MPPI-E-MDN-eq7.8", "MPPI-physics-eq7.8")
    g = won_lost("MPPI-GP-eq7.8", "MPPI-physics-eq7.8")
    assert (f"{eq} of 20 against {sum(reached['MPPI-E-MDN-eq7.8'])} (E-MDN; {e[0]} won, "
            f"{e[1]} lost, p = {e[2]:.2f}) and {sum(reached['MPPI-GP-eq7.8'])} (GP; {g[0]} "
            f"won, {g[1]} lost, p = {g[2]:.2f})") in text

    def position(m, k):
        r = by[(m, *k)]["metrics"]
        return pose_errors(r["states"], r["goal"], 0.03, math.radians(10))["reached_position"]

    missed = [k for k in keys if position("MPPI-physics", k) < 1]
    assert {c for c, _ in missed} == {"pose2"} and all(
        by[("MPPI-physics", *k)]["metrics"]["n_pushes"] == 25 for k in missed)
    assert all(position("MPPI-physics-eq7.8", k) == 1 for k in keys)
    assert (f"With h = 1, {len(missed)} runs from pose 2 never came within 3 cm of the goal "
            "in their 25 pushes; every eq. 7.8 run did") in text
    # the figure's example (trial 0 of pose 2) is one of the missed runs
    assert ("pose2", 0) in missed and (PHYSICS / "fig7_2_pose2.png").is_file()
    n = int(by[("MPPI-physics-eq7.8", "pose2", 0)]["metrics"]["n_pushes"])
    assert by[("MPPI-physics-eq7.8", "pose2", 0)]["success"]
    assert f"with eq. 7.8 it reaches the goal pose in {n} pushes" in text
    last = by[("MPPI-physics", "pose2", 0)]["metrics"]
    d = np.linalg.norm(np.asarray(last["states"])[-10:, :2] - np.asarray(last["goal"])[:2],
                       axis=1)
    assert (f"the box wanders {100 * d.min():.0f}-{100 * d.max():.0f} cm from the goal over "
            "its last 10 pushes") in text
    wall = [r["metrics"]["trial_wall_s"] for r in phys]
    per = [r["metrics"]["trial_wall_s"] / r["metrics"]["n_pushes"] for r in phys]
    assert (f"A run took {min(wall):.0f}-{max(wall):.0f} s (median {np.median(wall):.0f} s): "
            f"{min(per):.1f}-{max(per):.1f} s per push (median {np.median(per):.1f} s)") in text
    for model, said in (("E-MDN", "0.7"), ("GP", "2.5")):
        v = [r["metrics"]["trial_wall_s"] / r["metrics"]["n_pushes"] for r in box
             if r["method"].startswith(f"MPPI-{model}")]
        assert f"{np.median(v):.1f}" == said
    assert "a median of 0.7 s for the E-MDN and 2.5 s for the GP" in text
    pushes = [np.mean([by[("MPPI-physics-eq7.8", c, t)]["metrics"]["n_pushes"]
                       for t in range(10)]) for c in ("pose1", "pose2")]
    assert f"this one needed {pushes[0]:.1f} and {pushes[1]:.1f} pushes on average" in text
