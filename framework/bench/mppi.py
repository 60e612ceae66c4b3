"""Benchmark ``mppi``: one control decision of Experiment 2 (N = 150, T = 2, L = 20).

Side by side in this process, on the same fitted E-MDN forward model, from the same
state, with the same sample count and the same number of path-integral iterations per
decision, best-of-k wall time for both:

* ``decision_s``: :class:`mantra.control.mppi.MPPI` (Alg. 14: L + 1 = 21 iterations, then
  the window shift), dynamics through the model's torch fast path.
* ``pytorch_mppi_decision_s``: ``pytorch_mppi.MPPI`` driving the same model. It does one
  iteration per ``command()`` call and shifts its window *before* optimising, so one
  decision is 21 calls: the first with ``shift_nominal_trajectory=True``, the other 20
  with ``False`` (refinement without shifting) -- the same 21 iterations and one shift.
  Its dynamics is ``x + mean`` of the same ``predict_tensor`` call, its running cost the
  same ``(x - g)^T Q (x - g)`` (gamma = 0 as in Experiment 2), its noise the std of eq.
  7.10 (rho = 1, dt = 0.05) and the same control bounds.
* ``analytic_decision_s`` / ``pytorch_mppi_analytic_decision_s`` /
  ``analytic_mppi_speedup``: the same decision on a cheap analytic model (the box moves
  3 cm along the push direction rotated into the world by its yaw, a constant variance),
  where the controllers' own work, not the model, decides the time. Both get the same
  torch function; ours also reads its constant variance.
* ``gp_decision_s`` (when a ``gp`` forward model is registered): our MPPI with the GP
  trained on 1,000 pushes; ``emdn_vs_gp_speedup = gp_decision_s / decision_s``.

The push data are synthetic random pushes of the analytic planar push world
(:mod:`mantra.control.push_data`; no backend). The E-MDN is the thesis' Experiment 1
architecture (M = 10 members, 3 hidden layers of 20 units, K = 1) trained on the same
1,000 pushes for a short schedule: decision time does not depend on how long the weights
were trained. If the ``forward_models`` benchmark module is present, its metrics
(batched vs sequential ensemble training, GP vs scikit-learn) are merged in.
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

import mantra
from mantra.control.dynamics import forward_model_dynamics
from mantra.control.mppi import MPPI
from mantra.control.push_data import random_pushes

N, T, L = 150, 2, 20
Q = [1.5, 1.5, 0.01]
U_MIN, U_MAX = [-1.0, -1.0, 0.0], [1.0, 1.0, 1.0]


def _fit(name: str, data: Any, **params: Any) -> Any:

    return mantra.registry.get("forward_model", name)(**params).fit(data)


def _ours(model: Any, seed: int = 0, dyn: Any = None) -> Any:

    c = MPPI(dyn or forward_model_dynamics(model), 3, 3, n_samples=N, horizon=T, decay_steps=L,
             Q=Q, gamma=0.0, u_min=U_MIN, u_max=U_MAX, rho=1.0, dt=0.05, wrap_dims=[2],
             seed=seed)
    c.set_goal([0.4, 0.2, 0.0])
    return c


def analytic_push(x: Any, u: Any) -> tuple[Any, Any]:
    """The cheap analytic model: the box moves 3 cm along ``u``'s direction rotated by
    its yaw ``x[:, 2]`` and turns by ``0.1 (a - 0.5)`` (``a``: the contact location);
    variance 1e-4 everywhere. Torch in, torch out."""
    import torch

    c, s = torch.cos(x[:, 2]), torch.sin(x[:, 2])
    d = 0.03 * u[:, :2]
    nxt = torch.stack([x[:, 0] + c * d[:, 0] - s * d[:, 1], x[:, 1] + s * d[:, 0] + c * d[:, 1],
                       x[:, 2] + 0.1 * (u[:, 2] - 0.5)], 1)
    return nxt, torch.full_like(x, 1e-4)


def _pytorch_mppi(model: Any, dyn: Any = None) -> Any:
    import torch
    from pytorch_mppi import MPPI as PeerMPPI

    goal = torch.tensor([0.4, 0.2, 0.0])
    Qm = torch.diag(torch.tensor(Q))
    std = 1.0 / np.sqrt(1.0 * 0.05)  # eq. 7.10 with rho = 1, dt = 0.05, eta = 1

    def dynamics(x: Any, u: Any) -> Any:
        if dyn is not None:  # the analytic model: the same function ours gets, unwrapped
            return dyn(x, u)[0]
        # the forward model's yaw wrapped, as forward_model_dynamics does for ours
        mean, _ = model.predict_tensor(x, u, check_finite=False)
        nxt = x + mean
        nxt[:, 2] = torch.remainder(nxt[:, 2] + np.pi, 2 * np.pi) - np.pi
        return nxt

    def running_cost(x: Any, u: Any) -> Any:
        e = x - goal
        e[:, 2] = torch.remainder(e[:, 2] + np.pi, 2 * np.pi) - np.pi
        return ((e @ Qm) * e).sum(1)

    return PeerMPPI(dynamics, running_cost, 3, torch.eye(3) * std**2, num_samples=N,
                    horizon=T, lambda_=1.0, u_min=torch.tensor(U_MIN), u_max=torch.tensor(U_MAX))


def _interleaved_best(fns: list[Any], repeat: int) -> list[float]:
    """Best-of-``repeat`` wall time of each function, timed in turn each round (one
    warm-up call each first)."""
    import time

    for f in fns:
        f()
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for i, f in enumerate(fns):
            t0 = time.perf_counter()
            f()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def _forward_model_metrics(quick: bool) -> dict[str, float]:
    try:
        mod = importlib.import_module("mantra.bench.forward_models")
    except ImportError:
        return {}
    out = mod.run(quick=quick)
    return {k: float(v) for k, v in out.items()}


def run(quick: bool = False) -> dict[str, float]:
    import torch


    torch.manual_seed(0)
    repeat = 3 if quick else 7
    data = random_pushes(200 if quick else 1000, seed=0)
    emdn = _fit("emdn", data, n_members=10, hidden=[20, 20, 20], n_components=1,
                epochs=2 if quick else 20, batch_size=32, random_state=0, device="cpu")
    x0 = np.array([0.0, 0.0, 0.0])
    x0_t = torch.tensor(x0, dtype=torch.float32)

    ours = _ours(emdn)
    peer = _pytorch_mppi(emdn)

    def peer_decision() -> Any:
        u = peer.command(x0_t, shift_nominal_trajectory=True)
        for _ in range(L):  # L + 1 = 21 iterations per decision, one shift
            u = peer.command(x0_t, shift_nominal_trajectory=False)
        return u

    xb = torch.zeros(N, 3)
    ub = torch.rand(N, 3, generator=torch.Generator().manual_seed(0))

    def model_calls() -> None:  # the forward-model work inside one decision, alone
        for _ in range((L + 1) * T):
            emdn.predict_tensor(xb, ub, check_finite=False)

    # interleaved best-of-k: a load spike on the shared machine hits both sides alike
    decision_s, peer_s, model_s = _interleaved_best(
        [lambda: ours.command_tensor(x0_t), peer_decision, model_calls], repeat)
    ours_a, peer_a = _ours(None, dyn=analytic_push), _pytorch_mppi(None, dyn=analytic_push)

    def peer_analytic() -> Any:
        u = peer_a.command(x0_t, shift_nominal_trajectory=True)
        for _ in range(L):
            u = peer_a.command(x0_t, shift_nominal_trajectory=False)
        return u

    analytic_s, peer_analytic_s = _interleaved_best(
        [lambda: ours_a.command_tensor(x0_t), peer_analytic], repeat)
    metrics = {
        "analytic_decision_s": analytic_s,
        "pytorch_mppi_analytic_decision_s": peer_analytic_s,
        "analytic_mppi_speedup": peer_analytic_s / analytic_s,
        "decision_s": decision_s,
        "pytorch_mppi_decision_s": peer_s,
        "mppi_speedup": peer_s / decision_s,
        # 42 model calls alone: the floor both controllers share (speedup is bounded by
        # (model + peer overhead) / (model + our overhead))
        "model_calls_per_decision_s": model_s,
        # what a controller with no work of its own would reach against the peer on
        # these model calls: the ceiling of mppi_speedup
        "mppi_speedup_bound": peer_s / model_s,
        "model_share_of_decision": model_s / decision_s,
        "n_samples": float(N), "horizon": float(T), "decay_steps": float(L),
        "iterations_per_decision": float(L + 1),
    }
    if "gp" in mantra.registry.names("forward_model"):
        gp = _fit("gp", random_pushes(200 if quick else 1000, seed=1))
        gp_ctrl = _ours(gp)
        # a GP decision takes seconds: best-of-2 for both sides of this ratio
        gp_s, decision_s2 = _interleaved_best(
            [lambda: gp_ctrl.command_tensor(x0_t), lambda: ours.command_tensor(x0_t)], 2)
        metrics["gp_decision_s"] = gp_s
        metrics["emdn_vs_gp_speedup"] = gp_s / decision_s2
        metrics["gp_training_pushes"] = float(200 if quick else 1000)
    metrics.update(_forward_model_metrics(quick))
    return metrics
