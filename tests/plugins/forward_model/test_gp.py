"""Tests of the ``gp`` forward model: conformance suite plus a scikit-learn oracle."""

import numpy as np

import mantra
from mantra.interfaces.forward_model import TransitionDataset
from mantra.plugins.forward_models.gp import GPForwardModel
from mantra.testing import parametrize_with_checks


@parametrize_with_checks([GPForwardModel])
def test_conformance(component, check):
    check(component)


def test_registered():
    assert mantra.registry.get("forward_model", "gp") is GPForwardModel


def sine(n, seed):
    g = np.random.default_rng(seed)
    X = g.uniform(-3, 3, (n, 1))
    U = g.uniform(-1, 1, (n, 1))
    return TransitionDataset(X, U, X + np.sin(X) + 0.1 * g.standard_normal((n, 1)))


def test_matches_sklearn_predictive_mean_and_variance_in_1d():
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, WhiteKernel
    from sklearn.gaussian_process.kernels import ConstantKernel as C

    ds = sine(80, 0)
    ours = GPForwardModel().fit(ds)
    H = ds.inputs
    mu, sd = H.mean(0), H.std(0)
    sk = GaussianProcessRegressor(C(1.0) * RBF(np.ones(2)) + WhiteKernel(1.0),
                                  normalize_y=True, random_state=0)
    sk.fit((H - mu) / sd, ds.delta[:, 0])
    Q = np.column_stack([np.linspace(-2.8, 2.8, 25), np.linspace(-0.9, 0.9, 25)])
    m, v = ours.predict(Q[:, :1], Q[:, 1:])
    ms, ss = sk.predict((Q - mu) / sd, return_std=True)
    np.testing.assert_allclose(m[:, 0], ms, atol=0.05)
    np.testing.assert_allclose(v[:, 0], ss**2, rtol=0.3)
    assert np.max(np.abs(m[:, 0] - np.sin(Q[:, 0]))) < 0.15


def test_posterior_variance_grows_away_from_the_data_and_noise_is_homoscedastic():
    ds = sine(60, 1)
    g = GPForwardModel().fit(ds)
    _, v_in = g.predict(np.linspace(-2.5, 2.5, 11)[:, None], np.zeros((11, 1)))
    _, v_out = g.predict(np.array([[8.0]]), np.zeros((1, 1)))
    assert v_out[0, 0] > 10 * v_in.max()
    assert v_in.max() / v_in.min() < 1.5  # inside the data: ~ the one noise level
