"""Fig. 7.4's lesion, in numbers: how much more uncertain a model trained on the lesioned
push data is inside the hole than one trained on all the data.

For each E-MDN: the predictive position sd sqrt(var_x + var_y) (eq. 7.6; the map of
``mantra push heatmap --quantity position``) and the members' position spread (their
disagreement, the meta-uncertainty) on a 15 x 15 grid of box positions over
[-0.35, 0.35]^2 at theta = 0, each the mean over the heat map's 32 Monte Carlo
unit-direction actions (seed 0). "in": grid points within the lesioned disc; "out": farther than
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

from mantra.control.push_collection import model_heat_map, random_actions
from mantra.control.push_pipeline import load_model
from mantra.control.push_world import unit_direction

EXTENT, RESOLUTION, N_ACTIONS, SEED = (-0.35, 0.35), 15, 32, 0


def measures(path: str, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position sd and members' position spread ``(len(S),)`` at the grid states ``S``."""
    m = load_model(path)
    _, _, H = model_heat_map(m, EXTENT, EXTENT, resolution=RESOLUTION, n_actions=N_ACTIONS,
                             seed=SEED, dims=[0, 1])
    # the same actions as the map (model_heat_map draws them so)
    A = unit_direction(random_actions(np.random.default_rng(SEED), N_ACTIONS))
    X, U = np.repeat(S, len(A), 0), np.tile(A, (len(S), 1))
    mu_m, _ = m.member_moments(X, U)
    spread = np.sqrt(mu_m[:, :, :2].var(0).sum(-1)).reshape(len(S), -1).mean(1)
    return H.ravel(), spread


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--disc", default="0.1,0.1,0.15", help="lesioned disc x,y,radius (m)")
    ap.add_argument("--pair", nargs=3, action="append", required=True,
                    metavar=("NAME", "LESIONED", "FULL"))
    ap.add_argument("-o", "--out", help="also write the table here (Markdown)")
    a = ap.parse_args()
    cx, cy, rad = (float(v) for v in a.disc.split(","))
    xs = np.linspace(*EXTENT, RESOLUTION)
    gx, gy = np.meshgrid(xs, xs)  # the heat map's grid, in H.ravel()'s order
    S = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], 1)
    r = np.linalg.norm(S[:, :2] - [cx, cy], axis=1)
    inn, out = r < rad, r > rad + 0.05
    lines = ["| E-MDN target | position sd in/out (lesioned) | x lesion | members' position "
             "spread in/out (lesioned) | x lesion | spread in the disc, lesioned / full |",
             "|---|---|---|---|---|---|"]
    for name, les, full in a.pair:
        (sl, pl), (sf, pf) = measures(les, S), measures(full, S)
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
