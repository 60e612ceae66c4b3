"""The uncertainty-averse trajectory optimiser (thesis Alg. 15, eq. 7.13-7.14).

Starting from a straight line of ``T`` states from start to goal, the interior states
``x_1 .. x_{T-2}`` are perturbed ``N`` times per iteration, projected onto the state
constraints, scored by the predicted uncertainty (eq. 7.13: ``alpha / T * sigma(x)``,
e.g. from a pre-computed heat map, :class:`mantra.control.uncertainty_map.GridUncertainty`)
and moved by the exponentially weighted perturbation (eq. 7.14 with the weights of
eq. 7.8). The result is a low-uncertainty path of waypoints that
:meth:`mantra.control.mppi.MPPI.set_reference` then tracks (Experiment 4).

Our choices where the thesis leaves room (each says why):

* Eq. 7.13 is a sum of one term per waypoint and the perturbations are independent per
  waypoint, so the weight of waypoint ``i``'s perturbations only needs the terms that
  depend on ``x_i``: its own uncertainty and (below) the two segments touching it.
  Using the whole path's cost would only add the other waypoints' noise to the weights.
* A smoothness term ``beta * sum_i |x_{i+1} - x_i|^2`` (``beta = 0`` is the thesis'
  cost) keeps waypoints evenly spaced and the path short, so a push controller can
  follow it; pure eq. 7.13 lets waypoints drift apart into low-uncertainty corners.
* Weights use the PI2 normalisation ``exp(-h (c - min c) / (max c - min c))`` per
  waypoint, so the step does not depend on the scale of sigma.
* The stopping rule "while S >= epsilon" with epsilon described as a "threshold of
  cost change" is read as: stop when the cost changes by less than ``tol`` between
  iterations (or after ``max_iters``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from mantra.component import Params, format_pydantic_errors
from mantra.errors import ConfigError, ValidationError


class StateConstraints(Params):
    """``x_min <= x <= x_max`` (eq. 7.13's constraint) and forbidden discs in ``dims``.

    A state inside a disc ``[cx, cy, r]`` is projected radially onto its boundary; a
    state outside the box is clipped into it (box last, so the box always holds).
    """

    x_min: list[float] | None = None
    x_max: list[float] | None = None
    forbidden_discs: list[tuple[float, float, float]] = Field(default_factory=list)
    dims: tuple[int, int] = (0, 1)

    @model_validator(mode="after")
    def _check(self) -> StateConstraints:
        if (self.x_min is None) != (self.x_max is None):
            raise ValueError("give both x_min and x_max, or neither")
        if self.x_min is not None and self.x_max is not None:
            if len(self.x_min) != len(self.x_max) or any(a > b for a, b in zip(self.x_min, self.x_max, strict=True)):
                raise ValueError(f"need x_min <= x_max of equal length; got {self.x_min}, {self.x_max}")
        if any(r <= 0 for _, _, r in self.forbidden_discs):
            raise ValueError("forbidden disc radii must be > 0")
        return self

    def enforce(self, X: np.ndarray) -> np.ndarray:
        """Project states ``X`` ``(..., dx)`` onto the constraints (a new array)."""
        X = np.array(X, dtype=float)
        a, b = self.dims
        for cx, cy, r in self.forbidden_discs:
            d = X[..., [a, b]] - np.array([cx, cy])
            n = np.linalg.norm(d, axis=-1, keepdims=True)
            inside = (n < r)[..., 0]
            safe = np.where(n > 1e-12, d / np.maximum(n, 1e-12), np.array([1.0, 0.0]))
            proj = np.array([cx, cy]) + safe * r * (1 + 1e-9)
            X[..., a] = np.where(inside, proj[..., 0], X[..., a])
            X[..., b] = np.where(inside, proj[..., 1], X[..., b])
        if self.x_min is not None and self.x_max is not None:
            if len(self.x_min) != X.shape[-1]:
                raise ValidationError(
                    f"state constraints have {len(self.x_min)} bounds; states have {X.shape[-1]} dims")
            X = np.clip(X, self.x_min, self.x_max)
        return X

    def satisfied(self, X: np.ndarray, atol: float = 1e-9) -> np.ndarray:
        """Whether each state ``X`` ``(n, dx)`` meets every constraint, shape ``(n,)``."""
        X = np.asarray(X, dtype=float)
        ok = np.ones(len(X), dtype=bool)
        a, b = self.dims
        for cx, cy, r in self.forbidden_discs:
            ok &= np.hypot(X[:, a] - cx, X[:, b] - cy) >= r - atol
        if self.x_min is not None and self.x_max is not None:
            ok &= np.all((X >= np.array(self.x_min) - atol) & (X <= np.array(self.x_max) + atol), 1)
        return ok


class TrajectoryOptimiserParams(Params):
    n_samples: int = Field(64, ge=1, description="N perturbations per iteration")
    n_waypoints: int = Field(30, ge=3, description="T states from start to goal, inclusive")
    alpha: float = Field(1.0, gt=0.0, description="alpha of eq. 7.13")
    beta: float = Field(0.0, ge=0.0, description="smoothness weight (ours; 0 = thesis)")
    noise_std: list[float] = Field(default_factory=lambda: [0.02, 0.02, 0.0],
                                   description="std of delta x per state dimension")
    noise_decay: float = Field(0.99, gt=0.0, le=1.0, description="noise_std *= noise_decay per iteration")
    h: float = Field(10.0, gt=0.0, description="PI2 sensitivity of the weights")
    max_iters: int = Field(300, ge=1)
    tol: float = Field(1e-7, ge=0.0, description="stop when |S_k - S_(k-1)| < tol")
    seed: int = 0


@dataclass
class OptimisedTrajectory:
    """Alg. 15's output.

    Attributes
    ----------
    states : ndarray of shape (T, dx)
        Waypoints from start to goal.
    sigma : ndarray of shape (T,)
        Uncertainty of each waypoint.
    costs : ndarray of shape (n_iter + 1,)
        Total cost (eq. 7.13 plus smoothness) before and after every iteration.
    initial_states : ndarray of shape (T, dx)
        The straight line it started from.
    """

    states: np.ndarray
    sigma: np.ndarray
    costs: np.ndarray
    initial_states: np.ndarray


def straight_line(start: np.ndarray, goal: np.ndarray, n: int) -> np.ndarray:
    """``n`` states linearly interpolated from ``start`` to ``goal``, shape ``(n, dx)``."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - s) * np.asarray(start, float) + s * np.asarray(goal, float)


def optimise_trajectory(start: Any, goal: Any, sigma: Callable[[np.ndarray], np.ndarray],
                        constraints: StateConstraints | None = None,
                        params: TrajectoryOptimiserParams | None = None,
                        initial: np.ndarray | None = None, **kwargs: Any) -> OptimisedTrajectory:
    """Alg. 15: a low-uncertainty path from ``start`` to ``goal`` within the constraints.

    Parameters
    ----------
    start, goal : array of shape (dx,)
        Fixed end points (not optimised; Alg. 15 optimises states 1 .. T-2).
    sigma : callable
        ``sigma(X (B, dx)) -> (B,)`` predicted uncertainty of states, e.g.
        :class:`~mantra.control.uncertainty_map.GridUncertainty` of a heat map.
    constraints : StateConstraints, optional
    params : TrajectoryOptimiserParams, optional
        Or pass its fields as keywords.
    initial : array of shape (T, dx), optional
        Initial path (default the straight line, "a path from a previous moment" also works).

    Returns
    -------
    OptimisedTrajectory
    """
    if params is None:
        from pydantic import ValidationError as PydanticValidationError


        try:
            params = TrajectoryOptimiserParams(**kwargs)
        except PydanticValidationError as exc:
            raise ConfigError(format_pydantic_errors(exc, "trajectory_optimiser")) from None
    p = params
    cons = constraints or StateConstraints()
    x0, xg = np.asarray(start, float), np.asarray(goal, float)
    if x0.ndim != 1 or x0.shape != xg.shape or not (np.isfinite(x0).all() and np.isfinite(xg).all()):
        raise ValidationError(f"start and goal must be finite vectors of one shape; got {x0}, {xg}")
    dx = len(x0)
    if len(p.noise_std) != dx:
        raise ConfigError(f"trajectory_optimiser noise_std has {len(p.noise_std)} entries; "
                          f"the state has {dx} dimensions")
    for name, pt in (("start", x0), ("goal", xg)):
        if not cons.satisfied(pt[None])[0]:
            raise ValidationError(f"the {name} {pt} violates the state constraints {cons}")
    X = straight_line(x0, xg, p.n_waypoints) if initial is None else np.array(initial, float)
    if X.shape != (p.n_waypoints, dx):
        raise ValidationError(f"initial path must be ({p.n_waypoints}, {dx}); got {X.shape}")
    X[0], X[-1] = x0, xg
    X[1:-1] = cons.enforce(X[1:-1])
    X_init = X.copy()
    rng = np.random.default_rng(p.seed)
    std = np.asarray(p.noise_std, float)
    T, N = p.n_waypoints, p.n_samples

    def total(X: np.ndarray) -> float:
        s = float(np.sum(p.alpha / T * _check_sigma(sigma, X)))  # eq. 7.13
        return s + p.beta * float(np.sum(np.diff(X, axis=0) ** 2))

    costs = [total(X)]
    for _ in range(p.max_iters):
        inner = X[1:-1]
        dX = rng.standard_normal((N, T - 2, dx)) * std
        Xn = cons.enforce(inner[None] + dX)  # Enforce_state_constraints(x_{n,i})
        dX = Xn - inner[None]
        c = p.alpha / T * _check_sigma(sigma, Xn.reshape(-1, dx)).reshape(N, T - 2)
        if p.beta:
            c = c + p.beta * (((Xn - X[None, :-2]) ** 2).sum(-1) + ((X[None, 2:] - Xn) ** 2).sum(-1))
        z = c - c.min(0)
        span = z.max(0)
        z = np.where(span > 0, p.h * z / np.where(span > 0, span, 1.0), 0.0)
        w = np.exp(-z)
        w /= w.sum(0)  # eq. 7.8, per waypoint
        X[1:-1] = cons.enforce(inner + np.einsum("ni,nid->id", w, dX))  # eq. 7.14
        costs.append(total(X))
        std = std * p.noise_decay
        if abs(costs[-2] - costs[-1]) < p.tol:
            break
    return OptimisedTrajectory(states=X, sigma=_check_sigma(sigma, X), costs=np.array(costs),
                               initial_states=X_init)


def _check_sigma(sigma: Callable[[np.ndarray], np.ndarray], X: np.ndarray) -> np.ndarray:
    s = np.asarray(sigma(X), dtype=float).reshape(-1)
    if s.shape != (len(X),) or not np.isfinite(s).all():
        bad = np.flatnonzero(~np.isfinite(s)) if s.shape == (len(X),) else np.array([0])
        raise ValidationError(
            f"the uncertainty function returned {s.shape} values (expected {len(X)} finite) "
            f"e.g. at state {X[int(bad[0])] if bad.size else X[0]}")
    return s


def path_length(states: Sequence[Sequence[float]] | np.ndarray, dims: Sequence[int] = (0, 1)) -> float:
    """Length of a path ``(n, dx)`` in ``dims``."""
    X = np.asarray(states, dtype=float)[:, list(dims)]
    return float(np.linalg.norm(np.diff(X, axis=0), axis=1).sum())
