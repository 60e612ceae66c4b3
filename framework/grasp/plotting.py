"""Figures of grasp synthesis (matplotlib, Agg backend; imported lazily).

:func:`plot_grasps` draws, side by side, the object cloud coloured by each contact link's
feature likelihood ``M_i(r)`` (the link's affinity for the surface, thesis Fig. 5.2) and
the cloud with the top grasps drawn as their contact links' surface points (and the wrist
position).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mantra.figures import save_figure
from mantra.geometry.hand_surface import link_surface, world_link_poses


def plot_grasps(path: str | Path, object_model: Any, grasp_model: Any, grasps: list[Any],
                hand: Any, n_top: int = 3, max_points: int = 2500, dpi: int = 110) -> Path:
    """Write a PNG with one panel per contact model and one with the top grasps.

    Parameters
    ----------
    path : path of the PNG
    object_model : ObjectModel
    grasp_model : GraspModel
    grasps : list of Grasp, best first
    hand : BaseHand
    n_top : int, default 3
        Grasps drawn in the last panel.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    P = np.asarray(object_model.points, dtype=float)
    F = np.asarray(object_model.features, dtype=float)
    sel = np.linspace(0, len(P) - 1, min(len(P), max_points)).astype(int)
    links = list(grasp_model.contact_models)
    n_pan = len(links) + 1
    cols = min(n_pan, 3)
    rows = int(np.ceil(n_pan / cols))
    fig = plt.figure(figsize=(4.2 * cols, 4.0 * rows))
    for k, ln in enumerate(links):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        ll = grasp_model.contact_models[ln].feature_log_likelihood(F[sel])
        ll = np.where(np.isfinite(ll), ll, np.nan)
        hi = np.nanpercentile(ll, 99)
        lo = max(np.nanpercentile(ll, 1), hi - 30.0)  # the last 30 nats show the structure
        sc = ax.scatter(P[sel, 0], P[sel, 1], P[sel, 2], c=np.clip(ll, lo, hi), cmap="viridis",
                        s=3, linewidths=0)
        fig.colorbar(sc, ax=ax, shrink=0.6, label="log M_i(r)")
        ax.set_title(f"contact model: {ln}", fontsize=9)
        _equal_axes(ax, P)
    ax = fig.add_subplot(rows, cols, n_pan, projection="3d")
    ax.scatter(P[sel, 0], P[sel, 1], P[sel, 2], c="0.7", s=2, linewidths=0)
    top = grasps[:n_top]
    if top:
        surf = link_surface(hand, list(hand.contact_links), n_per_link=150)
        W = np.stack([g.wrist_pose for g in top])
        Q = np.stack([g.joints for g in top])
        pts = surf.world_points(world_link_poses(hand, W, Q))
        colours = plt.get_cmap("autumn")(np.linspace(0, 0.8, len(top)))
        for i, g in enumerate(top):
            ax.scatter(pts[i, :, 0], pts[i, :, 1], pts[i, :, 2], s=2, color=colours[i],
                       label=f"#{i} log L = {g.log_value:.1f}")
            ax.scatter(*g.wrist_pose[:3], s=30, marker="^", color=colours[i])
        # below the axes' box, clear of the title; the wrists inside the box
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, 0.0))
        _equal_axes(ax, np.concatenate([P, pts.reshape(-1, 3), W[:, :3]]))
    ax.set_title(f"top {len(top)} grasps ({hand.name})", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi)


def _equal_axes(ax: Any, P: np.ndarray) -> None:
    c = (P.max(axis=0) + P.min(axis=0)) / 2
    r = float(np.max(P.max(axis=0) - P.min(axis=0))) / 2 or 0.05
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.tick_params(labelsize=6)
