"""How far the executed grasps' demonstrated contacts were from the object, per stored trial.

    python scripts/contact_centre_gaps.py results/fig5_9/fig5_9.sqlite gmm noise_opt \\
        results/flat_objects/contact_centre_gaps_gmm.csv

For every trial of one method and condition of a Fig. 5.9 store (grasp trials), the cloud
the trial sensed is sensed again (``mantra.eval.trial_scene.trial_scene_data``, as the
trial pages do: same seed, same cloud), and at the executed grasp (the stored wrist pose and
grasp joints) each demonstrated contact link's contact centre (the contact model's
``query_frame``, the distance-weighted mean of the points it touched in the demonstration)
is placed in the world. The CSV has one row per trial: object, its height, trial, success,
and per link the centre's distance to the nearest sensed point and its signed distance
along that point's outward normal (> 0: outside the object). The numbers quoted in
``plugins/experts/contact_presence.py`` come from it.
"""

from __future__ import annotations

import csv
import sys

import numpy as np
from scipy.spatial import cKDTree

from mantra import registry
from mantra.eval.store import ResultStore
from mantra.eval.trial_scene import trial_scene_data
from mantra.geometry import se3
from mantra.geometry.hand_surface import world_link_poses
from mantra.grasp.contact_model import as_object_model
from mantra.grasp.pipeline import learnt_model


def main(store: str, method: str, condition: str, out: str) -> None:
    with ResultStore(store) as st:
        spec = st.get_meta("spec") or {}
        rows = sorted((r for r in st.records() if r.method == method
                       and r.condition == condition), key=lambda r: (r.object, r.trial))
    s = spec["settings"]
    mp = next(m["params"] for m in spec["methods"] if m["name"] == method)
    hand = registry.create("hand", s.get("hand", "wsg50"), {})
    model = learnt_model(s.get("demonstration", "wsg50_box"), mp.get("density", "gmm"))
    links = [ln for ln in model.contact_models if ln in hand.link_names]
    names = list(hand.link_names)
    centres = {ln: np.asarray(model.contact_models[ln].query_frame, dtype=float)[:3]
               for ln in links}
    with open(out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["object", "height", "trial", "success"]
                   + [f"{ln}_{k}" for ln in links for k in ("gap", "signed")])
        for r in rows:
            m = r.metrics
            if "wrist_pose" not in m or "grasp_joints" not in m:
                continue  # nothing was executed
            scene = trial_scene_data(r, spec)
            om = as_object_model(scene.cloud, radius=s.get("feature_radius", 0.01))
            tree = cKDTree(om.points)
            lp = world_link_poses(hand, np.array([m["wrist_pose"]]),
                                  np.array([m["grasp_joints"]]))[0]
            vals: list[float] = []
            for ln in links:
                p = se3.transform_points(lp[names.index(ln)], centres[ln])
                d, j = tree.query(p)
                vals += [float(d), float((p - om.points[j]) @ om.normals[j])]
            w.writerow([r.object, scene.spec.extents[2], r.trial, int(r.success)]
                       + [f"{v:.5f}" for v in vals])


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit("usage: contact_centre_gaps.py STORE METHOD CONDITION OUT.csv")
    main(*sys.argv[1:])
