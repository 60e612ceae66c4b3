"""Regenerate the bundled grasp demonstrations in framework/grasp/demos/.

    python scripts/make_grasp_demos.py

Each demonstration is built kinematically by mantra.grasp.demo_builder (the hand is
lowered onto a primitive object and closed until contact) and validated on reload.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import mantra
from mantra.grasp.demo_builder import top_down_demonstration
from mantra.grasp.demonstration import load_demonstration
from mantra.grasp.primitives import box_cloud, cylinder_cloud, sphere_cloud

OUT = Path(__file__).resolve().parents[1] / "framework" / "grasp" / "demos"


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    dlr = mantra.registry.create("hand", "dlr_hit2", {})
    dlr_closed = np.array([0.5 if "abduction" in d else 1.0 for d in dlr.doa_names])
    specs = [
        # thesis 5.6.1: a WSG 50 top grasp on a box; the pads straddle the top edges, so the
        # contact models see both flat faces and edges (Fig. 5.2)
        ("wsg50_box", "wsg50", box_cloud((0.05, 0.07, 0.12), n=3000, rng=0),
         dict(height=0.12 + 0.1535 - 0.03)),
        # a second WSG 50 grasp type on the same box: across its wide (7 cm) side, fingertips
        # deeper, for synthesis from several demonstrations
        ("wsg50_box_wide", "wsg50", box_cloud((0.05, 0.07, 0.12), n=3000, rng=0),
         dict(height=0.12 + 0.1535 - 0.05, yaw=float(np.pi / 2))),
        ("kg3_cylinder", "kg3", cylinder_cloud(0.035, 0.12, n=3000, rng=1), {}),
        ("dlr_hit2_sphere", "dlr_hit2", sphere_cloud(0.04, n=3000, rng=2),
         dict(centre_xy=(0.0, 0.09), closed_actuation=dlr_closed)),
    ]
    for stem, hand_name, (P, N), kw in specs:
        hand = mantra.registry.create("hand", hand_name, {})
        demo = top_down_demonstration(hand, P, N, **kw)
        path = demo.save(OUT / f"{stem}.yaml")
        load_demonstration(path)  # validates
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
