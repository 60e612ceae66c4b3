"""Per-object diagnostics of the query densities of eq. 5.15 (issue 10's question: is the
GMM's deficit in Fig. 5.9 the method or our implementation?).

For every object the grasp campaign senses it as a trial does (4 cameras, noise model of
eq. 5.26, fixed seed), builds the object model, runs Alg. 6 for each link of the WSG 50's
demonstration and fits the query density three ways: GMM with K_Q = 5 (section 5.6),
GMM with K_Q = 15 (mantra's default) and the KDE. It then measures, per link:

* ``gap_mm``: how far poses drawn from ``Q_i`` land from the Alg. 6 samples the density
  approximates (median distance from a drawn position to the nearest Alg. 6 sample
  position whose weight is at least 1% of the largest): the sampling stage of Alg. 7
  (line 10) draws the candidate link poses from ``Q_i``, so a large gap means candidates
  whose link floats off the object;
* ``heldout_ll``: the weighted median ``log Q_i`` of a fresh Alg. 6 sample set (how well
  each density generalises to samples it was not fitted on, in nats);
* ``offset_drop``: mean ``log Q_i(s) - log Q_i(s + 1 cm along the outward normal)`` over
  Alg. 6 samples: how much the density penalises a link 1 cm off the surface, the
  discrimination the ranking (eq. 5.17) and the annealing rely on.

It also checks the EM itself: on the positions of the resampled Alg. 6 samples, the mean
log-likelihood our ``GMMDensity(pose=False)`` reaches against scikit-learn's
``GaussianMixture`` with the same K (full covariances, same data).

Writes a CSV and, when a campaign store is given, a per-object table joined with the
success rates of the store, and a figure::

    python scripts/query_density_diagnostics.py --store results/fig5_9/fig5_9.sqlite \\
        --out results/fig5_9/query_density_diagnostics

(the committed output, ``results/fig5_9_link_frame/query_density_diagnostics``, was made
on the link-frame store before commit 1505d25)
"""

from __future__ import annotations

import argparse
import csv
import json
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from mantra import registry
from mantra.eval.grasp_trial import DEFAULTS
from mantra.grasp.contact_model import as_object_model, make_density
from mantra.grasp.pipeline import learnt_model
from mantra.grasp.query_density import fit_query_densities, sample_link_poses
from mantra.objects import get_object, load_manifest
from mantra.vision.sensing import sense_object

METHODS = {"gmm": ("gmm", {"n_components": 5}), "gmm_kq15": ("gmm", {"n_components": 15}),
           "kde": ("kde", None)}


def sense(object_id: str, seed: int, manifest: str | None) -> Any:
    spec = get_object(object_id, manifest)
    backend = registry.create("backend", "pybullet", {})
    try:
        backend.reset()
        oid = backend.load_object(spec)
        cloud = sense_object(backend, oid, noise=True, rng=np.random.default_rng(seed),
                             distance=DEFAULTS["camera_distance"],
                             height=DEFAULTS["camera_height"], n_views=DEFAULTS["n_views"])
    finally:
        backend.close()
    return cloud


def em_check(S: np.ndarray, w: np.ndarray, k: int, rng: np.random.Generator) -> tuple[float, float]:
    """Mean log-likelihood of ours vs scikit-learn on the positions of a resampled set."""
    from sklearn.mixture import GaussianMixture

    idx = rng.choice(len(S), size=len(S), p=w / w.sum())
    X = S[idx, :3] + rng.normal(scale=1e-4, size=(len(S), 3))  # break exact duplicates
    ours = make_density("gmm", {"n_components": k, "pose": False, "max_iter": 200,
                                "n_init": 3, "random_state": 0}).fit(X)
    sk = GaussianMixture(k, covariance_type="full", max_iter=200, n_init=3,
                         reg_covar=1e-6, random_state=0).fit(X)
    return float(np.mean(ours.score_samples(X))), float(sk.score(X))


def diagnose(object_id: str, seed: int, manifest: str | None) -> list[dict[str, Any]]:
    cloud = sense(object_id, seed, manifest)
    om = as_object_model(cloud, radius=0.01)
    pts = np.asarray(om.points)
    normals = np.asarray(om.normals)
    surf = cKDTree(pts)
    rows = []
    for method, (density, params) in METHODS.items():
        model = learnt_model("wsg50_box", density, None)
        rng = np.random.default_rng(seed)
        qm = fit_query_densities(model, om, n_samples=300, rng=rng, params=params)
        for link, q in qm.densities.items():
            S, w = qm.samples[link], qm.weights[link]
            sup = S[w >= 0.01 * w.max()]
            drawn = q.sample(500, rng)
            gap = cKDTree(sup[:, :3]).query(drawn[:, :3])[0]
            T, wt = sample_link_poses(model.contact_models[link], om, 300, rng)
            ll = q.score_samples(T)
            # the outward normal at each sample's nearest object point
            nn = surf.query(T[:, :3])[1]
            off = T.copy()
            off[:, :3] += 0.01 * normals[nn]
            drop = ll - q.score_samples(off)
            ours, sk = em_check(S, w, 5 if method == "gmm" else 15, rng) \
                if density == "gmm" else (float("nan"), float("nan"))
            rows.append({
                "object": object_id, "method": method, "link": link,
                "gap_mm": 1e3 * float(np.median(gap)),
                "heldout_ll": weighted_median(ll, wt),
                "offset_drop": float(np.average(np.clip(drop, -1e4, 1e4), weights=wt)),
                "em_ours_ll": ours, "em_sklearn_ll": sk,
            })
    return rows


