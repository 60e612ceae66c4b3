"""The numbers of results/flat_objects/README.md recompute from its stores and CSV (issue
24's thin flat objects): the plane + contact variant paired by seed with results/fig5_9's
thesis methods on the 60 objects, split low / tall; the imported flat objects; the
contact-centre gaps of the thesis' executed grasps."""

from __future__ import annotations

import csv
from collections import Counter
from pathlib import Path

import pytest
import yaml

from helpers import held, object_ci, paired_cell, sign_p, store_rows

RESULTS = Path(__file__).resolve().parents[2] / "results"
FOLDER = RESULTS / "flat_objects"
MANIFEST = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"
PAIRS = (("gmm_plane_contact", "gmm"), ("kde_plane_contact", "kde"))


def _text() -> str:
    return " ".join((FOLDER / "README.md").read_text().split())




def _rate(k: int, n: int) -> str:
    return f"{k} / {n} = {100 * k / n:.1f}%"


def _section(title: str) -> str:
    """The README's section ``## title``, whitespace-normalised, up to the next heading."""
    return _text().split(f"## {title}", 1)[1].split(" ## ", 1)[0]


def _keyed(name: str) -> dict[tuple, dict]:
    """A store's rows by (method, object, trial)."""
    return {(r["method"], r["object"], r["trial"]): r for r in store_rows(FOLDER / name)}




def _height() -> dict[str, float]:
    return {o["id"]: o["extents"][2] for o in yaml.safe_load(MANIFEST.read_text())["objects"]}


def test_the_variant_pairs_with_the_thesis_methods_on_the_60_objects():
    text = _text()
    var = store_rows(FOLDER / "fig5_9_plane_contact.sqlite")
    assert {r["code"][:7] for r in var} == {"176ec33"} and not any(r["dirty"] for r in var)
    base = {(r["method"], r["object"], r["trial"]): r["success"]
            for r in store_rows(RESULTS / "fig5_9" / "fig5_9.sqlite") if r["condition"] == "noise_opt"}
    h = _height()
    for vm, bm in PAIRS:
        rows = [r for r in var if r["method"] == vm]
        assert len(rows) == 600 and len({r["object"] for r in rows}) == 60
        for label, keep in (("all 60", lambda o: True), ("low (24)", lambda o: h[o] <= 0.04),
                            ("tall (36)", lambda o: h[o] > 0.04)):
            sub = [r for r in rows if keep(r["object"])]
            k = sum(r["success"] for r in sub)
            kb = sum(base[(bm, r["object"], r["trial"])] for r in sub)
            won = sum(1 for r in sub if r["success"] and not base[(bm, r["object"], r["trial"])])
            lost = sum(1 for r in sub if not r["success"] and base[(bm, r["object"], r["trial"])])
            line = (f"| {label} | {bm} | {_rate(kb, len(sub))} | **{_rate(k, len(sub))}** "
                    f"{object_ci(sub)} | {won} / {lost} (p = {sign_p(won, lost):.2g}) |")
            assert line in text, line


def test_the_imported_flat_objects():
    text = _text()
    rows = store_rows(FOLDER / "flat_objects.sqlite")
    assert len({r["code"][:7] for r in rows}) == 1 and not any(r["dirty"] for r in rows)
    assert len({r["object"] for r in rows}) == 8
    by = {(r["method"], r["object"], r["trial"]): r["success"] for r in rows}
    for m in ("gmm", "kde", "gmm_plane_contact", "kde_plane_contact"):
        sub = [r for r in rows if r["method"] == m]
        assert len(sub) == 80
        line = f"| {m} | **{_rate(sum(r['success'] for r in sub), 80)}** {object_ci(sub)} |"
        assert line in text, line
    for vm, bm in PAIRS:
        won = sum(1 for (m, o, t), s in by.items() if m == vm and s and not by[(bm, o, t)])
        lost = sum(1 for (m, o, t), s in by.items() if m == vm and not s and by[(bm, o, t)])
        line = f"| {vm} against {bm} | {won} / {lost} (p = {sign_p(won, lost):.2g}) |"
        assert line in text, line
    for o in sorted({r["object"] for r in rows}):
        cells = " | ".join(f"{sum(by[(m, o, t)] for t in range(10))} / 10" for m in
                           ("gmm", "kde", "gmm_plane_contact", "kde_plane_contact"))
        assert f"| {o} | {cells} |" in text, o


