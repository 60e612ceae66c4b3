"""Benchmark ``density``: GMM/KDE scoring and object-model features vs their peers.

Peers run side by side in this process: scikit-learn ``GaussianMixture.score_samples``
with the identical parameters (fed the tangent coordinates, so it does less work than
``gmm``), scipy ``gaussian_kde``, Open3D's normal estimation (normals only, same radius)
and a scipy ``cKDTree`` + numpy ``eigh`` implementation of the same two PCA passes.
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
from mantra.geometry.features import estimate_features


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


def scipy_features(points: np.ndarray, radius: float) -> np.ndarray:
    """Peer: normals + PCL-style curvature with cKDTree ball queries and batched eigh."""
    tree = cKDTree(points)
    nb = tree.query_ball_point(points, radius, workers=1)
    counts = np.fromiter((len(x) for x in nb), dtype=np.int64, count=len(nb))
    idx = np.concatenate([np.asarray(x, dtype=np.int64) for x in nb])
    owner = np.repeat(np.arange(len(points)), counts)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])

    def cov(vals: np.ndarray) -> np.ndarray:
        m = np.add.reduceat(vals, starts, axis=0) / counts[:, None]
        outer = vals[:, :, None] * vals[:, None, :]
        return np.add.reduceat(outer, starts, axis=0) / counts[:, None, None] - (
            m[:, :, None] * m[:, None, :])

    d = points[idx] - points[owner]
    _, vec = np.linalg.eigh(cov(d))
    n = vec[:, :, 0]
    n[np.einsum("ij,ij->i", n, points - points.mean(0)) < 0] *= -1
    nj = n[idx]
    proj = nj - np.einsum("ij,ij->i", nj, n[owner])[:, None] * n[owner]
    lam, _ = np.linalg.eigh(cov(proj))
    return lam[:, ::-1][:, :2]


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
    out["gmm_score_1000_s"] = best_time(lambda: gmm.score_samples(Q), rep, 20)
    out["sklearn_score_1000_s"] = best_time(lambda: sk.score_samples(T), rep, 5)
    out["gmm_vs_sklearn_speedup"] = out["sklearn_score_1000_s"] / out["gmm_score_1000_s"]
    q1 = Q[:1].copy()
    out["gmm_call_overhead_s"] = best_time(lambda: gmm.score_samples(q1), rep, 200)

    # -- kde (2000 kernels) vs scipy gaussian_kde on 1000 queries --------------------
    kde = KDEDensity().fit(X)
    skde = gaussian_kde(gmm._tangent(X)[0].T)
    out["kde_score_1000_s"] = best_time(lambda: kde.score_samples(Q), rep, 1)
    out["scipy_kde_score_1000_s"] = best_time(lambda: skde.logpdf(T.T), rep, 1)
    out["gmm_vs_kde_speedup"] = out["kde_score_1000_s"] / out["gmm_score_1000_s"]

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
    estimate_features(P[:2000], radius=0.05)  # numba compile / cache load
    out["features_307k_s"] = best_time(lambda: estimate_features(P, radius=radius), 3, 1)
    try:
        import open3d as o3d

        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(P))
        param = o3d.geometry.KDTreeSearchParamRadius(radius)
        out["open3d_normals_307k_s"] = best_time(lambda: pc.estimate_normals(param), 3, 1)
        out["features_vs_open3d_ratio"] = out["features_307k_s"] / out["open3d_normals_307k_s"]
    except ImportError:  # pragma: no cover - open3d is in the vision extra
        pass
    Ps = P if quick else P[rng.choice(len(P), 30000, replace=False)]
    # the scipy peer is timed on a 30k subsample (memory) at the same neighbour count
    # (radius scaled by sqrt(307k/30k)) and scaled linearly to the full cloud
    scale = len(P) / len(Ps)
    rs = radius * np.sqrt(scale)
    out["scipy_features_307k_s"] = best_time(lambda: scipy_features(Ps, rs), 1, 1) * scale
    out["features_vs_scipy_speedup"] = out["scipy_features_307k_s"] / out["features_307k_s"]
    return out
