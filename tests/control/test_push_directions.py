"""Push models are trained on and queried with the pushes the world executes: unit
directions (the world uses only the direction of ``(px, py)``)."""

from __future__ import annotations

import numpy as np
import torch

from mantra.control import push_pipeline as pp
from mantra.control.push_world import unit_direction
from mantra.interfaces.forward_model import TransitionDataset


def test_unit_direction_numpy_and_torch():
    U = np.array([[0.1, 0.1, 0.3], [-0.6, 0.8, 1.0], [0.0, 0.0, 0.5], [3.0, -4.0, 0.0]])
    want = np.array([[0.5**0.5, 0.5**0.5, 0.3], [-0.6, 0.8, 1.0], [0.0, 0.0, 0.5],
                     [0.6, -0.8, 0.0]])
    assert np.allclose(unit_direction(U), want)  # (0, 0), "no push", is kept
    got = unit_direction(torch.as_tensor(U, dtype=torch.float32))
    assert torch.is_tensor(got) and np.allclose(got.numpy(), want, atol=1e-6)


def _scaled_pushes(n: int = 120, seed: int = 0) -> TransitionDataset:
    """Box moves 5 cm along the push direction, whatever the length of (px, py)."""
    g = np.random.default_rng(seed)
    X = np.column_stack([g.uniform(-0.3, 0.3, (n, 2)), np.zeros(n)])
    ang = g.uniform(-np.pi, np.pi, n)
    length = g.uniform(0.05, 1.0, n)
    U = np.column_stack([length * np.cos(ang), length * np.sin(ang), g.uniform(0, 1, n)])
    Xn = X.copy()
    Xn[:, 0] += 0.05 * np.cos(ang)
    Xn[:, 1] += 0.05 * np.sin(ang)
    return TransitionDataset(X, U, Xn, angle_dims=(2,))


def test_mppi_dynamics_see_the_executed_push():
    model = pp.train(_scaled_pushes(), "emdn", {"n_members": 2, "hidden": [16],
                                                "epochs": 60, "learning_rate": 1e-2})
    dyn = pp.push_dynamics(model)
    x = np.zeros((2, 3))
    u = np.array([[0.1, 0.1, 0.5], [0.7, 0.7, 0.5]])  # the same push, two lengths
    mean, _ = dyn(x, u)
    assert np.allclose(mean[0], mean[1])
    # and the push the model predicts is the data's 5 cm one, not a shortened one
    assert abs(np.hypot(*mean[0, :2]) - 0.05) < 0.02
