"""Predictive uncertainty over the state space (Fig. 7.4) and a synthetic uncertainty field.

* :func:`state_uncertainty` marginalises the forward model's predicted std over actions
  by Monte Carlo: the average uncertainty of a state (section 7.3.1, Fig. 7.4).
* :func:`uncertainty_heat_map` evaluates it on an ``x, y`` grid; :class:`GridUncertainty`
  interpolates the grid, the pre-computed heat map Alg. 15 optimises against.
* :func:`with_uncertainty_region` adds a known high-variance region to any dynamics: a
  synthetic stand-in for a model trained on a lesioned dataset (tests, demonstrations).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from mantra.control.dynamics import Dynamics
from mantra.errors import ValidationError


def _is_torch(a: Any) -> bool:
    return type(a).__module__.startswith("torch")


def with_uncertainty_region(dynamics: Dynamics, centre: Sequence[float], radius: float,
                            peak_var: float, dims: Sequence[int] = (0, 1)) -> Dynamics:
    """Dynamics whose predicted variance rises near ``centre``.

    ``var += peak_var * exp(-|x[dims] - centre|^2 / (2 radius^2))`` on every state
    dimension, evaluated at the state the action is taken in; the mean is unchanged.
    Works on torch tensors and numpy arrays alike.
    """
    c = np.asarray(centre, dtype=float)
    idx = list(dims)
    if c.shape != (len(idx),) or radius <= 0 or peak_var < 0:
        raise ValidationError(
            f"uncertainty region needs a centre of {len(idx)} values, radius > 0 and "
            f"peak_var >= 0; got centre {centre}, radius {radius}, peak_var {peak_var}")

    def region(x: Any, u: Any) -> tuple[Any, Any]:
        mean, var = dynamics(x, u)
        if _is_torch(x):
            import torch

            ct = torch.as_tensor(c, dtype=x.dtype)
            bump = peak_var * torch.exp(-((x[:, idx] - ct) ** 2).sum(1) / (2 * radius**2))
            var = torch.as_tensor(var, dtype=x.dtype) + bump[:, None]
        else:
            bump = peak_var * np.exp(-((np.asarray(x)[:, idx] - c) ** 2).sum(1) / (2 * radius**2))
            var = np.asarray(var) + bump[:, None]
        return mean, var

    region.__name__ = f"{getattr(dynamics, '__name__', 'dynamics')}+uncertainty_region"
    return region


def state_uncertainty(dynamics: Dynamics, states: np.ndarray, actions: np.ndarray,
                      batch: int = 20000, dims: list[int] | None = None) -> np.ndarray:
    """Average predicted std of each state over sampled actions (Fig. 7.4).

    Parameters
    ----------
    dynamics : callable
        ``dynamics(x (B, dx), u (B, du)) -> (mean, var)`` taking numpy arrays (wrap a
        torch model with a lambda that converts).
    states : array of shape (S, dx)
    actions : array of shape (K, du)
        Monte Carlo action samples, shared by every state.
    dims : list of int, optional
        The state columns d to sum over (default: all; for a box pose that mixes m^2 and
        rad^2, ``[0, 1]`` is the position's sd in m).

    Returns
    -------
    sigma : ndarray of shape (S,)
        ``mean_k sqrt(sum_d var_d(x_s, u_k))``.
    """
    states = np.asarray(states, dtype=float)
    actions = np.asarray(actions, dtype=float)
    S, K = len(states), len(actions)
    out = np.empty(S)
    per = max(1, batch // max(K, 1))
    for s0 in range(0, S, per):
        xs = states[s0:s0 + per]
        X = np.repeat(xs, K, 0)
        U = np.tile(actions, (len(xs), 1))
        _, var = dynamics(X, U)
        var = np.asarray(var, dtype=float)
        if dims is not None:
            var = var[:, list(dims)]
        out[s0:s0 + per] = np.sqrt(var.sum(1)).reshape(len(xs), K).mean(1)
    return out


def uncertainty_heat_map(dynamics: Dynamics, xlim: tuple[float, float], ylim: tuple[float, float],
                         resolution: int, actions: np.ndarray, theta: float = 0.0,
                         dims: list[int] | None = None
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`state_uncertainty` on a grid of box positions with orientation ``theta``.

    Returns
    -------
    xs : ndarray of shape (resolution,)
    ys : ndarray of shape (resolution,)
    H : ndarray of shape (resolution, resolution)
        ``H[j, i]`` is the uncertainty at ``(xs[i], ys[j])``.
    """
    xs = np.linspace(*xlim, resolution)
    ys = np.linspace(*ylim, resolution)
    gx, gy = np.meshgrid(xs, ys)
    states = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, theta)], 1)
    H = state_uncertainty(dynamics, states, actions, dims=dims).reshape(resolution, resolution)
    return xs, ys, H


class GridUncertainty:
    """Bilinear interpolation of a heat map: ``sigma(X (B, >=2)) -> (B,)`` on ``X[:, :2]``
    (clamped to the grid's extent)."""

    def __init__(self, xs: np.ndarray, ys: np.ndarray, H: np.ndarray) -> None:
        self.xs, self.ys, self.H = np.asarray(xs, float), np.asarray(ys, float), np.asarray(H, float)
        if self.H.shape != (len(self.ys), len(self.xs)) or len(self.xs) < 2 or len(self.ys) < 2:
            raise ValidationError(
                f"heat map must be (len(ys), len(xs)) with at least 2x2 cells; got {self.H.shape} "
                f"for {len(self.xs)} xs and {len(self.ys)} ys")

    def __call__(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        fx = np.interp(X[:, 0], self.xs, np.arange(len(self.xs)))
        fy = np.interp(X[:, 1], self.ys, np.arange(len(self.ys)))
        i0 = np.clip(np.floor(fx).astype(int), 0, len(self.xs) - 2)
        j0 = np.clip(np.floor(fy).astype(int), 0, len(self.ys) - 2)
        tx, ty = fx - i0, fy - j0
        H = self.H
        return ((1 - tx) * (1 - ty) * H[j0, i0] + tx * (1 - ty) * H[j0, i0 + 1]
                + (1 - tx) * ty * H[j0 + 1, i0] + tx * ty * H[j0 + 1, i0 + 1])


def sigma_of_states(dynamics: Dynamics, actions: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """``sigma(X (B, dx)) -> (B,)``: :func:`state_uncertainty` as a function (no grid)."""
    return lambda X: state_uncertainty(dynamics, X, actions)
