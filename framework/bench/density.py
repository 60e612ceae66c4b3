"""Benchmark ``density``: GMM/KDE scoring and object-model features vs their peers.

Peers run side by side in this process, on the same data with the same repeat count
(best-of-k for both):

* ``gmm_score_1000_s`` vs ``sklearn_score_1000_s``: a global-chart GMM (contact-model
  data, K = 20) against scikit-learn ``GaussianMixture.score_samples`` with the identical
  parameters (fed the tangent coordinates, so it does less work than ``gmm``);
* ``gmm_vs_kde_speedup``: the query densities synthesis actually scores (Alg. 6 on a
  cylinder, rotations over SO(3): the GMM's per-component-chart path, K_Q = 5 as in
  section 5.6, ``gmm_kq15_...`` for mantra's default K_Q = 15; the KDE with its query
  kernels), on the same 1,000 link poses; ``gmm_global_vs_kde_speedup`` is the global-chart
  GMM above against a 2,000-kernel KDE (contact-model scoring);
* ``normals_vs_open3d_ratio``: our normals alone against Open3D's ``estimate_normals``
  (same cloud, same radius); ``features_vs_scipy_speedup``: normals + curvatures against a
  scipy ``cKDTree`` + numpy ``eigh`` implementation of the same two PCA passes, both on
  the full 307k-point cloud (the peer processes it in blocks to bound its memory).
"""

from __future__ import annotations

import os
import tempfile
import warnings

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation
from scipy.stats import gaussian_kde

from mantra import registry
from mantra.bench import best_time
from mantra.geometry.features import estimate_features, estimate_normals
from mantra.geometry.primitives import cylinder_cloud
from mantra.grasp.contact_model import as_object_model, learn
from mantra.grasp.demonstration import bundled_demo
from mantra.grasp.query_density import fit_query_densities


