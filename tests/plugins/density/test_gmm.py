"""Tests of the ``gmm`` density: conformance suite plus quality and oracle checks."""

from __future__ import annotations

import warnings
from typing import Literal

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mantra
from mantra.errors import ConvergenceWarning, ValidationError
from mantra.geometry.so3 import chart_exp, quat_multiply
from mantra.plugins.densities.gmm import GMMDensity
from mantra.testing import parametrize_with_checks
from mantra.testing.density_checks import synthetic_contacts


@parametrize_with_checks([GMMDensity])
def test_conformance(component, check):
    check(component)


def test_registered():
    assert mantra.registry.get("density", "gmm") is GMMDensity


def bimodal(n, seed):
    return synthetic_contacts(n, seed)


def test_recovers_modes_of_bimodal_mixture():
    g = GMMDensity(n_components=2, random_state=0, n_init=2).fit(bimodal(600, 1))
    order = np.argsort(g.means_[:, 0])
    np.testing.assert_allclose(g.weights_[order], [0.5, 0.5], atol=0.02)
    np.testing.assert_allclose(g.means_[order, :3], [[0, 0, 0], [0.05, 0.02, 0]], atol=3e-3)
    np.testing.assert_allclose(g.means_[order, 6:], [[10, 2], [25, 20]], atol=0.4)
    # mean rotations, mapped back through the chart, are the true cluster rotations
    q = quat_multiply(g.chart_[None], chart_exp(g.means_[order, 3:6]))
    true = chart_exp(np.array([[0.1, 0.0, 0.2], [0.0, 0.3, -0.1]]))
    assert np.all(np.abs(np.sum(q * true, axis=1)) > np.cos(0.03))


def test_two_components_beat_one_on_held_out_bimodal_data():
    train, test = bimodal(400, 2), bimodal(400, 3)
    k1 = GMMDensity(n_components=1).fit(train).score(test)
    k2 = GMMDensity(n_components=2, random_state=0).fit(train).score(test)
    assert k2 > k1 + 0.5


def test_sign_flipped_quaternions_do_not_split_a_mode():
    X = bimodal(400, 4)
    X = X[X[:, 0] < 0.025]  # one cluster only, with random quaternion signs
    g = GMMDensity(n_components=2, random_state=0).fit(X)
    # both components describe the same rotation cluster: no antipodal twin
    q = quat_multiply(g.chart_[None], chart_exp(g.means_[:, 3:6]))
    assert abs(np.dot(q[0], q[1])) > np.cos(0.1)


