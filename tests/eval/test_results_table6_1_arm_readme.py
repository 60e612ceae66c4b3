"""The headline numbers of results/active_vision_table6_1_arm/README.md recompute from its
store: the table over the complete trials (success with and without the slip limit, views,
collision probability, safe reaches, executions), the pairing with the floating hand's
issue-23 store by seed, nbv against random, and the goals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from helpers import markdown_table, rate_cell, sign_p, store_rows

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER = RESULTS / "active_vision_table6_1_arm"
FLOATING = RESULTS / "active_vision_table6_1_issue23" / "table6_1.sqlite"
STRATEGIES = ("nbv", "random", "full")
SLIP = 0.01


def _text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())


def _complete(rows: list[dict], methods: tuple[str, ...] = STRATEGIES
              ) -> tuple[list[int], list[dict]]:
    """The trials every object and method ran (the campaign runs trial-major), and their
    rows."""
    n = {t: sum(r["trial"] == t for r in rows) for t in {r["trial"] for r in rows}}
    full = sorted(t for t, k in n.items() if k == 14 * len(methods))
    return full, [r for r in rows if r["trial"] in full]


def _ok(r: dict, slip: bool) -> bool:
    return bool(r["success"]) and (not slip or r["metrics"].get("slip", math.inf) <= SLIP)


def _cell(rows: list[dict], strategy: str) -> list[dict]:
    out = [r for r in rows if r["method"] == strategy]
    assert out, strategy
    return out


def _mean(rows: list[dict], key: str) -> float:
    v = [float(r["metrics"][key]) for r in rows
         if isinstance(r["metrics"].get(key), (int, float)) and math.isfinite(r["metrics"][key])]
    return float(np.mean(v))


def _pct(k: int, n: int) -> str:
    return f"{k}/{n} = {100 * k / n:.1f}%"


def _ci(rows: list[dict], slip: bool) -> str:
    c = rate_cell({(r["object"], r["trial"]): _ok(r, slip) for r in rows})
    return c[c.index("["):]


def _rows() -> tuple[list[int], list[dict]]:
    rows = store_rows(FOLDER / "dlr_hit2.sqlite")
    assert {r["code"][:7] for r in rows} == {"0545888"} and not any(r["dirty"] for r in rows)
    assert {r["condition"] for r in rows} == {"dlr_hit2"}
    return _complete(rows)


def _check_table(rows: list[dict], header: str,
                 methods: tuple[str, ...] = STRATEGIES) -> None:
    """The README table under ``header``: per method the two success rates and their
    intervals, planning and all views, collision probability, safe reaches, executions."""
    table = markdown_table((FOLDER / "README.md").read_text(), header)
    assert [r[0] for r in table] == list(methods)
    for strategy, succ, ci, slip, ci_slip, planning, views, p, safe, executed in table:
        c = _cell(rows, strategy)
        assert succ == _pct(sum(_ok(r, False) for r in c), len(c)), strategy
        assert slip == _pct(sum(_ok(r, True) for r in c), len(c)), strategy
        assert ci == _ci(c, False) and ci_slip == _ci(c, True), strategy
        assert planning == f"{_mean(c, 'grasp_views'):.2f}", strategy
        assert views == f"{_mean(c, 'views_total'):.2f}", strategy
        assert p == f"{_mean(c, 'collision_probability'):.3f}", strategy
        assert safe == f"{sum(bool(r['metrics']['safe']) for r in c)}/{len(c)}", strategy
        ex = sum("lift_height_achieved" in r["metrics"] for r in c)
        assert executed == f"{ex}/{len(c)}", strategy


def test_the_table_recomputes_over_the_complete_trials():
    full, rows = _rows()
    text = _text()
    assert f"trials {', '.join(map(str, full))} of 4 complete ({len(rows)} episodes)" in text
    _check_table(rows, "| strategy | success |")


def test_the_pairing_with_the_floating_hand_recomputes():
    full, rows = _rows()
    floating = [r for r in store_rows(FLOATING)
                if r["condition"] == "dlr_hit2" and r["trial"] in full]
    table = markdown_table((FOLDER / "README.md").read_text(), "| strategy | criterion |")
    assert len(table) == 6
    for strategy, criterion, arm, flo, won_lost, p in table:
        slip = criterion == "slip <= 1 cm"
        a = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(rows, strategy)}
        f = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(floating, strategy)}
        assert set(a) == set(f)
        won = sum(a[k] and not f[k] for k in a)
        lost = sum(f[k] and not a[k] for k in a)
        assert arm == f"{sum(a.values())}/{len(a)}" and flo == f"{sum(f.values())}/{len(f)}"
        assert won_lost == f"{won} / {lost}" and p == f"{sign_p(won, lost):.2g}", (strategy,
                                                                                criterion)


def _check_nbv_against_random(rows: list[dict], text: str, prefix: str) -> None:
    """The README's "<prefix>nbv against random" sentences, lifted and within the slip
    limit: the difference in points, wins / losses and the sign test."""
    for slip, label in ((False, "lifted and held"), (True, "within the slip limit")):
        a = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(rows, "nbv")}
        b = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(rows, "random")}
        won = sum(a[k] and not b[k] for k in a)
        lost = sum(b[k] and not a[k] for k in a)
        diff = 100 * (sum(a.values()) - sum(b.values())) / len(a)
        said = (f"{prefix}nbv against random, {label}: {diff:+.1f} points, {won} won / "
                f"{lost} lost (sign test p = {sign_p(won, lost):.2g})")
        assert said in text, said


def test_nbv_against_random_and_the_goals_recompute():
    _, rows = _rows()
    text = _text()
    _check_nbv_against_random(rows, text, "")
    nbv = _cell(rows, "nbv")
    rate = 100 * sum(_ok(r, True) for r in nbv) / len(nbv)
    assert f"NBV within the slip limit: {rate:.1f}% against the goal of 80%" in text
    # the no-execution episodes of full: set aside by the arm's reach before the contact
    # gate ran (the arm_unreachable_plans metric came later)
    no_exec = [r for r in _cell(rows, "full") if "lift_height_achieved" not in r["metrics"]]
    assert f"Full executed nothing in {len(no_exec)} of {len(_cell(rows, 'full'))}**" in text
    assert all(r["metrics"]["grasps_without_contacts"] == 0 for r in no_exec)
    executed = [r for r in _cell(rows, "random") if "lift_height_achieved" in r["metrics"]]
    unsafe = [r for r in executed if not r["metrics"]["safe"]]
    assert f"{len(unsafe)} of the {len(executed)} random reaches executed were unsafe" in text
    cleared = [r for r in _cell(rows, "nbv") if "lift_height_achieved" in r["metrics"]
               and r["metrics"]["swept_unknown"] == 0]
    n_exec = sum("lift_height_achieved" in r["metrics"] for r in _cell(rows, "nbv"))
    assert f"no unknown swept voxel left in {len(cleared)} of its {n_exec}" in text


def test_the_index_entry_recomputes():
    _, rows = _rows()
    index = " ".join((RESULTS / "README.md").read_text().split())
    entry = index.split("- `active_vision_table6_1_arm/`", 1)[1].split(" - `", 1)[0]

    def r(strategy, slip):
        c = _cell(rows, strategy)
        return f"{100 * sum(_ok(x, slip) for x in c) / len(c):.1f}%"

    assert f"{len(rows)} episodes" in entry
    assert f"nbv {r('nbv', False)} lifted, **{r('nbv', True)} within a 1 cm slip limit**" in entry
    assert f"random {r('random', False)} / {r('random', True)}" in entry
    assert f"full {r('full', False)} / {r('full', True)}" in entry
    wsg, _, _ = _wsg50()

    def w(strategy, slip):
        c = _cell(wsg, strategy)
        return f"{100 * sum(_ok(x, slip) for x in c) / len(c):.1f}%"

    assert (f"The WSG 50 half (commit 50158c7, all {len(wsg)} episodes, jaws on one "
            f"transmission: `mimic_drive/`): nbv {w('nbv', False)} lifted, "
            f"**{w('nbv', True)} within the slip limit**, random {w('random', False)} / "
            f"{w('random', True)}, full {w('full', False)} / {w('full', True)}") in entry
    floating = " ".join((RESULTS / "active_vision_table6_1" / "README.md").read_text().split())
    assert (f"all {len(rows)} episodes at 0545888: nbv {r('nbv', False)} lifted, "
            f"{r('nbv', True)} within the 1 cm slip limit") in floating
    assert (f"for the WSG 50 (all {len(wsg)} episodes at 50158c7: nbv {w('nbv', False)} lifted, "
            f"{w('nbv', True)} within the slip limit)") in floating
    _, more, _ = _more()
    kde = _cell(more, "nbv_kde")
    assert (f"with the thesis' KDE {100 * sum(_ok(x, False) for x in kde) / len(kde):.1f}% / "
            f"{100 * sum(_ok(x, True) for x in kde) / len(kde):.1f}%") in floating


def _paired(rows: list[dict], other: list[dict], strategy: str, slip: bool
            ) -> tuple[str, str, str, str]:
    """Over the (object, trial) pairs both stores ran: "k/n" of ``rows``, of ``other``,
    "won / lost" and the sign test's p."""
    a = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(rows, strategy)}
    b = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(other, strategy)}
    keys = sorted(set(a) & set(b))
    won = sum(a[k] and not b[k] for k in keys)
    lost = sum(b[k] and not a[k] for k in keys)
    return (f"{sum(a[k] for k in keys)}/{len(keys)}", f"{sum(b[k] for k in keys)}/{len(keys)}",
            f"{won} / {lost}", f"{sign_p(won, lost):.2g}")


