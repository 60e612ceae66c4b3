"""Experiments 3 and 4 of chapter 7 on the friction-patch world (thesis section 7.3.3-7.3.4).

The world is :class:`~mantra.control.friction_patch.FrictionPatchWorld`: a rough patch of
higher friction lies on the straight line from the start to the goal (Fig. 7.5), and a
push's outcome depends on how much of the box is on it. A forward model is trained on
random pushes of that world with the pushes that start over the patch removed (the
lesion of Fig. 7.4, :func:`mantra.control.push_data.lesion`); :func:`lesion_measures`
says whether its predicted uncertainty is higher there.

* Experiment 3 (:func:`run_experiment3`): MPPI (Alg. 14) from start to goal with the
  uncertainty cost of eq. 7.11, ``gamma`` for the first ``gamma_pushes`` pushes and 0
  after (the thesis: gamma = 115 for 150 pushes), or ``gamma = 0`` throughout.
* Experiment 4 (:func:`run_experiment4`): Alg. 15 optimises way-points over the model's
  uncertainty heat map (:func:`heat_map`), then MPPI with ``gamma = 0`` tracks them.

:func:`thesis_mppi` is Experiment 3's MPPI (Fig. 7.5 caption); :func:`our_mppi` the
project's settings (:mod:`mantra.control.experiments`), a variant under its own name.
The controller's dynamics is either a trained forward model (queried with unit push
directions, :func:`mantra.control.push_pipeline.push_dynamics`) or ``"synthetic"``: the
world's nominal push (a ``push_length`` translation) plus a known high-variance disc over
the patch (:func:`~mantra.control.uncertainty_map.with_uncertainty_region`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.control.closed_loop import ClosedLoopResult, run_closed_loop
from mantra.control.dynamics import Dynamics
from mantra.control.friction_patch import FrictionPatchWorld
from mantra.control.mppi import MPPI, MPPIParams
from mantra.control.push_collection import random_actions
from mantra.control.push_pipeline import push_dynamics
from mantra.control.push_world import unit_direction
from mantra.control.trajectory_optimiser import (
    OptimisedTrajectory,
    StateConstraints,
    optimise_trajectory,
    path_length,
)
from mantra.control.uncertainty_map import (
    GridUncertainty,
    uncertainty_heat_map,
    with_uncertainty_region,
)
from mantra.interfaces.forward_model import BaseForwardModel

START = (0.0, 0.0, 0.0)
GOAL = (0.6, 0.0, 0.0)
#: where the random pushes reset the box (x_min, x_max, y_min, y_max), and the heat map
DATA_WORKSPACE = (-0.1, 0.7, -0.3, 0.3)
MAP_XLIM, MAP_YLIM = (-0.1, 0.7), (-0.3, 0.3)
#: Alg. 15's state box (the heat map's extent, orientation free)
TRACK_BOX = ([-0.1, -0.3, -np.pi], [0.7, 0.3, np.pi])
#: the synthetic condition's peak variance over the patch (per state dimension)
SYNTHETIC_PEAK_VAR = 1e-4


def thesis_mppi(gamma: float, seed: int = 0) -> MPPIParams:
    """Experiment 3's MPPI (Fig. 7.5): Q = diag(0.5, 0.5, 0.5), h = 2, rho = 2, T = 2,
    dt = 0.05, N = 10, L = 0, R = 0; push directions in [-1, 1]^2, contact fixed at 0.5
    (the push goes through the centre, so it is unused)."""
    return MPPIParams(n_samples=10, horizon=2, decay_steps=0, Q=[0.5, 0.5, 0.5], h=2.0,
                      rho=2.0, dt=0.05, gamma=gamma, u_min=[-1.0, -1.0, 0.5],
                      u_max=[1.0, 1.0, 0.5], u_init=[0.0, 0.0, 0.5], wrap_dims=[2],
                      dtype="float64", seed=seed)


def our_mppi(gamma: float, seed: int = 0) -> MPPIParams:
    """The project's MPPI for these experiments (:mod:`mantra.control.experiments`): N =
    64, T = 4, L = 2, eq. 7.8 with lambda = 0.01, rho = dt = 1, Q = diag(1, 1, 0)."""
    return MPPIParams(n_samples=64, horizon=4, decay_steps=2, Q=[1.0, 1.0, 0.0], rho=1.0,
                      dt=1.0, temperature=0.01, gamma=gamma, u_min=[-1.0, -1.0, 0.5],
                      u_max=[1.0, 1.0, 0.5], u_init=[0.0, 0.0, 0.5], wrap_dims=[2],
                      dtype="float64", seed=seed)


def controller_dynamics(model: BaseForwardModel | str, world: FrictionPatchWorld) -> Dynamics:
    """The dynamics MPPI plans with: a trained model at unit directions, or
    ``"synthetic"`` (module docstring)."""
    if not isinstance(model, str):
        return push_dynamics(model)
    if model != "synthetic":
        from mantra.errors import ValidationError

        raise ValidationError(f"controller model {model!r}: give a trained forward model or "
                              "'synthetic'")
    step = world.params.push_length

    def nominal(x: Any, u: Any) -> tuple[Any, Any]:
        if type(x).__module__.startswith("torch"):
            import torch

            d = unit_direction(u)[:, :2]
            c, s = torch.cos(x[:, 2]), torch.sin(x[:, 2])
            dx = torch.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1],
                              torch.zeros_like(c)], 1)
            return x + step * dx, torch.zeros_like(x)
        xn, dn = np.asarray(x, float), unit_direction(np.asarray(u, float))[:, :2]
        cn, sn = np.cos(xn[:, 2]), np.sin(xn[:, 2])
        dxn = np.stack([cn * dn[:, 0] - sn * dn[:, 1], sn * dn[:, 0] + cn * dn[:, 1],
                        np.zeros_like(cn)], 1)
        return xn + step * dxn, np.zeros_like(xn)

    return with_uncertainty_region(nominal, world.params.patch_centre, world.params.patch_radius,
                                   SYNTHETIC_PEAK_VAR)


def heat_map(dynamics: Dynamics, resolution: int = 33, n_actions: int = 32, seed: int = 0
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fig. 7.4's map: the predicted std ``sqrt(sum_d var_d)`` over x, y, theta (what
    eq. 7.11 penalises) averaged over ``n_actions`` unit-direction actions (Monte Carlo
    marginalisation over the actions, section 7.3.1), at theta = 0 on the map's grid."""
    actions = unit_direction(random_actions(np.random.default_rng(seed), n_actions))
    return uncertainty_heat_map(dynamics, MAP_XLIM, MAP_YLIM, resolution, actions)


