"""Tests of the ``kde`` density: conformance suite plus quality and oracle checks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate
from scipy.special import ive

import mantra
from mantra.geometry.so3 import chart_exp
from mantra.plugins.densities.gmm import GMMDensity
from mantra.plugins.densities.kde import KDEDensity, log_vmf_antipodal, sample_vmf_s3
from mantra.testing import parametrize_with_checks
from mantra.testing.density_checks import synthetic_contacts


@parametrize_with_checks([KDEDensity])
def test_conformance(component, check):
    check(component)


def test_registered():
    assert mantra.registry.get("density", "kde") is KDEDensity


@pytest.mark.parametrize("d", [1, 2])
def test_euclidean_matches_scipy_gaussian_kde(d):
    from scipy.stats import gaussian_kde

    rng = np.random.default_rng(d)
    X = np.concatenate([rng.normal(-2, 0.5, (150, d)), rng.normal(1, 1.0, (100, d))])
    # whiten so scipy's kernel covariance (data covariance x factor^2) is isotropic
    X = (X - X.mean(0)) @ np.linalg.inv(np.linalg.cholesky(np.cov(X.T).reshape(d, d))).T
    ref = gaussian_kde(X.T)
    bw = np.sqrt(ref.covariance[0, 0])  # scipy's kernel covariance includes factor^2
    np.testing.assert_allclose(ref.covariance, bw**2 * np.eye(d), atol=1e-9)
    k = KDEDensity(pose=False, feature_bandwidth=float(bw)).fit(X)
    Q = rng.normal(0, 2, (40, d))
    np.testing.assert_allclose(k.score_samples(Q), ref.logpdf(Q.T), rtol=1e-9, atol=1e-9)


def test_weighted_kernels_match_scipy():
    from scipy.stats import gaussian_kde

    rng = np.random.default_rng(0)
    X = rng.normal(size=(100, 1))
    w = rng.uniform(0.1, 1, 100)
    ref = gaussian_kde(X.T, weights=w, bw_method=0.3)
    k = KDEDensity(pose=False, feature_bandwidth=float(np.sqrt(ref.covariance[0, 0]))).fit(
        X, sample_weight=w)
    Q = np.linspace(-3, 3, 11)[:, None]
    np.testing.assert_allclose(k.score_samples(Q), ref.logpdf(Q.T), rtol=1e-9)


def test_vmf_kernel_normalised_on_so3():
    # integrate the antipodal kernel over the hemisphere in geodesic polar coordinates:
    # the kernel depends on the angle t from mu only; dS = 4 pi sin^2 t dt, t in [0, pi/2]
    for kappa in (0.5, 5.0, 80.0):
        def f(t, k=kappa):
            return np.exp(log_vmf_antipodal(np.array([np.cos(t)]), k))[0] \
                    * 4 * np.pi * np.sin(t) ** 2
        val, _ = integrate.quad(f, 0, np.pi / 2, points=[0.05])
        assert abs(val - 1) < 1e-6, (kappa, val)
    assert abs(ive(1, 3.0)) > 0


def test_vmf_sampler_matches_density():
    # E[mu.q] under vMF on S^3 is I_2(kappa) / I_1(kappa)
    g = np.random.default_rng(0)
    mu = chart_exp(np.array([[0.2, -0.1, 0.3]]))
    for kappa in (2.0, 30.0):
        S = sample_vmf_s3(np.repeat(mu, 20000, 0), kappa, g)
        assert np.allclose(np.linalg.norm(S, axis=1), 1)
        want = ive(2, kappa) / ive(1, kappa)
        assert abs((S @ mu[0]).mean() - want) < 0.01


def test_recovers_modes_and_gmm_is_close_on_bimodal_data():
    train, test = synthetic_contacts(600, 1), synthetic_contacts(300, 2)
    k = KDEDensity().fit(train)
    g = GMMDensity(n_components=2, random_state=0).fit(train)
    S = k.sample(4000, 0)
    left = S[:, 7] + S[:, 8] < 28.5  # split half-way between the feature modes
    assert abs(left.mean() - 0.5) < 0.05
    np.testing.assert_allclose(S[left, :3].mean(0), [0, 0, 0], atol=0.01)
    np.testing.assert_allclose(S[~left, :3].mean(0), [0.05, 0.02, 0], atol=0.01)
    # the true modes are local maxima: denser than the point half-way between them
    q = chart_exp(np.array([[0.1, 0.0, 0.2], [0.0, 0.3, -0.1]]))
    modes = np.array([np.r_[[0, 0, 0], q[0], [10, 2]], np.r_[[0.05, 0.02, 0], q[1], [25, 20]]])
    mid = modes.mean(0, keepdims=True)
    mid[0, 3:7] /= np.linalg.norm(mid[0, 3:7])
    assert np.all(k.score_samples(modes) > k.score_samples(mid)[0] + 1.0)
    # both models explain held-out data; the parametric one (right family) at least as well
    assert g.score(test) > k.score(test) - 1.0
    assert np.isfinite(k.score(test))


def test_condition_reweights_kernels():
    X = synthetic_contacts(200, 3)
    k = KDEDensity().fit(X)
    c = k.condition([25.0, 20.0])
    assert c.n_features_ == 0 and c.pose_
    assert c.weights_[100:].sum() > 0.999  # the second cluster owns those features


def test_bandwidths_can_be_set_and_are_validated():
    X = synthetic_contacts(100, 4)
    k = KDEDensity(position_bandwidth=0.01, feature_bandwidth=0.5,
                   rotation_concentration=50.0).fit(X)
    assert (k.position_bandwidth_, k.feature_bandwidth_, k.rotation_concentration_) == (
        0.01, 0.5, 50.0)
    with pytest.raises(mantra.ConfigError, match="position_bandwidth"):
        KDEDensity(position_bandwidth=-1.0)


def test_model_file_is_pickle_free(tmp_path):
    k = KDEDensity().fit(synthetic_contacts(500, 5))
    k.save(tmp_path / "k.npz")
    with np.load(tmp_path / "k.npz", allow_pickle=False) as z:
        assert z["data"].shape == (500, 9)


@settings(max_examples=20, deadline=None)
@given(st.floats(0.0, 3.0), st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_kde_invariant_to_quaternion_sign_and_scale(ang, x, y, z):
    k = KDEDensity().fit(synthetic_contacts(100, 6))
    axis = np.array([x, y, z + 1e-3])
    q = chart_exp((ang / 2 * axis / np.linalg.norm(axis))[None])[0]
    row = np.concatenate([[0.01, 0.0, 0.0], q, [12.0, 3.0]])[None]
    other = row.copy()
    other[0, 3:7] *= -3.0
    np.testing.assert_allclose(k.score_samples(other), k.score_samples(row), atol=1e-9)


def test_fitted_gmm_lower_bound_is_the_mean_log_likelihood():
    X = synthetic_contacts(300, 7)
    g = GMMDensity(n_components=2, random_state=0, tol=1e-10, max_iter=500).fit(X)
    assert abs(g.lower_bound_ - g.score(X)) < 1e-6
