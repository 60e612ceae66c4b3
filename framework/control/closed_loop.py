"""Closed-loop pushing: plan with a controller, act in a world, feed the new state back
(the ``while task not completed`` loop of Alg. 14).

The world is a plain callable ``world_step(x (dx,), u (du,)) -> x_next (dx,)``: a
simulated pusher on a backend (place pusher, push one step, read the object pose), or a
stand-in such as :class:`mantra.control.planar_push.PlanarPushModel` ``.step``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, cast

import numpy as np

from mantra.errors import ValidationError


class Controller(Protocol):
    """What :func:`run_closed_loop` needs of a controller (e.g. :class:`~mantra.control.mppi.MPPI`)."""

    goal: Any
    gamma: float

    def set_goal(self, goal: Any) -> None: ...
    def command(self, x: Any) -> np.ndarray: ...
    def predict(self, x: Any, u: Any) -> tuple[np.ndarray, float]: ...
    def goal_cost(self, x: Any, target: Any | None = None) -> float: ...
    def state_error(self, x: Any, target: Any) -> Any: ...


@dataclass
class ClosedLoopResult:
    """Outcome of one closed-loop run.

    Attributes
    ----------
    states : ndarray of shape (n + 1, dx)
        Visited states, ``states[0] = x0``.
    controls : ndarray of shape (n, du)
        Executed controls (pushes).
    costs : ndarray of shape (n + 1,)
        Goal cost ``(x - g)^T Q (x - g)`` of every visited state (Table 7.1's cost).
    predicted_sigma : ndarray of shape (n,)
        Forward model's predicted std ``sqrt(sum var)`` of every executed control.
    reached : bool
        Whether the goal was reached within ``tol`` before ``max_steps``.
    rollouts : list of ndarray
        Per step, the controller's sampled predicted trajectories (when recorded).
    """

    states: np.ndarray
    controls: np.ndarray
    costs: np.ndarray
    predicted_sigma: np.ndarray
    reached: bool
    goal: np.ndarray
    rollouts: list[np.ndarray] = field(default_factory=list)

    @property
    def n_pushes(self) -> int:
        return int(len(self.controls))

    @property
    def mean_sigma(self) -> float:
        """Mean predicted std along the executed path (Experiment 3's figure)."""
        return float(self.predicted_sigma.mean()) if len(self.predicted_sigma) else 0.0

    @property
    def initial_cost(self) -> float:
        return float(self.costs[0])

    @property
    def final_cost(self) -> float:
        return float(self.costs[-1])

    def summary(self) -> dict[str, float]:
        return {"n_pushes": float(self.n_pushes), "initial_cost": self.initial_cost,
                "final_cost": self.final_cost, "mean_sigma": self.mean_sigma,
                "reached": float(self.reached)}


def run_closed_loop(controller: Controller, world_step: Callable[[np.ndarray, np.ndarray], Any],
                    x0: Any, goal: Any | None, max_steps: int, tol: float, *,
                    tol_dims: Sequence[int] | None = None,
                    tol_angle: float | None = None, angle_dims: Sequence[int] = (),
                    gamma_schedule: Callable[[int], float] | None = None,
                    record_rollouts: bool = False) -> ClosedLoopResult:
    """Push from ``x0`` until within ``tol`` of the goal or ``max_steps`` pushes.

    Parameters
    ----------
    controller : Controller
        Plans one control per call of ``command(x)`` (receding horizon).
    world_step : callable
        ``world_step(x (dx,), u (du,)) -> x_next (dx,)``: executes one push, returns the
        sensed state.
    x0 : array of shape (dx,)
    goal : array of shape (dx,) or None
        ``None`` keeps the controller's goal (e.g. a tracking reference already set).
    max_steps : int
        Most pushes to make.
    tol : float
        Reached when the norm of the (angle-wrapped) error over ``tol_dims`` (default all
        dimensions) is ``<= tol``.
    tol_angle, angle_dims : float, sequence of int, optional
        With ``tol_angle`` set, reached also needs every wrapped error in ``angle_dims``
        (e.g. a pushed box's orientation, dimension 2) within ``tol_angle`` (rad); ``tol``
        then usually covers the position dimensions alone (``tol_dims``).
    gamma_schedule : callable, optional
        ``gamma_schedule(step) -> gamma`` set before each decision (Experiment 3 penalises
        uncertainty for the first 150 pushes and then sets gamma = 0).
    record_rollouts : bool
        Keep the controller's sampled trajectories of each decision (for Fig. 7.5); turns
        the controller's ``diagnostics`` on for the run.

    Returns
    -------
    ClosedLoopResult
    """
    x = np.asarray(x0, dtype=float).copy()
    if x.ndim != 1 or not np.isfinite(x).all():
        raise ValidationError(f"x0 must be a finite vector (dx,); got {x}")
    if max_steps < 0 or not tol >= 0:
        raise ValidationError(f"max_steps must be >= 0 and tol >= 0; got {max_steps}, {tol}")
    if tol_angle is not None and (not tol_angle >= 0 or not angle_dims
                                  or any(not 0 <= d < len(x) for d in angle_dims)):
        raise ValidationError(f"tol_angle must be >= 0 with angle_dims naming state dimensions "
                              f"(0..{len(x) - 1}); got {tol_angle}, {list(angle_dims)}")
    if goal is not None:
        controller.set_goal(goal)
    if controller.goal is None:
        raise ValidationError("run_closed_loop needs a goal, or a controller with a reference set")
    was = getattr(controller, "diagnostics", None)
    if record_rollouts and was is not None:
        cast(Any, controller).diagnostics = True
    try:
        return _run(controller, world_step, x, max_steps, tol, tol_dims, tol_angle,
                    list(angle_dims), gamma_schedule, record_rollouts)
    finally:
        if was is not None:
            cast(Any, controller).diagnostics = was


def _run(controller: Any, world_step: Callable[[np.ndarray, np.ndarray], np.ndarray],
         x: np.ndarray, max_steps: int, tol: float, tol_dims: Sequence[int] | None,
         tol_angle: float | None, angle_dims: list[int],
         gamma_schedule: Callable[[int], float] | None, record_rollouts: bool
         ) -> ClosedLoopResult:
    g = np.asarray(controller.goal, dtype=float)
    dims = list(range(len(x))) if tol_dims is None else list(tol_dims)

    def close(s: np.ndarray) -> bool:
        import torch

        e = np.asarray(controller.state_error(torch.as_tensor(s), torch.as_tensor(g)),
                       dtype=float)
        if tol_angle is not None and np.abs(e[angle_dims]).max() > tol_angle:
            return False
        return float(np.linalg.norm(e[dims])) <= tol

    states, controls, sigmas, rollouts = [x], [], [], []
    costs = [controller.goal_cost(x)]
    reached = close(x)
    step = 0
    while not reached and step < max_steps:
        if gamma_schedule is not None:
            controller.gamma = float(gamma_schedule(step))
        u = controller.command(x)
        _, sigma = controller.predict(x, u)
        sampled = getattr(controller, "rollouts_", None)
        if record_rollouts and sampled is not None:
            rollouts.append(np.array(sampled))
        x = np.asarray(world_step(x, u), dtype=float).reshape(-1)
        if x.shape != states[0].shape or not np.isfinite(x).all():
            raise ValidationError(f"world_step returned {x} for control {u}; expected a finite "
                                  f"state of shape {states[0].shape}")
        states.append(x)
        controls.append(np.asarray(u, dtype=float))
        sigmas.append(sigma)
        costs.append(controller.goal_cost(x))
        reached = close(x)
        step += 1
    du = len(controls[0]) if controls else int(getattr(controller, "du", 0))
    return ClosedLoopResult(
        states=np.array(states), controls=np.array(controls, dtype=float).reshape(len(controls), du),
        costs=np.array(costs), predicted_sigma=np.array(sigmas), reached=bool(reached),
        goal=g, rollouts=rollouts)
