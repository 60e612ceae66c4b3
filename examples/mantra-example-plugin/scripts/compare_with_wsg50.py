"""Compare the example ``panda_like`` gripper with the built-in WSG 50 on one object.

    PYTHONPATH=<where the example plugin is installed> python scripts/compare_with_wsg50.py \
        [--object cylinder_030_090] [--seeds 0 1 2] [--top 10]

Protocol (thesis 5.6, as ``mantra demo``): sense the object with the four simulated depth
cameras (noise on, seed s), synthesise with the default SynthesisConfig and the table plane
in the collision expert, execute each of the top-k grasps in PyBullet (reach, close, lift
20 cm, hold 2 s) with mantra's grasp execution. Demonstrations: ``wsg50_box`` (bundled) and
the plugin's ``panda_like_box``, plus a ``panda_like`` demonstration recorded on the WSG 50's
own demonstration cloud (same box, same cloud) to separate the hand from the demonstration.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

import mantra
from mantra.grasp import as_object_model, bundled_demo, learn, synthesize
from mantra.grasp.demonstration import load_demonstration
from mantra.grasp.execution import grasp_trial
from mantra.grasp.recording import record_demonstration
from mantra.objects import get_object
from mantra.vision.sensing import sense_object


def run(hand_name: str, demo: str, object_id: str, seeds: list[int], top: int) -> dict:
    hand = mantra.registry.create("hand", hand_name, {})
    model = learn(demo, density="gmm")
    spec = get_object(object_id)
    per_seed = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        sim = mantra.registry.create("backend", "pybullet", {})
        try:
            sim.reset()
            oid = sim.load_object(spec)
            P = sense_object(sim, oid, noise=True, rng=rng, distance=0.5, height=0.35,
                             n_views=4)
            experts = ["contact_query", "hand_configuration",
                       {"name": "collision", "params": {"table_height": 0.0}}]
            grasps = synthesize(model, as_object_model(P), hand, experts, rng=rng)
            ok, reasons = 0, []
            for g in grasps[:top]:
                traj = (g.trajectory[:2], np.stack([g.pregrasp_joints, g.pregrasp_joints]))
                out = grasp_trial(sim, spec, hand, traj, hand.grasp_configuration(),
                                  lift_height=0.2, hold_s=2.0)
                ok += bool(out.success)
                if not out.success:
                    reasons.append(out.reason)
        finally:
            sim.close()
        per_seed.append({"seed": seed, "lifted": ok, "of": min(top, len(grasps)),
                         "failures": reasons})
    return {"hand": hand_name, "demonstration": Path(demo).stem,
            "lifted": sum(s["lifted"] for s in per_seed),
            "of": sum(s["of"] for s in per_seed), "per_seed": per_seed}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--object", default="cylinder_030_090")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--demo", action="append", default=[],
                    help="another panda_like demonstration YAML to compare (repeatable), "
                         "e.g. one from 'mantra grasp record --hand panda_like --object "
                         "box_050_050_050'")
    a = ap.parse_args()
    wsg_demo = str(bundled_demo("wsg50_box"))
    same = load_demonstration(wsg_demo)
    panda = mantra.registry.create("hand", "panda_like", {})
    # the WSG 50 demonstration goes 3 cm below the box top: the same depth for the Panda
    rec = record_demonstration(panda, same.points, same.normals, approach="top", depth=0.03)
    tmp = Path(tempfile.mkdtemp()) / "panda_like_on_wsg50_box_cloud.yaml"
    rec.save(tmp)
    rows = [run("wsg50", wsg_demo, a.object, a.seeds, a.top),
            run("panda_like", str(bundled_demo("panda_like_box")), a.object, a.seeds, a.top),
            run("panda_like", str(tmp), a.object, a.seeds, a.top)]
    rows += [run("panda_like", d, a.object, a.seeds, a.top) for d in a.demo]
    for r in rows:
        print(f"{r['hand']:<11} demo {r['demonstration']:<32} lifted {r['lifted']:>2} of "
              f"{r['of']} ({', '.join(str(s['lifted']) for s in r['per_seed'])} per seed)")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