@pytest.mark.parametrize("d", [1, 2])
def test_euclidean_matches_sklearn_with_same_parameters(d):
    from sklearn.mixture import GaussianMixture

    rng = np.random.default_rng(d)
    X = np.concatenate([rng.normal(-2, 0.5, (200, d)), rng.normal(1, 1.0, (300, d))])
    sk = GaussianMixture(2, random_state=0).fit(X)
    g = GMMDensity.from_parameters(sk.weights_, sk.means_, sk.covariances_, pose=False,
                                   n_features=d)
    Q = np.concatenate([rng.normal(0, 2, (50, d)), [[40.0] * d, [-300.0] * d]])  # + far
    np.testing.assert_allclose(g.score_samples(Q), sk.score_samples(Q), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(g.score_samples(Q[-2:]), sk.score_samples(Q[-2:]), rtol=1e-10)
    # and our EM reaches sklearn's optimum on this data
    ours = GMMDensity(n_components=2, pose=False, random_state=0, tol=1e-8).fit(X)
    assert abs(ours.score(X) - sk.score(X)) < 1e-3


def test_pose_scores_are_tangent_gaussian_minus_jacobian():
    from sklearn.mixture import GaussianMixture

    X = bimodal(300, 5)
    g = GMMDensity(n_components=3, random_state=0).fit(X)
    sk = GaussianMixture(3)
    sk.weights_, sk.means_, sk.covariances_ = g.weights_, g.means_, g.covariances_
    sk.precisions_cholesky_ = g._prec_chol
    T, log_jac = g._tangent(X)
    np.testing.assert_allclose(g.score_samples(X), sk.score_samples(T) - log_jac, atol=1e-9)


def test_condition_uses_textbook_formula():
    # one component: conditional mean/cov by the textbook formulas (Bishop 2.81-2.82)
    X = bimodal(500, 6)
    g = GMMDensity(n_components=1).fit(X)
    S = g.covariances_[0]
    r = np.array([14.0, 5.0])
    c = g.condition(r)
    gain = S[:6, 6:] @ np.linalg.inv(S[6:, 6:])
    np.testing.assert_allclose(c.means_[0], g.means_[0, :6] + gain @ (r - g.means_[0, 6:]))
    np.testing.assert_allclose(c.covariances_[0], S[:6, :6] - gain @ S[6:, :6], atol=1e-12)
    # eq. 5.6b as printed (Sigma_u|r = Sigma_uu) would be wrong here: u and r are coupled
    assert not np.allclose(c.covariances_[0], S[:6, :6], rtol=1e-3)


def test_condition_weights_are_bayes_posterior():
    g = GMMDensity(n_components=2, random_state=0).fit(bimodal(400, 7))
    r = np.array([17.0, 10.0])
    c = g.condition(r)
    m = g.marginal()
    comp = [GMMDensity.from_parameters([1.0], m.means_[k:k + 1], m.covariances_[k:k + 1],
                                       pose=False, n_features=2) for k in range(2)]
    lik = np.array([np.exp(cm.score_samples(r[None])[0]) for cm in comp]) * g.weights_
    np.testing.assert_allclose(c.weights_, lik / lik.sum(), rtol=1e-9)
    assert abs(c.weights_.sum() - 1) < 1e-12


def test_convergence_warning_and_param_errors():
    X = bimodal(200, 8)
    with pytest.warns(ConvergenceWarning, match="max_iter"):
        GMMDensity(n_components=3, max_iter=1, tol=0.0, random_state=0).fit(X)
    with pytest.raises(ValidationError, match="n_components"):
        GMMDensity(n_components=500).fit(X)
    with pytest.raises(mantra.ConfigError):
        GMMDensity(reg_covar=-1.0)


def test_model_size_independent_of_training_set(tmp_path):
    sizes = []
    for n in (500, 5000):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            g = GMMDensity(n_components=5, random_state=0).fit(bimodal(n, 9))
        p = tmp_path / f"g{n}.npz"
        g.save(p)
        sizes.append(p.stat().st_size)
    assert sizes[0] == sizes[1] and sizes[0] < 8000


def test_marginal_and_condition_need_features():
    g = GMMDensity(n_components=1).fit(bimodal(100, 10)[:, :7])
    with pytest.raises(ValidationError):
        g.marginal()
    with pytest.raises(ValidationError):
        g.condition([1.0])


@settings(max_examples=25, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3), st.floats(0.0, 1.5))
def test_score_invariant_to_quaternion_sign_and_scale(x, y, z, ang):
    g = GMMDensity(n_components=2, random_state=0).fit(bimodal(200, 11))
    axis = np.array([x, y, z]) + 1e-3
    q = chart_exp((ang * axis / np.linalg.norm(axis))[None])[0]
    row = np.concatenate([[0.01, 0.0, 0.0], q, [12.0, 3.0]])[None]
    a = g.score_samples(row)
    row2 = row.copy()
    row2[0, 3:7] *= -2.5  # same rotation, other sign, not normalised
    np.testing.assert_allclose(g.score_samples(row2), a, atol=1e-9)


class ComponentChartGMM(GMMDensity):
    """gmm with per-component rotation charts by default (runs the suite on that path)."""

    name = "gmm_component_chart"

    class Params(GMMDensity.Params):
        rotation_chart: Literal["auto", "global", "component"] = "component"


@parametrize_with_checks([ComponentChartGMM])
def test_conformance_component_charts(component, check):
    check(component)


def spread_rotations(n, seed):
    """Four tight clusters rotated 0, 90, 180, 270 degrees about z (all of SO(3)'s z-circle)."""
    g = np.random.default_rng(seed)
    lab = np.arange(n) % 4
    ang = lab * np.pi / 2
    base = np.c_[np.zeros((n, 2)), np.sin(ang / 2), np.cos(ang / 2)]
    q = quat_multiply(base, chart_exp(0.05 * g.standard_normal((n, 3))))
    q[g.random(n) < 0.5] *= -1
    p = 0.01 * g.standard_normal((n, 3)) + lab[:, None] * np.array([0.02, 0, 0])
    return np.c_[p, q], lab


