"""Tests of the ``mdn`` forward model: conformance suite plus a bimodal-target check."""

import numpy as np

import mantra
from mantra.interfaces.forward_model import TransitionDataset
from mantra.plugins.forward_models.mdn import MDNForwardModel
from mantra.testing import parametrize_with_checks


@parametrize_with_checks([MDNForwardModel])
def test_conformance(component, check):
    check(component)


def test_registered():
    assert mantra.registry.get("forward_model", "mdn") is MDNForwardModel


def bimodal(n, seed):
    """The change is +1 or -1 (a coin flip) plus small noise, whatever the input."""
    g = np.random.default_rng(seed)
    X = g.uniform(-1, 1, (n, 1))
    U = g.uniform(-1, 1, (n, 1))
    sign = np.where(g.random(n) < 0.5, -1.0, 1.0)
    return TransitionDataset(X, U, X + sign[:, None] + 0.1 * g.standard_normal((n, 1)))


def test_mixture_fits_a_bimodal_target_better_than_one_gaussian():
    train, test = bimodal(400, 0), bimodal(400, 1)
    kw = dict(hidden=[16], epochs=60, learning_rate=3e-3, random_state=0)
    one = MDNForwardModel(n_components=1, **kw).fit(train).score_samples(test).mean()
    two = MDNForwardModel(n_components=2, **kw).fit(train).score_samples(test).mean()
    # one Gaussian: sd ~1 around 0 (log-lik ~ -1.4); two modes of sd 0.1: ~ +0.2
    assert two > one + 1.0, (one, two)
    # the predictive moments are the mixture's: mean ~0, variance ~1 + 0.01
    m = MDNForwardModel(n_components=2, **kw).fit(train)
    mean, var = m.predict(test.X[:50], test.U[:50])
    assert abs(mean.mean()) < 0.2 and 0.7 < var.mean() < 1.3, (mean.mean(), var.mean())
