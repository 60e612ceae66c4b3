"""The density benchmark runs (quick mode) and reports exactly its metrics (no timing asserts)."""

from __future__ import annotations

import math

import pytest

EXPECTED = {
    "gmm_score_1000_s", "sklearn_score_1000_s", "gmm_vs_sklearn_speedup", "gmm_call_overhead_s",
    "kde_score_1000_s", "scipy_kde_score_1000_s",
    "gmm_vs_kde_speedup", "features_307k_s", "open3d_normals_307k_s",
    "features_vs_open3d_ratio", "gmm_model_bytes", "kde_model_bytes", "scipy_features_307k_s",
    "features_vs_scipy_speedup",
}


@pytest.mark.slow
def test_density_bench_quick_reports_its_metrics():
    pytest.importorskip("sklearn")
    pytest.importorskip("open3d")
    from mantra.bench import density

    m = density.run(quick=True)
    assert set(m) == EXPECTED
    assert all(isinstance(v, float) and math.isfinite(v) and v > 0 for v in m.values())
    assert m["gmm_model_bytes"] < 10_000  # a GMM contact model is a few kilobytes


def test_depth_image_cloud_shape():
    import numpy as np

    from mantra.bench.density import depth_image_cloud

    P = depth_image_cloud(64, 48)
    assert P.shape == (64 * 48, 3) and np.all(np.isfinite(P)) and P[:, 2].min() >= -1e-12
