"""Re-run stored grasp trials on the code of this checkout and compare their outcomes.

    python scripts/replay_trials.py results/fig5_9/fig5_9.sqlite gmm noise_opt --trials 0 \
        --config configs/campaign_thesis_fig5_9.yaml

A store records the commit that made each trial. Pairing a new store with an older one
trial by trial (same seeds) is fair only if the code in between left those trials alone:
this re-runs a sample of them (every object, the trials given) with the store's own spec
(its settings, the method's and the condition's params) and prints how many came out the
same (success or failure) and how far the lifted heights moved. Exit 1 when an outcome
differs.

A store's spec holds the settings of its day: a setting added later takes today's default
on replay. ``--config`` takes the methods, conditions and settings from a campaign file
instead (results/fig5_9's store predates the hard support plane, on by default since, and
its config says ``support_plane: false``).
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys
from types import SimpleNamespace

import yaml

from mantra.eval.grasp_trial import grasp_trial


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store")
    ap.add_argument("method")
    ap.add_argument("condition")
    ap.add_argument("--trials", type=int, nargs="+", default=[0])
    ap.add_argument("--config", help="campaign file whose methods, conditions and settings "
                    "replace the store's")
    a = ap.parse_args()
    c = sqlite3.connect(f"file:{a.store}?mode=ro&immutable=1", uri=True)
    spec = json.loads(c.execute("select value from meta where key='spec'").fetchone()[0])
    if a.config:
        with open(a.config) as fh:
            spec.update({k: v for k, v in yaml.safe_load(fh).items()
                         if k in ("methods", "conditions", "settings")})
    method = next(m["params"] for m in spec["methods"] if m["name"] == a.method)
    cond = next(x["params"] for x in spec["conditions"] if x["name"] == a.condition)
    objects = spec.get("objects", {})
    manifest = objects.get("manifest") if isinstance(objects, dict) else None
    manifest = None if manifest in (None, "default") else manifest
    rows = c.execute("select object, trial, seed, success, metrics from trials where "
                     "method=? and condition=? and status='ok' order by object, trial",
                     (a.method, a.condition)).fetchall()
    rows = [r for r in rows if r[1] in set(a.trials)]
    same, moved = 0, 0.0
    for obj, trial, seed, success, metrics in rows:
        task = SimpleNamespace(method=method, condition=cond, settings=spec["settings"],
                               seed=seed, manifest=manifest,
                               key=SimpleNamespace(object=obj))
        out = grasp_trial(task)
        old = json.loads(metrics).get("lift_height_achieved", 0.0)
        new = out["metrics"].get("lift_height_achieved", 0.0)
        ok = bool(out["success"]) == bool(success)
        same += ok
        moved = max(moved, abs(float(new) - float(old)))
        print(f"{obj} trial {trial}: stored {bool(success)} replayed {bool(out['success'])}"
              f" lift {old:.4f} -> {new:.4f}{'' if ok else '  DIFFERS'}", flush=True)
    print(f"{same} of {len(rows)} trials the same; lifted heights moved by "
          f"{1000 * moved:.1f} mm at most")
    return 0 if same == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