def _wsg50() -> tuple[list[dict], list[dict], list[dict]]:
    """The WSG 50 half (jaws on one transmission), the earlier servo-jaw run and the
    floating hand's WSG 50 episodes."""
    rows = store_rows(FOLDER / "wsg50.sqlite")
    assert {r["code"][:7] for r in rows} == {"50158c7"} and not any(r["dirty"] for r in rows)
    assert {r["condition"] for r in rows} == {"wsg50"}
    full, rows = _complete(rows)
    assert full == [0, 1, 2, 3] and len(rows) == 168
    servo = store_rows(FOLDER / "wsg50_servo_770fb9e.sqlite")
    assert {r["code"][:7] for r in servo} == {"770fb9e"} and not any(r["dirty"] for r in servo)
    floating = [r for r in store_rows(FLOATING) if r["condition"] == "wsg50"]
    return rows, servo, floating


def test_the_wsg50_half_recomputes():
    rows, servo, floating = _wsg50()
    _check_table(rows, "| WSG 50 strategy | success |")
    table = markdown_table((FOLDER / "README.md").read_text(), "| WSG 50 strategy | criterion |")
    assert len(table) == 6
    for strategy, criterion, *cells in table:
        slip = criterion == "slip <= 1 cm"
        assert cells == [*_paired(rows, servo, strategy, slip),
                         *_paired(rows, floating, strategy, slip)], (strategy, criterion)
    text = _text()
    assert f"servo episodes: {len(servo)} (trial 0 and {len(servo) - 42} of trial 1)" in text
    _check_nbv_against_random(rows, text, "WSG 50 ")
    lifted = [r for r in rows if r["success"]]
    slipped = [r for r in lifted if r["metrics"]["slip"] > SLIP]
    sinking = sum(r["metrics"]["slip_down"] >= 0.5 * r["metrics"]["slip"] for r in slipped)
    assert (f"{len(slipped)} of the {len(lifted)} lifts slipped more than 1 cm, and "
            f"{sinking} of those mostly downward") in text
    med = [100 * np.median([r["metrics"]["slip"] for r in _cell(lifted, s)]) for s in STRATEGIES]
    assert f"median slip of a lifted object is {min(med):.2f}-{max(med):.2f} cm" in text


