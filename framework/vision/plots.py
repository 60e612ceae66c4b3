"""Pictures of active vision: an occupancy cross-section (thesis Fig. 6.5), the view set on
its hemispheres with numbered views (Fig. 6.3) and the swept volume Lambda_c of eq. 6.15 by
what the map knows of it. matplotlib is imported lazily."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.figures import save_figure

#: Fig. 6.5's colours: occupied red, free green, unknown dark blue
COLOURS = {"unknown": "#1f2a6b", "free": "#4caf50", "occupied": "#d62728"}


def _figure(ax: Any, projection: str | None = None) -> tuple[Any, Any]:
    if ax is not None:
        return ax.figure, ax
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.4, 5.6))
    return fig, fig.add_subplot(111, projection=projection)


def _save(fig: Any, path: Any) -> Path | None:
    if path is None:
        return None
    return save_figure(fig, path, 130, bbox_inches="tight")


def occupancy_slice(occupancy: Any, z: float, xy_min: Any, xy_max: Any) -> np.ndarray:
    """Labels ``(ny, nx)`` int8 (-1 unknown, 0 free, 1 occupied) of the voxels cut by
    the horizontal plane at height ``z``, over the rectangle ``[xy_min, xy_max]``."""
    s = occupancy.voxel_size
    lo, hi = np.asarray(xy_min, dtype=float), np.asarray(xy_max, dtype=float)
    if lo.shape != (2,) or hi.shape != (2,) or np.any(hi < lo):
        raise ValidationError(f"xy_min, xy_max must be 2-vectors with min <= max; got {lo}, {hi}")
    xs = (np.arange(np.floor(lo[0] / s), np.floor(hi[0] / s) + 1) + 0.5) * s
    ys = (np.arange(np.floor(lo[1] / s), np.floor(hi[1] / s) + 1) + 0.5) * s
    X, Y = np.meshgrid(xs, ys)
    P = np.stack([X.ravel(), Y.ravel(), np.full(X.size, (np.floor(z / s) + 0.5) * s)], 1)
    return occupancy.labels(P).reshape(X.shape)


def plot_occupancy_slice(occupancy: Any, z: float, xy_min: Any, xy_max: Any, *,
                         ax: Any = None, path: Any = None, title: str | None = None,
                         camera: Any = None) -> Any:
    """Horizontal cross-section of the map at height ``z`` coloured occupied / free /
    unknown (Fig. 6.5). ``camera`` (3,) marks a sensor position when it is in view.
    Returns the figure (saved to ``path`` and closed when given)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    lab = occupancy_slice(occupancy, z, xy_min, xy_max)
    fig, ax = _figure(ax)
    s = occupancy.voxel_size
    x0, y0 = np.floor(np.asarray(xy_min) / s) * s
    x1, y1 = (np.floor(np.asarray(xy_max) / s) + 1) * s
    cmap = ListedColormap([COLOURS["unknown"], COLOURS["free"], COLOURS["occupied"]])
    ax.imshow(lab + 1, origin="lower", extent=(x0, x1, y0, y1), cmap=cmap, vmin=0, vmax=2,
              interpolation="nearest")
    if camera is not None:
        c = np.asarray(camera, dtype=float)
        ax.plot([c[0]], [c[1]], marker="*", ms=14, color="gold", mec="k")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    n = {k: int(np.sum(lab == v)) for k, v in (("occupied", 1), ("free", 0), ("unknown", -1))}
    ax.legend(handles=[Patch(color=COLOURS[k], label=f"{k} ({n[k]})") for k in COLOURS],
              loc="upper right", fontsize=8, framealpha=0.9)
    ax.set_title(title or f"occupancy at z = {z * 100:.1f} cm ({s * 1000:g} mm voxels)")
    _save(fig, path)
    return fig


