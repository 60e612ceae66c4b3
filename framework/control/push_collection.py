"""Random-push data collection in the backend push world (Experiment 1) and the
uncertainty heat maps of models trained on it (Fig. 7.4).

:func:`collect_pushes` applies uniformly random pushes ``u = [px, py, a]`` (``px, py`` in
``[-1, 1]``, ``a`` in ``[0, 1]``) to the box of a :class:`~mantra.control.push_world.PushWorld`,
resetting it every ``reset_every`` pushes (the thesis' robot "periodically restarts the
box to an initial location") and whenever it leaves the workspace. The result is a
:class:`~mantra.interfaces.forward_model.TransitionDataset` with ``angle_dims=(2,)``;
:func:`mantra.control.push_data.lesion` removes a region of the state space from it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from mantra.control.dynamics import forward_model_dynamics
from mantra.control.push_world import PushWorld, unit_direction
from mantra.control.uncertainty_map import uncertainty_heat_map
from mantra.errors import BackendError, ValidationError
from mantra.interfaces.forward_model import TransitionDataset

#: default workspace (x_min, x_max, y_min, y_max) of the box centre (m), on a 1 m table
WORKSPACE = (-0.3, 0.3, -0.3, 0.3)


def random_actions(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` uniform actions ``(n, 3)``: direction in ``[-1, 1]^2``, contact in ``[0, 1]``."""
    return rng.uniform([-1.0, -1.0, 0.0], [1.0, 1.0, 1.0], (n, 3))


def collect_pushes(world: PushWorld, n: int, *, reset_every: int = 10,
                   workspace: Sequence[float] = WORKSPACE,
                   reset_pose: Sequence[float] | None = None,
                   seed: int = 0) -> TransitionDataset:
    """``n`` random pushes of the world's box.

    Parameters
    ----------
    world : PushWorld
    n : int
        Transitions to record (>= 2).
    reset_every : int
        Reset the box every this many pushes.
    workspace : (x_min, x_max, y_min, y_max)
        Box centre region; leaving it triggers a reset.
    reset_pose : [x, y, theta], optional
        Where resets put the box (the thesis' fixed initial location); default: a
        uniform random pose in ``workspace``.
    seed : int
        Seed of actions and reset poses.

    Returns
    -------
    TransitionDataset
        ``X (n, 3)``, ``U (n, 3)``, ``X_next (n, 3)``; a push that toppled the box is
        discarded and the box reset.
    """
    if n < 2 or reset_every < 1:
        raise ValidationError(f"collect_pushes needs n >= 2 and reset_every >= 1; got {n}, "
                              f"{reset_every}")
    x0, x1, y0, y1 = (float(v) for v in workspace)
    if not (x0 < x1 and y0 < y1):
        raise ValidationError(f"workspace must be (x_min, x_max, y_min, y_max) with min < max; "
                              f"got {tuple(workspace)}")
    rng = np.random.default_rng(seed)

    def fresh() -> np.ndarray:
        if reset_pose is not None:
            return world.reset(reset_pose)
        return world.reset([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-np.pi, np.pi)])

    X: list[np.ndarray] = []
    U: list[np.ndarray] = []
    Xn: list[np.ndarray] = []
    x = fresh()
    since = 0
    toppled = 0
    while len(X) < n:
        if since >= reset_every or not (x0 <= x[0] <= x1 and y0 <= x[1] <= y1):
            x, since = fresh(), 0
        u = random_actions(rng, 1)[0]
        try:
            nxt = world.push(u)
        except BackendError:
            toppled += 1
            if toppled > max(10, n // 10):
                raise
            x, since = fresh(), 0
            continue
        X.append(x)
        U.append(u)
        Xn.append(nxt)
        x, since = nxt, since + 1
    return TransitionDataset(np.array(X), np.array(U), np.array(Xn), angle_dims=(2,))


def model_heat_map(model: Any, xlim: tuple[float, float], ylim: tuple[float, float], *,
                   resolution: int = 25, n_actions: int = 32, theta: float = 0.0,
                   seed: int = 0, dims: list[int] | None = None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fig. 7.4's map of a fitted forward model: mean predicted std over ``n_actions``
    Monte Carlo actions (uniform, as in :func:`collect_pushes`) at each box position of a
    ``resolution x resolution`` grid with orientation ``theta``; the std sums the
    variances of the state columns ``dims`` (default all: x, y in m and theta in rad).

    Returns ``xs (r,)``, ``ys (r,)``, ``H (r, r)`` (:func:`uncertainty_heat_map`).
    """
    # unit directions: the pushes the world executes (and models are trained on)
    actions = unit_direction(random_actions(np.random.default_rng(seed), n_actions))
    return uncertainty_heat_map(forward_model_dynamics(model), xlim, ylim, resolution,
                                actions, theta=theta, dims=dims)
