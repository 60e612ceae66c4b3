"""Figures of the glove accuracy report (thesis Fig. 5.7; matplotlib, imported lazily).

- ``trajectory.png``: ground-truth motor angle and the raw estimate over time steps
  (Fig. 5.7), the whole run and one flexion;
- ``bland_altman.png``: Bland-Altman plots of the raw and calibrated mappings;
- ``angle_vs_estimate.png``: estimate against ground truth;
- ``error_by_range.png``: bias and SD of the differences per 10-deg range.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

_RAW, _CAL, _TRUTH = "#d95f02", "#1b9e77", "#333333"


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def plot_trajectory(path: Path, series: dict[str, np.ndarray], dpi: int = 110) -> Path:
    """Fig. 5.7: truth and raw estimate over time steps (whole run, and flexion 0)."""
    plt = _plt()
    truth, raw, flex = series["truth"], series["raw"], series["flexion"]
    steps = np.arange(truth.size)
    finite = np.concatenate([truth, raw, series["calibrated"]])
    lo, hi = float(finite.min()), float(finite.max())
    ylim = (min(-5.0, lo - 5.0), hi + 0.22 * (hi - min(lo, 0.0)))  # room for the legend
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.2), gridspec_kw={"height_ratios": [1.3, 1]})
    ax = axes[0]
    ax.plot(steps, truth, color=_TRUTH, lw=1.2, label="ground truth (motor)")
    ax.plot(steps, raw, color=_RAW, lw=0.8, alpha=0.85, label=r"$\theta_{raw}$ (eq. 5.24)")
    ax.set(xlabel="time step (100 Hz)", ylabel="angle (deg)",
           title=f"Bench trajectory: {np.unique(flex).size} flexions, {truth.size} readings")
    ax.legend(loc="upper center", fontsize=8, ncol=2, framealpha=0.95)
    ax.set_ylim(*ylim)
    m = flex == flex[0]
    ax = axes[1]
    ax.plot(steps[m], truth[m], color=_TRUTH, lw=1.4, label="ground truth")
    ax.plot(steps[m], raw[m], color=_RAW, lw=1.0, label=r"$\theta_{raw}$")
    ax.plot(steps[m], series["calibrated"][m], color=_CAL, lw=1.0,
            label=r"$\theta_{calibrated}$ (eq. 5.25)")
    ax.set(xlabel="time step (100 Hz)", ylabel="angle (deg)", title="First flexion")
    ax.set_ylim(*ylim)
    ax.legend(loc="upper center", fontsize=8, ncol=3, framealpha=0.95)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _ba_panel(ax: Any, est: np.ndarray, truth: np.ndarray, agreement: dict[str, float],
              color: str, title: str) -> None:
    mean = 0.5 * (est + truth)
    diff = est - truth
    ax.scatter(mean, diff, s=3, alpha=0.25, color=color, edgecolors="none")
    b, lo, hi = agreement["bias"], agreement["loa_low"], agreement["loa_high"]
    ax.axhline(0.0, color="#999999", lw=0.8)
    ax.axhline(b, color="k", lw=1.2)
    for v in (lo, hi):
        ax.axhline(v, color="k", lw=1.0, ls="--")
    for v, name in ((b, "bias"), (lo, "-1.96 SD"), (hi, "+1.96 SD")):
        ax.annotate(f"{name}: {v:.2f}", xy=(1.0, v), xycoords=("axes fraction", "data"),
                    xytext=(-4, 3), textcoords="offset points", ha="right", fontsize=8,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                          "alpha": 0.85})
    ax.set(title=title, xlabel="mean of estimate and ground truth (deg)")


def plot_bland_altman(path: Path, series: dict[str, np.ndarray], result: dict[str, Any],
                      dpi: int = 110) -> Path:
    """Bland-Altman plots, raw and calibrated side by side on one difference axis."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True)
    t = series["truth"]
    _ba_panel(axes[0], series["raw"], t, result["raw"]["agreement"], _RAW,
              "Raw mapping (eq. 5.24)")
    _ba_panel(axes[1], series["calibrated"], t, result["calibrated"]["agreement"], _CAL,
              "Calibrated mapping (eq. 5.25)")
    axes[0].set_ylabel("estimate - ground truth (deg)")
    fig.suptitle("Bland-Altman agreement with the motor angle (dashed: 95% limits)",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_angle_vs_estimate(path: Path, series: dict[str, np.ndarray], dpi: int = 110) -> Path:
    """Estimate against ground truth, both mappings, with the identity line."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), sharex=True, sharey=True)
    t = series["truth"]
    for ax, key, color, title in ((axes[0], "raw", _RAW, "Raw (eq. 5.24)"),
                                  (axes[1], "calibrated", _CAL, "Calibrated (eq. 5.25)")):
        ax.scatter(t, series[key], s=3, alpha=0.25, color=color, edgecolors="none")
        ax.plot([0, 90], [0, 90], color="k", lw=0.9, ls="--", label="identity")
        ax.set(title=title, xlabel="ground-truth angle (deg)", aspect="equal")
        ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("estimated angle (deg)")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_error_by_range(path: Path, result: dict[str, Any], dpi: int = 110) -> Path:
    """Bias (bars) +- SD (whiskers) and MAE (markers) per angle range."""
    plt = _plt()
    raw, cal = result["raw"]["by_range"], result["calibrated"]["by_range"]
    labels = [f"{r['low']:g}-{r['high']:g}" for r in raw]
    x = np.arange(len(labels))
    w = 0.38
    fig, ax = plt.subplots(figsize=(10, 4.4))
    for off, rows, color, name in ((-w / 2, raw, _RAW, "raw"), (w / 2, cal, _CAL, "calibrated")):
        bias = np.array([r["bias"] for r in rows])
        sd = np.array([r["sd"] for r in rows])
        ax.bar(x + off, bias, w, yerr=sd, color=color, alpha=0.8, capsize=3,
               label=f"{name}: bias +- SD")
        ax.plot(x + off, [r["mae"] for r in rows], "o", color="k", ms=4,
                mfc=color, label=f"{name}: mean |error|")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, labels)
    ax.set(xlabel="ground-truth angle range (deg)", ylabel="estimate - ground truth (deg)",
           title="Error by angle range")
    ax.legend(fontsize=8, ncol=2, loc="lower right")
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def write_figures(out: Path, result: dict[str, Any]) -> list[Path]:
    """All four figures of the report into ``out``."""
    s = result["series"]
    return [plot_trajectory(out / "trajectory.png", s),
            plot_bland_altman(out / "bland_altman.png", s, result),
            plot_angle_vs_estimate(out / "angle_vs_estimate.png", s),
            plot_error_by_range(out / "error_by_range.png", result)]
