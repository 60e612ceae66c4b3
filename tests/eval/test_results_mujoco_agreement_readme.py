"""The numbers of results/mujoco_agreement/README.md recompute from its two stores (issue
26): success in each engine, the trial-by-trial agreement, the disagreements, the medians
over the grasps both lift, and the code that wrote them."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np

from helpers import store_rows
from mantra.eval.report import compare_stores

FOLDER = Path(__file__).resolve().parents[2] / "results" / "mujoco_agreement"


def _rows(engine: str) -> dict[str, dict]:
    return {r["object"]: r for r in store_rows(FOLDER / f"{engine}.sqlite")}


def test_readme_numbers_recompute_from_the_stores():
    text = " ".join((FOLDER / "README.md").read_text().split())
    pb, mj = _rows("pybullet"), _rows("mujoco")
    assert len(pb) == len(mj) == 60 and set(pb) == set(mj)
    for rows in (pb, mj):  # one commit, a clean tree
        assert {r["code"][:7] for r in rows.values()} == {"af1d817"}
        assert not any(r["dirty"] for r in rows.values())
    kp, km = (sum(r["success"] for r in rows.values()) for rows in (pb, mj))
    assert f"| lifted and held | {kp} / 60 = {100 * kp / 60:.1f}% | {km} / 60 = {100 * km / 60:.1f}% |" in text
    c = compare_stores(FOLDER / "pybullet.sqlite", FOLDER / "mujoco.sqlite")
    assert c == json.loads((FOLDER / "compare_pybullet_mujoco.json").read_text())
    agree = c["both_success"] + c["both_failed"]
    assert f"same outcome as the other engine | {agree} / 60 = {100 * agree / 60:.1f}%" in text
    assert f"| {c['same_grasp']} / 60 (" in text
    exact = sum(pb[o]["metrics"]["wrist_pose"] == mj[o]["metrics"]["wrist_pose"] for o in pb)
    assert f"({exact} identical to the last bit" in text
    assert f"Both succeed on {c['both_success']}, both fail on {c['both_failed']}" in text
    phases = Counter((pb[o]["metrics"]["loss_phase"], mj[o]["metrics"]["loss_phase"])
                     for o in pb if not pb[o]["success"] and not mj[o]["success"])
    assert phases == {("never_rose", "never_rose"): 6, ("never_touched", "never_touched"): 1,
                      ("never_rose", "never_touched"): 1}
    # the two disagreements, as the table gives them
    only = {o: (pb[o]["success"], mj[o]["success"]) for o in pb
            if pb[o]["success"] != mj[o]["success"]}
    assert only == {"cylinder_030_040": (1, 0), "lego": (0, 1)}
    assert mj["cylinder_030_040"]["metrics"]["lift_height_achieved"] < -1.0  # off the table
    assert max(mj["cylinder_030_040"]["metrics"]["height_trace"]) > 0.10
    assert mj["sphere_015"]["metrics"]["lift_height_achieved"] < -3.0
    assert abs(pb["sphere_015"]["metrics"]["lift_height_achieved"]) < 1e-3
    both = [o for o in pb if pb[o]["success"] and mj[o]["success"]]

    def med(rows, key, scale=1.0):
        return float(np.median([rows[o]["metrics"][key] for o in both])) * scale

    assert (f"median slip of the object in the hand from closing to the end of the hold is "
            f"{med(pb, 'slip', 1000):.1f} mm in PyBullet and {med(mj, 'slip', 1000):.1f} mm in "
            "MuJoCo") in text
    assert (f"median deepest hand penetration {med(pb, 'max_penetration', 1000):.2f} mm and "
            f"{med(mj, 'max_penetration', 1000):.2f} mm") in text
    assert (f"at the end of the hold {med(pb, 'n_contacts_end'):.0f} and "
            f"{med(mj, 'n_contacts_end'):.0f}") in text
