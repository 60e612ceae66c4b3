"""results/online_moving_20x3's README recomputes from its store: success and the
slip-limited success of both executions in both conditions with their intervals, the
convergence, the paired comparison (sign test), the episodes still moving at
convergence and the tracking error at contact; the two older online READMEs point to it."""

from __future__ import annotations

import statistics
from pathlib import Path

import pytest

from helpers import markdown_table, rate_cell, sign_p, store_rows

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER = RESULTS / "online_moving_20x3"
STORE = FOLDER / "online_moving_20x3.sqlite"
METHODS = {"static": "wsg50_static", "moving": "wsg50_moving"}
CONDITIONS = ("carry", "carry_on")


def _text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())


def _rows() -> list[dict]:
    rows = store_rows(STORE)
    commits = {r["code"] for r in rows}
    assert len(commits) == 1 and not any(r["dirty"] for r in rows)
    return rows


def _cell(rows, condition, execution) -> dict[tuple[str, int], dict]:
    out = {(r["object"], r["trial"]): r for r in rows
           if r["condition"] == condition and r["method"] == METHODS[execution]}
    assert out, (condition, execution)
    return out


def _slip_ok(r: dict) -> bool:
    return bool(r["success"]) and r["metrics"]["slip"] <= 0.01


def _frac(k: int, n: int) -> str:
    return f"{k} / {n} = {100 * k / n:.1f}%"


def test_the_commit_is_stated():
    rows = _rows()
    assert f"commit {rows[0]['code'][:7]}, clean tree" in _text()


def test_the_table_recomputes_from_the_store():
    rows = _rows()
    table = markdown_table((FOLDER / "README.md").read_text(), "| condition | execution |")
    seen = set()
    for cond, ex, lifted, ci, slip, conv, moving in table:
        c = _cell(rows, cond, ex)
        n = len(c)
        assert lifted == _frac(sum(r["success"] for r in c.values()), n), (cond, ex)
        cell = rate_cell({k: bool(r["success"]) for k, r in c.items()})
        assert ci == cell[cell.index("["):], (cond, ex)
        assert slip == _frac(sum(_slip_ok(r) for r in c.values()), n), (cond, ex)
        assert conv == f"{sum(r['metrics']['converged'] for r in c.values())} / {n}"
        assert moving == f"{sum(r['metrics']['moving_at_convergence'] for r in c.values())} / {n}"
        seen.add((cond, ex))
    assert seen == {(c, e) for c in CONDITIONS for e in METHODS}


@pytest.mark.parametrize("condition", CONDITIONS)
def test_the_paired_comparison_recomputes(condition):
    rows = _rows()
    s, m = _cell(rows, condition, "static"), _cell(rows, condition, "moving")
    assert s.keys() == m.keys()
    # paired by seed: the same frames up to convergence, so the same update counts
    assert all(s[k]["metrics"]["n_updates"] == m[k]["metrics"]["n_updates"] for k in s)
    text = _text()
    parts = []
    for what, ok in (("lifted", lambda r: bool(r["success"])), ("slip-limited", _slip_ok)):
        won = sum(ok(m[k]) and not ok(s[k]) for k in s)
        lost = sum(ok(s[k]) and not ok(m[k]) for k in s)
        parts.append(f"{what} {won} won / {lost} lost (sign test p = {sign_p(won, lost):.2f})")
    assert (f"{condition}, moving against static, paired by seed: {parts[0]}; {parts[1]}."
            in text), parts


@pytest.mark.parametrize("condition", CONDITIONS)
def test_the_episodes_moving_at_convergence_recompute(condition):
    rows = _rows()
    s, m = _cell(rows, condition, "static"), _cell(rows, condition, "moving")
    keys = [k for k in s if s[k]["metrics"]["moving_at_convergence"]]
    assert keys == [k for k in m if m[k]["metrics"]["moving_at_convergence"]]
    n = len(keys)
    got = (f"{condition}, the {n} episodes whose object was still moving at convergence: "
           f"static lifted {sum(bool(s[k]['success']) for k in keys)} / {n}, moving "
           f"{sum(bool(m[k]['success']) for k in keys)} / {n}")
    assert got in _text(), got


@pytest.mark.parametrize("condition", CONDITIONS)
def test_the_tracking_error_recomputes(condition):
    rows = _rows()
    m = [r for r in _cell(rows, condition, "moving").values() if r["metrics"]["converged"]]
    err = [100 * r["metrics"]["tracking_error"] for r in m]
    mv = [r for r in m if r["metrics"]["moving_at_convergence"]]
    touched = sum(bool(r["metrics"]["touched"]) for r in m)
    text = _text()
    got = (f"{condition}: tracking error at contact median {statistics.median(err):.2f} cm, "
           f"max {max(err):.2f} cm over the {len(m)} moving executions; the hand touched "
           f"the object in {touched} of them")
    assert got in text, got
    if mv:
        sp = [100 * r["metrics"]["tracked_speed"] for r in mv]
        e2 = [100 * r["metrics"]["tracking_error"] for r in mv]
        got = (f"on the {len(mv)} still moving at convergence median {statistics.median(e2):.2f}"
               f" cm, max {max(e2):.2f} cm, tracked speed median {statistics.median(sp):.1f} "
               f"cm/s (true 5.0)")
        assert got in text, got


@pytest.mark.parametrize("folder", ["online_20x3", "online_softhand_20x3"])
def test_the_older_online_readmes_point_here(folder):
    text = " ".join((RESULTS / folder / "README.md").read_text().split())
    assert "../online_moving_20x3/" in text


ABLATION = FOLDER / "online_moving_untracked_20x3.sqlite"


@pytest.mark.parametrize("condition", CONDITIONS)
def test_the_untracked_ablation_recomputes(condition):
    """The moving execution without the tracker (its own store, a later commit, the same
    seeds): its rates and its paired comparison with both executions of the main store."""
    abl = store_rows(ABLATION)
    assert len({r["code"] for r in abl}) == 1 and not any(r["dirty"] for r in abl)
    text = _text()
    assert f"commit {abl[0]['code'][:7]}, clean tree" in text
    u = {(r["object"], r["trial"]): r for r in abl if r["condition"] == condition}
    n = len(u)
    main = _rows()
    table = markdown_table((FOLDER / "README.md").read_text(), "| condition | untracked |")
    row, = [r for r in table if r[0] == condition]
    cell = rate_cell({k: bool(r["success"]) for k, r in u.items()})
    assert row[1:] == [_frac(sum(r["success"] for r in u.values()), n), cell[cell.index("["):],
                       _frac(sum(_slip_ok(r) for r in u.values()), n)]
    parts = []
    for ex in ("moving", "static"):
        o = _cell(main, condition, ex)
        assert o.keys() == u.keys()
        # the same seeds, the same frames: the same convergence as the main store
        assert all(o[k]["metrics"]["n_updates"] == u[k]["metrics"]["n_updates"] for k in u)
        won = sum(bool(u[k]["success"]) and not o[k]["success"] for k in u)
        lost = sum(bool(o[k]["success"]) and not u[k]["success"] for k in u)
        parts.append(f"{won} won / {lost} lost against {ex} (sign test p = "
                     f"{sign_p(won, lost):.3f})")
    err = [100 * r["metrics"]["tracking_error"] for r in u.values() if r["metrics"]["converged"]]
    got = (f"{condition}, untracked, paired by seed: {parts[0]}, {parts[1]}; error at "
           f"contact median {statistics.median(err):.2f} cm, max {max(err):.2f} cm")
    assert got in text, got