def region_masks(xs: np.ndarray, ys: np.ndarray, world: FrictionPatchWorld,
                 margin: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Grid points ``(len(ys), len(xs))`` inside the lesioned disc, and farther than
    ``margin`` beyond it."""
    gx, gy = np.meshgrid(xs, ys)
    c, r = world.params.patch_centre, world.params.patch_radius
    dist = np.hypot(gx - c[0], gy - c[1])
    return dist <= r, dist > r + margin


def lesion_measures(dynamics: Dynamics, world: FrictionPatchWorld, seed: int = 0
                    ) -> dict[str, float]:
    """The heat map's mean std inside the lesioned disc, outside it (farther than 5 cm
    beyond its edge), their ratio, and the fraction of outside grid points below the
    inside mean."""
    xs, ys, H = heat_map(dynamics, seed=seed)
    inside, outside = region_masks(xs, ys, world)
    hin, hout = float(H[inside].mean()), float(H[outside].mean())
    return {"sigma_in": hin, "sigma_out": hout, "ratio_in_out": hin / hout,
            "fraction_out_below_in": float((H[outside] < hin).mean()),
            "sigma_max": float(H.max()), "sigma_min": float(H.min())}


def member_spread_measures(model: Any, world: FrictionPatchWorld, seed: int = 0,
                           resolution: int = 33, n_actions: int = 32) -> dict[str, float]:
    """For an ensemble (a model with ``member_moments``): the members' disagreement, the
    std of their mean predictions summed over x, y, theta (the meta-uncertainty part of
    eq. 7.6), averaged over the heat map's actions, inside the lesioned disc and outside
    (as :func:`lesion_measures`)."""
    xs = np.linspace(*MAP_XLIM, resolution)
    ys = np.linspace(*MAP_YLIM, resolution)
    gx, gy = np.meshgrid(xs, ys)
    S = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], 1)
    A = unit_direction(random_actions(np.random.default_rng(seed), n_actions))
    X, U = np.repeat(S, len(A), 0), np.tile(A, (len(S), 1))
    mu_m, _ = model.member_moments(X, U)
    spread = np.sqrt(np.asarray(mu_m).var(0).sum(-1)).reshape(len(S), -1).mean(1)
    spread = spread.reshape(gx.shape)
    inside, outside = region_masks(xs, ys, world)
    sin, sout = float(spread[inside].mean()), float(spread[outside].mean())
    return {"spread_in": sin, "spread_out": sout, "spread_ratio_in_out": sin / sout}


def path_metrics(r: ClosedLoopResult, world: FrictionPatchWorld, tol: float,
                 tol_angle: float) -> dict[str, float]:
    """What a run did: final position (m) and orientation (rad) errors, reached (both
    within ``tol`` / ``tol_angle`` at the final state), path length, the fraction of
    pushes that started with the box centre in the lesioned disc and with any of the box
    on the patch, and the largest |y|."""
    x, g = r.states, r.goal
    pos = float(np.linalg.norm(x[-1, :2] - g[:2]))
    ang = float(abs(np.remainder(x[-1, 2] - g[2] + np.pi, 2 * np.pi) - np.pi))
    starts = x[:-1] if len(x) > 1 else x
    frac = world.patch_fraction(starts)
    return {"position_error": pos, "orientation_error": ang,
            "reached_pose": float(pos <= tol and ang <= tol_angle),
            "path_length": path_length(x),
            "fraction_in_lesion": float(world.on_patch(starts).mean()),
            "fraction_touching_patch": float((frac > 0).mean()),
            "max_abs_y": float(np.abs(x[:, 1]).max())}


def run_experiment3(dynamics: Dynamics, world: FrictionPatchWorld, mppi: MPPIParams, *,
                    gamma_pushes: int, max_pushes: int, tol: float,
                    record_rollouts: bool = False) -> ClosedLoopResult:
    """Alg. 14 from :data:`START` to :data:`GOAL`: eq. 7.11's ``gamma = mppi.gamma`` for
    the first ``gamma_pushes`` pushes, then 0. Stops at ``tol`` (position) or
    ``max_pushes``."""
    g = float(mppi.gamma)
    ctrl = MPPI(dynamics, 3, 3, params=mppi)
    return run_closed_loop(ctrl, world.step, np.asarray(START), np.asarray(GOAL), max_pushes,
                           tol, tol_dims=[0, 1],
                           gamma_schedule=lambda k: g if k < gamma_pushes else 0.0,
                           record_rollouts=record_rollouts)


def run_experiment4(dynamics: Dynamics, world: FrictionPatchWorld, mppi: MPPIParams, *,
                    max_pushes: int, tol: float, seed: int = 0, n_waypoints: int = 25,
                    beta: float = 0.0, record_rollouts: bool = False
                    ) -> tuple[ClosedLoopResult, OptimisedTrajectory,
                               tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Alg. 15 over the model's heat map (within :data:`TRACK_BOX`), then Alg. 14 with
    ``gamma = 0`` tracks the way-points (``mppi.gamma`` is ignored). ``beta`` is the
    optimiser's smoothness weight (:mod:`mantra.control.trajectory_optimiser`; 0 is eq.
    7.13 as printed). Returns the run, the optimised path and the heat map."""
    heat = heat_map(dynamics, seed=seed)
    cons = StateConstraints(x_min=TRACK_BOX[0], x_max=TRACK_BOX[1])
    opt = optimise_trajectory(np.asarray(START), np.asarray(GOAL), GridUncertainty(*heat), cons,
                              beta=beta, n_waypoints=n_waypoints, noise_std=[0.02, 0.02, 0.0],
                              max_iters=300, seed=seed)
    ctrl = MPPI(dynamics, 3, 3, params=mppi.model_copy(update={"gamma": 0.0}))
    ctrl.set_reference(opt.states)
    r = run_closed_loop(ctrl, world.step, np.asarray(START), None, max_pushes, tol,
                        tol_dims=[0, 1], record_rollouts=record_rollouts)
    return r, opt, heat
