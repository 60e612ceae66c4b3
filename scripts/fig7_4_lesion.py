"""Fig. 7.4's lesion, in numbers: how much more uncertain a model trained on the lesioned
push data is inside the hole than one trained on all the data.

For each E-MDN: the predictive position sd sqrt(var_x + var_y) (eq. 7.6) and the members'
position spread (their disagreement, the meta-uncertainty) on a 15 x 15 grid of box
positions over [-0.35, 0.35]^2 at theta = 0, each the mean over 32 random unit-direction
actions (seed 0). "in": grid points within the lesioned disc; "out": farther than
radius + 5 cm from its centre; "x lesion": the lesioned model's value in the disc over the
full-data model's there.

    python scripts/fig7_4_lesion.py --disc 0.1,0.1,0.15 \
        --pair change results/push_table7_1/fig7_4/emdn_lesioned.npz results/push_table7_1/models/emdn.npz \
        [--pair NAME LESIONED FULL ...] [-o table.md]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from mantra.control.push_pipeline import load_model
from mantra.control.push_world import unit_direction


def measures(path: str, S: np.ndarray, A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    m = load_model(path)
    X, U = np.repeat(S, len(A), 0), np.tile(A, (len(S), 1))
    _, var = m.predict(X, U)
    sd = np.sqrt(var[:, 0] + var[:, 1]).reshape(len(S), -1).mean(1)
    mu_m, _ = m.member_moments(X, U)
    spread = np.sqrt(mu_m[:, :, :2].var(0).sum(-1)).reshape(len(S), -1).mean(1)
    return sd, spread


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--disc", default="0.1,0.1,0.15", help="lesioned disc x,y,radius (m)")
    ap.add_argument("--pair", nargs=3, action="append", required=True,
                    metavar=("NAME", "LESIONED", "FULL"))
    ap.add_argument("-o", "--out", help="also write the table here (Markdown)")
    a = ap.parse_args()
    cx, cy, rad = (float(v) for v in a.disc.split(","))
    xs = np.linspace(-0.35, 0.35, 15)
    gx, gy = np.meshgrid(xs, xs)
    S = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], 1)
    rng = np.random.default_rng(0)
    A = unit_direction(np.concatenate([rng.uniform(-1, 1, (32, 2)),
                                       rng.uniform(0, 1, (32, 1))], 1))
    r = np.linalg.norm(S[:, :2] - [cx, cy], axis=1)
    inn, out = r < rad, r > rad + 0.05
    lines = ["| E-MDN target | position sd in/out (lesioned) | x lesion | members' position "
             "spread in/out (lesioned) | x lesion | spread in the disc, lesioned / full |",
             "|---|---|---|---|---|---|"]
    for name, les, full in a.pair:
        (sl, pl), (sf, pf) = measures(les, S, A), measures(full, S, A)
        lines.append(f"| {name} | {sl[inn].mean() / sl[out].mean():.3f} | "
                     f"{sl[inn].mean() / sf[inn].mean():.3f} | "
                     f"{pl[inn].mean() / pl[out].mean():.3f} | "
                     f"{pl[inn].mean() / pf[inn].mean():.3f} | "
                     f"{pl[inn].mean() * 1e3:.1f} / {pf[inn].mean() * 1e3:.1f} mm |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
