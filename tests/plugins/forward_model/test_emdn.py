"""Tests of the ``emdn`` forward model: conformance suite plus meta-uncertainty checks."""

import numpy as np
import pytest

import mantra
from mantra.interfaces.forward_model import TransitionDataset
from mantra.plugins.forward_models.emdn import EMDNForwardModel
from mantra.testing import parametrize_with_checks


@parametrize_with_checks([EMDNForwardModel])
def test_conformance(component, check):
    check(component)


def test_registered():
    assert mantra.registry.get("forward_model", "emdn") is EMDNForwardModel


def sine(n=200, seed=0):
    g = np.random.default_rng(seed)
    X = g.uniform(-1, 1, (n, 1))
    U = g.uniform(-1, 1, (n, 1))
    return TransitionDataset(X, U, X + np.sin(2 * X) + 0.05 * g.standard_normal((n, 1)))


@pytest.fixture(scope="module")
def fitted():
    return EMDNForwardModel(n_members=5, hidden=[32], epochs=40, learning_rate=3e-3,
                            random_state=0).fit(sine())


def test_variance_grows_away_from_the_data(fitted):
    near = fitted.predict(np.linspace(-0.9, 0.9, 20)[:, None], np.zeros((20, 1)))[1].mean()
    far = fitted.predict(np.array([[3.0], [-3.0], [5.0]]), np.zeros((3, 1)))[1].min()
    assert far > 10 * near, (near, far)


def test_ensemble_moments_are_the_uniform_mixture_of_members(fitted):
    x, u = np.array([[0.3], [2.5]]), np.array([[0.0], [0.5]])
    mu, var = fitted.member_moments(x, u)  # (M, B, d)
    mean, v = fitted.predict(x, u)
    np.testing.assert_allclose(mean, mu.mean(0), rtol=1e-5, atol=1e-6)  # eq. 3.49
    np.testing.assert_allclose(v, (var + mu**2).mean(0) - mu.mean(0) ** 2, rtol=1e-3)  # 3.50


def test_members_differ_and_sequential_training_agrees(fitted):
    mu, _ = fitted.member_moments(np.array([[4.0]]), np.array([[0.0]]))
    assert np.ptp(mu[:, 0, 0]) > 0.05, "members must start from different random weights"
    seq = EMDNForwardModel(n_members=5, hidden=[32], epochs=40, learning_rate=3e-3,
                           random_state=0, batched=False).fit(sine())
    X = np.linspace(-0.9, 0.9, 30)[:, None]
    a = fitted.predict(X, np.zeros((30, 1)))[0]
    b = seq.predict(X, np.zeros((30, 1)))[0]
    truth = np.sin(2 * X)
    # both fit the data equally well (different mini-batch draws, same initial weights)
    assert np.sqrt(np.mean((a - truth) ** 2)) < 0.1 and np.sqrt(np.mean((b - truth) ** 2)) < 0.1


def test_randomised_priors_are_fixed_saved_and_loaded(tmp_path):
    ds = sine(60)
    X, U = ds.X, ds.U
    m = mantra.registry.get("forward_model", "emdn")(
        n_members=3, hidden=[16], epochs=5, prior_scale=2.0, random_state=0).fit(ds)
    prior = m.net_.prior_w1.clone()
    assert not any(p is m.net_.prior_w1 for p in m.net_.parameters())  # never trained
    # each member its own prior function
    assert not np.allclose(prior[0].numpy(), prior[1].numpy())
    m2 = type(m).load(m.save(tmp_path / "emdn.npz"))
    assert np.array_equal(m2.net_.prior_w1.numpy(), prior.numpy())
    a, b = m.predict(X[:7], U[:7]), m2.predict(X[:7], U[:7])
    assert np.allclose(a[0], b[0]) and np.allclose(a[1], b[1])


def test_file_from_before_priors_loads_without_them(tmp_path):
    ds = sine(40)
    X, U = ds.X, ds.U
    m = mantra.registry.get("forward_model", "emdn")(
        n_members=2, hidden=[8], epochs=2, random_state=0).fit(ds)
    path = m.save(tmp_path / "old.npz")
    from mantra.npz_file import read_npz, write_npz

    arrays, meta = read_npz(path, "forward model")
    del meta["params"]["prior_scale"], meta["state"]["prior_scale"]  # as files were written
    write_npz(path, arrays, meta)
    old = type(m).load(path)
    assert old.params.prior_scale == 0.0
    assert np.allclose(old.predict(X[:5], U[:5])[0], m.predict(X[:5], U[:5])[0])


def test_next_state_targets_predict_changes_and_check_the_columns(tmp_path):
    """next_state_dims (eq. 7.3's x_{t+1} as the networks' target): predictions are still
    state changes, the log-density is the change's, a file keeps the setting, and an
    angle column is refused (its absolute value wraps)."""
    from mantra.control.push_data import random_pushes
    from mantra.errors import ValidationError

    d = random_pushes(200, seed=0)
    kw = dict(n_members=3, hidden=[16, 16], epochs=40, learning_rate=3e-3, random_state=0,
              device="cpu")
    a = EMDNForwardModel(**kw).fit(d)
    b = EMDNForwardModel(**kw, next_state_dims=[0, 1]).fit(d)
    mu_a, _ = a.predict(d.X, d.U)
    mu_b, var_b = b.predict(d.X, d.U)
    rmse = lambda mu: np.sqrt(((mu - d.delta) ** 2).mean(0))  # noqa: E731
    # a next-state prediction left uncorrected would be off by the positions (~0.2 m)
    assert np.all(rmse(mu_b)[:2] < 2 * rmse(mu_a)[:2] + 0.005), (rmse(mu_a), rmse(mu_b))
    members, _ = b.member_moments(d.X[:20], d.U[:20])
    assert np.allclose(members.mean(0), mu_b[:20], atol=1e-5)
    assert abs(b.score_samples(d).mean() - a.score_samples(d).mean()) < 1.0
    f = tmp_path / "b.npz"
    b.save(f)
    c = EMDNForwardModel.load(f)
    assert c.params.next_state_dims == [0, 1]
    assert np.allclose(c.predict(d.X[:5], d.U[:5])[0], mu_b[:5])
    with pytest.raises(ValidationError, match="next_state_dims.*angle"):
        EMDNForwardModel(**{**kw, "epochs": 1}, next_state_dims=[2]).fit(d)