def depth_image_cloud(width: int = 640, height: int = 480, fov_deg: float = 60.0
                      ) -> np.ndarray:
    """A ``(width*height, 3)`` cloud: one ray per pixel of a camera 1 m above a table
    (plane ``z=0``) holding two spheres, intersected analytically (dense, like a depth
    image of a tabletop scene; ~1.8 mm pixel footprint)."""
    f = 0.5 * width / np.tan(np.radians(fov_deg) / 2)
    u, v = np.meshgrid(np.arange(width) - width / 2 + 0.5, np.arange(height) - height / 2 + 0.5)
    d = np.stack([u / f, v / f, -np.ones_like(u)], axis=-1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.array([0.0, 0.0, 1.0])
    t = -o[2] / d[:, 2]  # table plane
    for c, r in ((np.array([0.0, 0.0, 0.15]), 0.15), (np.array([0.3, 0.1, 0.06]), 0.06)):
        oc = o - c
        b = d @ oc
        disc = b * b - (oc @ oc - r * r)
        hit = disc > 0
        th = -b - np.sqrt(np.where(hit, disc, 0.0))
        t = np.where(hit & (th > 0) & (th < t), th, t)
    return o + t[:, None] * d


def scipy_features(points: np.ndarray, radius: float, block: int = 20000) -> np.ndarray:
    """Peer: normals + PCL-style curvature with cKDTree ball queries and batched eigh,
    ``block`` points at a time (the neighbour lists of a whole 307k cloud do not fit in
    memory as one array)."""
    tree = cKDTree(points)
    n = len(points)
    centroid = points.mean(0)

    def neighbours(lo: int, hi: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        nb = tree.query_ball_point(points[lo:hi], radius, workers=1)
        counts = np.fromiter((len(x) for x in nb), dtype=np.int64, count=len(nb))
        idx = np.concatenate([np.asarray(x, dtype=np.int64) for x in nb])
        owner = np.repeat(np.arange(lo, hi), counts)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        return idx, owner, starts, counts

    def cov(vals: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
        m = np.add.reduceat(vals, starts, axis=0) / counts[:, None]
        outer = vals[:, :, None] * vals[:, None, :]
        return np.add.reduceat(outer, starts, axis=0) / counts[:, None, None] - (
            m[:, :, None] * m[:, None, :])

    normals = np.empty((n, 3))
    for lo in range(0, n, block):  # pass 1: normals
        hi = min(n, lo + block)
        idx, owner, starts, counts = neighbours(lo, hi)
        _, vec = np.linalg.eigh(cov(points[idx] - points[owner], starts, counts))
        nb_ = vec[:, :, 0]
        nb_[np.einsum("ij,ij->i", nb_, points[lo:hi] - centroid) < 0] *= -1
        normals[lo:hi] = nb_
    curv = np.empty((n, 2))
    for lo in range(0, n, block):  # pass 2: curvatures of the projected normals
        hi = min(n, lo + block)
        idx, owner, starts, counts = neighbours(lo, hi)
        nj, no = normals[idx], normals[owner]
        proj = nj - np.einsum("ij,ij->i", nj, no)[:, None] * no
        lam, _ = np.linalg.eigh(cov(proj, starts, counts))
        curv[lo:hi] = lam[:, ::-1][:, :2]
    return curv


def _query_densities(density: str, n_components: int | None = None):
    """The query densities synthesis fits (Alg. 6, eq. 5.15) for the WSG 50 box
    demonstration on a cylinder: ``(QueryModel, link)``."""

    P, N = cylinder_cloud(0.03, 0.15, n=3000, rng=7)
    om = as_object_model(P, normals=N)
    model = learn(bundled_demo("wsg50_box"), density)
    params = None if n_components is None else {"n_components": n_components}
    q = fit_query_densities(model, om, 300, 0, params)
    return q, q.links[0]


def _contact_data(n: int, n_features: int, rng: np.random.Generator) -> np.ndarray:
    p = rng.normal(0.0, 0.02, (n, 3))
    q = Rotation.from_rotvec(rng.normal(0.0, 0.3, (n, 3))).as_quat()
    r = rng.normal(10.0, 3.0, (n, n_features))
    return np.concatenate([p, q, r], axis=1)


def _file_bytes(model) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "model.npz")
        model.save(path)
        return os.path.getsize(path)


def run(quick: bool = False) -> dict[str, float]:
    """Measure; ``quick`` shrinks the clouds/sets (to prove the benchmark runs)."""
    from sklearn.mixture import GaussianMixture  # the peer; scikit-learn is an extra

    GMMDensity = registry.get("density", "gmm")
    KDEDensity = registry.get("density", "kde")
    rng = np.random.default_rng(0)
    rep = 3 if quick else 7
    out: dict[str, float] = {}

    # -- gmm vs sklearn: K=20, tangent dimension 8 (pose + 2 features) ----------------
    X = _contact_data(2000, 2, rng)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gmm = GMMDensity(n_components=20, max_iter=30, random_state=0,
                         rotation_chart="global").fit(X)
    Q = _contact_data(1000, 2, rng)
    sk = GaussianMixture(n_components=20, covariance_type="full")
    sk.weights_, sk.means_, sk.covariances_ = gmm.weights_, gmm.means_, gmm.covariances_
    sk.precisions_cholesky_ = gmm._prec_chol
    T, log_jac = gmm._tangent(Q)
    assert np.allclose(sk.score_samples(T) - log_jac, gmm.score_samples(Q), atol=1e-8)
    # every scoring figure: best of `rep` repeats of `num` calls, the same for all sides
    num = 5
    out["gmm_score_1000_s"] = best_time(lambda: gmm.score_samples(Q), rep, num)
    out["sklearn_score_1000_s"] = best_time(lambda: sk.score_samples(T), rep, num)
    out["gmm_vs_sklearn_speedup"] = out["sklearn_score_1000_s"] / out["gmm_score_1000_s"]
    q1 = Q[:1].copy()
    out["gmm_call_overhead_s"] = best_time(lambda: gmm.score_samples(q1), rep, 200)

    # -- kde (2000 kernels) vs scipy gaussian_kde on 1000 queries --------------------
    kde = KDEDensity().fit(X)
    skde = gaussian_kde(gmm._tangent(X)[0].T)
    out["kde_score_1000_s"] = best_time(lambda: kde.score_samples(Q), rep, num)
    out["scipy_kde_score_1000_s"] = best_time(lambda: skde.logpdf(T.T), rep, num)
    out["gmm_global_vs_kde_speedup"] = out["kde_score_1000_s"] / out["gmm_score_1000_s"]

    # -- the query densities synthesis scores: GMM (per-component charts) vs KDE -------
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        qg, link = _query_densities("gmm", 5)
        qg15, _ = _query_densities("gmm", 15)
        qk, _ = _query_densities("kde")
    dg, dg15, dk = qg.densities[link], qg15.densities[link], qk.densities[link]
    assert not dg._global, "query densities over SO(3) use per-component charts"
    S = dg.sample(1000, np.random.default_rng(3))  # the same 1,000 link poses for all
    out["gmm_query_score_1000_s"] = best_time(lambda: dg.score_samples(S), rep, num)
    out["gmm_kq15_query_score_1000_s"] = best_time(lambda: dg15.score_samples(S), rep, num)
    out["kde_query_score_1000_s"] = best_time(lambda: dk.score_samples(S), rep, num)
    out["kde_query_kernels"] = float(len(qk.samples[link]))
    out["gmm_vs_kde_speedup"] = out["kde_query_score_1000_s"] / out["gmm_query_score_1000_s"]
    out["gmm_kq15_vs_kde_speedup"] = (out["kde_query_score_1000_s"]
                                      / out["gmm_kq15_query_score_1000_s"])

    # -- model size on disk: 500-point contact model ---------------------------------
    C = _contact_data(500, 2, rng)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out["gmm_model_bytes"] = float(_file_bytes(
            GMMDensity(n_components=5, random_state=0).fit(C)))
    out["kde_model_bytes"] = float(_file_bytes(KDEDensity().fit(C)))

    # -- object-model features on a 307k cloud vs Open3D normals and scipy ------------
    P = depth_image_cloud()
    if quick:
        P = P[rng.choice(len(P), 20000, replace=False)]
    radius = 0.01 if not quick else 0.02
    frep = 1 if quick else 3  # the same for every side
    estimate_features(P[:2000], radius=0.05)  # numba compile / cache load
    out["features_307k_s"] = best_time(lambda: estimate_features(P, radius=radius), frep, 1)
    out["normals_307k_s"] = best_time(lambda: estimate_normals(P, radius=radius), frep, 1)
    try:
        import open3d as o3d

        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(P))
        param = o3d.geometry.KDTreeSearchParamRadius(radius)
        out["open3d_normals_307k_s"] = best_time(lambda: pc.estimate_normals(param), frep, 1)
        out["normals_vs_open3d_ratio"] = out["normals_307k_s"] / out["open3d_normals_307k_s"]
    except ImportError:  # pragma: no cover - open3d is in the vision extra
        pass
    out["scipy_features_307k_s"] = best_time(lambda: scipy_features(P, radius), frep, 1)
    out["features_vs_scipy_speedup"] = out["scipy_features_307k_s"] / out["features_307k_s"]
    return out
