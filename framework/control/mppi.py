"""Uncertainty-averse MPPI with exploration decay (thesis Alg. 14, eq. 7.7-7.12).

Per control decision the controller refines a window of ``T`` controls with ``L + 1``
path-integral iterations (``for l = 0 to L`` in Alg. 14; ``L`` is the number of *decay
steps*, so ``L = 0`` in Experiment 3 means one iteration without decay). Each iteration
samples ``N`` perturbed control sequences, rolls them through the forward model's mean
(eq. 7.5), scores them with eq. 7.11-7.12 including ``gamma * sigma`` from the predicted
variance (eq. 7.6), and moves the window by the exponentially weighted perturbation
(eq. 7.8-7.9). The perturbation scale ``eta`` starts at ``eta_init`` and decays
geometrically (``eta <- 0.99 eta``, eq. 7.10). Then the first control is executed and
the window shifted (receding horizon, warm start).

Everything is vectorised over the ``N`` samples in torch; with a torch forward model the
whole decision runs without numpy round trips. A numpy dynamics is supported too
(``dynamics_arrays="numpy"``). Two modes: reach a goal (eq. 7.11-7.12) or track a
reference trajectory of waypoints (e.g. from Alg. 15, :mod:`mantra.control.trajectory_optimiser`).

Bending it to your problem:

* your dynamics: any ``dynamics(x (N, dx), u (N, du)) -> (mean, var)``;
* your cost: ``MPPI(..., cost=c)`` with ``c(x (N, dx), u (N, du), var (N, dx)) -> (N,)``,
  the running cost of taking ``u`` in ``x`` (``var``: the predicted variance of that
  transition), summed over the window; the terminal cost stays eq. 7.12 when a goal is
  set (``terminal_cost=`` replaces it). Default: eq. 7.11 (:meth:`MPPI.thesis_cost`),
  so an obstacle is ``cost=lambda x, u, var: ctrl.thesis_cost(x, u, var) + penalty(x)``;
* plain Gaussian exploration: ``noise_sigma`` (the perturbation std itself) with
  ``decay_rate=1`` instead of eq. 7.10's ``eta_init / sqrt(rho dt)``;
* ``check_predictions=False`` skips the per-iteration NaN/negative-variance check (a
  non-finite cost is still an error), ``diagnostics=True`` keeps every sample's predicted
  states (``rollouts_``) and the perturbation std per iteration (``noise_std_``); off by
  default, they cost a copy of all rollouts per decision.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from mantra.component import Params, format_pydantic_errors
from mantra.control.dynamics import (
    Dynamics,
    ForwardModelError,
    offending_row,
    report_bad_prediction,
)
from mantra.errors import ConfigError, ValidationError


class MPPIParams(Params):
    """Parameters of :class:`MPPI` (thesis names in brackets; defaults: Experiment 2)."""

    n_samples: int = Field(150, ge=1, description="N, sampled control sequences")
    horizon: int = Field(2, ge=1, description="T, controls in the window")
    decay_steps: int = Field(20, ge=0, description="L, decay steps: L + 1 iterations per decision")
    decay_rate: float = Field(0.99, gt=0.0, le=1.0, description="eta <- decay_rate * eta (Alg. 14)")
    eta_init: float = Field(1.0, gt=0.0, description="eta_init (eq. 7.10)")
    rho: float = Field(1.0, gt=0.0, description="rho, exploration constant (eq. 7.10)")
    dt: float = Field(0.05, gt=0.0, description="Delta t (eq. 7.10)")
    noise_scale: list[float] | None = Field(
        None, description="per-control-dimension multiplier of the eq. 7.10 std (ours; 1 = thesis)")
    noise_sigma: float | list[float] | None = Field(
        None, description="std of the control perturbations at the first iteration (one, or "
                          "one per control dimension); replaces eq. 7.10's eta_init * "
                          "noise_scale / sqrt(rho dt), so rho, dt, eta_init and noise_scale "
                          "are then unused. Constant noise: noise_sigma and decay_rate 1")
    check_predictions: bool = Field(
        True, description="check every prediction for NaN/inf or a negative variance and "
                          "name the offending input (off: only a non-finite cost is caught)")
    diagnostics: bool = Field(
        False, description="keep rollouts_ (the samples' predicted states) and noise_std_ "
                           "of the last decision")
    temperature: float = Field(1.0, gt=0.0, description="lambda (eq. 7.8)")
    h: float | None = Field(
        None, gt=0.0,
        description="if set, PI2-style weights exp(-h (S - min S) / (max S - min S)) "
                    "instead of exp(-S / lambda); the thesis' experiments give h, not lambda")
    Q: list[float] | list[list[float]] = Field(
        default_factory=lambda: [1.5, 1.5, 0.01], description="state gain: diagonal or matrix")
    R: list[float] | list[list[float]] | None = Field(None, description="control gain; None = 0")
    gamma: float = Field(0.0, ge=0.0, description="uncertainty penalty gamma (eq. 7.11)")
    u_min: list[float] | None = None
    u_max: list[float] | None = None
    u_init: list[float] | None = Field(None, description="value new controls start at; None = 0")
    wrap_dims: list[int] = Field(
        default_factory=list, description="state dimensions that are angles (errors wrapped to [-pi, pi))")
    dynamics_arrays: Literal["torch", "numpy"] = "torch"
    dtype: Literal["float32", "float64"] = "float32"
    seed: int = 0

    @model_validator(mode="after")
    def _bounds(self) -> MPPIParams:
        if self.noise_sigma is not None:
            sig = self.noise_sigma if isinstance(self.noise_sigma, list) else [self.noise_sigma]
            if not sig or not all(np.isfinite(s) and s > 0 for s in sig):
                raise ValueError(f"noise_sigma must be > 0 and finite; got {self.noise_sigma}")
            if self.noise_scale is not None:
                raise ValueError("give noise_sigma (the std itself) or noise_scale (a multiplier "
                                 "of eq. 7.10's std), not both")
        if (self.u_min is None) != (self.u_max is None):
            raise ValueError("give both u_min and u_max, or neither")
        if self.u_min is not None and self.u_max is not None:
            if len(self.u_min) != len(self.u_max):
                raise ValueError(f"u_min has {len(self.u_min)} entries, u_max {len(self.u_max)}")
            if any(lo > hi for lo, hi in zip(self.u_min, self.u_max, strict=True)):
                raise ValueError(f"u_min {self.u_min} must be <= u_max {self.u_max}")
        return self


def _gain(value: Any, dim: int, what: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 1:
        a = np.diag(a)
    if a.shape != (dim, dim) or not np.all(np.isfinite(a)):
        raise ConfigError(
            f"MPPI {what} must be a {dim}-vector (diagonal) or a {dim}x{dim} finite matrix "
            f"matching the {'state' if what == 'Q' else 'control'} dimension; got shape "
            f"{np.asarray(value).shape}")
    return a


class MPPI:
    """Model predictive path integral controller with exploration decay (Alg. 14).

    Parameters
    ----------
    dynamics : callable
        ``dynamics(x (B, dx), u (B, du)) -> (mean (B, dx), var (B, dx))``, e.g.
        :func:`mantra.control.dynamics.forward_model_dynamics` of a fitted forward model.
    state_dim, control_dim : int
        ``dx`` and ``du``.
    params : MPPIParams, optional
        All settings; or pass them as keywords (``MPPI(f, 3, 3, n_samples=150)``).
    cost : callable, optional
        ``cost(x (N, dx), u (N, du), var (N, dx)) -> (N,)``: the running cost of taking
        ``u`` in ``x`` with predicted transition variance ``var``, summed over the
        window (tensors of the controller's dtype). Default: eq. 7.11,
        :meth:`thesis_cost`.
    terminal_cost : callable, optional
        ``terminal_cost(x_T (N, dx)) -> (N,)``. Default: eq. 7.12 against the goal (none
        with a custom ``cost`` and no goal set).

    Attributes
    ----------
    U : tensor of shape (T, du)
        The current control window (warm start of the next decision).
    rollouts_ : ndarray of shape (N, T + 1, dx) or None
        Predicted states of the last iteration's samples (for plots, Fig. 7.5); kept only
        with ``diagnostics`` on.
    etas_ : list of float
        ``eta`` used by each iteration of the last decision (the decay schedule).
    noise_std_ : list of float
        Empirical std of the unbounded perturbations per iteration of the last decision,
        in units of the first iteration's std (``diagnostics`` only).
    diagnostics : bool
        Whether decisions keep ``rollouts_`` and ``noise_std_`` (``params.diagnostics``;
        may be switched per run, as ``run_closed_loop(record_rollouts=True)`` does).
    """

    def __init__(self, dynamics: Dynamics, state_dim: int, control_dim: int,
                 params: MPPIParams | None = None, *,
                 cost: Callable[[Any, Any, Any], Any] | None = None,
                 terminal_cost: Callable[[Any], Any] | None = None, **kwargs: Any) -> None:
        import torch

        if params is None:
            from pydantic import ValidationError as PydanticValidationError


            try:
                params = MPPIParams(**kwargs)
            except PydanticValidationError as exc:
                raise ConfigError(format_pydantic_errors(exc, "mppi")) from None
        elif kwargs:
            raise ConfigError(f"MPPI takes params= or keywords, not both (got {sorted(kwargs)})")
        if not callable(dynamics):
            raise ConfigError(f"MPPI dynamics must be callable; got {type(dynamics).__name__}")
        for what, fn in (("cost", cost), ("terminal_cost", terminal_cost)):
            if fn is not None and not callable(fn):
                raise ConfigError(f"MPPI {what} must be callable (x, u, var) -> (N,) costs; "
                                  f"got {type(fn).__name__}")
        self.cost, self.terminal_cost = cost, terminal_cost
        self.params = p = params
        self.dynamics = dynamics
        self.dx, self.du = int(state_dim), int(control_dim)
        self._torch = torch
        self.dtype = torch.float32 if p.dtype == "float32" else torch.float64
        t = self._tensor
        self.Q = t(_gain(p.Q, self.dx, "Q"))
        self.R = t(_gain(p.R, self.du, "R")) if p.R is not None else None
        for name, v in (("u_min", p.u_min), ("u_max", p.u_max), ("u_init", p.u_init),
                        ("noise_scale", p.noise_scale)):
            if v is not None and len(v) != self.du:
                raise ConfigError(f"MPPI {name} has {len(v)} entries; the control dimension is {self.du}")
        bad_wrap = [d for d in p.wrap_dims if not 0 <= d < self.dx]
        if bad_wrap:
            raise ConfigError(f"MPPI wrap_dims {bad_wrap} out of range for state dimension {self.dx}")
        self.u_min = t(p.u_min) if p.u_min is not None else None
        self.u_max = t(p.u_max) if p.u_max is not None else None
        self.u_init = t(p.u_init) if p.u_init is not None else torch.zeros(self.du, dtype=self.dtype)
        if self.u_min is not None and self.u_max is not None:
            self.u_init = torch.clamp(self.u_init, self.u_min, self.u_max)
        # eq. 7.10: delta u = eta * eps / (sqrt(rho) sqrt(dt)), optionally scaled per
        # dimension; or a std given as such (noise_sigma, with eta starting at 1)
        if p.noise_sigma is not None:
            sig = p.noise_sigma if isinstance(p.noise_sigma, list) else [p.noise_sigma] * self.du
            if len(sig) != self.du:
                raise ConfigError(f"MPPI noise_sigma has {len(sig)} entries; the control "
                                  f"dimension is {self.du}")
            self.noise_base = t(sig)
            self._eta0 = 1.0
        else:
            scale = t(p.noise_scale) if p.noise_scale is not None else torch.ones(self.du, dtype=self.dtype)
            self.noise_base = scale / float(np.sqrt(p.rho * p.dt))
            self._eta0 = p.eta_init
        self.diagnostics = bool(p.diagnostics)
        self.gamma = float(p.gamma)
        self._wrap = torch.zeros(self.dx, dtype=torch.bool)
        self._wrap[sorted(set(p.wrap_dims))] = True
        self._any_wrap = bool(p.wrap_dims)
        # pi and 2 pi as 0-d tensors of the controller's dtype: the same values a float
        # constant is rounded to in an op on such a tensor, without wrapping a Python
        # scalar into a tensor per op
        self._pi = torch.tensor(np.pi, dtype=self.dtype)
        self._two_pi = torch.tensor(2 * np.pi, dtype=self.dtype)
        # a diagonal Q costs (e * e) @ q instead of a matrix product (same value)
        qd = torch.diagonal(self.Q)
        self._q_diag = qd if bool(torch.equal(self.Q, torch.diag(qd))) else None
        self.goal: Any = None
        self.reference: Any = None
        self.reference_index = 0
        self.reset()

    # ------------------------------------------------------------------ set-up
    def _tensor(self, a: Any) -> Any:
        return self._torch.as_tensor(np.asarray(a, dtype=float), dtype=self.dtype)

    def _state(self, x: Any, what: str) -> Any:
        torch = self._torch
        xt = x.to(self.dtype) if torch.is_tensor(x) else self._tensor(x)
        if xt.shape != (self.dx,):
            raise ValidationError(f"MPPI {what} must have shape ({self.dx},); got {tuple(xt.shape)}")
        if not bool(torch.isfinite(xt).all()):
            raise ValidationError(f"MPPI {what} must be finite; got {xt.numpy()}")
        return xt

    def reset(self) -> None:
        """Fresh seeded noise stream and a control window of ``u_init``."""
        torch = self._torch
        self.generator = torch.Generator().manual_seed(int(self.params.seed))
        self.U = self.u_init.repeat(self.params.horizon, 1)
        self.reference_index = 0
        self.rollouts_: np.ndarray | None = None
        self.etas_: list[float] = []
        self.noise_std_: list[float] = []

    def set_goal(self, goal: Any) -> None:
        """Reach ``goal`` (shape ``(dx,)``): the cost of eq. 7.11-7.12."""
        self.goal = self._state(goal, "goal")
        self.reference = None

    def set_reference(self, waypoints: Any) -> None:
        """Track ``waypoints`` of shape ``(K, dx)`` (e.g. Alg. 15's output; Experiment 4).

        At a decision from state ``x`` the progress index ``k`` moves to the waypoint
        nearest to ``x`` at or after the previous ``k``; the state predicted ``t`` steps
        ahead is then scored against waypoint ``min(k + t, K - 1)`` with the same ``Q``.
        The last waypoint is the goal.
        """
        torch = self._torch
        w = waypoints.to(self.dtype) if torch.is_tensor(waypoints) else self._tensor(waypoints)
        if w.ndim != 2 or w.shape[1] != self.dx or w.shape[0] < 1:
            raise ValidationError(f"MPPI reference must have shape (K, {self.dx}); got {tuple(w.shape)}")
        if not bool(torch.isfinite(w).all()):
            raise ValidationError("MPPI reference waypoints must be finite")
        self.reference = w
        self.goal = w[-1]
        self.reference_index = 0

    # ------------------------------------------------------------------ costs
    def state_error(self, x: Any, target: Any) -> Any:
        """``x - target`` with angle dimensions (``wrap_dims``) wrapped to [-pi, pi)."""
        e = x - target
        if self._any_wrap:
            torch = self._torch
            pi: Any
            two_pi: Any
            if torch.is_tensor(e) and e.dtype == self.dtype:
                pi, two_pi = self._pi, self._two_pi  # the same values, see __init__
            else:
                pi, two_pi = np.pi, 2 * np.pi
            e = torch.where(self._wrap, torch.remainder(e + pi, two_pi) - pi, e)
        return e

    def _quadratic(self, e: Any) -> Any:
        """``e^T Q e`` per row of ``e`` ``(B, dx)``."""
        if self._q_diag is not None:
            return (e * e) @ self._q_diag
        return ((e @ self.Q) * e).sum(-1)

    def goal_cost(self, x: Any, target: Any | None = None) -> float:
        """``(x - g)^T Q (x - g)`` (eq. 7.12) of one state against the goal (or ``target``)."""
        xt = self._state(x, "state")
        g = self.goal if target is None else self._state(target, "target")
        if g is None:
            raise ValidationError("MPPI has no goal: call set_goal(goal) or set_reference(waypoints)")
        return float(self._quadratic(self.state_error(xt, g)[None])[0])

    def _targets(self, x0: Any) -> Any:
        """Targets of the predicted states ``x_0 .. x_T``, shape ``(T + 1, dx)``."""
        T = self.params.horizon
        if self.reference is None:
            return self.goal.expand(T + 1, self.dx)
        torch = self._torch
        ref = self.reference
        k = self.reference_index
        d = self.state_error(x0.expand(ref.shape[0] - k, self.dx), ref[k:]).norm(dim=1)
        self.reference_index = k = k + int(torch.argmin(d))
        idx = torch.clamp(torch.arange(T + 1) + k, max=ref.shape[0] - 1)
        return ref[idx]

    def _call_dynamics(self, x: Any, u: Any) -> tuple[Any, Any]:
        torch = self._torch
        dtype = self.dtype
        if self.params.dynamics_arrays == "numpy":
            mean, var = self.dynamics(x.numpy(), u.numpy())
            mean = torch.as_tensor(np.asarray(mean), dtype=dtype)
            var = torch.as_tensor(np.asarray(var), dtype=dtype)
        else:
            mean, var = self.dynamics(x, u)
            tensor = torch.Tensor
            # fast path: plain tensors of our dtype (the usual case) need no conversion
            if (type(mean) is not tensor or type(var) is not tensor or mean.dtype != dtype
                    or var.dtype != dtype):
                if not torch.is_tensor(mean):
                    mean = torch.as_tensor(np.asarray(mean), dtype=dtype)
                if not torch.is_tensor(var):
                    var = torch.as_tensor(np.asarray(var), dtype=dtype)
                if mean.dtype != dtype:
                    mean = mean.to(dtype)
                if var.dtype != dtype:
                    var = var.to(dtype)
        shape = x.shape
        if mean.shape != shape or var.shape != shape:
            raise ForwardModelError(
                f"forward model {self._dynamics_name()!r} returned mean {tuple(mean.shape)} and "
                f"var {tuple(var.shape)} for a batch of states {tuple(x.shape)}; both must be "
                f"{tuple(x.shape)} (B, dx)")
        return mean, var

    def _dynamics_name(self) -> str:
        return str(getattr(self.dynamics, "__name__", type(self.dynamics).__name__))

    def _check_predictions(self, calls: list[tuple[Any, Any, Any, Any]],
                           costs: Any = None, costs_finite: bool | None = None) -> None:
        """Raise naming the first input ``(x, u)`` whose prediction is NaN/inf or has a
        negative variance. ``calls`` holds ``(x, u, mean, var)`` of each horizon step.

        Fast path: one ``aminmax`` reduction per tensor (a NaN anywhere makes the min and
        max NaN, an inf makes one of them infinite, a negative variance the min < 0); only
        on an alarm are rows inspected. ``costs``: the samples' eq. 7.11-7.12 costs, given
        when they score every predicted mean (the default cost: each mean is the next
        state, and every state enters a quadratic, where NaN or inf stays non-finite even
        at a zero weight), so they stand in for the means' check; ``costs_finite``: whether
        those costs are all finite, when the caller knows it already (then ``costs`` is
        not needed)."""
        torch = self._torch
        isfinite = math.isfinite
        if costs_finite is None and costs is not None:
            lo, hi = torch.aminmax(costs)
            costs_finite = isfinite(float(lo)) and isfinite(float(hi))
        ok = costs_finite is not False
        if ok:
            inf = math.inf
            for _, _, m, v in calls:
                if costs_finite is None:  # no costs standing in: check the means too
                    lo, hi = torch.aminmax(m)
                    if not (isfinite(float(lo)) and isfinite(float(hi))):
                        ok = False
                        break
                lo, hi = torch.aminmax(v)
                if not (float(lo) >= 0 and float(hi) < inf):  # NaN fails both
                    ok = False
                    break
        if ok:
            return
        for t, (x, u, mean, var) in enumerate(calls):
            m, v = mean.detach().numpy(), var.detach().numpy()
            row = offending_row(m, v)
            if row >= 0:
                raise report_bad_prediction(self._dynamics_name(), x.detach().numpy(),
                                            u.detach().numpy(), m, v, row,
                                            f" at horizon step {t}")

    def rollout_costs(self, x0: Any, V: Any, targets: Any) -> tuple[Any, Any]:
        """Cost ``S`` (eq. 7.7) of control sequences ``V`` ``(N, T, du)`` from ``x0``.

        ``S = sum_{t<T} [gamma sigma_t + e_t^T Q e_t + v_t^T R v_t] + e_T^T Q e_T`` (the
        ``t = 0`` state term is left out: equal for all samples, it cancels in eq. 7.8) with
        ``e_t = x_t - target_t`` and ``sigma_t = sqrt(sum_d var_d(x_t, v_t))`` the
        predicted std of the transition taken at step t. (Alg. 14's listing pairs
        ``sigma_0 = sigma(x_0, 0)`` with ``x_0`` and never scores the last transition's
        sigma; ``sigma(x_0, 0)`` is the same for every sample and cancels in eq. 7.8, so we
        score the uncertainty of every sampled action instead.)

        Raises :class:`~mantra.errors.PredictionError` naming the input when the model
        predicts NaN/inf or a negative variance.

        Returns
        -------
        S : tensor of shape (N,)
        states : list of T + 1 tensors of shape (N, dx)
        """
        N, T, _ = V.shape
        rows = None if targets is None else targets.unbind(0)
        S, states, _ = self._rollout(x0.expand(N, self.dx), [V[:, t] for t in range(T)], rows)
        return S, states

    def _rollout(self, x: Any, us: list[Any], rows: Any) -> tuple[Any, list[Any], Any]:
        """:meth:`rollout_costs` from the expanded start ``x`` ``(N, dx)``, the controls of
        each step ``us`` (``T`` tensors ``(N, du)``) and the target of each state ``rows``
        (``T + 1`` tensors ``(dx,)``, or None). Also returns ``S.min()`` when every cost is
        finite (else None), for :meth:`_weights`."""
        torch = self._torch
        N = x.shape[0]
        states = [x]
        calls = []
        check = self.params.check_predictions
        custom = self.cost
        terminal = self.terminal_cost
        gamma, R = self.gamma, self.R
        call, err, quadratic = self._call_dynamics, self.state_error, self._quadratic
        # S starts as its first term (0 + a is a: the same values as from zeros, one op
        # fewer per term skipped)
        S: Any = None
        for t, v in enumerate(us):
            mean, var = call(x, v)
            if check:
                calls.append((x, v, mean, var))
            if custom is not None:
                c = self._custom(custom, "cost", N, x, v, var)
                S = c if S is None else S + c
            else:
                if t:  # eq. 7.11, state term (x_0's is the same for every sample: cancels in eq. 7.8)
                    c = quadratic(err(x, rows[t]))
                    S = c if S is None else S + c
                if gamma:
                    c = gamma * torch.sqrt(var.sum(1))  # eq. 7.11, gamma * sigma
                    S = c if S is None else S + c
                if R is not None:
                    c = ((v @ R) * v).sum(1)  # eq. 7.11, control term
                    S = c if S is None else S + c
            x = mean  # eq. 7.5: roll out the predictive mean
            states.append(x)
        if terminal is not None:
            c = self._custom(terminal, "terminal_cost", N, x)
            S = c if S is None else S + c
        elif rows is not None:
            c = quadratic(err(x, rows[len(us)]))  # eq. 7.12, terminal cost
            S = c if S is None else S + c
        if S is None:  # a custom cost always adds, the default has a terminal cost
            S = torch.zeros(N, dtype=self.dtype)
        # one reduction for both the check and the weights (min and max of S)
        lo, hi = torch.aminmax(S)
        finite = math.isfinite(float(lo)) and math.isfinite(float(hi))
        if check:  # the default costs score every mean (see _check_predictions)
            default = custom is None and terminal is None and rows is not None
            self._check_predictions(calls, costs_finite=finite if default else None)
        return S, states, (lo if finite else None)

    def thesis_cost(self, x: Any, u: Any, var: Any, target: Any = None) -> Any:
        """Eq. 7.11's running cost of one step, ``(N,)``: ``e^T Q e + gamma sigma + u^T R u``
        with ``e = x - target`` (default: the goal; angles wrapped) and ``sigma =
        sqrt(sum_d var_d)`` of the transition taken. The default ``cost``; a custom cost
        can add to it (an obstacle, a workspace bound)."""
        torch = self._torch
        g = self.goal if target is None else target
        if g is None:
            raise ValidationError("MPPI.thesis_cost needs a goal: call set_goal(goal) or pass "
                                  "target=")
        S = self._quadratic(self.state_error(x, g))
        if self.gamma:
            S = S + self.gamma * torch.sqrt(var.sum(1))
        if self.R is not None:
            S = S + ((u @ self.R) * u).sum(1)
        return S

    def _custom(self, fn: Callable[..., Any], what: str, n: int, *args: Any) -> Any:
        c = fn(*args)
        torch = self._torch
        if not torch.is_tensor(c):
            c = torch.as_tensor(np.asarray(c), dtype=self.dtype)
        if tuple(c.shape) != (n,):
            raise ConfigError(f"MPPI {what} {getattr(fn, '__name__', fn)!r} returned shape "
                              f"{tuple(c.shape)}; it must return one cost per sample, ({n},)")
        return c

    def _weights(self, S: Any, smin: Any = None) -> Any:
        """Eq. 7.8's normalised weights of the costs ``S`` ``(N,)``. ``smin``: ``S.min()``,
        given when every cost is known to be finite (:meth:`_rollout` knows it), which
        skips the NaN/inf handling (it would change nothing)."""
        torch = self._torch
        p = self.params
        if smin is None:
            inf = float("inf")
            S = torch.nan_to_num(S, nan=inf, posinf=inf)
            smin = S.min()
            if not math.isfinite(float(smin)):
                raise ForwardModelError(
                    "every sampled trajectory has an infinite cost; the forward model's "
                    "predictions overflow the cost (scale the state, lower Q/gamma, or bound "
                    "the controls)")
        if p.h is not None:
            z = S - smin
            # PI2-style normalisation (Theodorou et al. 2010): costs mapped to [0, 1], then h
            # (z >= 0 and NaN-free: the largest finite z, without a masked copy)
            span = torch.nan_to_num(z, posinf=0.0).max()
            z = p.h * z / span if float(span) > 0 else z * 0
            w = torch.exp(-z)
        else:
            # exp(-(S - smin) / lambda) (eq. 7.8) as exp((smin - S) / lambda): a - b is
            # exactly -(b - a) and (-z) / lambda exactly -(z / lambda), so the same values
            # with one op fewer (and none for lambda = 1: z / 1 is z)
            w = smin - S
            if p.temperature != 1.0:
                w = w / p.temperature
            w = w.exp_()
        return w.div_(w.sum())

    # ------------------------------------------------------------------ control
    def optimise(self, x: Any) -> Any:
        """Refine the window ``U`` from state ``x`` with ``L + 1`` iterations (Alg. 14's
        ``for l = 0 to L``); returns ``U`` ``(T, du)`` (a tensor). Does not shift.

        Runs under ``torch.inference_mode()`` (no autograd bookkeeping on any tensor op,
        the dynamics' included: the same arithmetic, less overhead per op); the window is
        an inference tensor, read-only outside it (``shift`` makes a new one)."""
        with self._torch.inference_mode():
            return self._optimise(x)

    def _optimise(self, x: Any) -> Any:
        torch = self._torch
        p = self.params
        if self.goal is None and self.cost is None:
            raise ValidationError("MPPI has no goal: call set_goal(goal) or set_reference(waypoints)")
        x0 = self._state(x, "state")
        targets = self._targets(x0) if self.goal is not None else None
        rows = None if targets is None else targets.unbind(0)
        diagnostics = self.diagnostics
        N, T, du = p.n_samples, p.horizon, self.du
        Tdu = T * du
        # the eta of each iteration (eq. 7.10's decay, in Python floats as ever) and as
        # 0-d tensors of our dtype: the same rounded value an op on a Python float uses
        etas = []
        eta = self._eta0
        for _ in range(p.decay_steps + 1):
            etas.append(eta)
            eta *= p.decay_rate  # exploration decay
        eta_t = torch.tensor(etas, dtype=self.dtype).unbind(0)
        # Everything per sample flattened to (N, T du), the memory layout of (N, T, du):
        # the same elements, and step t's controls V[:, t] are the same strided view;
        # per-control constants repeated per step
        base = self.noise_base.repeat(T)
        lo: Any = None
        hi: Any = None
        if self.u_min is not None and self.u_max is not None:
            lo, hi = self.u_min.repeat(T), self.u_max.repeat(T)
        bounded = lo is not None
        xN = x0.expand(N, self.dx)
        eps = torch.empty(N, Tdu, dtype=self.dtype)  # refilled in place per iteration
        self.etas_, stds = [], []
        states: list[Any] = []
        U = self.U.reshape(1, Tdu)
        for it in range(p.decay_steps + 1):
            torch.randn(N, Tdu, generator=self.generator, out=eps)
            V = eps * eta_t[it]  # eq. 7.10: eta * eps * base, in that order, then + U
            V.mul_(base)
            V.add_(U)
            if bounded:
                V.clamp_(lo, hi)
            us = [V.narrow(1, t * du, du) for t in range(T)]
            S, states, smin = self._rollout(xN, us, rows)
            w = self._weights(S, smin)  # eq. 7.8
            # eq. 7.9 with the bounded perturbation V - U, so U stays a convex combination
            # of bounded controls (within bounds, never NaN)
            # = torch.tensordot(w, V - U, dims=1), the same mm without its Python wrapper
            U = U + torch.mm(w.view(1, N), V - U)
            self.etas_.append(etas[it])
            if diagnostics:
                stds.append(eps.std())
        U = U.view(T, du)
        if not bool(torch.isfinite(U).all()):
            raise ForwardModelError(f"MPPI produced non-finite controls {U.numpy()} from state {x0.numpy()}")
        self.U = U
        if diagnostics:
            self.rollouts_ = torch.stack(states, 1).detach().numpy()
            # std of the unbounded perturbations in units of the base std (1/sqrt(rho dt)
            # for eq. 7.10, noise_sigma otherwise): eta * std(eps)
            self.noise_std_ = [e * float(sd) for e, sd in zip(self.etas_, stds, strict=True)]
        else:
            self.rollouts_, self.noise_std_ = None, []
        return U

    def shift(self) -> None:
        """Receding horizon: drop the executed control, append ``u_init`` (warm start)."""
        self.U = self._torch.cat([self.U[1:], self.u_init[None]], 0)

    def command_tensor(self, x: Any) -> Any:
        """Fast path: optimise from ``x``, return the first control as a tensor ``(du,)``,
        shift the window."""
        U = self.optimise(x)
        u0 = U[0].clone()
        self.shift()
        return u0

    def command(self, x: Any) -> np.ndarray:
        """The control ``(du,)`` to execute in state ``x`` ``(dx,)`` (numpy in, numpy out)."""
        return self.command_tensor(x).numpy().astype(float)

    def predict(self, x: Any, u: Any) -> tuple[np.ndarray, float]:
        """Predicted next state ``(dx,)`` and scalar std ``sqrt(sum var)`` of one action."""
        xt = self._state(x, "state")[None]
        ut = self._tensor(u).reshape(1, self.du)
        mean, var = self._call_dynamics(xt, ut)
        self._check_predictions([(xt, ut, mean, var)])
        return mean[0].numpy().astype(float), float(self._torch.sqrt(var[0].sum()))
