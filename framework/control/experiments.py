"""Experiments 3 and 4 of chapter 7 on the analytic push world, with our MPPI settings.

This is the project's demonstration of the two controllers, not the thesis' protocol.
Experiments 3 and 4 as the thesis ran them (a world whose dynamics depend on where the
box is, a learnt E-MDN on lesioned data, Experiment 3's MPPI settings, seeded trials,
a results folder) are :mod:`mantra.control.patch_experiments` on the friction-patch world
(:mod:`mantra.control.friction_patch`), run as the ``push_experiment`` campaign
(``results/push_experiments3_4/``).

The world here is the analytic planar quasi-static push model with the box pushed
through its centre (:class:`~mantra.control.planar_push.PlanarPushModel`,
``through_centre=True``), not a physics backend. A push's outcome does not depend on
where the box is, so lesioning the data removes nothing a model could miss. The
controller's forward model is one of

* ``"synthetic"``: the world's own dynamics plus a known high-variance disc
  (:func:`~mantra.control.uncertainty_map.with_uncertainty_region`), or
* any ``forward_model`` plugin (``"emdn"``, ``"gp"``, ``"mdn"``, ``"physics"``, one of
  yours) trained on pushes of that world from a *lesioned* data set (no data inside the
  disc), with :data:`LESIONED_TRAINING` where its ``Params`` have those fields and its
  ``Params`` defaults otherwise. Measured for the E-MDN on 1,500 pushes: the members
  agree across the hole and its predicted std there is no higher than elsewhere (the
  heat map varies by ~1 %), so gamma > 0 only follows that flat field. On the
  friction-patch world the lesion does show (``results/push_experiments3_4/README.md``).

Unlike the backend push world and the friction-patch world, which execute only the
direction of ``(px, py)`` (their models train on and are queried with
:func:`~mantra.control.push_world.unit_direction`), this world pushes
``push_length * min(|(px, py)|, 1)``: the length of the direction vector is part of the
action, so its models see the raw actions.

Experiment 3 (:func:`uncertainty_averse_experiment`): MPPI (Alg. 14) from start to goal
with ``gamma = 0`` and with ``gamma > 0`` (penalised for the first ``gamma_pushes``
pushes, then 0, as the thesis did); the disc lies on the straight line between them.
Experiment 4 (:func:`tracking_experiment`): Alg. 15 optimises way-points over the heat
map within box bounds and a forbidden disc, then MPPI with ``gamma = 0`` tracks them.

The default MPPI settings here are ours (N = 64, T = 4, L = 2, lambda = 0.01, rho = dt =
1, control bounds [-1, 1]^2 and a = 0.5), not Experiment 3's (N = 10, L = 0, h = 2, rho =
2; ``profile="thesis"``): with those, on this world, the box wanders before it heads for
the goal. gamma is given relative to the heat map: ``gamma = gamma_rel / (max H - min
H)``, so one setting serves both models.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np

from mantra.control.closed_loop import ClosedLoopResult, run_closed_loop
from mantra.control.dynamics import Dynamics, forward_model_dynamics
from mantra.control.mppi import MPPI
from mantra.control.planar_push import PlanarPushModel
from mantra.control.push_data import lesion, uniform_box_pushes
from mantra.control.trajectory_optimiser import StateConstraints, optimise_trajectory, path_length
from mantra.control.uncertainty_map import (
    GridUncertainty,
    uncertainty_heat_map,
    with_uncertainty_region,
)
from mantra.errors import ValidationError
from mantra.interfaces.forward_model import BaseForwardModel
from mantra.registry import registry

START = np.array([0.0, 0.0, 0.0])
GOAL = np.array([0.6, 0.0, 0.0])
REGION = (0.3, 0.0)
REGION_RADIUS = 0.08
XLIM, YLIM = (-0.2, 0.8), (-0.5, 0.5)
#: model name: "synthetic" or a forward_model plugin
Model = str
#: training budget of a learned model on the 1,500 lesioned pushes (ours, seconds on one
#: core), applied to the fields the model's Params have (an E-MDN takes all of them, a GP
#: none); ``model_params`` goes over it
LESIONED_TRAINING: dict[str, Any] = {"n_members": 5, "hidden": [32, 32], "epochs": 60,
                                     "learning_rate": 3e-3, "device": "cpu"}
Profile = Literal["ours", "thesis"]


def push_world(seed: int = 0) -> PlanarPushModel:
    """The stand-in world: 3 cm pushes through the box centre."""
    return PlanarPushModel(push_length=0.03, through_centre=True, seed=seed)


def controller_dynamics(model: Model, world: PlanarPushModel, seed: int = 0,
                        model_params: dict[str, Any] | None = None
                        ) -> tuple[Dynamics, Literal["torch", "numpy"]]:
    """The forward model the controller plans with (see the module docstring), and the
    array type it takes natively (both also take numpy, as the heat maps need)."""
    if model == "synthetic":
        return with_uncertainty_region(world.dynamics, REGION, REGION_RADIUS, 0.01), "numpy"

    if model not in registry.names("forward_model"):
        raise ValidationError(
            f"experiment model {model!r} is neither 'synthetic' nor a forward_model plugin; "
            f"choose one of synthetic, {', '.join(registry.names('forward_model'))}")
    cls = registry.get("forward_model", model)
    fields = cls.Params.model_fields
    kw = {k: v for k, v in LESIONED_TRAINING.items() if k in fields}
    if "random_state" in fields:
        kw["random_state"] = seed
    kw.update(model_params or {})
    data = uniform_box_pushes(1500, world, (XLIM[0] - 0.05, XLIM[1] + 0.05,
                                            YLIM[0] - 0.05, YLIM[1] + 0.05),
                              seed=seed, theta=0.0)
    fitted = cls(**kw).fit(lesion(data, REGION, 0.1))
    torch_native = type(fitted)._predict_torch is not BaseForwardModel._predict_torch
    return forward_model_dynamics(fitted), "torch" if torch_native else "numpy"


def _mppi(dynamics: Dynamics, arrays: Literal["torch", "numpy"], gamma: float, seed: int,
          profile: Profile = "ours") -> MPPI:
    common: dict[str, Any] = dict(gamma=gamma, u_min=[-1.0, -1.0, 0.5], u_max=[1.0, 1.0, 0.5],
                                  wrap_dims=[2], dynamics_arrays=arrays, dtype="float64",
                                  seed=seed)
    if profile == "thesis":  # Experiment 3 (Fig. 7.5 caption)
        return MPPI(dynamics, 3, 3, n_samples=10, horizon=2, decay_steps=0, Q=[0.5, 0.5, 0.5],
                    h=2.0, rho=2.0, dt=0.05, **common)
    return MPPI(dynamics, 3, 3, n_samples=64, horizon=4, decay_steps=2, Q=[1.0, 1.0, 0.0],
                rho=1.0, dt=1.0, temperature=0.01, **common)


def heat_map(dynamics: Dynamics, resolution: int = 41, seed: int = 0
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fig. 7.4's map: mean predicted std over 16 random centre pushes per box position."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(-1.0, 1.0, (16, 2))
    actions = np.concatenate([d, np.full((16, 1), 0.5)], 1)
    return uncertainty_heat_map(dynamics, XLIM, YLIM, resolution, actions)


def _run_report(r: ClosedLoopResult) -> dict[str, float]:
    out = r.summary()
    out["max_abs_y"] = float(np.abs(r.states[:, 1]).max())
    out["min_distance_to_region"] = float(
        np.hypot(r.states[:, 0] - REGION[0], r.states[:, 1] - REGION[1]).min())
    out["path_length"] = path_length(r.states)
    return out


def _aggregate(reports: list[dict[str, float]]) -> dict[str, float]:
    """Mean of every metric over trials, plus its min and max (``reached`` becomes the
    fraction of trials that reached the goal)."""
    out: dict[str, float] = {}
    for k in reports[0]:
        v = np.array([r[k] for r in reports], dtype=float)
        out[k] = float(v.mean())
        if len(v) > 1 and k != "reached":
            out[f"{k}_min"], out[f"{k}_max"] = float(v.min()), float(v.max())
    return out


def uncertainty_averse_experiment(model: Model = "synthetic", *, profile: Profile = "ours",
                                  gamma: float | None = None, gamma_rel: float = 0.3,
                                  gamma_pushes: int | None = None, max_steps: int | None = None,
                                  seed: int = 0, n_trials: int = 1,
                                  out_dir: str | Path | None = None,
                                  model_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """Experiment 3: gamma = 0 goes straight through the uncertain disc, gamma > 0 around.

    Parameters
    ----------
    profile : "ours" or "thesis"
        MPPI settings: ours (module docstring; gamma from ``gamma_rel``, penalised for 40
        pushes, at most 150) or Experiment 3's (N = 10, T = 2, L = 0, h = 2, rho = 2,
        dt = 0.05, Q = diag(0.5, 0.5, 0.5), gamma = 115 for 150 pushes, at most 300).
    gamma : float, optional
        Absolute uncertainty penalty (overrides the profile's).
    model_params : dict, optional
        Training parameters of a learned model, over :data:`LESIONED_TRAINING`.
    seed, n_trials : int
        Trials use seeds ``seed .. seed + n_trials - 1`` (world noise stream, model
        training, controller noise); the picture shows the first.

    Returns
    -------
    dict
        ``{"model", "profile", "gamma", "gamma_pushes", "n_trials", "gamma_0": {...},
        "gamma_pos": {...}, "figure"}``; per condition the mean (and min/max) over trials of
        pushes, initial/final cost, mean predicted sigma along the path, reached (fraction,
        within 2 cm), the largest |y| and the closest approach to the disc's centre.
    """
    thesis = profile == "thesis"
    pushes = gamma_pushes if gamma_pushes is not None else (150 if thesis else 40)
    steps = max_steps if max_steps is not None else (300 if thesis else 150)
    reports: dict[str, list[dict[str, float]]] = {"gamma_0": [], "gamma_pos": []}
    first: dict[str, ClosedLoopResult] = {}
    heat0: Any = None
    g_used = 0.0
    for trial in range(n_trials):
        s = seed + trial
        world = push_world(s)
        dyn, arrays = controller_dynamics(model, world, s, model_params)
        heat = heat_map(dyn, seed=s)
        if gamma is not None:
            g_used = float(gamma)
        elif thesis:
            g_used = 115.0
        else:
            g_used = gamma_rel / max(float(heat[2].max() - heat[2].min()), 1e-12)
        for key, g in (("gamma_0", 0.0), ("gamma_pos", g_used)):
            c = _mppi(dyn, arrays, g, s, profile)
            r = run_closed_loop(
                c, world.step, START, GOAL, max_steps=steps, tol=0.02, tol_dims=[0, 1],
                gamma_schedule=(lambda k, g=g: g if k < pushes else 0.0),
                record_rollouts=trial == 0)
            reports[key].append(_run_report(r))
            if trial == 0:
                first["gamma = 0" if key == "gamma_0" else f"gamma = {g:.3g}"] = r
                heat0 = heat
    result: dict[str, Any] = {"model": model, "profile": profile, "gamma": g_used,
                              "gamma_pushes": pushes, "n_trials": n_trials,
                              "gamma_0": _aggregate(reports["gamma_0"]),
                              "gamma_pos": _aggregate(reports["gamma_pos"])}
    if out_dir is not None:
        from mantra.control.plots import plot_push_paths

        result["figure"] = str(plot_push_paths(
            Path(out_dir) / f"experiment3_{model}_{profile}.png", heat0, first, goal=GOAL,
            half_extents=push_world().params.half_extents, rollouts_every=10,
            title=f"Experiment 3 (Alg. 14), {model} forward model, {profile} MPPI settings, "
                  f"analytic push world (seed {seed})"))
    return result


def tracking_experiment(model: Model = "synthetic", *, max_steps: int = 150, seed: int = 0,
                        out_dir: str | Path | None = None,
                        model_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """Experiment 4: Alg. 15 way-points over the heat map, then MPPI (gamma = 0) tracks them.

    The constraints are the box ``|y| <= 0.2`` and a forbidden disc below the uncertain
    region, so the optimiser has to pass above it.

    Returns
    -------
    dict
        ``{"model", "waypoint_sigma_mean", "straight_sigma_mean", "constraints_satisfied",
        "tracking": {...}, "straight": {...}, "max_tracking_error", "figure"}``.
    """
    world = push_world(seed)
    dyn, arrays = controller_dynamics(model, world, seed, model_params)
    heat = heat_map(dyn, seed=seed)
    grid = GridUncertainty(*heat)
    cons = StateConstraints(x_min=[XLIM[0], -0.2, -np.pi], x_max=[XLIM[1], 0.2, np.pi],
                            forbidden_discs=[(0.3, -0.12, 0.06)])
    opt = optimise_trajectory(START, GOAL, grid, cons, beta=1.0, n_waypoints=25,
                              noise_std=[0.02, 0.02, 0.0], max_iters=300, seed=seed)
    c = _mppi(dyn, arrays, 0.0, seed)
    c.set_reference(opt.states)
    tracked = run_closed_loop(c, world.step, START, None, max_steps=max_steps, tol=0.02,
                              tol_dims=[0, 1], record_rollouts=True)
    straight = run_closed_loop(_mppi(dyn, arrays, 0.0, seed), world.step, START, GOAL,
                               max_steps=max_steps, tol=0.02, tol_dims=[0, 1])
    # distance of every executed position to the way-point polyline (sampled densely)
    s = np.linspace(0, 1, 20)[:, None, None]
    dense = ((1 - s) * opt.states[None, :-1, :2] + s * opt.states[None, 1:, :2]).reshape(-1, 2)
    err = np.linalg.norm(tracked.states[:, None, :2] - dense[None], axis=2).min(1)
    result: dict[str, Any] = {
        "model": model,
        "waypoint_sigma_mean": float(grid(opt.states).mean()),
        "straight_sigma_mean": float(grid(opt.initial_states).mean()),
        "constraints_satisfied": bool(cons.satisfied(opt.states).all()),
        "optimiser_iterations": int(len(opt.costs) - 1),
        "tracking": _run_report(tracked), "straight": _run_report(straight),
        "max_tracking_error": float(err.max()),
    }
    if out_dir is not None:
        from mantra.control.plots import plot_push_paths, plot_trajectory_optimisation

        out = Path(out_dir)
        result["figure"] = str(plot_push_paths(
            out / f"experiment4_{model}.png", heat,
            {"MPPI tracking Alg. 15 way-points": tracked, "MPPI straight to the goal": straight},
            goal=GOAL, half_extents=world.params.half_extents, waypoints=opt.states,
            rollouts_every=10,
            title=f"Experiment 4 (Alg. 15 then Alg. 14), {model} forward model, analytic push world"))
        result["optimiser_figure"] = str(plot_trajectory_optimisation(
            out / f"experiment4_{model}_alg15.png", heat, opt.initial_states, opt.states,
            cons.forbidden_discs, (XLIM[0], XLIM[1], -0.2, 0.2)))
    return result
