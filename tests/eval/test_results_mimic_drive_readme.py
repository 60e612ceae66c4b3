"""The numbers of results/mimic_drive/README.md recompute from its stores: per hand and
drive the lifted and slip-limited counts, their intervals over objects, the median slip,
the paired wins and losses with their sign tests, the stores' code and trials, and the
claims about the WSG 50's remaining slips."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from helpers import agrees, markdown_table, rate_cell, sign_p, store_rows

FOLDER = Path(__file__).resolve().parents[2] / "results" / "mimic_drive"
SLIP = 0.01
#: README row label -> (store, the first drive's method, the second's)
ROWS = {
    "WSG 50, Fig. 5.9 noise + opt, GMM": ("wsg50.sqlite", "gmm_rigid", "gmm_servo"),
    "WSG 50, online (Alg. 8), carried": ("online_wsg50.sqlite", "wsg50_rigid", "wsg50_servo"),
    "WSG 50, Table 6.1 floating, NBV": ("active_vision_wsg50.sqlite", "nbv_rigid",
                                        "nbv_servo"),
    "DLR/HIT II, offline, GMM": ("dlr_hit2.sqlite", "gmm_servo", "gmm_rigid"),
    "Robotiq 2F-85, Fig. 5.9 noise + opt, KDE": ("robotiq_2f85.sqlite", "kde_servo",
                                                  "kde_rigid"),
}


def _text() -> str:
    return (FOLDER / "README.md").read_text()


def _ok(r: dict, slip: bool) -> bool:
    return bool(r["success"]) and (not slip or r["metrics"].get("slip", math.inf) <= SLIP)


def _cells(store: str, a: str, b: str) -> tuple[dict, dict]:
    rows = store_rows(FOLDER / store)
    cell = {m: {(r["object"], r["trial"]): r for r in rows if r["method"] == m} for m in (a, b)}
    assert cell[a] and set(cell[a]) == set(cell[b]), store  # every trial paired
    return cell[a], cell[b]


def _ci(c: dict, slip: bool) -> str:
    s = rate_cell({k: _ok(r, slip) for k, r in c.items()})
    return s[s.index("["):]


def _won_lost(a: dict, b: dict, slip: bool) -> str:
    w = sum(_ok(a[k], slip) and not _ok(b[k], slip) for k in a)
    lost = sum(_ok(b[k], slip) and not _ok(a[k], slip) for k in a)
    return f"{w} / {lost}", sign_p(w, lost)


def test_the_paired_table_recomputes():
    table = markdown_table(_text(), "| hand, protocol | drive |")
    assert len(table) == 2 * len(ROWS)
    for first, second in zip(table[0::2], table[1::2], strict=True):
        label = first[0]
        store, ma, mb = ROWS[label]
        a, b = _cells(store, ma, mb)
        assert second[0] == "" and first[1] == ma.split("_")[-1] and second[1] == mb.split("_")[-1]
        for row, c in ((first, a), (second, b)):
            n = len(c)
            assert row[2] == f"{sum(_ok(r, False) for r in c.values())}/{n}", label
            assert row[3] == _ci(c, False), label
            assert row[4] == f"{sum(_ok(r, True) for r in c.values())}/{n}", label
            assert row[5] == _ci(c, True), label
            slips = [100 * r["metrics"]["slip"] for r in c.values() if r["success"]]
            assert agrees(float(np.median(slips)), row[6]), label
        for col, slip in ((7, False), (8, True)):
            wl, p = _won_lost(a, b, slip)
            printed_wl, printed_p = first[col].split(", ")
            assert printed_wl == wl and agrees(p, printed_p), (label, slip)
        assert second[7] == second[8] == ""


def test_the_stores_table_gives_each_stores_code_and_trials():
    table = markdown_table(_text(), "| store | config |")
    assert {r[0].strip("`") for r in table} == {v[0] for v in ROWS.values()}
    for store, config, commit, trials, _ran in table:
        rows = store_rows(FOLDER / store.strip("`"))
        assert {r["code"][:7] for r in rows} == {commit}, store
        assert not any(r["dirty"] for r in rows), store
        assert (Path(__file__).resolve().parents[2] / config.strip("`")).is_file(), config
        n_obj, n_trials = (int(x) for x in trials.split(" objects x "))
        assert len({r["object"] for r in rows}) == n_obj, store
        assert {r["trial"] for r in rows} == set(range(n_trials)), store


def test_the_wsg50s_remaining_slips_are_mostly_sinking():
    a, _ = _cells("wsg50.sqlite", "gmm_rigid", "gmm_servo")
    slipped = [r for r in a.values() if r["success"] and r["metrics"]["slip"] > SLIP]
    sinking = [r for r in slipped if r["metrics"]["slip_down"] >= 0.5 * r["metrics"]["slip"]]
    text = " ".join(_text().split())
    assert f"{len(slipped)} of the {sum(r['success'] for r in a.values())} rigid lifts" in text
    assert f"{len(sinking)} of the {len(slipped)} moved mostly downward" in text
    assert sum(r["object"].startswith("random_") for r in slipped) >= len(slipped) - 1


def test_the_online_lifts_the_rigid_drive_lost_slid_under_servos():
    rigid, servo = _cells("online_wsg50.sqlite", "wsg50_rigid", "wsg50_servo")
    lost = [k for k in rigid if servo[k]["success"] and not rigid[k]["success"]]
    slips = sorted(100 * servo[k]["metrics"]["slip"] for k in lost)
    assert all(rigid[k]["metrics"]["wrist_pose"] == servo[k]["metrics"]["wrist_pose"]
               for k in lost)  # the same grasp
    assert slips[0] > 1.0
    text = " ".join(_text().split())
    assert (f"Online the rigid drive lost {len(lost)} lifts and won none" in text
            and f"slid {slips[0]:.1f}-{slips[-1]:.1f} cm" in text)


def test_the_active_vision_drives_executed_the_same_grasps():
    rigid, servo = _cells("active_vision_wsg50.sqlite", "nbv_rigid", "nbv_servo")
    assert all(rigid[k]["metrics"]["wrist_pose"] == servo[k]["metrics"]["wrist_pose"]
               for k in rigid)
    lifted = sum(r["success"] for r in rigid.values())
    assert lifted == sum(r["success"] for r in servo.values())
    text = " ".join(_text().split())
    assert (f"both drives planned and executed the same grasp in all {len(rigid)}: the same "
            f"{lifted} lifts, {sum(_ok(r, True) for r in rigid.values())} of them within the "
            f"limit with the rigid drive against {sum(_ok(r, True) for r in servo.values())} "
            "with servos") in text


def test_the_earlier_readmes_point_here_with_these_stores_numbers():
    """The WSG 50 sentences of the issue-23 and online_20x3 READMEs that cite this folder."""
    results = FOLDER.parent
    rigid, servo = _cells("wsg50.sqlite", "gmm_rigid", "gmm_servo")
    issue23 = " ".join((results / "active_vision_table6_1_issue23" / "README.md")
                       .read_text().split())
    assert (f"passes the slip limit in {sum(_ok(r, True) for r in rigid.values())} of "
            f"{len(rigid)} paired Fig. 5.9 trials against "
            f"{sum(_ok(r, True) for r in servo.values())}") in issue23
    on_r, on_s = _cells("online_wsg50.sqlite", "wsg50_rigid", "wsg50_servo")
    online = " ".join((results / "online_20x3" / "README.md").read_text().split())
    assert {r["code"][:7] for r in store_rows(FOLDER / "online_wsg50.sqlite")} == {"50158c7"}
    assert (f"at 50158c7, with the jaws on one rigid transmission, "
            f"{sum(_ok(r, True) for r in on_r.values())}/{len(on_r)} pass the slip limit "
            f"against {sum(_ok(r, True) for r in on_s.values())}/{len(on_s)}") in online


#: the Robotiq replays' rows -> (the servo replay, the rigid replay), under results/
REPLAYS = {
    "GMM, servos, fixed settle (the store)": (
        "mimic_drive/robotiq_replays/robotiq_gmm_settle0.json",
        "mimic_drive/robotiq_replays/robotiq_gmm_rigid_settle2.json"),
    "KDE, servos, fixed settle (the store)": (
        "active_vision_table6_1_arm/settle_replays/robotiq_kde_settle0.json",
        "mimic_drive/robotiq_replays/robotiq_kde_rigid_settle2.json"),
    "KDE, servos, settled": (
        "active_vision_table6_1_arm/settle_replays/robotiq_kde_settle2.json",
        "mimic_drive/robotiq_replays/robotiq_kde_rigid_settle2.json"),
}


def _replay(path: str) -> dict:
    import json

    return json.loads((FOLDER.parent / path).read_text())


def test_the_robotiq_replays_recompute():
    table = markdown_table(_text(), "| rigid and settled, against |")
    assert [r[0] for r in table] == list(REPLAYS)
    held = lambda r: r["success"] and r["slip"] <= SLIP  # noqa: E731
    lifted = lambda r: r["success"]  # noqa: E731
    for label, n, lift, lift_wl, slip, slip_wl in table:
        a, b = (_replay(p) for p in REPLAYS[label])
        assert a["code_commit"][:7] in ("0be23e1", "d4b5e54") and not a["code_dirty"]
        assert b["code_commit"][:7] == "d4b5e54" and not b["code_dirty"]
        assert b["backend_params"] == {"mimic_drive": "rigid"} and b["settle_max_s"] == 2.0
        assert a.get("backend_params", {}) == {}
        x, y = a["trials"], b["trials"]
        assert [(r["object"], r["trial"]) for r in x] == [(r["object"], r["trial"]) for r in y]
        assert n == str(len(x))
        for f, count, wl in ((lifted, lift, lift_wl), (held, slip, slip_wl)):
            won = sum(f(q) and not f(p) for p, q in zip(x, y, strict=True))
            lost = sum(f(p) and not f(q) for p, q in zip(x, y, strict=True))
            assert count == f"{sum(map(f, y))} against {sum(map(f, x))}", label
            assert wl == f"{won} / {lost}, {sign_p(won, lost):.2g}", label
    fixed = [_replay(p)["trials"] for p in (REPLAYS["GMM, servos, fixed settle (the store)"][0],
                                            REPLAYS["KDE, servos, fixed settle (the store)"][0])]
    same = sum(r["success"] == r["stored_success"] for t in fixed for r in t)
    assert same == 240 and "those replays reproduce all 240 stored outcomes" in " ".join(
        _text().split())


def test_the_index_states_the_robotiq_replays():
    held = lambda r: r["success"] and r["slip"] <= SLIP  # noqa: E731
    pairs = [REPLAYS["GMM, servos, fixed settle (the store)"],
             REPLAYS["KDE, servos, fixed settle (the store)"]]
    servo = [r for p in pairs for r in _replay(p[0])["trials"]]
    rigid = [r for p in pairs for r in _replay(p[1])["trials"]]
    index = " ".join((FOLDER.parent / "README.md").read_text().split())
    assert (f"rigid and settled holds {sum(map(held, rigid))} of {len(rigid)} within the limit "
            f"against {sum(map(held, servo))} with servos, and lifts "
            f"{sum(r['success'] for r in rigid)} against {sum(r['success'] for r in servo)}") \
        in index


def test_the_differences_state_the_robotiq_replays():
    diffs = " ".join(_text().split("## Differences from the thesis", 1)[1].split())
    assert "are executions of stored Fig. 5.9 plans, not a campaign" in diffs
    assert "let the grip settle until it is still before the lift" in diffs