def weighted_median(x: np.ndarray, w: np.ndarray) -> float:
    order = np.argsort(x)
    c = np.cumsum(w[order])
    return float(x[order][np.searchsorted(c, 0.5 * c[-1])])


def success_by_object(store: str) -> dict[tuple[str, str, str], float]:
    con = sqlite3.connect(store)
    out = {}
    for m, c, o, s in con.execute(
            "select method, condition, object, avg(success) from trials group by 1, 2, 3"):
        out[(m, c, o)] = float(s)
    con.close()
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default=None, help="campaign store to join success rates from")
    ap.add_argument("--manifest", default=None, help="object manifest (default: built-in)")
    ap.add_argument("--limit", type=int, default=60)
    ap.add_argument("--seed", type=int, default=2019)
    ap.add_argument("--out", default="runs/query_density_diagnostics")
    ap.add_argument("--join-only", action="store_true",
                    help="reuse OUT/per_link.csv, only join it with --store again")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ids = [o.id for o in load_manifest(args.manifest)][: args.limit]
    rows: list[dict[str, Any]] = []
    if args.join_only:
        with open(out / "per_link.csv", newline="") as f:
            rows = [{k: (v if k in ("object", "method", "link") else float(v))
                     for k, v in r.items()} for r in csv.DictReader(f)]
        ids = [i for i in ids if any(r["object"] == i for r in rows)]
    else:
        for i, oid in enumerate(ids):
            rows.extend(diagnose(oid, args.seed, args.manifest))
            print(f"[{i + 1}/{len(ids)}] {oid}", flush=True)
        with open(out / "per_link.csv", "w", newline="") as f:
            wr = csv.DictWriter(f, fieldnames=list(rows[0]))
            wr.writeheader()
            wr.writerows(rows)
    # per object and method: mean over links
    per: dict[tuple[str, str], dict[str, float]] = {}
    for r in rows:
        d = per.setdefault((r["object"], r["method"]), {})
        for k in ("gap_mm", "heldout_ll", "offset_drop", "em_ours_ll",
                  "em_sklearn_ll"):
            d.setdefault(k, []).append(r[k])  # type: ignore[attr-defined]
    summary = {key: {k: float(np.mean(v)) for k, v in d.items()} for key, d in per.items()}
    succ = success_by_object(args.store) if args.store else {}
    table = []
    for oid in ids:
        row: dict[str, Any] = {"object": oid}
        for m in METHODS:
            for k, v in summary[(oid, m)].items():
                row[f"{m}.{k}"] = v
            for c in ("noise_opt", "noise_no_opt", "clean_opt", "clean_no_opt"):
                if (m, c, oid) in succ:
                    row[f"{m}.{c}"] = succ[(m, c, oid)]
        table.append(row)
    with open(out / "per_object.csv", "w", newline="") as f:
        keys = sorted({k for r in table for k in r}, key=lambda k: (k != "object", k))
        wr = csv.DictWriter(f, fieldnames=keys)
        wr.writeheader()
        wr.writerows(table)
    means = {m: {k: float(np.mean(v)) if np.all(np.isfinite(v)) else None
                 for k in summary[(ids[0], m)]
                 for v in [np.array([summary[(o, m)][k] for o in ids])]} for m in METHODS}
    (out / "summary.json").write_text(json.dumps(means, indent=2))
    print(json.dumps(means, indent=2))
    if succ:
        plot(table, out / "gap_vs_success.png")


def plot(table: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for m, colour in (("gmm", "tab:blue"), ("gmm_kq15", "tab:green"), ("kde", "tab:orange")):
        g = [r[f"{m}.gap_mm"] for r in table if f"{m}.noise_opt" in r]
        s = [100 * r[f"{m}.noise_opt"] for r in table if f"{m}.noise_opt" in r]
        axes[0].scatter(g, s, s=14, alpha=0.7, c=colour, label=m)
    axes[0].set_xlabel("median distance of poses drawn from Q_i to Alg. 6 samples (mm)")
    axes[0].set_ylabel("success, noise + optimisation (%)")
    axes[0].set_xscale("log")
    axes[0].legend()
    d = [r["gmm.gap_mm"] for r in table if "gmm.noise_opt" in r and "kde.noise_opt" in r]
    diff = [100 * (r["gmm.noise_opt"] - r["kde.noise_opt"]) for r in table
            if "gmm.noise_opt" in r and "kde.noise_opt" in r]
    axes[1].scatter(d, diff, s=14, c="tab:blue")
    axes[1].axhline(0, c="k", lw=0.5)
    axes[1].set_xlabel("GMM (K_Q = 5) gap (mm)")
    axes[1].set_ylabel("GMM - KDE success, noise + opt (points)")
    fig.suptitle("Query densities per object (eq. 5.15): where drawn link poses land")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
