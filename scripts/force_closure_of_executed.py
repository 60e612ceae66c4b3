"""The force-closure epsilon of the grasps a Fig. 5.9 store executed, on the clouds they were
planned on, and whether they were lifted: does force closure on the sensed cloud predict
a grasp that holds?

    python scripts/force_closure_of_executed.py STORE OUT.json --trials 0 1 2
    python scripts/force_closure_of_executed.py \
        results/fig5_9_published_hands/fig5_9_robotiq_2f85_1d3b5ea.sqlite fc.json --trials 0 1 2

For every trial of a ``trial: grasp`` store (Fig. 5.9) the object's cloud is sensed again
with the trial's seed, exactly as the trial sensed it (the sensing draws first from the
trial's random generator). An active-vision store (``trial: active_grasp``, Table 6.1)
fused its cloud over the episode's views, which this does not repeat: there the object is
sensed once without noise from 8 views around it (its true surface, the same cloud for
every episode of the object). Then its object model is built, and the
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
    active = spec.get("trial") == "active_grasp"
    if spec.get("trial") not in ("grasp", "active_grasp"):
        print(f"error: {a.store} is a {spec.get('trial')!r} campaign; this reads grasp "
              "(Fig. 5.9) and active_grasp (Table 6.1) trials", file=sys.stderr)
        return 2
    s = {**DEFAULTS, **{k: v for k, v in spec["settings"].items() if k in DEFAULTS}}
    if active:  # the hand is the condition's (Table 6.1 runs one hand per condition)
        hands = {(c.get("params") or {}).get("hand") for c in spec["conditions"]}
        if len(hands) != 1 or None in hands:
            print(f"error: {a.store}: give a store whose conditions share one hand; got "
                  f"{sorted(map(str, hands))}", file=sys.stderr)
            return 2
        s["hand"] = hands.pop()
    manifest = (spec.get("objects") or {}).get("manifest") if isinstance(
        spec.get("objects"), dict) else None
    manifest = None if manifest in (None, "default") else manifest
    noise = {c["name"]: bool((c.get("params") or {}).get("noise", True)) and not active
             for c in spec["conditions"]}
    truth: dict[str, object] = {}  # active_grasp: one noiseless cloud per object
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
        if not active or obj not in truth:
            backend = registry.create("backend", s["backend"],
                                      dict(s["backend_params"] or {}))
            try:
                backend.reset()
                oid = backend.load_object(get_object(obj, manifest))
                cloud = sense_object(backend, oid, noise=noise[cond],
                                     rng=np.random.default_rng(0 if active else seed),
                                     distance=s["camera_distance"],
                                     height=s["camera_height"],
                                     n_views=8 if active else s["n_views"],
                                     camera=s["camera"])
            finally:
                backend.close()
            om = runner.object_model(cloud)
            if active:
                truth[obj] = om
        ctx = ExpertContext(hand=hand, object_model=truth[obj] if active else om)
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
                   "cloud": "true surface, 8 noiseless views" if active
                   else "re-sensed with each trial's seed",
                   "code_commit": prov.commit, "code_dirty": prov.dirty, "grasps": out},
                  f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
