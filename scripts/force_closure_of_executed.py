"""The force-closure epsilon of the grasps a Fig. 5.9 store executed, on the clouds they were
planned on, and whether they were lifted: does force closure on the sensed cloud predict
a grasp that holds?

    python scripts/force_closure_of_executed.py STORE OUT.json --trials 0 1 2
    python scripts/force_closure_of_executed.py \
        results/fig5_9_published_hands/fig5_9_robotiq_2f85_1d3b5ea.sqlite fc.json --trials 0 1 2

For every trial of the store (a ``trial: grasp`` campaign, noise conditions) the object's
cloud is sensed again with the trial's seed, exactly as the trial sensed it (the sensing
draws first from the trial's random generator), its object model built, and the
``force_closure`` expert's Ferrari-Canny epsilon (``plugins/experts/force_closure.py``:
object points within 5 mm of the contact links, friction cones) computed for the executed
grasp (its wrist pose and grasp joints ``h^f``) at each friction coefficient of
``--friction``. Nothing is executed. The output records the code (commit, dirty) that ran
it, the store and per trial: method, object, trial, the stored success and slip, and
epsilon per friction.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store")
    ap.add_argument("out")
    ap.add_argument("--trials", type=int, nargs="+", help="default: every trial")
    ap.add_argument("--friction", type=float, nargs="+", default=[0.3, 0.5, 0.8])
    a = ap.parse_args()

    from mantra import registry
    from mantra.eval.grasp_trial import DEFAULTS
    from mantra.grasp.pipeline import GraspRunner
    from mantra.interfaces.expert import ExpertContext, GraspBatch
    from mantra.objects import get_object
    from mantra.provenance import current_code_provenance
    from mantra.vision.sensing import sense_object

    con = sqlite3.connect(f"file:{a.store}?mode=ro&immutable=1", uri=True)
    spec = json.loads(con.execute("select value from meta where key='spec'").fetchone()[0])
    if spec.get("trial") != "grasp":
        print(f"error: {a.store} is a {spec.get('trial')!r} campaign; this reads grasp "
              "trials (Fig. 5.9)", file=sys.stderr)
        return 2
    s = {**DEFAULTS, **{k: v for k, v in spec["settings"].items() if k in DEFAULTS}}
    manifest = (spec.get("objects") or {}).get("manifest") if isinstance(
        spec.get("objects"), dict) else None
    manifest = None if manifest in (None, "default") else manifest
    noise = {c["name"]: bool((c.get("params") or {}).get("noise", True))
             for c in spec["conditions"]}
    rows = con.execute("select method, condition, object, trial, seed, success, metrics "
                       "from trials order by object, trial, method").fetchall()
    hand = registry.create("hand", s["hand"], {})
    runner = GraspRunner(hand, table_height=s["table_height"])
    experts = {mu: registry.create("expert", "force_closure", {"friction": mu})
               for mu in a.friction}
    out = []
    for method, cond, obj, trial, seed, success, metrics in rows:
        if a.trials is not None and trial not in a.trials:
            continue
        m = json.loads(metrics)
        if "grasp_joints" not in m:
            continue  # nothing executed
        backend = registry.create("backend", s["backend"], dict(s["backend_params"] or {}))
        try:
            backend.reset()
            oid = backend.load_object(get_object(obj, manifest))
            cloud = sense_object(backend, oid, noise=noise[cond],
                                 rng=np.random.default_rng(seed),
                                 distance=s["camera_distance"], height=s["camera_height"],
                                 n_views=s["n_views"], camera=s["camera"])
        finally:
            backend.close()
        ctx = ExpertContext(hand=hand, object_model=runner.object_model(cloud))
        g = GraspBatch(np.asarray(m["wrist_pose"], dtype=float)[None],
                       np.asarray(m["grasp_joints"], dtype=float)[None])
        eps = {str(mu): float(e.epsilon(g, ctx)[0]) for mu, e in experts.items()}
        out.append({"method": method, "condition": cond, "object": obj, "trial": trial,
                    "success": bool(success), "slip": m.get("slip"), "epsilon": eps})
        print(f"{method} {obj} {trial}: {'lifted' if success else 'failed'}, epsilon "
              + ", ".join(f"{k}: {v:.3f}" for k, v in eps.items()), flush=True)
    prov = current_code_provenance()
    with open(a.out, "w") as f:
        json.dump({"store": a.store, "trials": a.trials, "friction": a.friction,
                   "code_commit": prov.commit, "code_dirty": prov.dirty, "grasps": out},
                  f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
