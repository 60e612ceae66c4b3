"""Pictures of pushing over the predicted uncertainty (like thesis Fig. 7.5 and 7.6).

:func:`plot_push_paths` draws an uncertainty heat map (Fig. 7.4's Monte Carlo estimate),
one or more executed box paths with sub-sampled box outlines and circles whose radius is
the predicted std at that push, the start and goal boxes, optionally the way-points of
Alg. 15 (red dots) and the controller's sampled rollouts of some decisions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mantra.figures import save_figure


def _box_outline(pose: np.ndarray, half: tuple[float, float]) -> np.ndarray:
    hx, hy = half
    c = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]])
    th = pose[2] if len(pose) > 2 else 0.0
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return c @ R.T + pose[:2]


def _show_heat(ax: Any, heat: tuple[np.ndarray, np.ndarray, np.ndarray],
               interpolation: str | None = None) -> Any:
    """Draw a heat map ``(xs (nx,), ys (ny,), H (ny, nx))`` on ``ax``; returns the image."""
    xs, ys, H = heat
    return ax.imshow(H, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]),
                     cmap="viridis", aspect="equal", interpolation=interpolation)


def _save(fig: Any, path: str | Path) -> Path:
    fig.tight_layout()
    return save_figure(fig, path)


def plot_push_paths(path: str | Path, heat: tuple[np.ndarray, np.ndarray, np.ndarray] | None,
                    runs: Mapping[str, Any], *, goal: np.ndarray,
                    half_extents: tuple[float, float] = (0.05, 0.05),
                    waypoints: np.ndarray | None = None, title: str = "",
                    box_every: int = 8, rollouts_every: int = 0,
                    sigma_scale: float | None = None,
                    regions: Sequence[tuple[float, float, float]] = ()) -> Path:
    """Write a PNG of push paths over an uncertainty heat map.

    Parameters
    ----------
    path : str or Path
        Output ``.png``.
    heat : (xs (nx,), ys (ny,), H (ny, nx)) or None
        Heat map of the mean predicted std over actions
        (:func:`mantra.control.uncertainty_map.uncertainty_heat_map`); None: no map.
    runs : mapping of label to ClosedLoopResult
        One panel per run, side by side (e.g. gamma = 0 and gamma > 0).
    goal : array of shape (dx,)
    waypoints : array of shape (K, dx), optional
        Alg. 15's way-points, drawn as red dots in every panel.
    box_every : int
        Draw every ``box_every``-th box pose as a dashed outline.
    rollouts_every : int
        If > 0, draw the sampled predicted trajectories of every ``rollouts_every``-th
        decision (needs runs recorded with ``record_rollouts=True``).
    sigma_scale : float, optional
        Circle radius per unit of predicted std (default: the largest circle is a box
        half-width).
    regions : sequence of (cx, cy, r)
        Discs to outline in every panel (e.g. a friction patch), cyan dotted.

    Returns
    -------
    Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = max(1, len(runs))
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 4.6), squeeze=False)
    all_sig = np.concatenate([np.asarray(r.predicted_sigma) for r in runs.values()] or [np.zeros(1)])
    scale = sigma_scale or (half_extents[0] / max(float(all_sig.max()), 1e-12))
    for ax, (label, r) in zip(axes[0], runs.items(), strict=False):
        S = np.asarray(r.states)
        m = 1.5 * max(half_extents)
        if heat is not None:
            xs, ys, _ = heat
            im = _show_heat(ax, heat, "bilinear")
            lo_x, hi_x, lo_y, hi_y = xs[0], xs[-1], ys[0], ys[-1]
        else:
            ax.set_aspect("equal")
            lo_x, hi_x = float(np.min(S[:, 0])), float(np.max(S[:, 0]))
            lo_y, hi_y = float(np.min(S[:, 1])), float(np.max(S[:, 1]))
            g = np.asarray(goal, dtype=float)
            lo_x, hi_x = min(lo_x, g[0]) - m, max(hi_x, g[0]) + m
            lo_y, hi_y = min(lo_y, g[1]) - m, max(hi_y, g[1]) + m
        if rollouts_every and r.rollouts:
            for k in range(0, len(r.rollouts), rollouts_every):
                for traj in r.rollouts[k][:, :, :2]:
                    ax.plot(traj[:, 0], traj[:, 1], lw=0.4, alpha=0.35)
        for k in range(0, len(S), max(1, box_every)):
            o = _box_outline(S[k], half_extents)
            ax.plot(o[:, 0], o[:, 1], "k--", lw=0.7)
            if k < len(r.predicted_sigma):
                ax.add_patch(plt.Circle((S[k, 0], S[k, 1]), scale * r.predicted_sigma[k],
                                        fill=False, color="orange", lw=0.8))
        ax.plot(S[:, 0], S[:, 1], "w-" if heat is not None else "b-", lw=1.6)
        for pose in (S[0], np.asarray(goal, dtype=float)):
            o = _box_outline(pose, half_extents)
            ax.fill(o[:, 0], o[:, 1], color="0.6", alpha=0.8, ec="k")
        if waypoints is not None:
            ax.plot(waypoints[:, 0], waypoints[:, 1], "r.", ms=6)
        for cx, cy, rad in regions:
            ax.add_patch(plt.Circle((cx, cy), rad, fill=False, ls=":", lw=1.2, color="c"))
        status = "reached" if r.reached else "not reached"
        ax.set_title(f"{label}\n{r.n_pushes} pushes, {status}, mean sigma {r.mean_sigma:.3g}",
                     fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        # the heat map's extent, grown to show the whole path (outside it: no map)
        ax.set_xlim(min(lo_x, S[:, 0].min() - m), max(hi_x, S[:, 0].max() + m))
        ax.set_ylim(min(lo_y, S[:, 1].min() - m), max(hi_y, S[:, 1].max() + m))
        if heat is not None:
            fig.colorbar(im, ax=ax, shrink=0.8, label="mean predicted std")
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_trajectory_optimisation(path: str | Path, heat: tuple[np.ndarray, np.ndarray, np.ndarray],
                                 initial: np.ndarray, optimised: np.ndarray,
                                 forbidden_discs: Sequence[tuple[float, float, float]] = (),
                                 bounds: tuple[float, float, float, float] | None = None) -> Path:
    """Write a PNG of Alg. 15: the initial straight path and the optimised way-points over
    the heat map, with forbidden discs (hatched) and the box bounds (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4.6))
    im = _show_heat(ax, heat)
    ax.plot(initial[:, 0], initial[:, 1], "w--", lw=1, label="initial path")
    ax.plot(optimised[:, 0], optimised[:, 1], "r.-", lw=1, ms=5, label="Alg. 15 way-points")
    for cx, cy, r in forbidden_discs:
        ax.add_patch(plt.Circle((cx, cy), r, fill=False, hatch="//", color="w"))
    if bounds is not None:
        x0, x1, y0, y1 = bounds
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "w:", lw=1)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.colorbar(im, ax=ax, shrink=0.8, label="mean predicted std")
    return _save(fig, path)


def plot_heat_map(path: str | Path, heat: tuple[np.ndarray, np.ndarray, np.ndarray], *,
                  starts: np.ndarray | None = None, ends: np.ndarray | None = None,
                  lesion: tuple[float, float, float] | None = None, title: str = "",
                  label: str = "mean predicted std over actions") -> Path:
    """Write a PNG like Fig. 7.4: a forward model's mean predicted std over actions at each
    box position, with the data's start (green +) and end (red x) positions ``(n, 2)`` and
    an optional lesioned disc ``(cx, cy, r)`` (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs, ys, _ = heat
    fig, ax = plt.subplots(figsize=(5.5, 4.6))
    im = _show_heat(ax, heat, "bilinear")
    if starts is not None:
        ax.plot(starts[:, 0], starts[:, 1], "g+", ms=4, label="start of push")
    if ends is not None:
        ax.plot(ends[:, 0], ends[:, 1], "rx", ms=3, label="after push")
    if lesion is not None:
        ax.add_patch(plt.Circle(lesion[:2], lesion[2], fill=False, ls="--", color="w",
                                label="lesioned region"))
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    if starts is not None or lesion is not None:
        ax.legend(fontsize=7, loc="upper right")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    import textwrap

    if title:  # wrapped to the figure's width: a one-line title was cut at both ends
        ax.set_title("\n".join(textwrap.wrap(title, 46)), fontsize=9)
    fig.colorbar(im, ax=ax, shrink=0.8, label="\n".join(textwrap.wrap(label, 40)))
    return _save(fig, path)
