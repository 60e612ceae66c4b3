"""Synthetic push transitions from the analytic planar push world (Experiment 1's random
pushes with periodic resets, without a robot or a backend).

The data set is a :class:`mantra.interfaces.forward_model.TransitionDataset` with
``angle_dims=(2,)``, ready for any ``forward_model``'s ``fit``. :func:`lesion` removes
the transitions that start inside a region of the table (Fig. 7.4's lesioned data sets).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mantra.control.planar_push import PlanarPushModel, push
from mantra.errors import ValidationError
from mantra.interfaces.forward_model import TransitionDataset


def random_pushes(n: int, world: PlanarPushModel | None = None, *, reset_every: int = 20,
                  workspace: tuple[float, float, float, float] = (-0.1, 0.7, -0.3, 0.3),
                  seed: int = 0) -> TransitionDataset:
    """``n`` random pushes, the box reset to a random pose every ``reset_every`` pushes
    and whenever it leaves ``workspace = (x_min, x_max, y_min, y_max)``.

    Actions are uniform: direction ``(px, py)`` in ``[-1, 1]^2``, contact ``a`` in
    ``[0, 1]``.
    """
    if n < 2 or reset_every < 1:
        raise ValidationError(f"random_pushes needs n >= 2 and reset_every >= 1; got {n}, {reset_every}")
    world = world or PlanarPushModel(seed=seed)
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = workspace
    X, U, Xn = np.empty((n, 3)), rng.uniform([-1, -1, 0], [1, 1, 1], (n, 3)), np.empty((n, 3))
    x = np.zeros(3)
    for i in range(n):
        if i % reset_every == 0 or not (x0 <= x[0] <= x1 and y0 <= x[1] <= y1):
            x = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-np.pi, np.pi)])
        X[i] = x
        x = world.step(x, U[i])
        Xn[i] = x
    return TransitionDataset(X, U, Xn, angle_dims=(2,))


def lesion(data: TransitionDataset, centre: Sequence[float], radius: float) -> TransitionDataset:
    """The transitions whose start position is farther than ``radius`` from ``centre``
    (a disc of the table without data)."""
    c = np.asarray(centre, dtype=float)
    keep = np.hypot(data.X[:, 0] - c[0], data.X[:, 1] - c[1]) > radius
    if keep.sum() < 2:
        raise ValidationError(f"lesioning at {centre} with radius {radius} leaves {int(keep.sum())} samples")
    return data.subset(keep)


def uniform_box_pushes(n: int, world: PlanarPushModel, box: tuple[float, float, float, float],
                       seed: int = 0, theta: float | None = None) -> TransitionDataset:
    """``n`` independent pushes from poses uniform over ``box = (x_min, x_max, y_min, y_max)``
    with uniform orientation, or all at orientation ``theta`` (even coverage, for heat
    maps and lesion studies)."""
    rng = np.random.default_rng(seed)
    th = rng.uniform(-np.pi, np.pi, n) if theta is None else np.full(n, float(theta))
    X = np.stack([rng.uniform(box[0], box[1], n), rng.uniform(box[2], box[3], n), th], 1)
    U = rng.uniform([-1, -1, 0], [1, 1, 1], (n, 3))
    c_scale, a_shift = world.perturbations(n)
    Xn = push(X, U, world.params, c_scale, a_shift)
    return TransitionDataset(X, U, Xn, angle_dims=(2,))
