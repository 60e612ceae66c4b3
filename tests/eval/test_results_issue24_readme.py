"""The headline numbers of results/fig5_9_published_hands/README.md recompute from its
stores (issue 24): success rates with their 95% CI over objects, the failure phases, the
pairing by seed with the WSG 50's store, and the worst objects."""

from __future__ import annotations

import re
from collections import Counter
from functools import cache
from pathlib import Path

import pytest

from helpers import held as _held
from helpers import object_ci, sign_p, store_rows
from helpers import paired_cell as _paired

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER = RESULTS / "fig5_9_published_hands"
PHASES = ("never_touched", "never_rose", "dropped_in_lift", "dropped_in_hold")


def _worst(by: dict, keys, n: int = 8) -> str:
    """The README's "objects with the lowest rates" line of one method's ``keys``."""
    per = Counter()
    for k in keys:
        per[k[1]] += _held(by[k], False)
    return ", ".join(f"{o} {c}/10" for o, c in sorted(per.items(), key=lambda x: (x[1], x[0]))[:n])


@pytest.mark.parametrize("hand, methods", [("robotiq_2f85", ("gmm", "kde")),
                                           ("allegro", ("kde",))])
def test_readme_numbers_recompute_from_the_stores(hand, methods):
    raw = (FOLDER / "README.md").read_text()
    text = " ".join(raw.split())
    # every difference from the thesis' run is stated: the hands, the condition, the
    # methods, the grip forces
    diffs = raw.split("## Differences from the thesis", 1)[1]
    for said in ("WSG 50 only", "noise + opt condition", "only with the KDE", "20 N per pad",
                 "9 N per fingertip", "no hard support plane", "0.7 N m at every joint",
                 "pre-shape and closing synergies are mantra's", "not the thesis' object set",
                 "without a slip limit",
                 "`gmm_plane_facing` rows use mantra's experts"):
        assert said in " ".join(diffs.split()), said
    rows = store_rows(FOLDER / f"fig5_9_{hand}.sqlite")
    assert {r["method"] for r in rows} == set(methods)
    # recorded by the code of one commit, with a clean tree
    assert {r["code"][:7] for r in rows} == {"b94f144"} and not any(r["dirty"] for r in rows)
    wsg = {(r["method"], r["object"], r["trial"]): r["success"]
           for r in store_rows(RESULTS / "fig5_9" / "fig5_9.sqlite")
           if r["condition"] == "noise_opt"}
    for m in methods:
        sub = [r for r in rows if r["method"] == m]
        assert len(sub) == 600 and len({r["object"] for r in sub}) == 60
        k = sum(r["success"] for r in sub)
        assert (f"| {hand} | {m} | **{k} / 600 = {100 * k / 600:.1f}%** | "
                f"{object_ci(sub)} |") in text, (hand, m)
        ph = Counter(r["metrics"].get("loss_phase") for r in sub if not r["success"])
        assert f"| {hand} | {m} | " + " | ".join(str(ph[p]) for p in PHASES) + " |" in text
        kw = sum(wsg[(m, r["object"], r["trial"])] for r in sub)
        won = sum(1 for r in sub if r["success"] and not wsg[(m, r["object"], r["trial"])])
        lost = sum(1 for r in sub if not r["success"] and wsg[(m, r["object"], r["trial"])])
        assert (f"| {hand} | {m} | {k} / 600 | {kw} / 600 | {won} / {lost} |") in text


def test_low_objects_table_recomputes():
    """The README's low (<= 4 cm tall) / tall split, from the manifest's extents."""
    import yaml

    manifest = (Path(__file__).resolve().parents[2] / "framework" / "data" / "objects"
                / "manifest.yaml")
    height = {o["id"]: o["extents"][2] for o in yaml.safe_load(manifest.read_text())["objects"]}
    text = (FOLDER / "README.md").read_text()
    stores = {"WSG 50": RESULTS / "fig5_9" / "fig5_9.sqlite",
              "Robotiq 2F-85": FOLDER / "fig5_9_robotiq_2f85.sqlite",
              "Allegro": FOLDER / "fig5_9_allegro.sqlite"}
    for label, path in stores.items():
        rows = [r for r in store_rows(path) if r["condition"] == "noise_opt"]
        for m in sorted({r["method"] for r in rows} & {"gmm", "kde"}):
            low = [r["success"] for r in rows if r["method"] == m and height[r["object"]] <= 0.04]
            tall = [r["success"] for r in rows if r["method"] == m and height[r["object"]] > 0.04]
            assert (f"| {label} | {m} | {sum(low)} / {len(low)} = {100 * sum(low) / len(low):.1f}% "
                    f"| {sum(tall)} / {len(tall)} = {100 * sum(tall) / len(tall):.1f}% |") in text


def test_support_plane_variant_pairs_with_the_thesis_protocol():
    text = " ".join((FOLDER / "README.md").read_text().split())
    var = store_rows(FOLDER / "allegro_support_plane_36d0b3d.sqlite")
    assert len(var) == 300 and {r["method"] for r in var} == {"kde_support_plane"}
    assert {r["code"][:7] for r in var} == {"36d0b3d"} and not any(r["dirty"] for r in var)
    base = {(r["object"], r["trial"]): r["success"]
            for r in store_rows(FOLDER / "fig5_9_allegro.sqlite")}
    k = sum(r["success"] for r in var)
    kb = sum(base[(r["object"], r["trial"])] for r in var)
    won = sum(1 for r in var if r["success"] and not base[(r["object"], r["trial"])])
    lost = sum(1 for r in var if not r["success"] and base[(r["object"], r["trial"])])
    assert (f"| all 60 objects | **{k} / 300 = {100 * k / 300:.1f}%** "
            f"{object_ci(var)} | {kb} / 300 = {100 * kb / 300:.1f}% "
            f"| {won} / {lost} ") in text


# -- the rest of the README's numbers (issue 25) --------------------------------------------

@cache
def _wsg_noise_opt() -> tuple[dict, ...]:
    """results/fig5_9's noise + opt trials (its store has 7,200: read it once)."""
    return tuple(r for r in store_rows(RESULTS / "fig5_9" / "fig5_9.sqlite")
                 if r["condition"] == "noise_opt")


def _norm_text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())




def _by_trial(rows):
    return {(r["object"], r["trial"]): bool(r["success"]) for r in rows}


def test_the_sign_tests_and_the_worst_objects_recompute():
    from helpers import agrees

    text = _norm_text()
    rob = {m: _by_trial(r for r in store_rows(FOLDER / "fig5_9_robotiq_2f85.sqlite") if r["method"] == m)
           for m in ("gmm", "kde")}
    won = sum(rob["kde"][k] and not rob["gmm"][k] for k in rob["kde"])
    lost = sum(rob["gmm"][k] and not rob["kde"][k] for k in rob["kde"])
    m = re.search(r"with the Robotiq, trial by trial: (\d+) won, (\d+) lost \(sign test p = ([\d.e-]+)\)", text)
    assert (int(m[1]), int(m[2])) == (won, lost) and agrees(sign_p(won, lost), m[3])
    wsg = {mth: _by_trial(r for r in _wsg_noise_opt() if r["method"] == mth) for mth in ("gmm", "kde")}
    allegro = _by_trial(store_rows(FOLDER / "fig5_9_allegro.sqlite"))
    said = re.search(r"Robotiq GMM p = ([\d.e-]+), Robotiq KDE p = ([\d.e-]+), Allegro p = ([\d.e-]+)\.", text)
    for (hand, base), printed in zip(((rob["gmm"], wsg["gmm"]), (rob["kde"], wsg["kde"]),
                                      (allegro, wsg["kde"])), said.groups(), strict=True):
        w = sum(hand[k] and not base[k] for k in hand)
        lo = sum(base[k] and not hand[k] for k in hand)
        assert agrees(sign_p(w, lo), printed), printed
    # the worst objects: the 8 lowest rates, ties by name
    for label, trials in (("robotiq_2f85, gmm", rob["gmm"]), ("robotiq_2f85, kde", rob["kde"]),
                          ("allegro, kde", allegro)):
        per: dict[str, int] = {}
        for (obj, _), v in trials.items():
            per[obj] = per.get(obj, 0) + v
        worst = sorted(per, key=lambda o: (per[o], o))[:8]
        assert f"- {label}: " + ", ".join(f"{o} {per[o]}/10" for o in worst) in text, label


