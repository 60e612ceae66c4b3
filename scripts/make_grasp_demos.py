"""Regenerate the bundled grasp demonstrations in framework/grasp/demos/.

    python scripts/make_grasp_demos.py            # all of them
    python scripts/make_grasp_demos.py NAME ...   # only these (e.g. softhand_cylinder)

Each demonstration is built kinematically by mantra.grasp.demo_builder (the hand is
moved onto a primitive object along its approach axis and closed until contact) and
validated on reload; tests/grasp/test_demos_sim.py checks that each lifts its object in
pybullet.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import mantra
from mantra.geometry.primitives import box_cloud, cylinder_cloud
from mantra.grasp.demo_builder import approach_demonstration, top_down_demonstration
from mantra.grasp.demonstration import load_demonstration

OUT = Path(__file__).resolve().parents[1] / "framework" / "grasp" / "demos"


def side_wrist(x: float, y: float, z: float) -> np.ndarray:
    """Wrist pose of a side grasp: the palm faces world +x (approach axis +z of the wrist
    frame along world +x), the thumb side (wrist +x) up, the fingers (wrist +y) along
    world -y; the wrist is at ``(x, y, z)``."""
    axes = np.stack([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]], axis=1)  # x, y, z
    return np.r_[x, y, z, Rotation.from_matrix(axes).as_quat()]


def main(names: list[str]) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    dlr = mantra.registry.create("hand", "dlr_hit2", {})
    # DLR/HIT II wrap grasp: index, middle, ring and little close (abduction neutral), the
    # thumb stays at its pre-grasp (it flexes across the palm, along the cylinder's axis,
    # and would push the cylinder out of the wrap)
    dlr_closed = np.array([a if d.startswith("thumb") else (0.5 if "abduction" in d else 1.0)
                           for d, a in zip(dlr.doa_names, dlr.pregrasp_actuation, strict=True)])
    # tripod: thumb, index and middle flex (abduction neutral), ring and little stay open
    dlr_tripod = np.array([0.5 if "abduction" in d else (
        1.0 if d.split("_")[0] in ("thumb", "index", "middle") else a)
        for d, a in zip(dlr.doa_names, dlr.pregrasp_actuation, strict=True)])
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
        # power (wrap) grasp from the side of a standing 6 cm cylinder: the palm touches it
        # and four fingers wrap around it, pre-shaped 0.2 short of contact so the closing
        # motion is short (a top-down grasp of a sphere slipped out in pybullet)
        ("dlr_hit2_cylinder", "dlr_hit2", cylinder_cloud(0.03, 0.14, n=3000, rng=2),
         dict(wrist=side_wrist(-0.035, 0.075, 0.09), closed_actuation=dlr_closed,
              preshape_margin=0.2)),
        # DLR/HIT II precision (tripod) grasp from the top of the 5 cm cube of the manifest
        # (box_050_050_050): the opposed thumb on one face, index and middle fingertips on
        # the opposite one (ring and little stay open). The wrist puts the cube's centre at
        # (35, 105, 75) mm in the hand frame, between the closing thumb and fingertips, with
        # the thumb-index axis along a face normal (yaw 120.7 deg)
        ("dlr_hit2_tripod", "dlr_hit2", box_cloud((0.05, 0.05, 0.05), n=3000, rng=5),
         dict(wrist=np.r_[-0.0724, -0.0837, 0.1, 0.4947, 0.8691, 0.0, 0.0],
              closed_actuation=dlr_tripod, adaptive=True, preshape_margin=0.2)),
        # SoftHand power grasp from the side of a standing 5 cm cylinder; the one-tendon
        # synergy closes adaptively (links stop on contact, the rest wraps on)
        ("softhand_cylinder", "softhand", cylinder_cloud(0.025, 0.12, n=3000, rng=3),
         dict(wrist=side_wrist(-0.028, 0.065, 0.075), adaptive=True, preshape_margin=0.2)),
        # SoftHand top power grasp of a 5 x 5 x 10 cm box: fingers on one side, the
        # opposed thumb on the other
        ("softhand_box", "softhand", box_cloud((0.05, 0.05, 0.10), n=3000, rng=4),
         dict(wrist=np.r_[-0.01, 0.06, 0.12, 1.0, 0.0, 0.0, 0.0], adaptive=True,
              preshape_margin=0.2)),
    ]
    unknown = set(names) - {s[0] for s in specs}
    if unknown:
        raise SystemExit(f"unknown demonstration(s) {sorted(unknown)}; "
                         f"known: {[s[0] for s in specs]}")
    for stem, hand_name, (P, N), kw in specs:
        if names and stem not in names:
            continue
        hand = mantra.registry.create("hand", hand_name, {})
        if "wrist" in kw:
            demo = approach_demonstration(hand, P, N, **kw)
        else:
            demo = top_down_demonstration(hand, P, N, **kw)
        path = demo.save(OUT / f"{stem}.yaml")
        load_demonstration(path)  # validates
        print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv[1:])
