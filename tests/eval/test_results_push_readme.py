"""The headline numbers of results/push_table7_1/README.md recompute from its stores: the
Table 7.1 rows (means and 95% Student-t intervals of the costs and pushes, reached), the
next-state E-MDN beside them and its per-trial pushes paired with the change-target E-MDN,
the example runs, and the table7_1.md / table7_1.json that `mantra push table` wrote."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from helpers import agrees, markdown_table, store_rows
from mantra.eval.push_campaign import THESIS_TABLE_7_1, mean_ci

FOLDER = Path(__file__).resolve().parents[2] / "results" / "push_table7_1"
STORES = {"": FOLDER / "store.sqlite", "next_state": FOLDER / "next_state" / "store.sqlite"}
COMMITS = {"": "147dd4f", "next_state": "637c5a4"}
NEXT_STATE = "MPPI-E-MDN-next-state"


def _text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())


def _rows(which: str = "") -> list[dict]:
    rows = store_rows(STORES[which])
    assert {r["code"][:7] for r in rows} == {COMMITS[which]} and not any(r["dirty"] for r in rows)
    return rows


def _cell(rows: list[dict], method: str, pose: str) -> list[dict]:
    out = sorted((r for r in rows if r["method"] == method and r["condition"] == pose),
                 key=lambda r: r["trial"])
    assert out, (method, pose)
    return out


def _summary(rows: list[dict], key: str) -> dict[str, float]:
    return mean_ci([float(r["metrics"][key]) for r in rows])


def _interval_agrees(s: dict[str, float], printed: str) -> bool:
    """``printed`` is "mean [lo, hi]"."""
    m, lo, hi = re.fullmatch(r"(\S+) \[(\S+), (\S+)\]", printed).groups()
    return agrees(s["mean"], m) and agrees(s["lo"], lo) and agrees(s["hi"], hi)


def test_the_result_table_recomputes_from_the_store():
    rows = _rows()
    assert len(rows) == 18
    text = (FOLDER / "README.md").read_text()
    # the cube run's table (the box re-run's, above it, is tested in test_results_push_box_readme)
    cube = text[text.index("## Result (the 7 cm cube"):]
    table = markdown_table(cube, "| Treatment | Starting pose |")
    assert len(table) == 6
    for method, pose, trials, initial, final, pushes, reached, thesis in table:
        sub = _cell(rows, method, pose)
        assert trials == str(len(sub))
        ini = _summary(sub, "initial_cost")  # "the same in every trial": no interval
        assert ini["hi"] - ini["lo"] < 1e-9 and agrees(ini["mean"], initial), (method, pose)
        assert _interval_agrees(_summary(sub, "final_cost"), final), (method, pose)
        assert _interval_agrees(_summary(sub, "n_pushes"), pushes), (method, pose)
        assert agrees(_summary(sub, "reached")["mean"], reached), (method, pose)
        t = THESIS_TABLE_7_1[(sub[0]["metrics"]["model"], pose)]
        assert thesis == f"{t['initial_cost']:.3f} / {t['final_cost']:.3f} / {t['n_pushes']:g}"


def test_the_claims_about_the_table_recompute():
    rows = _rows()
    text = _text()
    assert all(r["metrics"]["reached"] == 1.0 for r in rows) and len(rows) == 18
    assert "every one of the 18 trials reached the goal" in text
    final = [_summary(_cell(rows, m, p), "final_cost")["mean"]
             for m in {r["method"] for r in rows} for p in ("pose1", "pose2")]
    assert max(final) < 0.03 and "to below 0.03" in text
    pushes = {(m, p): _summary(_cell(rows, m, p), "n_pushes")["mean"]
              for m in {r["method"] for r in rows} for p in ("pose1", "pose2")}
    emdn = [pushes["MPPI-E-MDN", p] for p in ("pose1", "pose2")]
    others = [v for (m, _), v in pushes.items() if m != "MPPI-E-MDN"]
    assert max(emdn) < min(others)
    assert (f"the E-MDN is the fewest as well: {emdn[0]:.1f} and {emdn[1]:.1f} pushes, against "
            f"{min(others):.1f}-{max(others):.1f} for the others") in text


def test_the_next_state_emdn_recomputes_and_pairs_with_the_change_target():
    rows, change = _rows("next_state"), _rows()
    assert {r["method"] for r in rows} == {NEXT_STATE} and len(rows) == 6
    table = markdown_table((FOLDER / "README.md").read_text(),
                           "| Treatment | Starting pose | Trials | Final cost |")
    assert len(table) == 2
    for treatment, pose, trials, final, pushes, reached in table:
        assert treatment == "MPPI-E-MDN, next-state target"
        sub = _cell(rows, NEXT_STATE, pose)
        assert trials == str(len(sub))
        assert _interval_agrees(_summary(sub, "final_cost"), final), pose
        assert _interval_agrees(_summary(sub, "n_pushes"), pushes), pose
        assert agrees(_summary(sub, "reached")["mean"], reached), pose
    text = _text()
    for pose, label in (("pose1", "pose 1"), ("pose2", "pose 2")):
        pairs = []
        for a, b in zip(_cell(rows, NEXT_STATE, pose), _cell(change, "MPPI-E-MDN", pose),
                        strict=True):
            assert a["trial"] == b["trial"]
            budget = " (budget)" if not a["metrics"]["reached"] else ""
            pairs.append(f"{a['metrics']['n_pushes']:.0f}{budget} / {b['metrics']['n_pushes']:.0f}")
        assert f"{label}: {', '.join(pairs)}." in text, (pose, pairs)


@pytest.mark.parametrize("which", ["", "next_state"])
def test_table7_1_md_and_json_recompute_from_their_store(which):
    """What `mantra push table` wrote beside each store."""
    rows = _rows(which)
    folder = STORES[which].parent
    data = json.loads((folder / "table7_1.json").read_text())
    assert not data["failed"] and [c["commit"][:7] for c in data["code"]] == [COMMITS[which]]
    assert not any(c["dirty"] for c in data["code"])
    assert len(data["rows"]) == len({(r["method"], r["condition"]) for r in rows})
    table = markdown_table((folder / "table7_1.md").read_text(), "| Treatment |")
    assert len(table) == len(data["rows"])
    for row, md in zip(data["rows"], table, strict=True):
        sub = _cell(rows, row["method"], row["condition"])
        assert row["trials"] == len(sub) and md[:3] == [row["method"], row["condition"],
                                                       str(len(sub))]
        for key, printed in zip(("initial_cost", "final_cost", "n_pushes"), md[3:6], strict=True):
            s = _summary(sub, key)
            assert row[key] == pytest.approx(s), (row["method"], row["condition"], key)
            assert _interval_agrees(s, printed), (row["method"], row["condition"], key)
        assert row["reached"] == pytest.approx(_summary(sub, "reached"))
        assert agrees(row["reached"]["mean"], md[6])


@pytest.mark.parametrize("folder, said", [
    ("example_run", "It reached the goal in 14 pushes."),
    ("example_run_sapien", "It reached the goal in 13 pushes, final cost 0.002.")])
def test_the_example_runs(folder, said):
    run = json.loads((FOLDER / folder / "trajectory.json").read_text())
    assert run["model"] == "emdn" and run["reached"] == 1.0
    n = int(re.search(r"in (\d+) pushes", said).group(1))
    assert run["n_pushes"] == n and len(run["controls"]) == n
    if "final cost" in said:
        assert agrees(run["final_cost"], said.rsplit(" ", 1)[1].rstrip("."))
    section = _text().split(f"`{folder}/`", 1)[1]
    assert said in section[:400], folder


def test_the_lesion_table_is_lesion_md():
    """The Fig. 7.4 table of the README is the one scripts/fig7_4_lesion.py wrote."""
    raw = (FOLDER / "README.md").read_text()
    header = "| E-MDN target | position sd in/out (lesioned) |"
    assert (markdown_table(raw, header)
            == markdown_table((FOLDER / "fig7_4" / "lesion.md").read_text(), header))


def test_the_datasets_recompute():
    """300 random pushes, and the lesioned set: those that start within 15 cm of (0.1, 0.1)
    removed."""
    import numpy as np

    text = _text()
    data = np.load(FOLDER / "models" / "data.npz")
    lesioned = np.load(FOLDER / "fig7_4" / "data_lesioned.npz")
    n = len(data["X"])
    assert f"The script collects {n} random pushes" in text and f"Data: {n} random pushes" in text
    keep = np.linalg.norm(data["X"][:, :2] - [0.1, 0.1], axis=1) > 0.15
    for key in ("X", "U", "X_next"):
        assert np.array_equal(lesioned[key], data[key][keep]), key
    assert (f"the same {n}-push collection, with the transitions that start within 15 cm of "
            f"(0.1, 0.1) removed; {int(keep.sum())} are left") in text