def test_the_support_plane_variant_split_and_the_goals_recompute():
    import yaml

    manifest = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"
    height = {o["id"]: o["extents"][2] for o in yaml.safe_load(manifest.read_text())["objects"]}
    text = _norm_text()
    var = store_rows(FOLDER / "allegro_support_plane_36d0b3d.sqlite")
    base = _by_trial(store_rows(FOLDER / "fig5_9_allegro.sqlite"))
    for label, low in (("low (24)", True), ("tall (36)", False)):
        sub = [r for r in var if (height[r["object"]] <= 0.04) == low]
        kb = sum(base[(r["object"], r["trial"])] for r in sub)
        assert (f"| {label} | {sum(r['success'] for r in sub)} / {len(sub)} | {kb} / {len(sub)} | |"
                in text), label
    failed = [r for r in var if not r["success"]]
    never = sum(r["metrics"].get("loss_phase") == "never_touched" for r in failed)
    assert f"({never} of its {len(failed)} failures never touch it)" in text
    allegro = store_rows(FOLDER / "fig5_9_allegro.sqlite")
    low = [r["success"] for r in allegro if height[r["object"]] <= 0.04]
    tall = [r["success"] for r in allegro if height[r["object"]] > 0.04]
    assert (f"its tripod lifts {100 * sum(tall) / len(tall):.0f}% of the tall objects and "
            f"{100 * sum(low) / len(low):.0f}% of the low ones") in text
    lost = [r for r in allegro if not r["success"]]
    ph = Counter(r["metrics"].get("loss_phase") for r in lost)
    assert f"{ph['never_touched']} of its {len(lost)} failures never touch the object" in text
    assert f"and {ph['never_rose']} touch it without lifting it" in text
    rob = [r for r in store_rows(FOLDER / "fig5_9_robotiq_2f85.sqlite") if r["method"] == "kde"]
    wsg = [r for r in _wsg_noise_opt() if r["method"] == "kde"]
    assert (f"level with the WSG 50 on the same trials ({sum(r['success'] for r in rob)} against "
            f"{sum(r['success'] for r in wsg)}") in text


# -- the Allegro with the level tripod pre-shape (fig5_9_allegro_c9d338c.sqlite) ------------

LEVEL = "fig5_9_allegro_c9d338c.sqlite"