MORE = ("nbv_kde", "random_nogate")


def _more() -> tuple[list[int], list[dict], list[dict]]:
    """The KDE and ungated-baseline rows (their own store, the same seeds), its complete
    trials and the main store's rows of those trials."""
    rows = store_rows(FOLDER / "dlr_hit2_more.sqlite")
    assert {r["code"][:7] for r in rows} == {"ba341d8"} and not any(r["dirty"] for r in rows)
    assert {r["method"] for r in rows} == set(MORE)
    full, rows = _complete(rows, MORE)
    _, main = _rows()
    return full, rows, [r for r in main if r["trial"] in full]


def _won_lost(rows: list[dict], a: str, b: str, slip: bool
              ) -> tuple[int, int, int, int, float]:
    """Method ``a`` against ``b`` over the same (object, trial) keys of ``rows``: their
    successes, ``a``'s wins and losses and the sign test's p."""
    x = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(rows, a)}
    y = {(r["object"], r["trial"]): _ok(r, slip) for r in _cell(rows, b)}
    assert set(x) == set(y), (a, b)
    won = sum(x[k] and not y[k] for k in x)
    lost = sum(y[k] and not x[k] for k in x)
    return sum(x.values()), sum(y.values()), won, lost, sign_p(won, lost)


def test_the_kde_and_ungated_rows_recompute():
    full, rows, main = _more()
    text = _text()
    assert f"trials {', '.join(map(str, full))} of 4 complete ({len(rows)} episodes)" in text
    _check_table(rows, "| row | success |", MORE)
    # the pairs by seed: the row, the other row (either store), both criteria
    both = rows + main
    pairs = markdown_table((FOLDER / "README.md").read_text(), "| row | paired with |")
    assert len(pairs) == 8
    for row, other, criterion, this, that, won_lost, p in pairs:
        ka, kb, won, lost, pv = _won_lost(both, row, other, criterion == "slip <= 1 cm")
        n = len(_cell(rows, row)) if row in MORE else len(_cell(main, row))
        assert this == f"{ka}/{n}" and that == f"{kb}/{n}", (row, other)
        assert won_lost == f"{won} / {lost}" and p == f"{pv:.2g}", (row, other)
    kde = _cell(rows, "nbv_kde")
    rate = 100 * sum(_ok(r, True) for r in kde) / len(kde)
    assert f"NBV with the KDE within the slip limit: {rate:.1f}% against the goal of 80%" in text


def test_the_claims_about_the_kde_and_ungated_rows_recompute():
    _, rows, main = _more()
    text = _text()
    both = rows + main

    k = _won_lost(both, "nbv_kde", "nbv", True)
    assert (f"({k[0]} and {k[1]} of 56 within the limit, {k[2]} won / {k[3]} lost)") in text
    kde = _cell(rows, "nbv_kde")
    lifted = [r for r in kde if r["success"]]
    slipped = [r["metrics"]["slip"] for r in lifted if r["metrics"]["slip"] > SLIP]
    assert (f"{len(slipped)} of the KDE's {len(lifted)} lifted grasps slipped more than 1 cm "
            f"(up to {100 * max(slipped):.1f} cm)") in text
    lego = [r for r in kde if r["object"] == "lego"]
    assert len(lego) == 4 and not any("lift_height_achieved" in r["metrics"] for r in lego)
    gated = [r["metrics"]["grasps_without_contacts"] for r in lego]
    left = [r["metrics"]["arm_unreachable_plans"] for r in lego]
    assert all(g + u == 9 for g, u in zip(gated, left, strict=True))
    assert (f"the gate set aside {min(gated)}-{max(gated)} of the 9 views' plans, and the arm "
            f"reached none of the 5 best grasps of the remaining {min(left)}-{max(left)} "
            "plans") in text
    g = _won_lost(both, "random_nogate", "random", False)
    assert (f"the random baseline lifts {g[0]} of 56 against {g[1]} ({g[2]} won / {g[3]} lost, "
            f"p = {g[4]:.2g})") in text
    s = _won_lost(both, "random_nogate", "random", True)
    assert f"within the slip limit it is level ({s[0]} against {s[1]})" in text
    ex = [r for r in _cell(rows, "random_nogate") if "lift_height_achieved" in r["metrics"]]
    ex_gated = [r for r in _cell(main, "random") if "lift_height_achieved" in r["metrics"]]
    unsafe = sum(not r["metrics"]["safe"] for r in ex)
    unsafe_gated = sum(not r["metrics"]["safe"] for r in ex_gated)
    assert (f"{unsafe} of the {len(ex)} it executed were unsafe (after 3 cycles the least "
            f"risky grasp is executed), against {unsafe_gated} of {len(ex_gated)} with the "
            "gate") in text
    for strategy, label in (("nbv", "with the GMM"), ("nbv_kde", "with the KDE")):
        a, b, won, lost, p = _won_lost(both, strategy, "random_nogate", True)
        assert (f"{label} by {100 * (a - b) / 56:.1f} points{' within the slip limit' if strategy == 'nbv' else ''} "
                f"({won} won / {lost} lost, p = {p:.2g})") in text


