"""Batched stochastic dynamics as plain callables, the contract every controller uses.

A dynamics is ``dynamics(x, u) -> (mean, var)`` with ``x`` of shape ``(B, dx)``, ``u`` of
shape ``(B, du)`` and ``mean``, ``var`` of shape ``(B, dx)``: the predictive mean and the
per-dimension predictive variance of the **next state** (thesis eq. 7.5-7.6). It follows
pytorch_mppi's convention (a plain batched function), so any forward model plugs in:
:func:`forward_model_dynamics` adapts a ``BaseForwardModel``, whose ``predict`` gives the
*state change* (mantra's forward-model convention), by adding the state.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from mantra.errors import MantraError, PredictionError

#: ``dynamics(x (B, dx), u (B, du)) -> (mean (B, dx), var (B, dx))``
Dynamics = Callable[[Any, Any], tuple[Any, Any]]

#: a dynamics returned non-finite or mis-shaped predictions
ForwardModelError = PredictionError


def _wrap(a: Any) -> Any:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def forward_model_dynamics(model: Any) -> Dynamics:
    """Adapt a fitted forward model (``BaseForwardModel``) to the dynamics contract.

    The model predicts the state change ``delta`` (mean and variance, each ``(B, dx)``);
    the dynamics returns ``x + mean`` (angle dimensions ``model.angle_dims_`` wrapped to
    ``[-pi, pi)``) and the same variance. Torch tensors go through the model's
    ``predict_tensor`` fast path (no numpy round trip, no second finiteness check: the
    controller checks the outputs itself and names the offending input); numpy arrays
    through ``predict``.

    Parameters
    ----------
    model : BaseForwardModel
        A fitted forward model.

    Returns
    -------
    callable
        ``dynamics(x, u) -> (mean, var)`` of the next state.
    """
    predict = getattr(model, "predict", None)
    if not callable(predict):
        raise MantraError(
            f"forward_model_dynamics needs a fitted forward model with predict(X, U); got "
            f"{type(model).__name__}. Pass mantra.registry.get('forward_model', NAME)(...).fit(data),"
            f" or give the controller a plain dynamics callable instead.")
    fast = getattr(model, "predict_tensor", None)
    angles = list(getattr(model, "angle_dims_", ()) or ())
    masks: dict[Any, Any] = {}

    def dynamics(x: Any, u: Any) -> tuple[Any, Any]:
        if fast is not None and type(x).__module__.startswith("torch"):
            import torch

            mean, var = fast(x, u, check_finite=False)
            nxt = x + mean
            if angles:
                key = (x.shape[1], x.device)
                if key not in masks:
                    masks[key] = torch.zeros(x.shape[1], dtype=torch.bool, device=x.device)
                    masks[key][angles] = True
                nxt = torch.where(masks[key], _wrap(nxt), nxt)
            return nxt, var
        mean, var = predict(x, u)
        nxt = np.array(x, dtype=float) + mean
        if angles:
            nxt[:, angles] = _wrap(nxt[:, angles])
        return nxt, var

    dynamics.__name__ = f"{getattr(model, 'name', '') or type(model).__name__}"
    return dynamics


def offending_row(mean: np.ndarray, var: np.ndarray) -> int:
    """Index of the first row of ``mean``/``var`` (each ``(B, dx)``) that is not finite,
    or ``-1`` when every row is finite (a variance must also be >= 0)."""
    bad = ~(np.isfinite(mean).all(axis=1) & np.isfinite(var).all(axis=1) & (var >= 0).all(axis=1))
    idx = np.flatnonzero(bad)
    return int(idx[0]) if idx.size else -1


def report_bad_prediction(name: str, x: np.ndarray, u: np.ndarray, mean: np.ndarray,
                          var: np.ndarray, row: int, where: str = "") -> PredictionError:
    """Build the error naming the input ``(x[row], u[row])`` whose prediction is bad."""
    return PredictionError(
        f"forward model {name!r} returned a non-finite prediction{where} for input "
        f"x={np.array2string(x[row], precision=4)}, u={np.array2string(u[row], precision=4)} "
        f"(batch row {row}): mean={np.array2string(mean[row], precision=4)}, "
        f"var={np.array2string(var[row], precision=4)}. Means and variances must be finite and "
        f"variances >= 0; check the model's training data covers this input, or bound the "
        f"controls (u_min/u_max) and states the controller may reach.")
