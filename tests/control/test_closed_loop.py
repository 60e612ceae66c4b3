"""The closed-loop runner and the uncertainty maps."""

import numpy as np
import pytest
import torch

from mantra.control.closed_loop import run_closed_loop
from mantra.control.mppi import MPPI
from mantra.control.planar_push import PlanarPushModel
from mantra.control.uncertainty_map import (
    GridUncertainty,
    state_uncertainty,
    uncertainty_heat_map,
    with_uncertainty_region,
)
from mantra.errors import ValidationError


def _controller(**kw):
    world = PlanarPushModel(push_length=0.04, through_centre=True)
    c = MPPI(world.dynamics, 3, 3, dynamics_arrays="numpy", n_samples=64, horizon=2,
             decay_steps=3, u_min=[-1, -1, 0.5], u_max=[1, 1, 0.5], Q=[1.5, 1.5, 0.01],
             wrap_dims=[2], temperature=0.001, **kw)
    return c, world


def test_pushes_the_box_to_the_goal_and_reports():
    c, world = _controller()
    r = run_closed_loop(c, world.step, [0, 0, 0], [0.3, 0.2, 0], max_steps=40, tol=0.02,
                        tol_dims=[0, 1], record_rollouts=True)
    assert r.reached and r.n_pushes == len(r.controls) == len(r.states) - 1
    assert r.final_cost < 0.02 * r.initial_cost
    assert r.initial_cost == pytest.approx(1.5 * (0.09 + 0.04), rel=1e-5)
    assert r.mean_sigma == 0.0  # deterministic model
    assert len(r.rollouts) == r.n_pushes and r.rollouts[0].shape == (64, 3, 3)
    assert set(r.summary()) == {"n_pushes", "initial_cost", "final_cost", "mean_sigma", "reached"}


def test_gamma_schedule_and_limits():
    c, world = _controller(gamma=5.0)
    seen = []
    run_closed_loop(c, world.step, [0, 0, 0], [0.3, 0, 0], max_steps=3, tol=0.0,
                    gamma_schedule=lambda k: seen.append(k) or 0.0)
    assert seen == [0, 1, 2] and c.gamma == 0.0
    r = run_closed_loop(c, world.step, [0.3, 0, 0], [0.3, 0, 0], max_steps=5, tol=0.01)
    assert r.reached and r.n_pushes == 0 and r.controls.shape == (0, 3)


def test_an_orientation_tolerance_must_hold_too():
    # through the centre the box never turns: the position goal is met, a turned goal is not
    c, world = _controller()
    goal = [0.3, 0.2, 0.5]
    r = run_closed_loop(c, world.step, [0, 0, 0], goal, max_steps=40, tol=0.02, tol_dims=[0, 1])
    assert r.reached and r.n_pushes < 40
    c, world = _controller()
    r2 = run_closed_loop(c, world.step, [0, 0, 0], goal, max_steps=r.n_pushes + 3, tol=0.02,
                         tol_dims=[0, 1], tol_angle=0.1, angle_dims=[2])
    assert not r2.reached and r2.n_pushes == r.n_pushes + 3  # it kept pushing to the budget
    assert abs(r2.states[-1, 2]) < 1e-9
    c, world = _controller()
    r3 = run_closed_loop(c, world.step, [0, 0, 0], goal, max_steps=40, tol=0.02,
                         tol_dims=[0, 1], tol_angle=0.6, angle_dims=[2])
    assert r3.reached and r3.n_pushes == r.n_pushes  # within 0.6 rad already: as before
    with pytest.raises(ValidationError, match="angle_dims"):
        run_closed_loop(c, world.step, [0, 0, 0], goal, 5, 0.02, tol_angle=0.1, angle_dims=[3])


def test_bad_world_and_inputs():
    c, _ = _controller()
    with pytest.raises(ValidationError, match="world_step"):
        run_closed_loop(c, lambda x, u: np.full(3, np.nan), [0, 0, 0], [0.3, 0, 0], 5, 0.01)
    with pytest.raises(ValidationError, match="x0"):
        run_closed_loop(c, lambda x, u: x, [0, np.nan, 0], [0.3, 0, 0], 5, 0.01)


def test_heat_map_finds_the_region_and_grid_interpolates():
    base = PlanarPushModel(through_centre=True).dynamics
    dyn = with_uncertainty_region(base, (0.2, -0.1), 0.05, 1e-2)
    actions = np.random.default_rng(0).uniform([-1, -1, 0], [1, 1, 1], (8, 3))
    xs, ys, H = uncertainty_heat_map(dyn, (0, 0.4), (-0.2, 0.2), 21, actions)
    j, i = np.unravel_index(np.argmax(H), H.shape)
    assert (xs[i], ys[j]) == (pytest.approx(0.2), pytest.approx(-0.1))
    grid = GridUncertainty(xs, ys, H)
    gx, gy = np.meshgrid(xs, ys)
    np.testing.assert_allclose(grid(np.stack([gx.ravel(), gy.ravel()], 1)), H.ravel(), atol=1e-12)
    mid = grid(np.array([[(xs[3] + xs[4]) / 2, ys[5]]]))[0]
    assert mid == pytest.approx((H[5, 3] + H[5, 4]) / 2)
    s = state_uncertainty(dyn, np.array([[0.2, -0.1, 0.0]]), actions)
    assert s[0] == pytest.approx(np.sqrt(3 * 1e-2))
    # the position only: two of the three variances
    s = state_uncertainty(dyn, np.array([[0.2, -0.1, 0.0]]), actions, dims=[0, 1])
    assert s[0] == pytest.approx(np.sqrt(2 * 1e-2))
    # torch tensors go through the same region
    tdyn = with_uncertainty_region(lambda x, u: (x, torch.zeros_like(x)), (0.2, -0.1), 0.05, 1e-2)
    _, v = tdyn(torch.tensor([[0.2, -0.1, 0.0]], dtype=torch.float64), torch.zeros(1, 3))
    assert torch.is_tensor(v) and float(v[0, 0]) == pytest.approx(1e-2)
