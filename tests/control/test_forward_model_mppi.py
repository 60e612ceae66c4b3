"""MPPI driving a learnt forward model (E-MDN) through the adapter's torch fast path."""

import numpy as np
import pytest

import mantra
from mantra.control.closed_loop import run_closed_loop
from mantra.control.dynamics import forward_model_dynamics
from mantra.control.mppi import MPPI
from mantra.control.planar_push import PlanarPushModel
from mantra.control.push_data import lesion, random_pushes, uniform_box_pushes


@pytest.fixture(scope="module")
def world_and_model():
    world = PlanarPushModel(push_length=0.03, through_centre=True)
    data = uniform_box_pushes(300, world, (-0.1, 0.5, -0.2, 0.2), seed=0, theta=0.0)
    model = mantra.registry.get("forward_model", "emdn")(
        n_members=3, hidden=[24], epochs=12, learning_rate=3e-3, random_state=0,
        device="cpu").fit(data)
    return world, model


def test_emdn_mppi_pushes_the_box_towards_the_goal(world_and_model):
    world, model = world_and_model
    c = MPPI(forward_model_dynamics(model), 3, 3, n_samples=64, horizon=3, decay_steps=2,
             Q=[1.0, 1.0, 0.0], u_min=[-1, -1, 0.5], u_max=[1, 1, 0.5], dt=1.0,
             temperature=0.01, wrap_dims=[2])
    r = run_closed_loop(c, world.step, [0, 0, 0], [0.3, 0.1, 0], max_steps=30, tol=0.03,
                        tol_dims=[0, 1])
    assert r.reached, r.states[-1]
    assert r.final_cost < 0.05 * r.initial_cost
    assert np.all(r.predicted_sigma > 0)  # E-MDN variances are positive


def test_adapter_returns_next_states_with_torch_and_numpy(world_and_model):
    import torch

    _, model = world_and_model
    f = forward_model_dynamics(model)
    x = np.array([[0.1, 0.0, 0.0], [0.2, 0.1, 3.1]])
    u = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5]])
    mn, vn = f(x, u)
    mt, vt = f(torch.as_tensor(x, dtype=torch.float32), torch.as_tensor(u, dtype=torch.float32))
    delta, _ = model.predict(x, u)
    expect = x + delta
    expect[:, 2] = (expect[:, 2] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(mn, expect, atol=1e-9)
    np.testing.assert_allclose(mt.numpy(), expect, atol=1e-5)
    np.testing.assert_allclose(vt.numpy(), vn, rtol=1e-4)
    # the first push (+x in the object frame) moves the box along +x by ~3 cm
    assert 0.015 < mn[0, 0] - 0.1 < 0.045


def test_push_data_helpers():
    data = random_pushes(60, seed=1, reset_every=10)
    assert data.n == 60 and data.angle_dims == (2,)
    kept = lesion(data, (0.3, 0.0), 0.15)
    assert np.all(np.hypot(kept.X[:, 0] - 0.3, kept.X[:, 1]) > 0.15)
    with pytest.raises(mantra.ValidationError):
        lesion(data, (0.3, 0.0), 10.0)
