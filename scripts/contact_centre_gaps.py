"""How far the executed grasps' demonstrated contacts were from the object, per stored trial.

    python scripts/contact_centre_gaps.py results/fig5_9/fig5_9.sqlite gmm noise_opt \\
        results/flat_objects/contact_centre_gaps_gmm.csv

For every trial of one method and condition of a Fig. 5.9 store (grasp trials), the cloud
the trial sensed is sensed again (the trial's generator is first used by the sensing, so
the same seed gives the same cloud), and at the executed grasp (the stored wrist pose and
grasp joints) each demonstrated contact link's contact centre (the contact model's
``query_frame``, the distance-weighted mean of the points it touched in the demonstration)
is placed in the world. The CSV has one row per trial: object, its height, trial, success,
and per link the centre's distance to the nearest sensed point and its signed distance
along that point's outward normal (> 0: outside the object). The numbers quoted in
``plugins/experts/contact_presence.py`` come from it.
"""

from __future__ import annotations

import csv
import json
import sqlite3
import sys

import numpy as np
from scipy.spatial import cKDTree

from mantra import registry
from mantra.geometry import se3
from mantra.geometry.hand_surface import world_link_poses
from mantra.grasp.contact_model import as_object_model
from mantra.grasp.pipeline import learnt_model
from mantra.objects import get_object
from mantra.vision.sensing import sense_object


def main(store: str, method: str, condition: str, out: str) -> None:
    c = sqlite3.connect(f"file:{store}?mode=ro&immutable=1", uri=True)
    spec = json.loads(c.execute("select value from meta where key='spec'").fetchone()[0])
    s = spec["settings"]
    mp = next(m["params"] for m in spec["methods"] if m["name"] == method)
    noise = bool(next(x["params"] for x in spec["conditions"]
                      if x["name"] == condition).get("noise", True))
    rows = c.execute("select object, trial, seed, success, metrics from trials where "
                     "method=? and condition=? order by object, trial",
                     (method, condition)).fetchall()
    hand = registry.create("hand", s.get("hand", "wsg50"), {})
    model = learnt_model(s.get("demonstration", "wsg50_box"), mp.get("density", "gmm"))
    links = [ln for ln in model.contact_models if ln in hand.link_names]
    names = list(hand.link_names)
    centres = {ln: np.asarray(model.contact_models[ln].query_frame, dtype=float)[:3]
               for ln in links}
    backend = registry.create("backend", s.get("backend", "pybullet"), {})
    with open(out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["object", "height", "trial", "success"]
                   + [f"{ln}_{k}" for ln in links for k in ("gap", "signed")])
        try:
            for obj, trial, seed, success, metrics in rows:
                m = json.loads(metrics)
                if "wrist_pose" not in m or "grasp_joints" not in m:
                    continue  # nothing was executed
                spec_o = get_object(obj)
                backend.reset()
                oid = backend.load_object(spec_o)
                cloud = sense_object(backend, oid, noise=noise,
                                     rng=np.random.default_rng(seed),
                                     distance=s.get("camera_distance", 0.5),
                                     height=s.get("camera_height", 0.35),
                                     n_views=s.get("n_views", 4))
                om = as_object_model(cloud, radius=s.get("feature_radius", 0.01))
                tree = cKDTree(om.points)
                lp = world_link_poses(hand, np.array([m["wrist_pose"]]),
                                      np.array([m["grasp_joints"]]))[0]
                vals: list[float] = []
                for ln in links:
                    p = se3.transform_points(lp[names.index(ln)], centres[ln])
                    d, j = tree.query(p)
                    vals += [float(d), float((p - om.points[j]) @ om.normals[j])]
                w.writerow([obj, spec_o.extents[2], trial, int(success)]
                           + [f"{v:.5f}" for v in vals])
        finally:
            backend.close()


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit("usage: contact_centre_gaps.py STORE METHOD CONDITION OUT.csv")
    main(*sys.argv[1:])
