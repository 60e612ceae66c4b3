"""Draw a vertical cross-section of objects' visual meshes and collision parts.

    python scripts/plot_collision_section.py OUT.png URDF [URDF ...] [--plane y] [--at 0]

Each URDF (one rigid link, as ``mantra objects import`` writes them or pybullet_data ships
them) gets a panel: the visual mesh's section in black, each convex collision part's
section filled. A collision geometry that fills a cavity the visual mesh shows open (a cup
filled to its rim) is plain to see; ``mantra.object_import.geometry.filled_fraction``
measures it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("urdfs", nargs="+")
    ap.add_argument("--plane", choices=("x", "y"), default="y",
                    help="the section's normal: x (a y-z section) or y (an x-z section)")
    ap.add_argument("--at", type=float, default=0.0, help="where the plane cuts (m)")
    ap.add_argument("--titles", nargs="+", help="one per URDF (default: the file names)")
    a = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mantra.errors import MantraError
    from mantra.object_import import geometry as geo
    from mantra.object_import.descriptions import read_urdf

    normal = np.array([1.0, 0, 0]) if a.plane == "x" else np.array([0, 1.0, 0])
    axis = 1 if a.plane == "x" else 0  # the horizontal axis of the drawing
    titles = a.titles or [Path(u).name for u in a.urdfs]
    if len(titles) != len(a.urdfs):
        print(f"error: --titles gives {len(titles)} titles for {len(a.urdfs)} URDFs",
              file=sys.stderr)
        return 2
    fig, axes = plt.subplots(1, len(a.urdfs), figsize=(4.2 * len(a.urdfs), 4.6), squeeze=False)
    for ax, urdf, title in zip(axes[0], a.urdfs, titles, strict=True):
        try:
            vis, col = read_urdf(Path(urdf))
        except MantraError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        origin = normal * a.at
        for k, part in enumerate(col):
            sec = part.section(plane_origin=origin, plane_normal=normal)
            if sec is None:
                continue
            for poly in sec.discrete:
                ax.fill(poly[:, axis] * 100, poly[:, 2] * 100, alpha=0.35,
                        color=plt.cm.tab20(k % 20), lw=0)
        sec = geo.merge(vis).section(plane_origin=origin, plane_normal=normal)
        for poly in (sec.discrete if sec is not None else []):
            ax.plot(poly[:, axis] * 100, poly[:, 2] * 100, "k-", lw=1.2)
        filled = geo.filled_fraction(geo.merge(vis), col, 0.003)
        ax.set_title(f"{title}\n{len(col)} collision parts; {100 * filled:.0f}% of the visual "
                     "surface\nmore than 3 mm inside them", fontsize=9)
        ax.set_xlabel(f"{'yx'[a.plane == 'y']} (cm)")
        ax.set_ylabel("z (cm)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    fig.suptitle(f"section at {a.plane} = {a.at:g} m: visual mesh (black), collision parts "
                 "(filled)", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
