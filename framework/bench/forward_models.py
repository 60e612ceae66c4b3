"""Benchmark ``forward_models`` (``mantra bench forward-models``): training and GP peers.

* Batched vs sequential E-MDN training: the same data (326 synthetic pushes, the size of
  Experiment 1), the same members, architecture (thesis Experiment 1: M = 10, three hidden
  layers of 20, K = 1, batch size 5, eps = 0.005) and epochs, best-of-k wall time for both;
  ``ensemble_train_speedup`` = sequential / batched.
* Our GP (gpytorch, exact) vs scikit-learn's ``GaussianProcessRegressor`` on the same
  standardised inputs, one regressor per output with the same kernel family (constant x
  ARD squared exponential + white noise), hyperparameters by marginal likelihood (L-BFGS
  for both, no restarts): predictive NLL of held-out pushes (mean over points and outputs,
  original units, noise included) and fit time, best-of-k for both.

The metric functions are importable (``mantra bench mppi`` reports them too).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

import mantra
from mantra.bench import best_time
from mantra.interfaces.forward_model import TransitionDataset
from mantra.testing.forward_model_checks import synthetic_pushes

#: thesis Experiment 1's E-MDN (section 7.3.1), with the epochs set by the benchmark
EXPERIMENT_1_EMDN: dict[str, Any] = {"n_members": 10, "hidden": [20, 20, 20],
                                     "n_components": 1, "batch_size": 5,
                                     "learning_rate": 1e-3, "adversarial_eps": 0.005}


def ensemble_training_metrics(n: int = 326, epochs: int = 10, repeat: int = 3,
                              params: dict[str, Any] | None = None) -> dict[str, float]:
    """Best-of-``repeat`` fit time of the E-MDN, members batched vs one after the other.

    Returns ``ensemble_batched_train_s``, ``ensemble_sequential_train_s``,
    ``ensemble_train_speedup`` (sequential / batched), ``ensemble_members``,
    ``ensemble_epochs`` and ``ensemble_n``.
    """
    E = mantra.registry.get("forward_model", "emdn")
    kw = dict(EXPERIMENT_1_EMDN if params is None else params, epochs=epochs, device="cpu",
              random_state=0)
    ds = synthetic_pushes(n, seed=0)
    E(**dict(kw, epochs=1)).fit(ds)  # warm up torch (imports, allocator) outside the timing
    batched = best_time(lambda: E(**kw, batched=True).fit(ds), repeat=repeat)
    sequential = best_time(lambda: E(**kw, batched=False).fit(ds), repeat=repeat)
    return {"ensemble_batched_train_s": batched, "ensemble_sequential_train_s": sequential,
            "ensemble_train_speedup": sequential / batched,
            "ensemble_members": float(kw["n_members"]), "ensemble_epochs": float(epochs),
            "ensemble_n": float(n)}


def _nll(y: np.ndarray, mean: np.ndarray, var: np.ndarray) -> float:
    return float(np.mean(0.5 * ((y - mean) ** 2 / var + np.log(2 * np.pi * var))))


def _sklearn_fit(train: TransitionDataset) -> tuple[list[Any], np.ndarray, np.ndarray]:
    """One scikit-learn GP per output on standardised inputs; (models, mean, sd)."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, WhiteKernel
    from sklearn.gaussian_process.kernels import ConstantKernel as C

    H = train.inputs
    mu, sd = H.mean(0), np.where(H.std(0) > 1e-12, H.std(0), 1.0)
    Y = train.delta
    models = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # ConvergenceWarning on bounds: the peer as is
        for j in range(Y.shape[1]):
            k = C(1.0) * RBF(np.ones(H.shape[1])) + WhiteKernel(1e-2)
            models.append(GaussianProcessRegressor(k, normalize_y=True, random_state=0)
                          .fit((H - mu) / sd, Y[:, j]))
    return models, mu, sd


def _sklearn_predict(fitted: tuple[list[Any], np.ndarray, np.ndarray], H_test: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    models, mu, sd = fitted
    means, stds = zip(*(m.predict((H_test - mu) / sd, return_std=True) for m in models),
                      strict=True)
    return np.column_stack(means), np.column_stack(stds) ** 2


def gp_vs_sklearn_metrics(n_train: int = 326, n_test: int = 300, repeat: int = 3
                          ) -> dict[str, float]:
    """Our ``gp`` vs scikit-learn's GaussianProcessRegressor on the same pushes.

    Returns ``gp_nll``, ``sklearn_gp_nll`` (held-out predictive NLL), ``gp_fit_s``,
    ``sklearn_gp_fit_s`` (best-of-``repeat``), ``gp_vs_sklearn_fit_speedup`` and
    ``gp_n_train``.
    """
    G = mantra.registry.get("forward_model", "gp")
    train, test = synthetic_pushes(n_train, seed=1), synthetic_pushes(n_test, seed=2)
    G(max_iter=2, device="cpu").fit(synthetic_pushes(20, seed=3))  # warm up imports
    ours = G(device="cpu").fit(train)
    mean, var = ours.predict(test.X, test.U)
    sk_mean, sk_var = _sklearn_predict(_sklearn_fit(train), test.inputs)
    gp_fit = best_time(lambda: G(device="cpu").fit(train), repeat=repeat)
    sk_fit = best_time(lambda: _sklearn_fit(train), repeat=repeat)
    return {"gp_nll": _nll(test.delta, mean, var),
            "sklearn_gp_nll": _nll(test.delta, sk_mean, sk_var),
            "gp_fit_s": gp_fit, "sklearn_gp_fit_s": sk_fit,
            "gp_vs_sklearn_fit_speedup": sk_fit / gp_fit, "gp_n_train": float(n_train)}


def run(quick: bool = False) -> dict[str, float]:
    """All metrics; ``quick`` shrinks data, epochs and repeats (smoke test)."""
    if quick:
        out = ensemble_training_metrics(n=40, epochs=1, repeat=1)
        out.update(gp_vs_sklearn_metrics(n_train=40, n_test=40, repeat=1))
        return out
    out = ensemble_training_metrics()
    out.update(gp_vs_sklearn_metrics())
    return out
