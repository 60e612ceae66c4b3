"""A handful of active-vision episodes with the arm and with the floating hand, same seeds.

Not a campaign (configs/campaign_active_vision_table6_1_arm.yaml is that): one nbv episode
per object, hand and condition with Table 6.1's settings, printing one JSON line each
(success, views per phase, eq. 6.15 and its swept voxels by label, what the arm added and
what was clipped, what it hit on the way).

    python scripts/arm_vs_floating_episodes.py --objects mug box_025_060_120 \
        --hands dlr_hit2 wsg50 --arms none kuka_iiwa --seed 2019 [--arm-clip map]
"""

from __future__ import annotations

import argparse
import json
import time

from mantra.vision.episode import run_episode

KEYS = ("views_phase1", "views_phase2", "grasp_views", "collision_probability",
        "collision_probability_as_printed", "safe", "cycles", "swept_voxels", "swept_free",
        "swept_occupied", "swept_unknown", "swept_arm", "swept_outside", "arm_waypoints",
        "arm_unreachable_plans")
EXECUTION = ("lift_height_achieved", "slip", "object_moved_reach", "arm_contacts_object",
             "arm_contacts_table", "loss_phase")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", nargs="+", default=["mug", "box_025_060_120",
                                                     "cylinder_030_090"])
    ap.add_argument("--hands", nargs="+", default=["dlr_hit2", "wsg50"])
    ap.add_argument("--arms", nargs="+", default=["none", "kuka_iiwa"])
    ap.add_argument("--seed", type=int, default=2019)
    ap.add_argument("--arm-clip", default="workspace", choices=("workspace", "map", "none"))
    a = ap.parse_args()
    for hand in a.hands:
        for obj in a.objects:
            for arm in a.arms:
                t = time.perf_counter()
                cfg = {"hand": hand, "arm": None if arm == "none" else arm,
                       "arm_clip": a.arm_clip,
                       "synthesis": {"n_candidates": 200, "n_iterations": 100}}
                ep = run_episode(obj, cfg, seed=a.seed)
                m = ep.metrics()
                row = {"object": obj, "hand": hand, "arm": arm, "seed": a.seed,
                       "arm_clip": a.arm_clip if arm != "none" else None,
                       "success": ep.success, "reason": ep.reason,
                       **{k: m.get(k) for k in KEYS},
                       **{k: ep.execution.get(k) for k in EXECUTION},
                       "wall_s": round(time.perf_counter() - t, 1)}
                print(json.dumps(row, default=float), flush=True)


if __name__ == "__main__":
    main()