def test_the_pairing_check_recomputes():
    """The main table's first nbv episodes re-run at ba341d8: the same views and wrist
    poses, one outcome changed (the teddy)."""
    check = store_rows(FOLDER / "nbv_check_ba341d8.sqlite")
    assert {r["code"][:7] for r in check} == {"ba341d8"} and not any(r["dirty"] for r in check)
    _, main = _rows()
    by = {(r["method"], r["object"], r["trial"]): r for r in main}
    assert sorted((r["object"], r["trial"]) for r in check) == [
        ("duck", 0), ("lego", 0), ("mug", 0), ("teddy", 0)]
    changed = []
    for r in check:
        a = by[("nbv", r["object"], r["trial"])]
        assert r["metrics"]["views"] == a["metrics"]["views"]
        w, v = r["metrics"].get("wrist_pose"), a["metrics"].get("wrist_pose")
        assert (w is None) == (v is None)
        if w is not None:
            assert np.allclose(w, v, atol=1e-12, rtol=0)
        if r["success"] != a["success"]:
            changed.append((r["object"], a["success"], r["metrics"]["loss_phase"]))
    assert changed == [("teddy", 1, "dropped_in_lift")]
    slip = by[("nbv", "teddy", 0)]["metrics"]["slip"]
    assert (f"the teddy, lifted at 0545888 ({100 * slip:.1f} cm slip), dropped in the lift at "
            "ba341d8") in _text()


def test_the_index_entry_of_the_kde_and_ungated_rows_recomputes():
    _, rows, _ = _more()
    index = " ".join((RESULTS / "README.md").read_text().split())
    entry = index.split("- `active_vision_table6_1_arm/`", 1)[1].split(" - `", 1)[0]

    def r(strategy, slip):
        c = _cell(rows, strategy)
        return f"{100 * sum(_ok(x, slip) for x in c) / len(c):.1f}%"

    assert (f"nbv lifts {r('nbv_kde', False)}, {r('nbv_kde', True)} within the limit; the "
            f"random baseline without the `min_link_contacts` gate {r('random_nogate', False)} "
            f"/ {r('random_nogate', True)}") in entry


SETTLED = ("nbv", "nbv_kde", "random")


def _settled() -> tuple[list[dict], list[dict], list[dict]]:
    """The rows run after the grip settles before the lift (commit 61d2985, all four
    trials), and the stores they pair with: the main one (nbv, random) and ``_more``
    (nbv_kde)."""
    rows = store_rows(FOLDER / "dlr_hit2_settle_61d2985.sqlite")
    assert {r["code"][:7] for r in rows} == {"61d2985"} and not any(r["dirty"] for r in rows)
    assert {r["method"] for r in rows} == set(SETTLED)
    full, rows = _complete(rows, SETTLED)
    assert full == [0, 1, 2, 3] and len(rows) == 168
    return rows, store_rows(FOLDER / "dlr_hit2.sqlite"), store_rows(FOLDER / "dlr_hit2_more.sqlite")


def test_the_settled_rows_recompute():
    rows, main, more = _settled()
    text = _text()
    _check_table(rows, "| settled row | success |", SETTLED)
    pairs = markdown_table((FOLDER / "README.md").read_text(), "| settled row | paired with |")
    assert len(pairs) == 6
    for row, other, criterion, this, that, won_lost, p in pairs:
        source = more if "dlr_hit2_more.sqlite" in other else main
        assert other.split()[0] == row
        assert [this, that, won_lost, p] == list(
            _paired(rows, source, row, criterion == "slip <= 1 cm")), (row, criterion)
    for strategy in ("nbv", "nbv_kde"):
        for slip, label in ((False, "lifted and held"), (True, "within the slip limit")):
            a, b, won, lost, pv = _won_lost(rows, strategy, "random", slip)
            said = (f"settled {strategy} against random, {label}: {100 * (a - b) / 56:+.1f} "
                    f"points, {won} won / {lost} lost (sign test p = {pv:.2g})")
            assert said in text, said
        c = _cell(rows, strategy)
        rate = 100 * sum(_ok(r, True) for r in c) / len(c)
        assert f"settled {strategy} within the slip limit: {rate:.1f}% against the goal of 80%" \
            in text
    executed = [r for s in SETTLED for r in _cell(rows, s) if "lift_height_achieved" in r["metrics"]]
    longer = [r["metrics"]["settle_s"] for r in executed if r["metrics"]["settle_s"] > 0]
    capped = sum(s >= 2.0 - 1e-6 for s in longer)
    assert (f"{len(longer)} of the {len(executed)} executed grasps settled longer than the "
            f"fixed 0.3 s (median {np.median(longer):.1f} s more; {capped} reached the 2 s "
            "cap)") in text
    lifted = [r for r in executed if r["success"] and r["method"] != "random"]
    slipped = [r["metrics"]["slip"] for r in lifted if r["metrics"]["slip"] > SLIP]
    assert (f"{len(slipped)} of nbv's {len(lifted)} lifted grasps (both densities) still "
            f"slipped more than 1 cm (up to {100 * max(slipped):.1f} cm)") in text


