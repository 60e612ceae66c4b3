"""Batched stochastic dynamics as plain callables, the contract every controller uses.

A dynamics is ``dynamics(x, u) -> (mean, var)`` with ``x`` of shape ``(B, dx)``, ``u`` of
shape ``(B, du)`` and ``mean``, ``var`` of shape ``(B, dx)``: the predictive mean and the
per-dimension predictive variance of the next state (thesis eq. 7.5-7.6). It follows
pytorch_mppi's convention (a plain batched function), so any forward model plugs in:
:func:`forward_model_dynamics` adapts a ``BaseForwardModel``'s ``predict``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from mantra.errors import MantraError

#: ``dynamics(x (B, dx), u (B, du)) -> (mean (B, dx), var (B, dx))``
Dynamics = Callable[[Any, Any], tuple[Any, Any]]


class ForwardModelError(MantraError, RuntimeError):
    """A forward model (dynamics) returned non-finite or mis-shaped predictions."""


def forward_model_dynamics(model: Any) -> Dynamics:
    """Adapt a fitted forward model to the dynamics contract.

    Parameters
    ----------
    model : BaseForwardModel
        Anything with ``predict(X (B, dx), U (B, du)) -> (mean (B, dx), var (B, dx))``.
        Torch tensors go in and come out unchanged when the model takes torch (the fast
        path, no numpy round trip); numpy arrays likewise.

    Returns
    -------
    callable
        ``dynamics(x, u) -> (mean, var)``.
    """
    predict = getattr(model, "predict", None)
    if not callable(predict):
        raise MantraError(
            f"forward_model_dynamics needs an object with a predict(X, U) method; got "
            f"{type(model).__name__}. Pass a fitted forward_model component "
            f"(mantra.registry.get('forward_model', NAME)) or a plain dynamics callable.")

    def dynamics(x: Any, u: Any) -> tuple[Any, Any]:
        return predict(x, u)

    dynamics.__name__ = f"{type(model).__name__}.predict"
    return dynamics


def offending_row(mean: np.ndarray, var: np.ndarray) -> int:
    """Index of the first row of ``mean``/``var`` (each ``(B, dx)``) that is not finite,
    or ``-1`` when every row is finite (a variance must also be >= 0)."""
    bad = ~(np.isfinite(mean).all(axis=1) & np.isfinite(var).all(axis=1) & (var >= 0).all(axis=1))
    idx = np.flatnonzero(bad)
    return int(idx[0]) if idx.size else -1


def report_bad_prediction(name: str, x: np.ndarray, u: np.ndarray, mean: np.ndarray,
                          var: np.ndarray, row: int, where: str = "") -> ForwardModelError:
    """Build the error naming the input ``(x[row], u[row])`` whose prediction is bad."""
    return ForwardModelError(
        f"forward model {name!r} returned a non-finite prediction{where} for input "
        f"x={np.array2string(x[row], precision=4)}, u={np.array2string(u[row], precision=4)} "
        f"(batch row {row}): mean={np.array2string(mean[row], precision=4)}, "
        f"var={np.array2string(var[row], precision=4)}. Means and variances must be finite and "
        f"variances >= 0; check the model's training data covers this input, or bound the "
        f"controls (u_min/u_max) and states the controller may reach.")