def plot_swept_volume(occupancy: Any, swept: Any, *, outside: Any = None, points: Any = None,
                      probability: float | None = None, ax: Any = None, path: Any = None,
                      title: str | None = None, max_points: int = 6000) -> Any:
    """The swept voxels Lambda_c of eq. 6.15 ``(K, 3)`` coloured by the map's label
    (occupied / free / unknown, Fig. 6.5's colours), with ``outside`` (M, 3), the swept
    points eq. 6.15 leaves out (the arm condition's clip), in light grey and ``points``
    (n, 3), e.g. the object cloud, in black; at most ``max_points`` of each drawn (evenly
    sub-sampled), the legend counts them all. ``probability`` goes in the title. Returns
    the figure (saved to ``path`` and closed when given)."""
    from matplotlib.lines import Line2D

    S = np.asarray(swept, dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(S)):
        raise ValidationError("swept must be finite (K, 3) points")
    lab = occupancy.labels(S) if len(S) else np.zeros(0, np.int8)
    fig, ax = _figure(ax, projection="3d")

    def thin(Q: np.ndarray) -> np.ndarray:
        return Q[:: max(1, -(-len(Q) // max_points))]

    handles = []
    if outside is not None and len(outside):
        out = np.asarray(outside, dtype=float).reshape(-1, 3)
        T = thin(out)
        ax.scatter(T[:, 0], T[:, 1], T[:, 2], s=1, color="0.8", alpha=0.4)
        handles.append(Line2D([], [], ls="", marker="o", color="0.7",
                              label=f"left out ({len(out)})"))
    for name, v in (("free", 0), ("unknown", -1), ("occupied", 1)):
        Q = S[lab == v]
        if len(Q):
            T = thin(Q)
            ax.scatter(T[:, 0], T[:, 1], T[:, 2], s=2, color=COLOURS[name],
                       alpha=0.9 if v else 0.25)
        handles.append(Line2D([], [], ls="", marker="o", color=COLOURS[name],
                              label=f"{name} ({len(Q)})"))
    if points is not None and len(points):
        T = thin(np.asarray(points, dtype=float).reshape(-1, 3))
        ax.scatter(T[:, 0], T[:, 1], T[:, 2], s=1, color="k")
        handles.append(Line2D([], [], ls="", marker="o", color="k", label="object cloud"))
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    p = "" if probability is None else f", p = {probability:.3g}"
    ax.set_title(title or f"swept volume Lambda_c (eq. 6.15): {len(S)} voxels{p}")
    _save(fig, path)
    return fig


def plot_view_sphere(poses: Any, center: Any, *, chosen: Any = None, scores: Any = None,
                     ax: Any = None, path: Any = None, title: str | None = None,
                     points: Any = None) -> Any:
    """The views ``(N, 7)`` around ``center`` on their hemispheres, each numbered, with
    its line of sight; ``chosen`` (indices, in order) are drawn large and labelled with
    their rank; ``scores`` (N,) colour the views; ``points`` (n, 3) e.g. the object
    cloud. Returns the figure (saved to ``path`` and closed when given)."""
    from scipy.spatial.transform import Rotation

    P = np.asarray(poses, dtype=float).reshape(-1, 7)
    c = np.asarray(center, dtype=float).reshape(3)
    fig, ax = _figure(ax, projection="3d")
    E = P[:, :3]
    radii = np.unique(np.round(np.linalg.norm(E - c, axis=1), 3))
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi / 2, 8))
    for r in radii:
        ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                          c[2] + r * np.cos(v), color="0.8", lw=0.4)
    axis = Rotation.from_quat(P[:, 3:]).apply([0.0, 0.0, 1.0])
    L = 0.25 * radii.min() if len(radii) else 0.1
    ax.quiver(E[:, 0], E[:, 1], E[:, 2], axis[:, 0], axis[:, 1], axis[:, 2], length=L,
              color="0.5", lw=0.6, arrow_length_ratio=0.25)
    col = "tab:blue" if scores is None else np.asarray(scores, dtype=float)
    sc = ax.scatter(E[:, 0], E[:, 1], E[:, 2], c=col, s=22, depthshade=False,
                    **({} if scores is None else {"cmap": "viridis"}))
    if scores is not None:
        fig.colorbar(sc, ax=ax, shrink=0.6, pad=0.12, label="utility")
    for i, e in enumerate(E):
        ax.text(e[0], e[1], e[2] + 0.015, str(i), fontsize=6.5, color="k")
    if chosen is not None:
        ch = [int(i) for i in chosen]
        Ec = E[ch]
        ax.plot(Ec[:, 0], Ec[:, 1], Ec[:, 2], color="tab:purple", lw=1.2)
        ax.scatter(Ec[:, 0], Ec[:, 1], Ec[:, 2], s=90, color="tab:purple", depthshade=False)
        for k, e in enumerate(Ec):
            ax.text(e[0], e[1], e[2] + 0.04, f"#{k + 1}", fontsize=9, color="tab:purple",
                    weight="bold")
    if points is not None:
        Q = np.asarray(points, dtype=float).reshape(-1, 3)
        Q = Q[:: max(1, len(Q) // 3000)]
        ax.scatter(Q[:, 0], Q[:, 1], Q[:, 2], s=1, color="tab:red", alpha=0.5)
    ax.scatter([c[0]], [c[1]], [c[2]], marker="x", color="k", s=40)
    R = radii.max() if len(radii) else 0.5
    ax.set_xlim(c[0] - R, c[0] + R)
    ax.set_ylim(c[1] - R, c[1] + R)
    ax.set_zlim(c[2] - 0.05, c[2] + R)
    ax.set_box_aspect((2 * R, 2 * R, R + 0.05))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(title or f"view set: {len(P)} views on {len(radii)} hemispheres")
    _save(fig, path)
    return fig


def plot_contact_regions(points: Any, regions: dict[str, Any], *, ax: Any = None,
                         path: Any = None, title: str | None = None,
                         max_points: int = 6000) -> Any:
    """The fused cloud ``(N, 3)`` in grey with the planned contact region of each finger
    link (``regions``: link -> point indices) in its own colour (Fig. 6.4)."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(P) == 0:
        raise ValidationError("plot_contact_regions needs a non-empty cloud")
    import matplotlib.pyplot as plt

    fig, ax = _figure(ax, projection="3d")
    sel = np.linspace(0, len(P) - 1, min(len(P), max_points)).astype(int)
    ax.scatter(*P[sel].T, s=1.5, c="0.75", linewidths=0)
    colours = plt.get_cmap("tab10")(np.arange(max(1, len(regions))) % 10)
    for (ln, idx), col in zip(regions.items(), colours, strict=False):
        Q = P[np.asarray(idx, dtype=int)]
        ax.scatter(*Q.T, s=6, color=col, label=f"{ln} ({len(Q)})", linewidths=0)
    lo, hi = P.min(axis=0), P.max(axis=0)
    c, r = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-3)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    if regions:
        ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title or "planned contact regions per finger link")
    _save(fig, path)
    return fig