REPLAYS = {  # README row -> (replay files' stem, the store and method replayed)
    "DLR/HIT II on the arm, nbv (GMM)": ("dlr_hit2_nbv", "dlr_hit2.sqlite", "nbv"),
    "DLR/HIT II on the arm, nbv (KDE)": ("dlr_hit2_more_nbv_kde", "dlr_hit2_more.sqlite",
                                         "nbv_kde"),
    "Robotiq 2F-85, Fig. 5.9 noise + opt, KDE, trials 0-1": (
        "robotiq_kde", "fig5_9_robotiq_2f85_6c5e48e.sqlite", "kde"),
}


def _replay(stem: str, settle: int) -> list[dict]:
    import json

    d = json.loads((FOLDER / "settle_replays" / f"{stem}_settle{settle}.json").read_text())
    assert d["code_commit"][:7] == "0be23e1" and d["code_dirty"] is False
    assert d["settle_max_s"] == float(settle)
    return d["trials"]


def test_the_settle_replays_recompute():
    table = markdown_table((FOLDER / "README.md").read_text(), "| replay | store, method |")
    assert [r[0] for r in table] == list(REPLAYS)
    for row, store_method, n, fixed, settled, won_lost, p, same in table:
        stem, store, method = REPLAYS[row]
        assert store_method == f"`{store}`, {method}"
        a, b = _replay(stem, 0), _replay(stem, 2)
        key = [(r["object"], r["trial"]) for r in a]
        assert key == [(r["object"], r["trial"]) for r in b] and n == str(len(a))
        lift = [r["success"] for r in a], [r["success"] for r in b]
        held = ([r["success"] and r["slip"] <= SLIP for r in a],
                [r["success"] and r["slip"] <= SLIP for r in b])
        assert fixed == f"{sum(lift[0])} / {sum(held[0])}" and settled == \
            f"{sum(lift[1])} / {sum(held[1])}", row
        won = sum(y and not x for x, y in zip(*held, strict=True))
        lost = sum(x and not y for x, y in zip(*held, strict=True))
        assert won_lost == f"{won} / {lost}" and p == f"{sign_p(won, lost):.2g}", row
        agree = sum(r["success"] == r["stored_success"] for r in a)
        assert same == f"{agree} / {len(a)}", row


def test_the_claims_about_the_settle_recompute():
    rows, _, _ = _settled()
    text = _text()
    nbv = [r for r in rows if r["method"] != "random" and "lift_height_achieved" in r["metrics"]]
    lifted = sum(bool(r["success"]) for r in nbv)
    assert f"{len(nbv) - lifted} of its {len(nbv)} executed grasps were not lifted and held" \
        in text
    dlr = [(_replay(s, 0), _replay(s, 2)) for s in ("dlr_hit2_nbv", "dlr_hit2_more_nbv_kde")]
    held = lambda r: r["success"] and r["slip"] <= SLIP  # noqa: E731
    won = sum(held(y) and not held(x) for a, b in dlr for x, y in zip(a, b, strict=True))
    lost = sum(held(x) and not held(y) for a, b in dlr for x, y in zip(a, b, strict=True))
    lifts = [sum(r["success"] for a, b in dlr for r in (b if k else a)) for k in (1, 0)]
    n = sum(len(a) for a, _ in dlr)
    assert (f"the settle wins {won} and loses {lost} within the slip limit, and lifts "
            f"{lifts[0]} of the {n} grasps against {lifts[1]}") in text
    a, b = _replay("robotiq_kde", 0), _replay("robotiq_kde", 2)
    w = sum(held(y) and not held(x) for x, y in zip(a, b, strict=True))
    lo = sum(held(x) and not held(y) for x, y in zip(a, b, strict=True))
    assert (f"it loses within the slip limit ({w} won / {lo} lost, p = {sign_p(w, lo):.2g}) "
            f"and lifts as before ({sum(r['success'] for r in b)} against "
            f"{sum(r['success'] for r in a)})") in text
    assert "commit 61d2985, clean tree" in text and "at commit 0be23e1, clean tree" in text


def test_the_index_entry_of_the_settled_rows_recomputes():
    rows, main, _ = _settled()
    index = " ".join((RESULTS / "README.md").read_text().split())

    def r(strategy, slip):
        c = _cell(rows, strategy)
        return f"{100 * sum(_ok(x, slip) for x in c) / len(c):.1f}%"

    assert r("nbv", False) == r("nbv_kde", False) and r("nbv", True) == r("nbv_kde", True)
    _, _, won_lost, _ = _paired(rows, main, "nbv", True)
    a, b, *_ = _won_lost(rows, "nbv", "random", True)
    assert (f"nbv lifts {r('nbv', False)} with either density, **{r('nbv', True)} within the "
            f"slip limit** (GMM {won_lost.replace(' / ', ' won / ')} lost against the main "
            f"table), {100 * (a - b) / 56:.1f} points above random ({r('random', True)})") in index


def _anchored() -> tuple[list[dict], list[dict]]:
    """The anchored campaign (commit 3c20890, stopped during trial 2 and resumed: all four
    trials) and the settled store's rows of the same trials."""
    rows = store_rows(FOLDER / "dlr_hit2_anchor_3c20890.sqlite")
    assert {r["code"][:7] for r in rows} == {"3c20890"} and not any(r["dirty"] for r in rows)
    full, rows = _complete(rows, SETTLED)
    assert full == [0, 1, 2, 3] and len(rows) == 168
    settled, _, _ = _settled()
    return rows, [r for r in settled if r["trial"] in full]


