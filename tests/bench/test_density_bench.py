"""Helpers of the density benchmark (the quick run itself is in tests/test_benchmarks.py)."""

from __future__ import annotations


def test_depth_image_cloud_shape():
    import numpy as np

    from mantra.bench.density import depth_image_cloud

    P = depth_image_cloud(64, 48)
    assert P.shape == (64 * 48, 3) and np.all(np.isfinite(P)) and P[:, 2].min() >= -1e-12