@pytest.mark.parametrize("method", ["gmm", "kde"])
def test_contact_centre_gaps(method):
    """The executed grasps of results/fig5_9 (noise + opt), by their farthest
    demonstrated contact centre (scripts/contact_centre_gaps.py)."""
    text = _text()
    with open(FOLDER / f"contact_centre_gaps_{method}.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 600
    links = [c[:-4] for c in rows[0] if c.endswith("_gap")]
    for label, keep in (("low", lambda r: float(r["height"]) <= 0.04),
                        ("tall", lambda r: float(r["height"]) > 0.04)):
        sub = [r for r in rows if keep(r)]
        gap = [max(float(r[f"{ln}_gap"]) for ln in links) for r in sub]
        cells = []
        for lo, hi in ((0.0, 0.006), (0.006, 0.01), (0.01, 1e9)):
            s = [r for r, g in zip(sub, gap, strict=True) if lo <= g < hi]
            cells.append(f"{sum(int(r['success']) for r in s)} / {len(s)}")
        line = f"| {method} | {label} | " + " | ".join(cells) + " |"
        assert line in text, line


def test_closing_axis_tilt_table():
    """The thesis' executed grasps (results/fig5_9, noise + opt) by the tilt of the WSG
    50's closing axis (its wrist x axis) from the horizontal."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    text = _text()
    h = _height()
    rows = [r for r in store_rows(RESULTS / "fig5_9" / "fig5_9.sqlite") if r["condition"] == "noise_opt"]
    for m in ("gmm", "kde"):
        for label, low in (("low", True), ("tall", False)):
            sub = [r for r in rows if r["method"] == m and (h[r["object"]] <= 0.04) == low]
            tilt = np.array([np.degrees(np.arcsin(min(1.0, abs(Rotation.from_quat(
                r["metrics"]["wrist_pose"][3:]).apply([1.0, 0.0, 0.0])[2])))) for r in sub])
            ok = np.array([r["success"] for r in sub])
            cells = [f"{int(ok[(tilt >= lo) & (tilt < hi)].sum())} / {int(((tilt >= lo) & (tilt < hi)).sum())}"
                     for lo, hi in ((0, 10), (10, 20), (20, 91))]
            line = f"| {m} | {label} | " + " | ".join(cells) + " |"
            assert line in text, line


def test_the_stopped_allegro_run():
    text = _text()
    var = store_rows(FOLDER / "allegro_plane_contact_stopped.sqlite")
    assert {r["code"][:7] for r in var} == {"60d307f"} and not any(r["dirty"] for r in var)
    base = {(r["object"], r["trial"]): r["success"] for r in
            store_rows(RESULTS / "fig5_9_published_hands" / "fig5_9_allegro.sqlite")}
    k = sum(r["success"] for r in var)
    kb = sum(base[(r["object"], r["trial"])] for r in var)
    won = sum(1 for r in var if r["success"] and not base[(r["object"], r["trial"])])
    lost = sum(1 for r in var if not r["success"] and base[(r["object"], r["trial"])])
    n = len(var)
    assert (f"{k} / {n} lifted against {kb} / {n}, {won} won / {lost} lost (sign test "
            f"p = {sign_p(won, lost):.2g})") in text
    assert f"after the first {n} trials in campaign order (the first " \
           f"{len({r['object'] for r in var})} objects)" in text
    rejected = sum(1 for r in var if not r["success"]
                   and r["metrics"].get("reason", "").startswith("every candidate"))
    assert f"{rejected} of its failures had every candidate rejected" in text


def test_the_variant_failures_named_in_the_readme():

    text = _text()
    var = store_rows(FOLDER / "fig5_9_plane_contact.sqlite")
    base = [r for r in store_rows(RESULTS / "fig5_9" / "fig5_9.sqlite") if r["condition"] == "noise_opt"]
    nb = {m: sum(1 for r in base if r["method"] == m and not r["success"]) for m in ("gmm", "kde")}
    nv = {m: sum(1 for r in var if r["method"] == m and not r["success"])
          for m in ("gmm_plane_contact", "kde_plane_contact")}
    assert (f"the GMM's failures drop from {nb['gmm']} to {nv['gmm_plane_contact']} of 600, "
            f"the KDE's from {nb['kde']} to {nv['kde_plane_contact']}") in text
    worst = Counter(r["object"] for r in var if r["method"] == "gmm_plane_contact"
                    and not r["success"])
    assert (f"(`random_027` {worst['random_027']} of 10, `box_080_050_025` "
            f"{worst['box_080_050_025']}, `box_070_040_030`, `cylinder_040_030` and "
            f"`random_024` 3 each)") in text
    assert {worst[o] for o in ("box_070_040_030", "cylinder_040_030", "random_024")} == {3}
    assert max(v for o, v in worst.items() if o not in (
        "random_027", "box_080_050_025", "box_070_040_030", "cylinder_040_030",
        "random_024")) < 3
    rejected = sum(1 for r in var if r["method"] == "gmm_plane_contact" and not r["success"]
                   and r["metrics"].get("reason", "").startswith("every candidate"))
    assert f"and {rejected} trials where every candidate was rejected" in text


def test_the_imported_objects_failures_named_in_the_readme():
    text = _text()
    rows = store_rows(FOLDER / "flat_objects.sqlite")
    for m, label in (("gmm_plane_contact", "GMM"), ("kde_plane_contact", "KDE")):
        fails = [r for r in rows if r["method"] == m and not r["success"]]
        touched = sum(1 for r in fails if r["metrics"].get("reason", "").startswith(
            "the hand touched the object but never lifted it"))
        assert f"{touched} of the {label} variant's {len(fails)}" in text, (m, touched, len(fails))


def test_the_tv_remote_pads():
    """The demonstrated contact centres of the KDE variant's TV-remote grasps, by forward
    kinematics from the stored wrist poses and grasp joints."""
    import numpy as np

    from mantra import registry
    from mantra.geometry import se3
    from mantra.geometry.hand_surface import world_link_poses
    from mantra.grasp.pipeline import learnt_model

    text = _text()
    hand = registry.create("hand", "wsg50", {})
    model = learnt_model("wsg50_box", "kde")
    names = list(hand.link_names)
    sep, mid, ok = [], [], []
    for r in store_rows(FOLDER / "flat_objects.sqlite"):
        if r["method"] != "kde_plane_contact" or r["object"] != "tv_remote":
            continue
        m = r["metrics"]
        lp = world_link_poses(hand, np.array([m["wrist_pose"]]), np.array([m["grasp_joints"]]))[0]
        c = [se3.transform_points(lp[names.index(ln)], np.asarray(cm.query_frame)[:3])
             for ln, cm in model.contact_models.items()]
        sep.append(float(np.linalg.norm(c[0] - c[1])))
        mid.append(float((c[0][2] + c[1][2]) / 2))
        ok.append(bool(r["success"]))
    sep, mid, ok = np.array(sep), np.array(mid), np.array(ok)
    assert f"in its {int((~ok).sum())} failures" in text and f"in its {int(ok.sum())} lifts" in text
    top = 0.025  # the remote's rest height 12.985 mm + half its 24 mm
    assert (f"{100 * sep[~ok].min():.1f}-{100 * sep[~ok].max():.1f} cm apart" in text)
    assert (f"{1000 * (mid[~ok].min() - top):.0f}-{1000 * (mid[~ok].max() - top):.0f} mm "
            "above its 25 mm top") in text
    assert (f"{100 * sep[ok].min():.1f}-{100 * sep[ok].max():.1f} cm apart at "
            f"{1000 * mid[ok].min():.0f}-{1000 * mid[ok].max():.0f} mm") in text


def test_the_slip_paragraph():
    import numpy as np

    text = _text()
    var = store_rows(FOLDER / "fig5_9_plane_contact.sqlite")
    cells = []
    med = set()
    for m in ("gmm_plane_contact", "kde_plane_contact"):
        slip = np.array([r["metrics"]["slip"] for r in var if r["method"] == m and r["success"]])
        cells.append(f"{int((slip <= 0.01).sum())} of {len(slip)}")
        med.add(f"{100 * np.median(slip):.2f}")
    assert f"the variants keep {cells[0]} and {cells[1]} successes" in text
    assert len(med) == 1 and f"the median success slides {med.pop()} cm" in text


def test_every_difference_from_the_thesis_is_stated():
    diffs = " ".join((FOLDER / "README.md").read_text()
                     .split("## Differences from the thesis", 1)[1].split())
    for said in ("two experts are mantra's, not the thesis'", "Only the noise + opt condition",
                 "only the WSG 50", "generated meshes, not the thesis' objects",
                 "published hands ran only on the eight flat objects",
                 "`max_angle` and `sampling_rounds` are mantra's too",
                 "the thesis runs Alg. 7 once", "jaws are a rigid transmission",
                 "trials 0-2 of the 60 objects, not all 10",
                 "at most 4 cm tall", "slip not limited"):
        assert said in diffs, said


FACING_METHODS = ("gmm", "kde", "gmm_plane_contact", "kde_plane_contact", "gmm_plane_facing",
                  "kde_plane_facing", "gmm_plane_facing_rounds", "kde_plane_facing_rounds")


def _facing_rows() -> list[dict]:
    a = store_rows(FOLDER / "flat_objects_facing_4077c7f.sqlite")
    b = store_rows(FOLDER / "flat_objects_facing_rounds_7531305.sqlite")
    assert {r["code"][:7] for r in a} == {"4077c7f"} and {r["code"][:7] for r in b} == {"7531305"}
    assert not any(r["dirty"] for r in a + b)
    return a + b


def _rejected(r: dict) -> bool:
    return str(r["metrics"].get("reason", "")).startswith("every candidate grasp was rejected")


def test_the_facing_variants_on_the_imported_flat_objects():
    """The facing check and the sampling rounds: every figure of the section's three tables
    recomputes from its two stores (the same seeds, so the pairs are trial by trial)."""
    text = _text()
    rows = _facing_rows()
    by = {(r["method"], r["object"], r["trial"]): r for r in rows}
    assert len(by) == len(rows) == 8 * 80
    for m in FACING_METHODS:
        sub = [r for r in rows if r["method"] == m]
        assert len(sub) == 80 and len({r["object"] for r in sub}) == 8
        k = sum(r["success"] for r in sub)
        rej = sum(_rejected(r) for r in sub)
        # a rejected trial executes nothing, so it is never a success
        assert not any(r["success"] and _rejected(r) for r in sub)
        line = (f"| {m} | **{_rate(k, 80)}** {object_ci(sub)} | {rej} | {k} / {80 - rej} |")
        assert line in text, line
    for a, b in (("gmm_plane_facing", "gmm_plane_contact"), ("kde_plane_facing", "kde_plane_contact"),
                 ("gmm_plane_facing_rounds", "gmm_plane_contact"),
                 ("kde_plane_facing_rounds", "kde_plane_contact"),
                 ("gmm_plane_facing_rounds", "gmm"), ("kde_plane_facing_rounds", "kde")):
        won = sum(1 for (m, o, t), r in by.items()
                  if m == a and r["success"] and not by[(b, o, t)]["success"])
        lost = sum(1 for (m, o, t), r in by.items()
                   if m == a and not r["success"] and by[(b, o, t)]["success"])
        line = f"| {a} against {b} | {won} / {lost} (p = {sign_p(won, lost):.2g}) |"
        assert line in text, line
    for o in sorted({r["object"] for r in rows}):
        cells = " | ".join(f"{sum(by[(m, o, t)]['success'] for t in range(10))} / 10"
                           for m in FACING_METHODS)
        assert f"| {o} | {cells} |" in text, o
    # the rounds: a trial of the rounds store ran at most 5, and more than one only when
    # the first rejected everything; the tea box's GMM found nothing in 8 of 10
    rounds = [r for r in rows if r["method"].endswith("_rounds")]
    assert all(1 <= r["metrics"]["sampling_rounds"] <= 5 for r in rounds)
    assert all(r["metrics"]["sampling_rounds"] == 5 for r in rounds if _rejected(r))
    tea = [r for r in rounds if r["object"] == "tea_box" and r["method"].startswith("gmm")]
    assert sum(_rejected(r) for r in tea) == 8
    assert "The GMM variant found no grasp in 8 of its 10 trials even after 5 rounds" in text


def test_the_facing_trials_that_need_one_round_are_those_of_the_facing_store():
    """sampling_rounds changes nothing where one round finds a grasp: a rounds trial that
    ran one round executed the same grasp as the facing store's same trial."""
    rows = _facing_rows()
    by = {(r["method"], r["object"], r["trial"]): r for r in rows}
    n = 0
    for (m, o, t), r in by.items():
        if m.endswith("_rounds") and r["metrics"]["sampling_rounds"] == 1:
            base = by[(m.removesuffix("_rounds"), o, t)]["metrics"]
            assert r["metrics"]["wrist_pose"] == pytest.approx(base["wrist_pose"], abs=1e-9)
            n += 1
    assert n > 60, n


def test_the_facing_variants_on_the_60_objects():
    text = _text()
    var = store_rows(FOLDER / "fig5_9_plane_facing_795ef69.sqlite")
    assert {r["code"][:7] for r in var} == {"795ef69"} and not any(r["dirty"] for r in var)
    thesis = [r for r in store_rows(RESULTS / "fig5_9" / "fig5_9.sqlite")
              if r["condition"] == "noise_opt" and r["trial"] < 3]
    by = {(r["method"], r["object"], r["trial"]): r for r in var + thesis}
    keys = sorted({(r["object"], r["trial"]) for r in var})
    assert len(keys) == 180 and len(var) == 4 * 180
    h = _height()
    for m in ("gmm", "kde", "gmm_plane_contact", "kde_plane_contact", "gmm_plane_facing_rounds",
              "kde_plane_facing_rounds"):
        sub = [by[(m, o, t)] for o, t in keys]
        low = [r for r in sub if h[r["object"]] <= 0.04]
        tall = [r for r in sub if h[r["object"]] > 0.04]
        assert len(low) == 72 and len(tall) == 108
        line = (f"| {m} | **{_rate(sum(r['success'] for r in sub), 180)}** {object_ci(sub)} | "
                f"{sum(r['success'] for r in low)} / 72 | {sum(r['success'] for r in tall)} / 108 | "
                f"{sum(_rejected(r) for r in sub)} |")
        assert line in text, line
    for a, b in (("gmm_plane_facing_rounds", "gmm_plane_contact"),
                 ("kde_plane_facing_rounds", "kde_plane_contact"),
                 ("gmm_plane_facing_rounds", "gmm"), ("kde_plane_facing_rounds", "kde")):
        won = sum(1 for o, t in keys if by[(a, o, t)]["success"] and not by[(b, o, t)]["success"])
        lost = sum(1 for o, t in keys if not by[(a, o, t)]["success"] and by[(b, o, t)]["success"])
        line = f"| {a} against {b} | {won} / {lost} (p = {sign_p(won, lost):.2g}) |"
        assert line in text, line
    more = sum(1 for r in var if r["method"].endswith("_rounds")
               and r["metrics"]["sampling_rounds"] > 1)
    assert f"It needed more than one round in {more} of its 360 trials" in text
    for m, label in (("gmm_plane_facing_rounds", "GMM"), ("kde_plane_facing_rounds", "KDE")):
        low = [by[(m, o, t)] for o, t in keys if h[o] <= 0.04]
        assert f"{100 * sum(r['success'] for r in low) / 72:.1f}% ({label})" in text


def test_the_project_readme_and_the_expert_guide_quote_the_facing_stores():
    rows = _facing_rows()

    def pct(m: str) -> str:
        sub = [r for r in rows if r["method"] == m]
        return f"{100 * sum(r['success'] for r in sub) / len(sub):.1f}%"

    readme = " ".join((RESULTS.parent / "README.md").read_text().split())
    guide = " ".join((RESULTS.parent / "docs" / "writing-an-expert.md").read_text().split())
    g, k = pct("gmm_plane_facing_rounds"), pct("kde_plane_facing_rounds")
    gc, kc = pct("gmm_plane_contact"), pct("kde_plane_contact")
    gt, kt = pct("gmm"), pct("kde")
    assert (f"lifts {g} (GMM) and {k} (KDE), against {gc} and {kc} without it and {gt} and "
            f"{kt} with the thesis' experts") in readme
    assert (f"this lifts {g} (GMM) and {k} (KDE) with the WSG 50, against {gc} and {kc} "
            f"without the facing check, and {gt} and {kt} with the thesis' experts alone") in guide


@pytest.mark.parametrize("store, hand, n_trials", [
    ("flat_objects_robotiq_2f85_317285b.sqlite", "Robotiq 2F-85", 10),
    ("flat_objects_allegro_317285b_stopped.sqlite", "Allegro", 2)])
def test_the_published_hands_on_the_flat_objects(store, hand, n_trials):
    """Each hand's rows (the stopped Allegro store over its whole trials 0-1 only)."""
    text = _text()
    rows = [r for r in store_rows(FOLDER / store) if r["trial"] < n_trials]
    assert {r["code"][:7] for r in rows} == {"317285b"} and not any(r["dirty"] for r in rows)
    by = {(r["method"], r["object"], r["trial"]): r for r in rows}
    n = 8 * n_trials
    for m in ("gmm", "kde", "gmm_plane_facing_rounds", "kde_plane_facing_rounds"):
        sub = [r for r in rows if r["method"] == m]
        assert len(sub) == n
        ph = Counter(r["metrics"].get("loss_phase") for r in sub if not r["success"])
        line = (f"| {hand} | {m} | **{_rate(sum(r['success'] for r in sub), n)}** "
                f"{object_ci(sub)} | {sum(_rejected(r) for r in sub)} | {ph['never_touched']} | "
                f"{ph['never_rose']} | {ph['dropped_in_lift'] + ph['dropped_in_hold']} |")
        assert line in text, line
    for a, b in (("gmm_plane_facing_rounds", "gmm"), ("kde_plane_facing_rounds", "kde")):
        won = sum(1 for (m, o, t), r in by.items()
                  if m == a and r["success"] and not by[(b, o, t)]["success"])
        lost = sum(1 for (m, o, t), r in by.items()
                   if m == a and not r["success"] and by[(b, o, t)]["success"])
        assert f"| {hand} | {a} against {b} | {won} / {lost} (p = {sign_p(won, lost):.2g}) |" in text
    if hand == "Allegro":
        rej = sum(_rejected(r) for r in rows if r["method"].endswith("_rounds"))
        assert f"rejects every candidate of 5 rounds in {rej} of its {2 * n} trials" in text
        extra = [r for r in store_rows(FOLDER / store) if r["trial"] >= n_trials]
        assert f"The store also holds {len(extra)} trials of trial 2" in text
    else:
        for m, said in (("kde", "of the KDE's"), ("kde_plane_facing_rounds", "of its variant's")):
            fail = [r for r in rows if r["method"] == m and not r["success"]]
            drop = sum(r["metrics"].get("loss_phase") in ("dropped_in_lift", "dropped_in_hold")
                       for r in fail)
            assert f"{drop} {said} {len(fail)}" in text, m


def test_the_robotiq_with_its_linkage_closed():
    """The Robotiq's flat-object rows at 6c5e48e, paired with 317285b (the same grasps
    executed) and with the WSG 50's stores, and the section's prose."""
    import yaml

    text = _text()
    diffs = text.split("## Differences from the thesis", 1)[1]
    assert "The Robotiq's four-bar linkages are pinned in `flat_objects_robotiq_2f85_6c5e48e" in diffs
    sec = text.split("## The Robotiq with its linkage closed", 1)[1].split("## ", 1)[0]
    new = store_rows(FOLDER / "flat_objects_robotiq_2f85_6c5e48e.sqlite")
    assert {r["code"][:7] for r in new} == {"6c5e48e"} and not any(r["dirty"] for r in new)
    by = {(r["method"], r["object"], r["trial"]): r for r in new}
    was = {(r["method"], r["object"], r["trial"]): r
           for r in store_rows(FOLDER / "flat_objects_robotiq_2f85_317285b.sqlite")}
    assert by.keys() == was.keys() and len(by) == 320
    assert all(by[k]["metrics"]["wrist_pose"] == pytest.approx(was[k]["metrics"]["wrist_pose"],
                                                               abs=1e-9) for k in by)
    wsg = {(r["method"], r["object"], r["trial"]): r
           for s in ("flat_objects_facing_4077c7f.sqlite", "flat_objects_facing_rounds_7531305.sqlite")
           for r in store_rows(FOLDER / s)}
    rate, gain, fails = {}, {}, {}
    for m in ("gmm", "kde", "gmm_plane_facing_rounds", "kde_plane_facing_rounds"):
        ks = sorted(k for k in by if k[0] == m)
        sub = [by[k] for k in ks]
        k = sum(r["success"] for r in sub)
        rate[m] = f"{100 * k / 80:.1f}%"
        ph = Counter(r["metrics"].get("loss_phase") for r in sub if not r["success"])
        fails[m] = (ph["never_rose"], 80 - k)
        slip = sum(1 for r in sub if r["success"] and r["metrics"]["slip"] <= 0.01)
        before = sum(was[x]["success"] for x in ks)
        gain[m] = k - before
        won = sum(by[x]["success"] and not was[x]["success"] for x in ks)
        lost = sum(was[x]["success"] and not by[x]["success"] for x in ks)
        ww = sum(by[x]["success"] and not wsg[x]["success"] for x in ks)
        wl = sum(wsg[x]["success"] and not by[x]["success"] for x in ks)
        line = (f"| {m} | **{_rate(k, 80)}** {object_ci(sub)} | {sum(_rejected(r) for r in sub)} | "
                f"{ph['never_touched']} | {ph['never_rose']} | "
                f"{ph['dropped_in_lift'] + ph['dropped_in_hold']} | {slip} / 80 | {before} / 80 | "
                f"{won} / {lost} (p = {sign_p(won, lost):.2g}) | "
                f"{sum(wsg[x]['success'] for x in ks)} / 80 | {ww} / {wl} |")
        assert line in sec, line
    kv = "kde_plane_facing_rounds"
    w = sum(by[x]["success"] and not was[x]["success"] for x in by if x[0] == kv)
    lo = sum(was[x]["success"] and not by[x]["success"] for x in by if x[0] == kv)
    assert (f"the KDE {rate['kde']} and its facing variant {rate[kv]} ({w} won / {lo} lost "
            "against the same variant before)") in sec
    assert (f"The GMM gains as much in trials ({gain['gmm']} and "
            f"{gain['gmm_plane_facing_rounds']}) but stays at {rate['gmm']} and "
            f"{rate['gmm_plane_facing_rounds']}") in sec
    g, gf = fails["gmm"], fails["gmm_plane_facing_rounds"]
    assert f"never rise ({g[0]} of {g[1]} and {gf[0]} of {gf[1]})" in sec
    # the Robotiq's tall objects in Fig. 5.9 with the linkage closed
    manifest = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"
    h = {o["id"]: o["extents"][2] for o in yaml.safe_load(manifest.read_text())["objects"]}
    fig = [r for r in store_rows(RESULTS / "fig5_9_published_hands" / "fig5_9_robotiq_2f85_6c5e48e.sqlite")
           if r["method"] == "kde" and h[r["object"]] > 0.04]
    tall = 100 * sum(r["success"] for r in fig) / len(fig)
    k = sum(by[x]["success"] for x in by if x[0] == kv)
    assert (f"(KDE {tall:.1f}% with the linkage closed), the flat ones are still lower by "
            f"{tall - 100 * k / 80:.1f} points with the variant") in sec


def test_the_robotiq_on_one_transmission():
    """The Robotiq's flat-object rows at c5f26d4 (rigid drive, grip settled), paired with
    6c5e48e on the same grasps, the slip medians quoted against Fig. 5.9's low objects and
    the standing objects' rate."""
    import numpy as np

    sec = _section("The Robotiq on one transmission, the grip settled")
    by = _keyed("flat_objects_robotiq_2f85_c5f26d4.sqlite")
    new = list(by.values())
    assert {r["code"][:7] for r in new} == {"c5f26d4"} and not any(r["dirty"] for r in new)
    was = _keyed("flat_objects_robotiq_2f85_6c5e48e.sqlite")
    assert by.keys() == was.keys() and len(by) == 320
    for k in by:
        for m in ("wrist_pose", "grasp_joints"):
            assert by[k]["metrics"][m] == pytest.approx(was[k]["metrics"][m], abs=1e-9)

    medians, cnt = [], {}
    for m in ("gmm", "kde", "gmm_plane_facing_rounds", "kde_plane_facing_rounds"):
        ks = sorted(k for k in by if k[0] == m)
        sub = [by[k] for k in ks]
        wl = [paired_cell(by, was, ks, s) for s in (False, True)]
        med = float(np.median([100 * r["metrics"]["slip"] for r in sub if r["success"]]))
        medians.append(med)
        k1 = sum(held(r, False) for r in sub)
        cnt[m] = (k1, sum(held(was[k], False) for k in ks), sum(held(r, True) for r in sub),
                  sum(held(was[k], True) for k in ks), wl[0])
        line = (f"| {m} | **{_rate(k1, 80)}** {object_ci(sub)} | {cnt[m][2]} / 80 | {med:.1f} | "
                f"{cnt[m][1]} / 80 | {cnt[m][3]} / 80 | {wl[0]} | {wl[1]} |")
        assert line in sec, line
    kd, kv = cnt["kde"], cnt["kde_plane_facing_rounds"]
    assert (f"(the KDE {kd[0]} against {kd[1]}, p = {kd[4].split('p = ')[1][:-1]}; its variant "
            f"{kv[0]} against {kv[1]}, p = {kv[4].split('p = ')[1][:-1]}) and hold more within "
            f"1 cm ({kd[2]} against {kd[3]}, {kv[2]} against {kv[3]})") in sec
    assert f"slip {min(medians):.1f}-{max(medians):.1f} cm (median)" in sec
    manifest = RESULTS.parent / "framework" / "data" / "objects" / "manifest.yaml"
    h = {o["id"]: o["extents"][2] for o in yaml.safe_load(manifest.read_text())["objects"]}
    fig = store_rows(RESULTS / "fig5_9_published_hands" / "fig5_9_robotiq_2f85_c5f26d4.sqlite")
    low = {m: float(np.median([100 * r["metrics"]["slip"] for r in fig if r["method"] == m
                               and r["success"] and h[r["object"]] <= 0.04]))
           for m in ("gmm", "kde")}
    assert f"slip {low['gmm']:.2f} cm (GMM) and {low['kde']:.2f} cm (KDE)" in sec
    tall = [r for r in fig if r["method"] == "kde" and h[r["object"]] > 0.04]
    assert (f"the KDE lifts {_rate(kd[0], 80).split('= ')[1]} of them against "
            f"{100 * sum(r['success'] for r in tall) / len(tall):.1f}% of the tall objects") in sec


def test_the_robotiq_with_anchors_and_the_force_closure_shortlist():
    """The flat-object rows at f7a4133: the thesis methods on the same grasps as c5f26d4
    (anchors alone), the shortlist rows paired with them, and the prose's counts."""
    sec = _section("The Robotiq with its grip held, and a force-closure shortlist")
    by = _keyed("flat_objects_robotiq_2f85_force_closure_f7a4133.sqlite")
    new = list(by.values())
    assert {r["code"][:7] for r in new} == {"f7a4133"} and not any(r["dirty"] for r in new)
    was = _keyed("flat_objects_robotiq_2f85_c5f26d4.sqlite")
    changed = {}
    for m in ("gmm", "kde", "gmm_force_closure", "kde_force_closure"):
        base = m.split("_")[0]
        ks = sorted(k for k in by if k[0] == m)
        assert len(ks) == 80
        old = {k: was[(base, *k[1:])] for k in ks}
        here = {k: by[(base, *k[1:])] for k in ks}
        same = sum(by[k]["metrics"]["wrist_pose"] == old[k]["metrics"]["wrist_pose"] for k in ks)
        if m == base:
            assert same == 80, m  # the thesis methods executed the c5f26d4 grasps
        else:
            changed[m] = 80 - same
        sub = [by[k] for k in ks]
        k0, k1 = (sum(held(r, s) for r in sub) for s in (False, True))
        o0, o1 = (sum(held(old[k], s) for k in ks) for s in (False, True))
        cells = [paired_cell(by, old, ks, s) for s in (False, True)]
        pairs = (["-", "-"] if m == base else
                 [paired_cell(by, here, ks, s) for s in (False, True)])
        line = (f"| {m} | **{_rate(k0, 80)}** {object_ci(sub)} | {k1} / 80 | {o0} / 80 | "
                f"{o1} / 80 | {cells[0]} | {cells[1]} | {pairs[0]} | {pairs[1]} |")
        assert line in sec, line
    assert (f"It changed the executed grasp in {changed['gmm_force_closure']} of the GMM's 80 "
            f"trials and {changed['kde_force_closure']} of the KDE's") in sec
    fails = {m: Counter(r["object"] for r in new if r["method"] == m and not r["success"])
             for m in ("kde", "kde_force_closure")}
    assert (f"{fails['kde']['tuna_can']} of the KDE's {sum(fails['kde'].values())} failures, "
            f"{fails['kde_force_closure']['tuna_can']} of its shortlist's "
            f"{sum(fails['kde_force_closure'].values())}") in sec
    fig = [r for r in store_rows(RESULTS / "fig5_9_published_hands"
                                 / "fig5_9_robotiq_2f85_1d3b5ea.sqlite") if r["method"] == "kde"]
    kde = sum(r["success"] for r in new if r["method"] == "kde")
    assert (f"the Robotiq's KDE lifts {100 * kde / 80:.1f}% of them here against "
            f"{100 * sum(r['success'] for r in fig) / len(fig):.1f}% of Fig. 5.9's objects") in sec


def test_the_anchored_flat_rows_agree_with_the_replays_and_the_gains_by_object():
    import json

    sec = _section("The Robotiq with its grip held, and a force-closure shortlist")
    new = store_rows(FOLDER / "flat_objects_robotiq_2f85_force_closure_f7a4133.sqlite")
    rep = []
    for m in ("gmm", "kde"):
        d = json.loads((RESULTS / "friction_anchor" / "replays"
                        / f"robotiq_2f85_flat_{m}_hold.json").read_text())
        rep.append(sum(t["success"] and t["slip"] <= 0.01 for t in d["trials"]))
    assert f"as the replays of `../friction_anchor/` had measured ({rep[0]} and {rep[1]})" in sec
    got = [sum(held(r, True) for r in new if r["method"] == m) for m in ("gmm", "kde")]
    assert f"hold {got[0]} and {got[1]} within 1 cm" in sec
    lifted = {m: Counter(r["object"] for r in new if r["method"] == m and r["success"])
              for m in ("gmm", "gmm_force_closure")}
    gain = {o: lifted["gmm_force_closure"][o] - lifted["gmm"][o] for o in lifted["gmm_force_closure"]}
    assert gain["butter_250g"] == gain["soap_bar"] == gain["tea_box"] == 2
    assert "the butter, the soap bar and the tea box gain 2 each" in sec