def test_the_anchored_campaign_recomputes():
    import json

    rows, settled = _anchored()
    text = _text()
    _check_table(rows, "| anchored row | success |", SETTLED)
    table = markdown_table((FOLDER / "README.md").read_text(), "| anchored row | criterion |")
    assert len(table) == 6
    replays = {}
    for row, criterion, this, that, won_lost, p, replayed in table:
        slip = criterion == "slip <= 1 cm"
        assert [this, that, won_lost, p] == list(_paired(rows, settled, row, slip)), row
        d = json.loads((RESULTS / "friction_anchor" / "replays"
                        / f"dlr_hit2_arm_{row}_hold.json").read_text())
        rep = {(t["object"], t["trial"]): t for t in d["trials"]}
        keys = [(r["object"], r["trial"]) for r in _cell(rows, row)]
        k = sum(bool(rep[x]["success"]) and (not slip or rep[x]["slip"] <= SLIP)
                for x in keys if x in rep)
        assert replayed == f"{k}/{len(keys)}", row
        replays[row, slip] = k
    # the executed plans are the settled store's
    a = {(r["method"], r["object"], r["trial"]): r for r in rows}
    b = {(r["method"], r["object"], r["trial"]): r for r in settled}
    ran = [x for x in a if "wrist_pose" in a[x]["metrics"]]
    same = [x for x in ran if a[x]["metrics"]["wrist_pose"] == b[x]["metrics"].get("wrist_pose")]
    assert {x[1] for x in ran if x not in same} == {"mug"}
    assert f"in {len(same)} of the {len(ran)} executed episodes; the other {len(ran) - len(same)}" \
        in text
    _, _, won, lost, pv = _won_lost(rows, "nbv", "random", True)
    x, y, *_ = _won_lost(rows, "nbv", "random", True)
    assert (f"anchored nbv against random, within the slip limit: {100 * (x - y) / 56:+.1f} "
            f"points, {won} won / {lost} lost (sign test p = {pv:.2g})") in text
    assert f"It is {100 * (x - y) / 56:.1f} points above random" in text
    nbv = sum(_ok(r, True) for r in _cell(rows, "nbv"))
    assert (f"({nbv} of 56 within the limit for nbv; "
            f"{sum(_ok(r, True) for r in _cell(rows, 'nbv_kde'))} against "
            f"{replays['nbv_kde', True]} for the KDE, "
            f"{sum(_ok(r, True) for r in _cell(rows, 'random'))} against "
            f"{replays['random', True]} for random)") in text
    assert replays["nbv", True] == nbv
    assert f"over all four trials NBV holds {100 * nbv / 56:.1f}% within 1 cm" in text
    # why nbv's episodes failed the limit
    bad = [r for r in _cell(rows, "nbv") if not _ok(r, True)]
    phase = [r["metrics"].get("loss_phase") or "" for r in bad]
    lego = sum("no grasp found" in (r["metrics"].get("reason") or "") for r in bad)
    never = sum(p in ("never_touched", "never_rose") for p in phase)
    slipped = sum(bool(r["success"]) for r in bad)
    assert lego == 4 and all(r["object"] == "lego" for r in bad
                             if "no grasp found" in (r["metrics"].get("reason") or ""))
    assert (f"nbv's {len(bad)} episodes outside the limit: the lego {lego} (no grasp the arm "
            f"reaches passes the `min_link_contacts` gate), closings that never held the "
            f"object {never}") in text
    assert (f"{phase.count('dropped_in_lift')} dropped in the lift (teddy) and {slipped} "
            "lifted that slipped more than 1 cm") in text
    assert lego + never + phase.count("dropped_in_lift") + slipped == len(bad)


def test_the_force_closure_shortlist_recomputes():
    """nbv with the force-closure shortlist (commit b537463, all 56 episodes), paired with
    the hold replays of the settled plans and the anchored campaign."""
    import json

    rows = store_rows(FOLDER / "dlr_hit2_force_closure_b537463.sqlite")
    assert {r["code"][:7] for r in rows} == {"b537463"} and not any(r["dirty"] for r in rows)
    assert {r["method"] for r in rows} == {"nbv_force_closure"} and len(rows) == 56
    text = _text()
    _check_table(rows, "| shortlist row | success |", ("nbv_force_closure",))
    anchored, _ = _anchored()
    d = json.loads((RESULTS / "friction_anchor" / "replays" / "dlr_hit2_arm_nbv_hold.json")
                   .read_text())
    rep = {(t["object"], t["trial"]): t for t in d["trials"]}
    fc = {(r["object"], r["trial"]): r for r in rows}
    an = {(r["object"], r["trial"]): r for r in _cell(anchored, "nbv")}
    table = markdown_table((FOLDER / "README.md").read_text(), "| nbv_force_closure against |")
    assert len(table) == 4
    for label, criterion, this, that, won_lost, p in table:
        slip = criterion == "slip <= 1 cm"
        if "hold replays" in label:
            keys = sorted(fc)
            other = {k: k in rep and bool(rep[k]["success"])
                     and (not slip or rep[k]["slip"] <= SLIP) for k in keys}
        else:
            keys = sorted(an)
            other = {k: _ok(an[k], slip) for k in keys}
        mine = {k: _ok(fc[k], slip) for k in keys}
        won = sum(mine[k] and not other[k] for k in keys)
        lost = sum(other[k] and not mine[k] for k in keys)
        assert [this, that, won_lost, p] == [
            f"{sum(mine.values())}/{len(keys)}", f"{sum(other.values())}/{len(keys)}",
            f"{won} / {lost}", f"{sign_p(won, lost):.2g}"], (label, criterion)
    settled, _, _ = _settled()
    st = {(r["object"], r["trial"]): r for r in _cell(settled, "nbv")}
    ran = [k for k in fc if "wrist_pose" in fc[k]["metrics"]]
    changed = sum(fc[k]["metrics"]["wrist_pose"] != st[k]["metrics"].get("wrist_pose")
                  for k in ran)
    assert f"changed the executed grasp in {changed} of the {len(ran)} executed episodes" in text
    rate = 100 * sum(_ok(r, True) for r in rows) / 56
    assert (f"nbv_force_closure within the slip limit: {rate:.1f}% against the goal of 80%: "
            "**not met**") in text and rate < 80
    assert all("no grasp found" in (fc["lego", t]["metrics"].get("reason") or "")
               for t in range(4))


