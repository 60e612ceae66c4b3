"""The figure of an online grasping episode: the object's path and the grasp's rank."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mantra.figures import save_figure


def plot_episode(path: str | Path, res: Any, title: str = "") -> Path:
    """Write a PNG: left, the object's path on the table (refreshes marked); right, the
    rank of the executed (or final top) grasp in the queue per update and the count of
    updates the top grasp has stayed on top (the 10-update rule)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    P = np.asarray(res.object_path)
    if len(P):
        a.plot(P[:, 0] * 100, P[:, 1] * 100, "-", color="0.5", lw=1, label="object path")
        r = np.asarray(res.refreshed, dtype=bool)[: len(P)]
        a.plot(P[r, 0] * 100, P[r, 1] * 100, "o", ms=4, color="tab:orange",
               label=f"model refresh ({int(r.sum())})")
        a.plot(P[0, 0] * 100, P[0, 1] * 100, "s", color="tab:green", label="start")
        a.plot(P[-1, 0] * 100, P[-1, 1] * 100, "*", ms=12, color="tab:red",
               label="grasp executed" if res.converged else "end")
    tr = (getattr(res, "moving", None) or {}).get("trace")
    if tr and tr.get("true_origins"):
        # a moving execution: where the object was at each camera frame of the reach and
        # close, and where the tracker predicted it (both the object's origin, as the path)
        T = np.asarray(tr["true_origins"]) * 100
        E = np.asarray(tr["predicted_origins"]) * 100
        a.plot(T[:, 0], T[:, 1], ".-", color="tab:green", ms=4, lw=1,
               label="object during execution (true)")
        a.plot(E[:, 0], E[:, 1], "+", color="tab:blue", ms=7,
               label=f"tracked ({int(sum(tr['frames_used']))}/{len(E)} frames used)")
        err = 100 * float(res.moving["tracking_error"])
        a.set_title(f"object on the table; tracking error at contact {err:.2f} cm")
    if res.grasp is not None:
        w = np.asarray(res.grasp.wrist_pose)
        a.plot(w[0] * 100, w[1] * 100, "x", ms=10, color="k",
               label="wrist (planned)" if tr else "wrist (executed)")
    if tr and tr.get("wrist_at_contact"):
        w = np.asarray(tr["wrist_at_contact"])
        a.plot(w[0] * 100, w[1] * 100, "x", ms=10, color="tab:red", label="wrist at contact")
    a.set_xlabel("x (cm)")
    a.set_ylabel("y (cm)")
    a.set_aspect("equal", adjustable="datalim")
    a.legend(fontsize=8, loc="best")
    if not a.get_title():
        a.set_title("object on the table")
    u = np.arange(len(res.rank_history))
    rk = np.asarray(res.rank_history, dtype=float)
    rk[rk < 0] = np.nan
    b.plot(u, rk, ".-", color="tab:blue", label="rank of the executed grasp (0 = top)")
    b.plot(u, res.top_counts, "-", color="tab:purple", alpha=0.7,
           label="updates the current top has stayed on top")
    b.axhline(10, ls="--", color="0.6", lw=0.8)
    b.set_xlabel("update (camera frame)")
    b.set_ylabel("rank / count")
    b.legend(fontsize=8, loc="upper left")
    outcome = ("lifted" if res.success else "failed") if res.converged else "no convergence"
    # n_refreshes also counts the alignment on the frame after the release (no update)
    extra = res.n_refreshes - int(np.asarray(res.refreshed, dtype=bool).sum())
    note = f" (+{extra} at release)" if extra > 0 else ""
    b.set_title(f"queue: {res.n_updates} updates, {res.n_refreshes - max(extra, 0)} "
                f"refreshes{note}; {outcome}")
    fig.suptitle(f"online grasp synthesis (Alg. 8) {title}")
    fig.tight_layout()
    return save_figure(fig, path)