def test_auto_chart_switches_to_components_for_spread_rotations():
    X, _ = spread_rotations(400, 0)
    g = GMMDensity(n_components=4, random_state=0).fit(X)
    assert not g._global
    tight = GMMDensity(n_components=2, random_state=0).fit(bimodal(200, 1))
    assert tight._global


def test_component_charts_recover_modes_all_around_so3():
    X, lab = spread_rotations(800, 1)
    g = GMMDensity(n_components=4, rotation_chart="component", random_state=0, n_init=3).fit(X)
    np.testing.assert_allclose(np.sort(g.weights_), 0.25, atol=0.02)
    ang = np.arange(4) * np.pi / 2
    true = np.c_[np.zeros((4, 2)), np.sin(ang / 2), np.cos(ang / 2)]
    got = quat_multiply(g.charts_, chart_exp(g.means_[:, 3:6]))
    dots = np.abs(got @ true.T)  # each true mode matched by one component
    assert np.all(dots.max(axis=0) > np.cos(0.05))
    S = g.sample(2000, 0)
    assert np.allclose(np.linalg.norm(S[:, 3:7], axis=1), 1)


def test_mode_at_the_global_cut_is_not_split_by_component_charts():
    # 2/3 of the rotations at 0 deg, 1/3 at 180 deg about z: the global chart sits at the
    # big cluster, so the small one straddles the log map's cut (|w| = pi/2)
    X, lab = spread_rotations(1200, 3)
    X = X[(lab == 0) | (lab == 2)]
    X = np.concatenate([X, spread_rotations(1200, 4)[0][::4]])  # extra 0-deg rows
    X = X[np.random.default_rng(5).permutation(len(X))]
    train, test = X[::2], X[1::2]
    comp = GMMDensity(n_components=2, rotation_chart="component", random_state=0).fit(train)
    glob = GMMDensity(n_components=2, rotation_chart="global", random_state=0).fit(train)
    assert comp.score(test) > glob.score(test) + 1.0
    assert GMMDensity(n_components=2, random_state=0).fit(train)._global is False


def test_wrong_schema_version_is_a_model_file_error(tmp_path):
    import json

    from mantra.errors import ModelFileError

    g = GMMDensity(n_components=1).fit(bimodal(50, 12))
    g.save(tmp_path / "g.npz")
    with np.load(tmp_path / "g.npz", allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(bytes(arrays["__meta__"]).decode())
    meta["schema_version"] = 999
    arrays["__meta__"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ModelFileError, match="schema version"):
        GMMDensity.load(tmp_path / "bad.npz")
    from mantra.plugins.densities.kde import KDEDensity

    with pytest.raises(ModelFileError, match="not 'kde'"):
        KDEDensity.load(tmp_path / "g.npz")


def test_sample_conditional_matches_condition_sample():
    """The batched conditional sampler of Alg. 6 draws from the same distributions as
    condition(r).sample(n), group by group."""
    from mantra.geometry.se3 import quat_angle
    from mantra.geometry.so3 import mean_rotation

    GMM = mantra.registry.get("density", "gmm")
    rng = np.random.default_rng(0)
    D = 7
    A = rng.normal(size=(2, D, D)) * 0.1
    covs = A @ np.swapaxes(A, 1, 2) + 0.01 * np.eye(D)
    means = np.array([[0.0, 0, 0, 0.1, 0, 0, 1.0], [0.05, 0.02, 0, 0, 0.2, 0, -1.0]])
    g = GMM.from_parameters([0.3, 0.7], means, covs, pose=True, n_features=1)
    R = np.array([[0.8], [-0.5]])
    n = 20000
    out = g.sample_conditional(R, [n, n], 1)
    assert out.shape == (2 * n, 7)
    for i, r in enumerate(R):
        ref = g.condition(r).sample(n, 2)
        mine = out[i * n:(i + 1) * n]
        se = ref[:, :3].std(axis=0) / np.sqrt(n)
        assert np.all(np.abs(mine[:, :3].mean(0) - ref[:, :3].mean(0)) < 5 * np.sqrt(2) * se)
        np.testing.assert_allclose(mine[:, :3].std(0), ref[:, :3].std(0), rtol=0.05)
        ang = quat_angle(mean_rotation(mine[:, 3:7]), mean_rotation(ref[:, 3:7]))
        assert ang < 0.02
    with pytest.raises(ValidationError, match="counts"):
        g.sample_conditional(R, [1, -1])