def test_the_index_quotes_the_anchored_and_shortlist_rows():
    index = " ".join((RESULTS / "README.md").read_text().split())
    anchored, _ = _anchored()
    a = 100 * sum(_ok(r, True) for r in _cell(anchored, "nbv")) / 56
    fc = store_rows(FOLDER / "dlr_hit2_force_closure_b537463.sqlite")
    b = 100 * sum(_ok(r, True) for r in fc) / 56
    assert f"nbv holds **{a:.1f}%** within the limit" in index
    assert f"(commit b537463, all 56 episodes) **{b:.1f}%**" in index


def test_the_epsilon_diagnostic_recomputes():
    import json

    d = json.loads((FOLDER / "force_closure" / "epsilon_of_executed_settle_61d2985.json")
                   .read_text())
    assert d["code_commit"][:7] == "d19911f" and d["code_dirty"] is False
    assert d["cloud"] == "true surface, 8 noiseless views"
    settled, _, _ = _settled()
    st = {(r["method"], r["object"], r["trial"]): r for r in settled}
    g = [x for x in d["grasps"] if x["method"] == "nbv"]
    assert len(g) == sum("grasp_joints" in r["metrics"] for r in _cell(settled, "nbv"))
    for x in g:  # the outcomes are the store's
        assert x["success"] == bool(st["nbv", x["object"], x["trial"]]["success"])
    held = [x["success"] and x["slip"] <= SLIP for x in g]
    z = [h for x, h in zip(g, held, strict=True) if x["epsilon"]["0.5"] == 0]
    p = [h for x, h in zip(g, held, strict=True) if x["epsilon"]["0.5"] > 0]
    assert (f"those without closure held {sum(z)} of {len(z)} within 1 cm, those with it "
            f"{sum(p)} of {len(p)}") in _text()


def test_the_guarded_close_recomputes():
    """nbv with the guarded close (commit 376e38f, all 56 episodes), paired with the
    anchored campaign's nbv: the same plans, so the close alone."""
    rows = store_rows(FOLDER / "dlr_hit2_guarded_376e38f.sqlite")
    assert {r["code"][:7] for r in rows} == {"376e38f"} and not any(r["dirty"] for r in rows)
    assert {r["method"] for r in rows} == {"nbv_guarded"} and len(rows) == 56
    _check_table(rows, "| guarded row | success |", ("nbv_guarded",))
    anchored, _ = _anchored()
    an = {(r["object"], r["trial"]): r for r in _cell(anchored, "nbv")}
    g = {(r["object"], r["trial"]): r for r in rows}
    ran = [k for k in g if "wrist_pose" in g[k]["metrics"]]
    assert all(g[k]["metrics"]["wrist_pose"] == an[k]["metrics"]["wrist_pose"] for k in ran)
    text = _text()
    assert f"its executed plans are the anchored campaign's in all {len(ran)} executed" in text
    table = markdown_table((FOLDER / "README.md").read_text(), "| nbv_guarded against |")
    assert [r[1] for r in table] == ["lifted and held", "slip <= 1 cm"]
    for (_, criterion, this, that, won_lost, p), slip in zip(table, (False, True), strict=True):
        keys = sorted(g)
        w = sum(_ok(g[k], slip) and not _ok(an[k], slip) for k in keys)
        lo = sum(_ok(an[k], slip) and not _ok(g[k], slip) for k in keys)
        assert [this, that, won_lost, p] == [
            f"{sum(_ok(g[k], slip) for k in keys)}/56", f"{sum(_ok(an[k], slip) for k in keys)}/56",
            f"{w} / {lo}", f"{sign_p(w, lo):.2g}"], criterion
    rate = 100 * sum(_ok(r, True) for r in rows) / 56
    assert (f"nbv_guarded within the slip limit: {rate:.1f}% against the goal of 80%: "
            "**not met**") in text and rate < 80
    bad = [r for r in rows if "lift_height_achieved" in r["metrics"] and not _ok(r, True)]
    never = sum(r["metrics"].get("loss_phase") in ("never_touched", "never_rose") for r in bad)
    slipped = sum(bool(r["success"]) for r in bad)
    assert (f"Of its {len(bad)} executed episodes outside the limit, {never} are closings that "
            f"never held the object") in text
    assert f"and {slipped} lifted and slipped more than 1 cm" in text
    assert never + slipped == len(bad)
    index = " ".join((RESULTS / "README.md").read_text().split())
    w = sum(_ok(g[k], True) and not _ok(an[k], True) for k in g)
    lo = sum(_ok(an[k], True) and not _ok(g[k], True) for k in g)
    assert (f"with mantra's guarded close (commit 376e38f, the same plans) **{rate:.1f}%** "
            f"({w} won / {lo} lost)") in index
    top = " ".join((RESULTS.parent / "README.md").read_text().split())
    k = sum(_ok(r, True) for r in rows)
    assert k == sum(_ok(r, True) for r in an.values())
    assert f"nbv holds {k} of 56 within 1 cm with either close" in top


