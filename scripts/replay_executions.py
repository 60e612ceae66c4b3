"""Execute again the grasps a store's trials executed, on the code of this checkout, with
one execution setting changed, and write every outcome to a JSON file.

    python scripts/replay_executions.py STORE METHOD OUT.json --settle-max-s 0
    python scripts/replay_executions.py results/fig5_9_published_hands/fig5_9_robotiq_2f85_6c5e48e.sqlite \
        kde robotiq_kde_settle2.json --trials 0 1 --settle-max-s 2

Only the execution runs: the stored plan (pre-grasp and grasp wrist poses and joints, and
for an arm episode of Table 6.1 the arm's joint trajectory and lift) is sent to the engine
as the trial sent it, so two replays that differ in one setting pair that setting's
effect alone, trial by trial. ``--backend-params`` changes an engine setting the same way (``mimic_drive``). A replay
with the store's own setting first checks that the
replay reproduces the stored outcomes (``mantra.grasp.execution.settle_grip``: with
``--settle-max-s 0`` the execution is the one before the settle existed).

The output records the code (commit, dirty) that ran it, the store, the method and the
setting (``--closing``, ``--backend-params``), and per trial: object, trial, stored success and slip, replayed success, slip
and ``settle_s``.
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
    ap.add_argument("method")
    ap.add_argument("out")
    ap.add_argument("--trials", type=int, nargs="+", help="default: every trial")
    ap.add_argument("--objects", nargs="+", help="default: every object")
    ap.add_argument("--conditions", nargs="+", help="default: every condition")
    ap.add_argument("--settle-max-s", type=float, required=True,
                    help="execute_grasp's settle_max_s (0: lift after the fixed settle)")
    ap.add_argument("--closing", choices=["linear", "guarded"], default="linear",
                    help="close the hand linearly (as every store so far) or with guards "
                         "(mantra.grasp.guarded_close; the fingers of the demonstration's "
                         "contact links)")
    ap.add_argument("--backend-params", default="{}",
                    help="JSON merged over the store's backend params, e.g. "
                         "'{\"mimic_drive\": \"rigid\"}'")
    a = ap.parse_args()

    from mantra import registry
    from mantra.grasp import execution as ex
    from mantra.objects import get_object
    from mantra.provenance import current_code_provenance

    try:
        override = json.loads(a.backend_params)
        assert isinstance(override, dict)
    except (ValueError, AssertionError):
        print(f"error: --backend-params {a.backend_params!r} is not a JSON object",
              file=sys.stderr)
        return 2
    con = sqlite3.connect(f"file:{a.store}?mode=ro&immutable=1", uri=True)
    spec = json.loads(con.execute("select value from meta where key='spec'").fetchone()[0])
    rows = con.execute("select object, trial, condition, success, metrics from trials where "
                       "method=? and status='ok' order by object, trial",
                       (a.method,)).fetchall()
    con.close()
    if not rows:
        print(f"error: store {a.store!r} has no trials of method {a.method!r}",
              file=sys.stderr)
        return 2
    conditions = {c["name"]: c["params"] for c in spec["conditions"]}
    objects = spec.get("objects", {})  # the campaign's object set (as mantra.eval.trial_scene)
    manifest = objects.get("manifest") if isinstance(objects, dict) else None
    manifest = None if manifest in (None, "default") else manifest
    active = spec.get("trial") == "active_grasp"
    out = []
    for obj, trial, cond, success, metrics in rows:
        if a.trials is not None and trial not in a.trials:
            continue
        if a.objects is not None and obj not in a.objects:
            continue
        if a.conditions is not None and cond not in a.conditions:
            continue
        m = json.loads(metrics)
        params = {**spec["settings"], **conditions.get(cond, {})}
        if active:
            from mantra.eval.active_grasp_trial import episode_config
            from mantra.motion.arm_reach import ArmReach

            if "arm_q" not in m or not m.get("wrist_pose"):
                continue  # the episode executed nothing
            cfg = episode_config(spec["settings"], **conditions.get(cond, {}))
            hand = registry.create("hand", params["hand"], {})
            reach = ArmReach.from_dict(m, hand.flange_mount_pose())
            poses = reach.wrist[[0, -1]]
            backend_name, backend_params = cfg.backend, dict(cfg.backend_params)
            lift, hold = cfg.lift_height, cfg.hold_s
        else:
            if not m.get("wrist_pose"):
                continue
            hand = registry.create("hand", params["hand"], {})
            reach = None
            poses = np.array([m["pregrasp_pose"], m["wrist_pose"]])
            backend_name = params.get("backend", "pybullet")
            backend_params = dict(params.get("backend_params", {}))
            lift, hold = float(params.get("lift_height", 0.2)), float(params.get("hold_s", 2.0))
        pre, hf = np.asarray(m["pregrasp_joints"]), np.asarray(m["grasp_joints"])
        guard = None
        if a.closing == "guarded":
            from mantra.eval.grasp_trial import DEFAULTS
            from mantra.grasp.demonstration import default_demonstration
            from mantra.grasp.guarded_close import guarded_close_for
            from mantra.grasp.pipeline import learnt_model

            method = {x["name"]: x.get("params", {}) for x in spec["methods"]}[a.method]
            density = method.get("density", spec["settings"].get("density", "gmm"))
            demo = (cfg.demonstration if active else params.get("demonstration", DEFAULTS["demonstration"])) \
                or default_demonstration(hand.name)
            links = learnt_model(demo, density, None).links
            guard = guarded_close_for(hand, links)
        backend = registry.create("backend", backend_name, {**backend_params, **override})
        try:
            res = ex.grasp_trial(backend, get_object(obj, manifest), hand, (poses, np.stack([pre, pre])),
                                 hf, arm=reach, q_squeeze=ex.squeeze_target(hand, hf),
                                 lift_height=lift, hold_s=hold, settle_max_s=a.settle_max_s,
                                 guard=guard)
        finally:
            backend.close()
        out.append({"object": obj, "trial": trial, "condition": cond,
                    "stored_success": bool(success), "stored_slip": m.get("slip"),
                    "success": bool(res.success), "slip": float(res.slip),
                    "settle_s": float(res.settle_s)})
        print(f"{obj} {trial}: stored {bool(success)}, replayed {res.success}, slip "
              f"{1000 * res.slip:.1f} mm, settled {res.settle_s:.1f} s more", flush=True)
    prov = current_code_provenance()
    with open(a.out, "w") as fh:
        json.dump({"store": a.store, "method": a.method, "settle_max_s": a.settle_max_s,
                   "objects": a.objects, "conditions": a.conditions,
                   "backend_params": override, "closing": a.closing,
                   "code_commit": prov.commit, "code_dirty": prov.dirty, "trials": out},
                  fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