def _allegro_store_tables(store: str, code: str, label: str, split: str, worst_label: str,
                          text: str) -> dict[str, dict]:
    """The rate, failure-phase, low/tall and worst-object lines of one Allegro store with
    both methods; returns its outcomes by method."""
    import yaml

    rows = store_rows(FOLDER / store)
    assert {r["code"][:7] for r in rows} == {code} and not any(r["dirty"] for r in rows)
    assert {r["method"] for r in rows} == {"gmm", "kde"} and len(rows) == 1200
    height = {o["id"]: o["extents"][2] for o in yaml.safe_load(
        (RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml").read_text())["objects"]}
    new = {m: _by_trial(r for r in rows if r["method"] == m) for m in ("gmm", "kde")}
    for m in ("gmm", "kde"):
        sub = [r for r in rows if r["method"] == m]
        assert len(sub) == 600 and len({r["object"] for r in sub}) == 60
        k = sum(r["success"] for r in sub)
        assert (f"| {label} | {m} | **{k} / 600 = {100 * k / 600:.1f}%** | "
                f"{object_ci(sub)} |") in text, m
        ph = Counter(r["metrics"].get("loss_phase") for r in sub if not r["success"])
        assert f"| {label} | {m} | " + " | ".join(str(ph[p]) for p in PHASES) + " |" in text, m
        low = [r["success"] for r in sub if height[r["object"]] <= 0.04]
        tall = [r["success"] for r in sub if height[r["object"]] > 0.04]
        assert (f"| {split} | {m} | {sum(low)} / {len(low)} = "
                f"{100 * sum(low) / len(low):.1f}% | {sum(tall)} / {len(tall)} = "
                f"{100 * sum(tall) / len(tall):.1f}% |") in text, m
        tally: dict[str, int] = {}
        for (obj, _), v in new[m].items():
            tally[obj] = tally.get(obj, 0) + v
        worst = sorted(tally, key=lambda o: (tally[o], o))[:8]
        assert (f"- {worst_label}, {m}: "
                + ", ".join(f"{o} {tally[o]}/10" for o in worst)) in text, m
    return new


def _pairs_recompute(pairs, text: str) -> None:
    """Rows ``| said | A k / 600 | B k / 600 | won / lost [(p = ...)] |`` of a pairing table."""
    from helpers import agrees

    for said, a, b, with_p in pairs:
        assert set(a) <= set(b)
        won = sum(a[k] and not b[k] for k in a)
        lost = sum(b[k] and not a[k] for k in a)
        cell = (f"| {said} | {sum(a.values())} / 600 | {sum(b[k] for k in a)} / 600 | "
                f"{won} / {lost}")
        assert cell in text, said
        if with_p:
            m = re.search(re.escape(cell) + r" \(p = ([\d.e-]+)\) \|", text)
            assert m and agrees(sign_p(won, lost), m[1]), said


def test_level_tripod_numbers_recompute_from_its_store():
    text = _norm_text()
    rows = store_rows(FOLDER / LEVEL)
    new = _allegro_store_tables(LEVEL, "c9d338c", "allegro (level tripod)",
                                "Allegro, level tripod", "allegro level tripod", text)
    # the paired comparisons: against the first pre-shape, GMM against KDE, against the WSG 50
    first = _by_trial(store_rows(FOLDER / "fig5_9_allegro.sqlite"))
    wsg = {m: _by_trial(r for r in _wsg_noise_opt() if r["method"] == m) for m in ("gmm", "kde")}
    _pairs_recompute((
        ("KDE, level tripod (A) against the first pre-shape (B)", new["kde"], first, True),
        ("GMM (A) against the KDE (B), both level tripod", new["gmm"], new["kde"], True),
        ("GMM, level tripod (A) against the WSG 50's GMM (B)", new["gmm"], wsg["gmm"], False),
        ("KDE, level tripod (A) against the WSG 50's KDE (B)", new["kde"], wsg["kde"], False)),
        text)
    # the prose: the failures that moved, and the goal
    kde = [r for r in rows if r["method"] == "kde" and not r["success"]]
    ph = Counter(r["metrics"].get("loss_phase") for r in kde)
    ph0 = Counter(r["metrics"].get("loss_phase")
                  for r in store_rows(FOLDER / "fig5_9_allegro.sqlite") if not r["success"])
    assert (f'"never touched" fell from {ph0["never_touched"]} to {ph["never_touched"]} '
            f"(KDE)") in text
    assert (f"{ph['never_rose']} KDE trials touch it without lifting it and "
            f"{ph['dropped_in_lift']} drop it during the lift") in text
    assert f"({ph['never_touched']} of the KDE's {len(kde)} failures never touch the object)" in text
    g, k = (100 * sum(new[m].values()) / 600 for m in ("gmm", "kde"))
    assert f"it lifts {g:.1f}% with the GMM and {k:.1f}% with the KDE, far from 85%" in text
    assert (f"level tripod: GMM {g:.1f}% [") in text and f"KDE {k:.1f}% [" in text


# -- the Allegro with its data sheet's joint torque (fig5_9_allegro_c3ac02a.sqlite) ----------

TORQUE = "fig5_9_allegro_c3ac02a.sqlite"


def test_joint_torque_numbers_recompute_from_its_store():
    text = _norm_text()
    new = _allegro_store_tables(TORQUE, "c3ac02a", "allegro (joint torque)",
                                "Allegro, joint torque", "allegro joint torque", text)
    level = {m: _by_trial(r for r in store_rows(FOLDER / LEVEL) if r["method"] == m)
             for m in ("gmm", "kde")}
    wsg = {m: _by_trial(r for r in _wsg_noise_opt() if r["method"] == m) for m in ("gmm", "kde")}
    _pairs_recompute((
        ("GMM, joint torque (A) against the level tripod's GMM (B)", new["gmm"], level["gmm"], True),
        ("KDE, joint torque (A) against the level tripod's KDE (B)", new["kde"], level["kde"], True),
        ("GMM, joint torque (A) against the WSG 50's GMM (B)", new["gmm"], wsg["gmm"], True),
        ("KDE, joint torque (A) against the WSG 50's KDE (B)", new["kde"], wsg["kde"], True),
        ("GMM (A) against the KDE (B), both joint torque", new["gmm"], new["kde"], True)), text)
    # lifted and held within 1 cm of slip, every hand on the same trials
    stores = (("WSG 50", _wsg_noise_opt()),
              ("Robotiq 2F-85", store_rows(FOLDER / "fig5_9_robotiq_2f85.sqlite")),
              ("Allegro, joint torque", store_rows(FOLDER / TORQUE)))
    for label, rows in stores:
        for m in ("gmm", "kde"):
            sub = [r for r in rows if r["method"] == m]
            k = sum(r["success"] for r in sub)
            held = sum(1 for r in sub if r["success"] and r["metrics"].get("slip", 1.0) <= 0.01)
            assert f"| {label} | {m} | {k} / 600 | {held} / 600 |" in text, (label, m)
    # the goal row: both rates with their CIs, and "met" only if both CIs clear 85%
    cells = []
    lows = []
    for m, name in (("gmm", "GMM"), ("kde", "KDE")):
        rows = [r for r in store_rows(FOLDER / TORQUE) if r["method"] == m]
        ci = object_ci(rows)
        cells.append(f"{name} {100 * sum(r['success'] for r in rows) / 600:.1f}% {ci}")
        lows.append(float(ci[1:].split(",")[0]) / 100)
    row = next(ln for ln in (FOLDER / "README.md").read_text().splitlines()
               if ln.startswith("| Allegro >= 85%"))
    assert f"joint torque: {cells[0]}, {cells[1]};" in row
    assert row.endswith("| yes, with the joint torque (both methods, both 95% CIs above 85%) |")
    assert min(lows) > 0.85


def test_joint_torque_prose_recomputes():
    import yaml

    text = _norm_text()
    rows = store_rows(FOLDER / TORQUE)
    new = {m: _by_trial(r for r in rows if r["method"] == m) for m in ("gmm", "kde")}
    level = {m: _by_trial(r for r in store_rows(FOLDER / LEVEL) if r["method"] == m)
             for m in ("gmm", "kde")}
    wsg = {m: _by_trial(r for r in _wsg_noise_opt() if r["method"] == m) for m in ("gmm", "kde")}

    def wl(a, b):
        return sum(a[k] and not b[k] for k in a), sum(b[k] and not a[k] for k in a)

    (gw, gl), (kw, kl) = wl(new["gmm"], level["gmm"]), wl(new["kde"], level["kde"])
    assert (f"it won {gw} trials and lost {gl} with the GMM, {kw} and {kl} with the KDE"
            in text)
    kw, kl = wl(new["kde"], wsg["kde"])
    gw, gl = wl(new["gmm"], wsg["gmm"])
    assert (f"the KDE is level with the WSG 50 on the same trials ({kw} won / {kl} lost) "
            f"and the GMM above it ({gw} / {gl})") in text and gw > gl
    # held within 1 cm: the Allegro's share against the two grippers' range
    def held(rs, m):
        return sum(1 for r in rs if r["method"] == m and r["success"]
                   and r["metrics"].get("slip", 1.0) <= 0.01) / 600

    allegro = [held(rows, m) for m in ("gmm", "kde")]
    grippers = [held(rs, m) for rs in (_wsg_noise_opt(),
                                       store_rows(FOLDER / "fig5_9_robotiq_2f85.sqlite"))
                for m in ("gmm", "kde")]
    assert (f"the Allegro keeps {100 * min(allegro):.0f}% of its trials, against "
            f"{100 * min(grippers):.0f}-{100 * max(grippers):.0f}% for the two grippers") in text
    assert round(100 * max(allegro)) == round(100 * min(allegro))
    # the mug, and the low objects in the goals paragraph
    mug = {m: [r for r in rows if r["object"] == "mug" and r["method"] == m] for m in ("gmm", "kde")}
    fails = [r for m in mug for r in mug[m] if not r["success"]]
    never = sum(r["metrics"].get("loss_phase") == "never_rose" for r in fails)
    assert (f"the mug ({sum(r['success'] for r in mug['gmm'])}/10 and "
            f"{sum(r['success'] for r in mug['kde'])}/10; {never} of its {len(fails)} failures "
            f"never rise") in text
    height = {o["id"]: o["extents"][2] for o in yaml.safe_load(
        (RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml").read_text())["objects"]}
    low = [100 * sum(v for (o, _), v in new[m].items() if height[o] <= 0.04) / 240
           for m in ("gmm", "kde")]
    assert f"(KDE), {low[0]:.1f}% and {low[1]:.1f}% of the low objects" in text
    assert f"the same tripod lifts {low[0]:.1f}% (GMM) and {low[1]:.1f}% (KDE) of the low objects" in text
    first = _by_trial(store_rows(FOLDER / "fig5_9_allegro.sqlite"))
    moved = sum(level["kde"].values()) - sum(first.values())
    assert f"the level tripod alone moved the KDE by {moved} trials (p = 0.24)" in text


def test_the_allegro_off_the_manifest_recomputes():
    text = _norm_text()
    off = store_rows(FOLDER / "fig5_9_allegro_offmanifest_7109398.sqlite")
    assert {r["code"][:7] for r in off} == {"7109398"} and not any(r["dirty"] for r in off)
    assert len(off) == 240 and len({r["object"] for r in off}) == 40
    wsg = store_rows(RESULTS / "fig5_9" / "offmanifest" / "offmanifest.sqlite")
    on = store_rows(FOLDER / TORQUE)
    for m in ("gmm", "kde"):
        sub = [r for r in off if r["method"] == m]
        k = sum(r["success"] for r in sub)
        a = _by_trial(sub)
        b = _by_trial(r for r in wsg if r["method"] == m)
        won = sum(a[x] and not b[x] for x in a)
        lost = sum(b[x] and not a[x] for x in a)
        kon = sum(r["success"] for r in on if r["method"] == m)
        row = (f"| {m} | **{k} / 120 = {100 * k / 120:.1f}%** {object_ci(sub)} | "
               f"{sum(b[x] for x in a)} / 120 | {won} / {lost} (p = ")
        assert row in text, m
        p = re.search(re.escape(row) + r"([\d.e-]+)\) \| ([\d.]+)% \|", text)
        from helpers import agrees

        assert p and agrees(sign_p(won, lost), p[1]) and p[2] == f"{100 * kon / 600:.1f}", m
        assert f"{m.upper()} {100 * k / 120:.1f}%" in text


def test_the_robotiq_gmm_variants_recompute():
    """The Robotiq's table-aware GMM variants, paired by seed with the thesis methods re-run
    at 169ed2d; that re-run executed the b94f144 store's grasps."""
    import yaml

    text = " ".join((FOLDER / "README.md").read_text().split())
    base = store_rows(FOLDER / "fig5_9_robotiq_2f85_169ed2d.sqlite")
    var = store_rows(FOLDER / "fig5_9_robotiq_2f85_plane_contact_4077c7f.sqlite")
    old = store_rows(FOLDER / "fig5_9_robotiq_2f85.sqlite")
    assert {r["code"][:7] for r in base} == {"169ed2d"} and {r["code"][:7] for r in var} == {"4077c7f"}
    assert not any(r["dirty"] for r in base + var)
    by = {(r["method"], r["object"], r["trial"]): r for r in base + var}
    prev = {(r["method"], r["object"], r["trial"]): r for r in old}
    assert prev.keys() == {k for k in by if k[0] in ("gmm", "kde")}
    same = sum(prev[k]["success"] == by[k]["success"] for k in prev)
    only_old = sum(prev[k]["success"] and not by[k]["success"] for k in prev)
    only_new = sum(by[k]["success"] and not prev[k]["success"] for k in prev)
    assert all(prev[k]["metrics"]["wrist_pose"] == pytest.approx(by[k]["metrics"]["wrist_pose"],
                                                                  abs=1e-9) for k in prev)
    assert (f"the same outcome in {100 * same / len(prev):.1f}% of them ({only_old} lifted only "
            f"at b94f144, {only_new} only at 169ed2d)") in text
    manifest = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"
    h = {o["id"]: o["extents"][2] for o in yaml.safe_load(manifest.read_text())["objects"]}
    keys = sorted({(r["object"], r["trial"]) for r in var})
    assert len(keys) == 600
    rate = {}
    for m in ("gmm", "kde", "gmm_plane_contact", "gmm_plane_facing"):
        sub = [by[(m, o, t)] for o, t in keys]
        k = sum(r["success"] for r in sub)
        rate[m] = f"{100 * k / 600:.1f}%"
        low = [r for r in sub if h[r["object"]] <= 0.04]
        tall = [r for r in sub if h[r["object"]] > 0.04]
        slip = sum(1 for r in sub if r["success"] and r["metrics"]["slip"] <= 0.01)
        rej = sum(1 for r in sub if str(r["metrics"].get("reason", "")).startswith("every"))
        line = (f"| {m} | **{k} / 600 = {rate[m]}** {object_ci(sub)} | "
                f"{sum(r['success'] for r in low)} / 240 | {sum(r['success'] for r in tall)} / 360 | "
                f"{slip} / 600 | {rej} |")
        assert line in text, line
    for a, b in (("gmm_plane_contact", "gmm"), ("gmm_plane_facing", "gmm"),
                 ("gmm_plane_facing", "gmm_plane_contact"), ("gmm_plane_contact", "kde")):
        won = sum(1 for o, t in keys if by[(a, o, t)]["success"] and not by[(b, o, t)]["success"])
        lost = sum(1 for o, t in keys if not by[(a, o, t)]["success"] and by[(b, o, t)]["success"])
        assert f"| {a} against {b} | {won} / {lost} (p = {sign_p(won, lost):.2g}) |" in text
    for m in ("gmm_plane_contact", "gmm_plane_facing"):
        wins: Counter = Counter()
        n: Counter = Counter()
        for o, t in keys:
            wins[o] += by[(m, o, t)]["success"]
            n[o] += 1
        worst = sorted(wins, key=lambda o: (wins[o], o))[:8]
        assert f"- {m}: " + ", ".join(f"{o} {wins[o]}/{n[o]}" for o in worst) in text, m
    never_rose = sum(1 for o, t in keys if by[("gmm_plane_contact", o, t)]["metrics"].get(
        "loss_phase") == "never_rose")
    failed = sum(1 for o, t in keys if not by[("gmm_plane_contact", o, t)]["success"])
    assert f"({never_rose} of the plane-contact variant's {failed})" in text
    assert (f"Before (servos alone): KDE {rate['kde']}, GMM 77.2%, the variants "
            f"{rate['gmm_plane_contact']} and {rate['gmm_plane_facing']}") in text


def test_the_closed_linkage_rows_recompute():
    """The 2F-85 with its four-bar linkages pinned (6c5e48e): both Robotiq configs re-run,
    paired by seed with the stores before it, which executed the same wrist poses."""
    import yaml

    text = " ".join((FOLDER / "README.md").read_text().split())
    sec = text.split("## The 2F-85's closed linkage", 1)[1].split("## ", 1)[0]
    new = (store_rows(FOLDER / "fig5_9_robotiq_2f85_6c5e48e.sqlite")
           + store_rows(FOLDER / "fig5_9_robotiq_2f85_plane_contact_6c5e48e.sqlite"))
    old = (store_rows(FOLDER / "fig5_9_robotiq_2f85_169ed2d.sqlite")
           + store_rows(FOLDER / "fig5_9_robotiq_2f85_plane_contact_4077c7f.sqlite"))
    assert {r["code"][:7] for r in new} == {"6c5e48e"} and not any(r["dirty"] for r in new)
    by = {(r["method"], r["object"], r["trial"]): r for r in new}
    was = {(r["method"], r["object"], r["trial"]): r for r in old}
    assert by.keys() == was.keys() and len(by) == 2400
    ran = [k for k in by if "wrist_pose" in by[k]["metrics"]]
    none = [k for k in by if "wrist_pose" not in by[k]["metrics"]]
    assert all("wrist_pose" not in was[k]["metrics"] for k in none)
    for key in ("wrist_pose", "grasp_joints"):
        assert all(by[k]["metrics"][key] == pytest.approx(was[k]["metrics"][key], abs=1e-9)
                   for k in ran), key
    assert (f"the same wrist pose and joints in all {len(ran):,} trials that executed a grasp "
            f"(in the other {len(none)} both rejected every candidate)") in sec
    manifest = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"
    h = {o["id"]: o["extents"][2] for o in yaml.safe_load(manifest.read_text())["objects"]}
    rate = {}
    for m in ("gmm", "kde", "gmm_plane_contact", "gmm_plane_facing"):
        ks = sorted(k for k in by if k[0] == m)
        sub = [by[k] for k in ks]
        k = sum(r["success"] for r in sub)
        rate[m] = f"{100 * k / 600:.1f}%"
        low = sum(r["success"] for r in sub if h[r["object"]] <= 0.04)
        tall = sum(r["success"] for r in sub if h[r["object"]] > 0.04)
        slip = sum(1 for r in sub if r["success"] and r["metrics"]["slip"] <= 0.01)
        before = sum(was[x]["success"] for x in ks)
        won = sum(by[x]["success"] and not was[x]["success"] for x in ks)
        lost = sum(was[x]["success"] and not by[x]["success"] for x in ks)
        ph = Counter(r["metrics"].get("loss_phase") for r in sub if not r["success"])
        line = (f"| {m} | **{k} / 600 = {rate[m]}** {object_ci(sub)} | {low} / 240 | "
                f"{tall} / 360 | {slip} / 600 | " + " | ".join(str(ph[p]) for p in PHASES)
                + f" | {before} / 600 | {won} / {lost} (p = {sign_p(won, lost):.2g}) |")
        assert line in sec, line
        per: Counter = Counter()
        for r in sub:
            per[r["object"]] += r["success"]
        worst = sorted(per, key=lambda o: (per[o], o))[:8]
        assert f"- {m}: " + ", ".join(f"{o} {per[o]}/10" for o in worst) in sec, m
    for a, b in (("gmm_plane_contact", "kde"), ("gmm", "kde"), ("gmm_plane_contact", "gmm")):
        ks = sorted((o, t) for mm, o, t in by if mm == a)
        won = sum(by[(a, o, t)]["success"] and not by[(b, o, t)]["success"] for o, t in ks)
        lost = sum(by[(b, o, t)]["success"] and not by[(a, o, t)]["success"] for o, t in ks)
        assert f"| {a} against {b} | {won} / {lost} (p = {sign_p(won, lost):.2g}) |" in sec
    # the prose: how many more each lifted, the slip range, the failures left
    gain = {m: sum(by[k]["success"] for k in by if k[0] == m)
            - sum(was[k]["success"] for k in was if k[0] == m) for m in rate}
    assert (f"(the KDE {gain['kde']} more trials, the thesis' GMM {gain['gmm']}, the two "
            f"variants {gain['gmm_plane_contact']} and {gain['gmm_plane_facing']})") in sec

    def slips(rows):
        return sorted(sum(1 for r in rows if r["method"] == m and r["success"]
                          and r["metrics"]["slip"] <= 0.01) for m in rate)

    a, b = slips(old), slips(new)
    assert f"rose from {a[0]}-{a[-1]} to {b[0]}-{b[-1]} of 600" in sec
    pc = [by[k] for k in by if k[0] == "gmm_plane_contact"]
    rose = sum(1 for r in pc if r["metrics"].get("loss_phase") == "never_rose")
    assert f"({rose} of the plane-contact variant's {sum(not r['success'] for r in pc)})" in sec
    diffs = text.split("## Differences from the thesis", 1)[1]
    assert "the stores of 6c5e48e pin its two four-bar loops" in diffs
    goals = text.split("## Against the issue's goals", 1)[1]
    cells = {m: f"{rate[m]} {object_ci([by[k] for k in by if k[0] == m])}" for m in rate}
    assert (f"with its linkage closed (6c5e48e): KDE {cells['kde']}, the thesis' GMM "
            f"{cells['gmm']}, the table-aware GMM {cells['gmm_plane_contact']}, with the "
            f"facing check {cells['gmm_plane_facing']}.") in goals
    assert f"the GMM with mantra's facing variant at the bound ({rate['gmm_plane_facing']})" in goals


def test_the_rigid_settled_rows_recompute():
    """The Robotiq on one transmission with the grip settled (4be7db1, trials 0-4), paired
    with the closed-linkage store (6c5e48e) on the same trials and the same plans."""
    text = " ".join((FOLDER / "README.md").read_text().split())
    sec = text.split("## The 2F-85 on one transmission, the grip settled", 1)[1].split("## ", 1)[0]
    new = store_rows(FOLDER / "fig5_9_robotiq_2f85_4be7db1_trials0-4.sqlite")
    old = store_rows(FOLDER / "fig5_9_robotiq_2f85_6c5e48e.sqlite")
    assert {r["code"][:7] for r in new} == {"4be7db1"} and not any(r["dirty"] for r in new)
    assert sorted({r["trial"] for r in new}) == [0, 1, 2, 3, 4] and len(new) == 600
    by = {(r["method"], r["object"], r["trial"]): r for r in new}
    was = {(r["method"], r["object"], r["trial"]): r for r in old}
    for k in by:  # the same plan executed
        for key in ("wrist_pose", "grasp_joints"):
            assert by[k]["metrics"][key] == pytest.approx(was[k]["metrics"][key], abs=1e-9)
    assert "the same wrist pose and joints as `fig5_9_robotiq_2f85_6c5e48e.sqlite` in all " \
           f"{len(by)} trials" in sec

    for m in ("gmm", "kde"):
        ks = sorted(k for k in by if k[0] == m)
        n = len(ks)
        sub = [by[k] for k in ks]
        wl = []
        for s in (False, True):
            w = sum(_held(by[k], s) and not _held(was[k], s) for k in ks)
            lo = sum(_held(was[k], s) and not _held(by[k], s) for k in ks)
            wl.append(f"{w} / {lo} (p = {sign_p(w, lo):.2g})")
        k1, k2 = sum(_held(r, False) for r in sub), sum(_held(r, True) for r in sub)
        line = (f"| {m} | **{k1} / {n} = {100 * k1 / n:.1f}%** {object_ci(sub)} | {k2} / {n} | "
                f"{sum(_held(was[k], False) for k in ks)} / {n} | "
                f"{sum(_held(was[k], True) for k in ks)} / {n} | {wl[0]} | {wl[1]} |")
        assert line in sec, line
    kde = sorted(k for k in by if k[0] == "kde")
    fewer = sum(was[k]["success"] for k in kde) - sum(by[k]["success"] for k in kde)
    lost = sum(was[k]["success"] and not by[k]["success"] for k in kde)
    won = sum(by[k]["success"] and not was[k]["success"] for k in kde)
    assert f"(the KDE {fewer} fewer of {len(kde)}, p = {sign_p(won, lost):.2g})" in sec
    goals = text.split("## Against the issue's goals", 1)[1]
    rate = {m: 100 * sum(by[k]["success"] for k in by if k[0] == m) / 300 for m in ("gmm", "kde")}
    assert (f"(4be7db1, trials 0-4 only): KDE {rate['kde']:.1f}%, the thesis' GMM "
            f"{rate['gmm']:.1f}%") in goals
    diffs = text.split("## Differences from the thesis", 1)[1]
    assert "`fig5_9_robotiq_2f85_4be7db1_trials0-4.sqlite` and " \
           "`fig5_9_robotiq_2f85_c5f26d4.sqlite` drive them as one rigid transmission" in diffs
    assert "The grip settles until it is still (at most 2 s past the fixed 0.3 s) before the " \
           "lift in `fig5_9_robotiq_2f85_4be7db1_trials0-4.sqlite` and " \
           "`fig5_9_robotiq_2f85_c5f26d4.sqlite` only" in diffs


def test_the_ten_trials_on_one_transmission_recompute():
    """The Robotiq on one transmission with the grip settled, all ten trials (c5f26d4):
    trials 0-4 as at 4be7db1, the same plans as at 6c5e48e, the table, the worst objects,
    the open mug's replays folded in, and the failure phases."""
    import json

    import yaml

    text = " ".join((FOLDER / "README.md").read_text().split())
    sec = text.split("## The 2F-85 on one transmission, all ten trials", 1)[1]
    sec = sec.split(" ## ", 1)[0]
    new = store_rows(FOLDER / "fig5_9_robotiq_2f85_c5f26d4.sqlite")
    assert {r["code"][:7] for r in new} == {"c5f26d4"} and not any(r["dirty"] for r in new)
    assert len(new) == 1200 and {r["trial"] for r in new} == set(range(10))

    def key(r):
        return (r["method"], r["object"], r["trial"])

    by = {key(r): r for r in new}
    was = {key(r): r for r in store_rows(FOLDER / "fig5_9_robotiq_2f85_6c5e48e.sqlite")}
    first = store_rows(FOLDER / "fig5_9_robotiq_2f85_4be7db1_trials0-4.sqlite")
    assert all((by[key(r)]["success"], by[key(r)]["metrics"]["slip"])
               == (r["success"], r["metrics"]["slip"]) for r in first)
    assert f"slip in all {len(first)}." in sec
    for k in by:
        for m in ("wrist_pose", "grasp_joints"):
            assert by[k]["metrics"][m] == pytest.approx(was[k]["metrics"][m], abs=1e-9)
    assert f"in all {len(by):,} trials" in sec
    height = {o["id"]: o["extents"][2] for o in yaml.safe_load(
        (RESULTS.parent / "framework/data/objects/manifest.yaml").read_text())["objects"]}

    lifted = {}
    for m in ("gmm", "kde"):
        ks = sorted(k for k in by if k[0] == m)
        sub = [by[k] for k in ks]
        n = len(ks)
        lifted[m] = sum(_held(r, False) for r in sub)
        wl = [_paired(by, was, ks, s) for s in (False, True)]
        low = [by[k] for k in ks if height[k[1]] <= 0.04]
        tall = [by[k] for k in ks if height[k[1]] > 0.04]
        line = (f"| {m} | **{lifted[m]} / {n} = {100 * lifted[m] / n:.1f}%** {object_ci(sub)} | "
                f"{sum(_held(r, False) for r in low)} / {len(low)} | "
                f"{sum(_held(r, False) for r in tall)} / {len(tall)} | "
                f"{sum(_held(r, True) for r in sub)} / {n} | {sum(_held(was[k], False) for k in ks)} / "
                f"{n} | {sum(_held(was[k], True) for k in ks)} / {n} | {wl[0]} | {wl[1]} |")
        assert line in sec, line
        assert f"- {m}: {_worst(by, ks)}" in sec
    held = {m: (sum(_held(by[k], True) for k in by if k[0] == m),
                sum(_held(was[k], True) for k in was if k[0] == m)) for m in ("gmm", "kde")}
    assert (f"({held['gmm'][0]} against {held['gmm'][1]} of 600, {held['kde'][0]} against "
            f"{held['kde'][1]})") in sec
    wl_lift = []
    for m in ("gmm", "kde"):
        ks = [k for k in by if k[0] == m]
        wl_lift.append((sum(_held(by[k], False) and not _held(was[k], False) for k in ks),
                        sum(_held(was[k], False) and not _held(by[k], False) for k in ks)))
    assert "({} won / {} lost, {} / {})".format(*wl_lift[0], *wl_lift[1]) in sec
    opened = {}
    for m in ("gmm", "kde"):
        rep = json.loads((RESULTS / "open_mug" / "replays" /
                          f"robotiq_2f85_{m}_open.json").read_text())["trials"]
        assert len(rep) == 10
        opened[m] = sum(t["success"] for t in rep)
        mug = sum(_held(by[k], False) for k in by if k[0] == m and k[1] == "mug")
        opened[m + "_total"] = lifted[m] - mug + opened[m]
    assert (f"its 10 grasps lift {opened['gmm']} (GMM) and {opened['kde']} (KDE) instead of "
            f"{sum(_held(by[k], False) for k in by if k[:2] == ('gmm', 'mug'))} and "
            f"{sum(_held(by[k], False) for k in by if k[:2] == ('kde', 'mug'))}") in sec
    assert (f"GMM at {opened['gmm_total']} / 600 = {100 * opened['gmm_total'] / 600:.1f}% and the "
            f"KDE at {opened['kde_total']} / 600 = {100 * opened['kde_total'] / 600:.1f}%") in sec
    fails = [by[k] for k in by if k[0] == "gmm" and not by[k]["success"]]
    rose = Counter(r["object"] for r in fails if r["metrics"]["loss_phase"] == "never_rose")
    assert f"of its {len(fails)} failures {sum(rose.values())} touch the object" in sec
    assert (f"(the mug {rose['mug']} of them, the cylinder_040_030, 8 cm across against the "
            f"85 mm stroke, {rose['cylinder_040_030']}, and random_002 {rose['random_002']})"
            ) in sec
    goals = text.split("## Against the issue's goals", 1)[1]
    cell = {m: f"{100 * lifted[m] / 600:.1f}% {object_ci([by[k] for k in by if k[0] == m])}"
            for m in lifted}
    assert (f"all ten trials (c5f26d4): KDE {cell['kde']}, the thesis' GMM {cell['gmm']}"
            ) in goals


def test_the_table_aware_gmm_on_one_transmission_recomputes():
    """The plane-contact variants at c5f26d4, paired with 6c5e48e on the same grasps and
    with the thesis' methods of the c5f26d4 store, and the goals row."""
    import yaml

    text = " ".join((FOLDER / "README.md").read_text().split())
    sec = text.split("## The table-aware GMM on one transmission, the grip settled", 1)[1]
    sec = sec.split(" ## ", 1)[0]
    new = store_rows(FOLDER / "fig5_9_robotiq_2f85_plane_contact_c5f26d4.sqlite")
    assert {r["code"][:7] for r in new} == {"c5f26d4"} and not any(r["dirty"] for r in new)

    def key(r):
        return (r["method"], r["object"], r["trial"])

    by = {key(r): r for r in new}
    was = {key(r): r for r in store_rows(FOLDER / "fig5_9_robotiq_2f85_plane_contact_6c5e48e.sqlite")}
    thesis = {key(r): r for r in store_rows(FOLDER / "fig5_9_robotiq_2f85_c5f26d4.sqlite")}
    assert by.keys() == was.keys() and len(by) == 1200
    executed = [k for k in by if by[k]["metrics"].get("wrist_pose")]
    assert {k for k in was if was[k]["metrics"].get("wrist_pose")} == set(executed)
    for k in executed:
        assert by[k]["metrics"]["wrist_pose"] == pytest.approx(was[k]["metrics"]["wrist_pose"],
                                                               abs=1e-9)
    assert (f"Its {len(executed):,} trials that executed a grasp executed the same wrist pose "
            f"as `fig5_9_robotiq_2f85_plane_contact_6c5e48e.sqlite`; in the other "
            f"{len(by) - len(executed)}") in sec
    height = {o["id"]: o["extents"][2] for o in yaml.safe_load(
        (RESULTS.parent / "framework/data/objects/manifest.yaml").read_text())["objects"]}

    def wl(a, b, ks, slip=False):
        w = sum(_held(a[k], slip) and not _held(b[k], slip) for k in ks)
        lo = sum(_held(b[k], slip) and not _held(a[k], slip) for k in ks)
        return w, lo

    rate = {}
    for m in ("gmm_plane_contact", "gmm_plane_facing"):
        ks = sorted(k for k in by if k[0] == m)
        sub = [by[k] for k in ks]
        k1 = sum(_held(r, False) for r in sub)
        rate[m] = f"{100 * k1 / len(ks):.1f}% {object_ci(sub)}"
        low = [by[k] for k in ks if height[k[1]] <= 0.04]
        tall = [by[k] for k in ks if height[k[1]] > 0.04]
        rej = sum(1 for r in sub if str(r["metrics"].get("reason", "")).startswith("every candidate"))
        cells = [_paired(by, was, ks, s) for s in (False, True)]
        line = (f"| {m} | **{k1} / 600 = {100 * k1 / 600:.1f}%** {object_ci(sub)} | "
                f"{sum(_held(r, False) for r in low)} / {len(low)} | "
                f"{sum(_held(r, False) for r in tall)} / {len(tall)} | "
                f"{sum(_held(r, True) for r in sub)} / 600 | {rej} | "
                f"{sum(_held(was[k], False) for k in ks)} / 600 | "
                f"{sum(_held(was[k], True) for k in ks)} / 600 | {cells[0]} | {cells[1]} |")
        assert line in sec, line
        th = {b: {k: thesis[(b,) + k[1:]] for k in ks} for b in ("gmm", "kde")}
        mine = {k: by[k] for k in ks}
        rate[m + "_vs"] = ["{} / {}".format(*wl(mine, th[b], ks)) for b in ("gmm", "kde")]
    pc, pf = rate["gmm_plane_contact_vs"], rate["gmm_plane_facing_vs"]
    assert (f"plane-contact variant wins {pc[0]} against the GMM and loses {pc[1]} against the "
            f"KDE; the facing variant {pf[0]} and {pf[1]}") in sec
    facing = sum(_held(by[k], False) for k in by if k[0] == "gmm_plane_facing") / 6
    assert f"is {facing:.1f}% here" in sec
    goals = text.split("## Against the issue's goals", 1)[1]
    assert (f"the table-aware GMM {rate['gmm_plane_contact']}, with the facing check "
            f"{rate['gmm_plane_facing']};") in goals
    assert f"below it on one transmission ({facing:.1f}%)" in goals


def test_the_held_grip_and_the_open_mug_recompute():
    """The Robotiq at 1d3b5ea (friction anchors hold the settled grip, the mug open),
    paired with the c5f26d4 store on the same grasps (the mug's aside), and the goals row."""
    text = " ".join((FOLDER / "README.md").read_text().split())
    sec = text.split("## The 2F-85 with its settled grip held, the mug open", 1)[1]
    sec = sec.split(" ## ", 1)[0]
    new = store_rows(FOLDER / "fig5_9_robotiq_2f85_1d3b5ea.sqlite")
    assert {r["code"][:7] for r in new} == {"1d3b5ea"} and not any(r["dirty"] for r in new)
    assert len(new) == 1200

    def key(r):
        return (r["method"], r["object"], r["trial"])

    by = {key(r): r for r in new}
    was = {key(r): r for r in store_rows(FOLDER / "fig5_9_robotiq_2f85_c5f26d4.sqlite")}
    same = {k for k in by if by[k]["metrics"]["wrist_pose"]
            == pytest.approx(was[k]["metrics"]["wrist_pose"], abs=1e-9)}
    other = sorted({k[1] for k in by if k not in same})
    assert f"All {len(same):,} trials but" in sec and other == ["mug"]

    rate = {}
    for m in ("gmm", "kde"):
        ks = sorted(k for k in by if k[0] == m)
        sub = [by[k] for k in ks]
        k1 = sum(_held(r, False) for r in sub)
        rate[m] = f"{100 * k1 / 600:.1f}% {object_ci(sub)}"
        cells = [_paired(by, was, ks, s) for s in (False, True)]
        line = (f"| {m} | **{k1} / 600 = {100 * k1 / 600:.1f}%** {object_ci(sub)} | "
                f"{sum(_held(r, True) for r in sub)} / 600 | {sum(_held(was[k], False) for k in ks)} / "
                f"600 | {sum(_held(was[k], True) for k in ks)} / 600 | {cells[0]} | {cells[1]} |")
        assert line in sec, line
        assert f"- {m}: {_worst(by, ks)}" in sec
    goals = text.split("## Against the issue's goals", 1)[1]
    assert (f"with the settled grip held and the mug open (1d3b5ea): KDE {rate['kde']}, the "
            f"thesis' GMM {rate['gmm']}") in goals


def test_the_kq15_and_force_closure_rows_recompute():
    """mantra's K_Q = 15 GMM and the thesis' GMM with the force-closure shortlist, each
    paired by seed with the thesis' GMM and the KDE of the 1d3b5ea store; the epsilon
    diagnostic; the shortlist's unchanged trials; the goals row."""
    import json

    text = " ".join((FOLDER / "README.md").read_text().split())
    sec = text.split("## mantra's GMM (K_Q = 15) and a force-closure shortlist", 1)[1]
    sec = sec.split(" ## ", 1)[0]
    ref = store_rows(FOLDER / "fig5_9_robotiq_2f85_1d3b5ea.sqlite")
    base = {m: {(r["object"], r["trial"]): r for r in ref if r["method"] == m}
            for m in ("gmm", "kde")}
    rates = {}
    for stem, code, m in (("kq15_b83ab33", "b83ab33", "gmm_kq15"),
                          ("force_closure_58095e3", "58095e3", "gmm_force_closure")):
        rows = store_rows(FOLDER / f"fig5_9_robotiq_2f85_{stem}.sqlite")
        assert {r["code"][:7] for r in rows} == {code} and not any(r["dirty"] for r in rows)
        assert {r["method"] for r in rows} == {m} and len(rows) == 600
        by = {(r["object"], r["trial"]): r for r in rows}
        assert by.keys() == base["gmm"].keys()
        ks = sorted(by)
        k0, k1 = (sum(_held(by[k], s) for k in ks) for s in (False, True))
        ci = object_ci([by[k] for k in ks])
        rates[m] = f"{100 * k0 / 600:.1f}% {ci}"
        cells = [_paired(by, base[b], ks, s) for b in ("gmm", "kde") for s in (False, True)]
        line = (f"| {m} | **{k0} / 600 = {100 * k0 / 600:.1f}%** {ci} | {k1} / 600 | "
                + " | ".join(cells) + " |")
        assert line in sec, line
        wk = {("x", o, t): r for (o, t), r in by.items()}
        assert f"- {m}: {_worst(wk, sorted(wk))}" in sec
        if m == "gmm_force_closure":
            g = base["gmm"]
            same = [k for k in ks if by[k]["metrics"]["wrist_pose"] == g[k]["metrics"]["wrist_pose"]]
            agree = sum(by[k]["success"] == g[k]["success"] for k in same)
            ch = [k for k in ks if k not in same]
            assert (f"changed the executed grasp in {len(ch)} of the 600 trials (they lift "
                    f"{sum(by[k]['success'] for k in ch)} against "
                    f"{sum(g[k]['success'] for k in ch)}); in the other {len(same)} it "
                    f"executed the thesis GMM's grasp and got its outcome in all {agree}") in sec
            assert agree == len(same)
    d = json.loads((FOLDER / "robotiq_2f85_force_closure"
                    / "epsilon_of_executed_1d3b5ea_trials0-2.json").read_text())
    assert d["code_commit"][:7] == "04ecfe6" and d["code_dirty"] is False
    assert d["trials"] == [0, 1, 2] and len(d["grasps"]) == 360
    for m in ("gmm", "kde"):
        g = [x for x in d["grasps"] if x["method"] == m]
        stored = {(x["object"], x["trial"]): x["success"] for x in g}
        assert all(stored[k] == bool(base[m][k]["success"]) for k in stored)
        z = [x for x in g if x["epsilon"]["0.5"] == 0]
        p = [x for x in g if x["epsilon"]["0.5"] > 0]
        assert (f"| {m} | {sum(x['success'] for x in z)} / {len(z)} | "
                f"{sum(x['success'] for x in p)} / {len(p)} |") in sec
    fails = {m: [x for x in d["grasps"] if x["method"] == m and x["epsilon"]["0.5"] == 0]
             for m in ("gmm", "kde")}
    assert (f"({sum(not x['success'] for x in fails['gmm'])} of {len(fails['gmm'])} against "
            f"{sum(not x['success'] for x in fails['kde'])} of {len(fails['kde'])})") in sec
    import yaml

    manifest = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"
    h = {o["id"]: o["extents"][2] for o in yaml.safe_load(manifest.read_text())["objects"]}
    fc = store_rows(FOLDER / "fig5_9_robotiq_2f85_force_closure_58095e3.sqlite")

    def split(rows):
        low = [r for r in rows if h[r["object"]] <= 0.04]
        tall = [r for r in rows if h[r["object"]] > 0.04]
        return (sum(r["success"] for r in low), len(low), sum(r["success"] for r in tall),
                len(tall))

    a, b = split(fc), split(list(base["gmm"].values()))
    assert (f"Low objects {a[0]} / {a[1]} ({b[0]}), tall {a[2]} / {a[3]} ({b[2]})") in sec
    goals = text.split("## Against the issue's goals", 1)[1]
    assert (f"the same with K_Q = 15 (b83ab33): {rates['gmm_kq15']}; the thesis' GMM with "
            f"mantra's force-closure shortlist (58095e3): {rates['gmm_force_closure']}") in goals


def test_the_index_quotes_the_kq15_and_force_closure_rows():
    index = " ".join((RESULTS / "README.md").read_text().split())
    pct = {}
    for stem in ("kq15_b83ab33", "force_closure_58095e3"):
        rows = store_rows(FOLDER / f"fig5_9_robotiq_2f85_{stem}.sqlite")
        pct[stem] = f"{100 * sum(_held(r, False) for r in rows) / len(rows):.1f}%"
    assert f"mantra's K_Q = 15 GMM lifts {pct['kq15_b83ab33']} (commit b83ab33" in index
    assert (f"a force-closure shortlist of its 10 results **{pct['force_closure_58095e3']}** "
            "(commit 58095e3") in index
    flat = store_rows(RESULTS / "flat_objects" / "flat_objects_robotiq_2f85_force_closure_f7a4133.sqlite")
    r = {m: f"{100 * sum(_held(x, False) for x in flat if x['method'] == m) / 80:.1f}%"
         for m in ("gmm", "kde", "gmm_force_closure", "kde_force_closure")}
    assert (f"lifts them GMM {r['gmm_force_closure']} ({r['gmm']} without the shortlist), KDE "
            f"{r['kde_force_closure']} ({r['kde']})") in index


def test_the_force_closure_shortlist_off_the_manifest_recomputes():
    text = " ".join((FOLDER / "README.md").read_text().split())
    sec = text.split("## mantra's GMM (K_Q = 15) and a force-closure shortlist", 1)[1]
    sec = sec.split(" ## ", 1)[0]
    rows = store_rows(FOLDER / "fig5_9_robotiq_2f85_force_closure_offmanifest_b5961b3.sqlite")
    assert {r["code"][:7] for r in rows} == {"b5961b3"} and not any(r["dirty"] for r in rows)
    assert len({r["object"] for r in rows}) == 40 and len(rows) == 480
    by = {(r["method"], r["object"], r["trial"]): r for r in rows}
    kept = {}
    for m in ("gmm", "kde", "gmm_force_closure", "kde_force_closure"):
        base = m.split("_")[0]
        ks = sorted(k for k in by if k[0] == m)
        ref = {k: by[(base, *k[1:])] for k in ks}
        sub = [by[k] for k in ks]
        k0, k1 = (sum(_held(r, s) for r in sub) for s in (False, True))
        pairs = (["-", "-"] if m == base else [_paired(by, ref, ks, s) for s in (False, True)])
        line = (f"| {m} | **{k0} / 120 = {100 * k0 / 120:.1f}%** {object_ci(sub)} | {k1} / 120 | "
                f"{pairs[0]} | {pairs[1]} |")
        assert line in sec, line
        if m != base:
            same = [k for k in ks if by[k]["metrics"]["wrist_pose"] == ref[k]["metrics"]["wrist_pose"]]
            assert all(by[k]["success"] == ref[k]["success"] for k in same)
            kept[m] = len(same)
    assert (f"({kept['gmm_force_closure']} and {kept['kde_force_closure']} of 120 "
            "trials)") in sec
    index = " ".join((RESULTS / "README.md").read_text().split())
    r = {m: f"{100 * sum(_held(x, False) for x in rows if x['method'] == m) / 120:.1f}%"
         for m in ("gmm", "kde", "gmm_force_closure", "kde_force_closure")}
    assert (f"(GMM {r['gmm_force_closure']} against {r['gmm']}, KDE {r['kde_force_closure']} "
            f"against {r['kde']})") in index


def test_the_table_aware_gmm_off_the_manifest_recomputes():
    """gmm_plane_contact on the 40 off-manifest objects (23e1e65), paired by seed with the
    thesis' methods of the b5961b3 store."""
    text = " ".join((FOLDER / "README.md").read_text().split())
    rows = store_rows(FOLDER / "fig5_9_robotiq_2f85_gmm_plane_contact_offmanifest_23e1e65.sqlite")
    assert {r["code"][:7] for r in rows} == {"23e1e65"} and not any(r["dirty"] for r in rows)
    assert {r["method"] for r in rows} == {"gmm_plane_contact"} and len(rows) == 120
    ref = store_rows(FOLDER / "fig5_9_robotiq_2f85_force_closure_offmanifest_b5961b3.sqlite")
    by = {(r["object"], r["trial"]): r for r in rows}
    import sqlite3

    seeds = []
    for name, m in (("fig5_9_robotiq_2f85_gmm_plane_contact_offmanifest_23e1e65.sqlite",
                     "gmm_plane_contact"),
                    ("fig5_9_robotiq_2f85_force_closure_offmanifest_b5961b3.sqlite", "gmm")):
        con = sqlite3.connect(f"file:{FOLDER / name}?mode=ro&immutable=1", uri=True)
        seeds.append(set(con.execute("select object, trial, seed from trials where method = ?",
                                     (m,))))
        con.close()
    assert seeds[0] == seeds[1] and len(seeds[0]) == 120  # paired by seed
    keys = sorted(by)
    k0, k1 = (sum(_held(r, s) for r in rows) for s in (False, True))
    cells = []
    for m in ("gmm", "kde"):
        other = {(r["object"], r["trial"]): r for r in ref if r["method"] == m}
        cells += [_paired(by, other, keys, s) for s in (False, True)]
    line = (f"| gmm_plane_contact | **{k0} / 120 = {100 * k0 / 120:.1f}%** {object_ci(rows)} "
            f"| {k1} / 120 | " + " | ".join(cells) + " |")
    assert line in text, line
    gmm = {(r["object"], r["trial"]): r for r in ref if r["method"] == "gmm"}
    g0, g1 = (sum(_held(r, s) for r in gmm.values()) for s in (False, True))
    assert f"they lift {g0 - k0} fewer than the thesis' GMM and hold {g1 - k1} fewer" in text
    lost = Counter(r["metrics"].get("loss_phase") for r in rows if not r["success"])
    assert (f"{lost['never_rose']} of their {120 - k0} failures touched the object and never "
            "lifted it") in text
    index = " ".join((RESULTS / "README.md").read_text().split())
    assert (f"table-aware GMM off the manifest (commit 23e1e65): {100 * k0 / 120:.1f}% against "
            f"the thesis' GMM's {100 * g0 / 120:.1f}%, {cells[1].split(' (')[0].replace(' / ', ' won / ')} "
            "lost within 1 cm") in index