def test_the_torsional_friction_campaign_recomputes():
    """nbv and random with the objects' torsional friction at 0.005 m (commit bf494bf, all
    112 episodes), paired with the anchored campaign: the same plans, so the friction
    alone."""
    rows = store_rows(FOLDER / "dlr_hit2_torsion_bf494bf.sqlite")
    assert {r["code"][:7] for r in rows} == {"bf494bf"} and not any(r["dirty"] for r in rows)
    assert {r["method"] for r in rows} == {"nbv", "random"} and len(rows) == 112
    _check_table(rows, "| torsion row | success |", ("nbv", "random"))
    anchored, _ = _anchored()
    text = _text()
    table = markdown_table((FOLDER / "README.md").read_text(),
                           "| torsion row against the anchored campaign |")
    assert [(r[0], r[1]) for r in table] == [
        (m, c) for m in ("nbv", "random") for c in ("lifted and held", "slip <= 1 cm")]
    n_ran = {}
    for method, criterion, this, that, won_lost, p in table:
        g = {(r["object"], r["trial"]): r for r in _cell(rows, method)}
        an = {(r["object"], r["trial"]): r for r in _cell(anchored, method)}
        ran = [k for k in g if "wrist_pose" in g[k]["metrics"]]
        assert all(g[k]["metrics"]["wrist_pose"] == an[k]["metrics"]["wrist_pose"] for k in ran)
        n_ran[method] = len(ran)
        slip = criterion == "slip <= 1 cm"
        keys = sorted(g)
        w = sum(_ok(g[k], slip) and not _ok(an[k], slip) for k in keys)
        lo = sum(_ok(an[k], slip) and not _ok(g[k], slip) for k in keys)
        assert [this, that, won_lost, p] == [
            f"{sum(_ok(g[k], slip) for k in keys)}/56", f"{sum(_ok(an[k], slip) for k in keys)}/56",
            f"{w} / {lo}", f"{sign_p(w, lo):.2g}"], (method, criterion)
    assert (f"executed plans are the anchored campaign's in all {n_ran['nbv']} executed nbv "
            f"episodes and all {n_ran['random']} executed random ones") in text
    nbv, rnd = _cell(rows, "nbv"), _cell(rows, "random")
    rate = 100 * sum(_ok(r, True) for r in nbv) / 56
    nb = {(r["object"], r["trial"]): _ok(r, True) for r in nbv}
    ra = {(r["object"], r["trial"]): _ok(r, True) for r in rnd}
    w = sum(nb[k] and not ra[k] for k in nb)
    lo = sum(ra[k] and not nb[k] for k in nb)
    gap = rate - 100 * sum(ra.values()) / 56
    assert (f"nbv with the torsional friction of 0.005 m within the slip limit: {rate:.1f}% against the goal "
            f"of 80%: **not met**; {gap:.1f} points above random ({w} won / {lo} lost, sign "
            f"test p = {sign_p(w, lo):.2g})") in text and rate < 80
    bad = [r for r in nbv if not _ok(r, True)]
    lego = sum(r["object"] == "lego" and "lift_height_achieved" not in r["metrics"] for r in bad)
    never = [r for r in bad if r["metrics"].get("loss_phase") in ("never_touched", "never_rose",
                                                                  "dropped_in_lift")]
    slipped = [r for r in bad if r["success"]]
    assert lego + len(never) + len(slipped) == len(bad)
    assert (f"nbv's {len(bad)} episodes outside the limit: the lego {lego} (nothing executed, "
            f"as before), {len(never)} grasps that did not hold the object") in text
    assert f"and {len(slipped)} lifted that slipped more than 1 cm" in text


def test_the_index_names_the_torsional_friction():
    rows = store_rows(FOLDER / "dlr_hit2_torsion_bf494bf.sqlite")
    anchored, _ = _anchored()
    g = {(r["object"], r["trial"]): r for r in _cell(rows, "nbv")}
    an = {(r["object"], r["trial"]): r for r in _cell(anchored, "nbv")}
    w = sum(_ok(g[k], True) and not _ok(an[k], True) for k in g)
    lo = sum(_ok(an[k], True) and not _ok(g[k], True) for k in g)
    rate = 100 * sum(_ok(r, True) for r in g.values()) / 56
    rnd = 100 * sum(_ok(r, True) for r in _cell(rows, "random")) / 56
    index = " ".join((RESULTS / "README.md").read_text().split())
    assert (f"commit bf494bf, the same plans) **{rate:.1f}%** ({w} won / {lo} lost; random "
            f"{rnd:.1f}%): the 80% goal is not met") in index


def test_the_top_readme_names_the_torsional_friction():
    rows = store_rows(FOLDER / "dlr_hit2_torsion_bf494bf.sqlite")
    rate = 100 * sum(_ok(r, True) for r in _cell(rows, "nbv")) / 56
    top = " ".join((RESULTS.parent / "README.md").read_text().split())
    assert f"Table 6.1 on the arm with it: nbv {rate:.1f}% within 1 cm" in top
    assert "`backend_params: {torsional_friction: 0.001}`, the default" in top
    from mantra import registry

    assert registry.get("backend", "pybullet").Params().torsional_friction == 0.001
