"""MPPI with exploration decay (Alg. 14): convergence, decay schedule, uncertainty aversion,
NaN handling, bounds, determinism, tracking."""

import numpy as np
import pytest
import torch

from mantra.control.closed_loop import run_closed_loop
from mantra.control.dynamics import ForwardModelError, forward_model_dynamics
from mantra.control.mppi import MPPI
from mantra.control.uncertainty_map import with_uncertainty_region
from mantra.errors import ConfigError, MantraError, ValidationError

DT = 0.1
A = np.array([[1, 0, DT, 0], [0, 1, 0, DT], [0, 0, 1, 0], [0, 0, 0, 1.0]])
B = np.array([[0, 0], [0, 0], [DT, 0], [0, DT]])


def double_integrator(x, u):
    """Known linear dynamics, torch in, torch out, deterministic (zero variance)."""
    At = torch.as_tensor(A, dtype=x.dtype)
    Bt = torch.as_tensor(B, dtype=x.dtype)
    return x @ At.T + u @ Bt.T, torch.zeros_like(x)


def double_integrator_np(x, u):
    return x @ A.T + u @ B.T, np.zeros_like(x)


def point_mass(x, u):
    """Planar point mass moved by at most 3 cm per step (u in [-1, 1]^2)."""
    return x + 0.03 * u, torch.full_like(x, 1e-6)


def make_di(**kw):
    base = dict(n_samples=200, horizon=15, decay_steps=3, Q=[1, 1, 0.1, 0.1], u_min=[-1, -1],
                u_max=[1, 1], rho=1.0, dt=1.0, temperature=0.5, seed=3)
    base.update(kw)
    return MPPI(double_integrator, 4, 2, **base)


def test_double_integrator_reaches_goal():
    c = make_di()
    goal = np.array([1.0, -0.5, 0.0, 0.0])
    r = run_closed_loop(c, lambda x, u: A @ x + B @ u, np.zeros(4), goal, max_steps=80, tol=0.05)
    assert r.reached, r.states[-1]
    assert r.final_cost < 0.01 * r.initial_cost
    assert np.all(np.abs(r.controls) <= 1.0 + 1e-6)


def test_numpy_dynamics_matches_torch_fast_path():
    kw = dict(dtype="float64", horizon=5, decay_steps=2)
    ct, cn = make_di(**kw), make_di(dynamics_arrays="numpy", **kw)
    cn.dynamics = double_integrator_np
    for c in (ct, cn):
        c.set_goal([1.0, 1.0, 0.0, 0.0])
    x = np.array([0.1, -0.2, 0.0, 0.3])
    np.testing.assert_allclose(ct.command(x), cn.command(x), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("L", [0, 1, 20])
def test_exploration_decay_schedule(L):
    c = MPPI(point_mass, 2, 2, n_samples=4000, horizon=2, decay_steps=L, eta_init=1.0,
             rho=2.0, dt=0.05, Q=[1, 1], diagnostics=True)
    c.set_goal([1.0, 0.0])
    c.command(np.zeros(2))
    # L decay steps -> L + 1 iterations, eta = 0.99^l (Alg. 14)
    assert len(c.etas_) == L + 1
    np.testing.assert_allclose(c.etas_, 0.99 ** np.arange(L + 1))
    # the sampled perturbations have std eta (in units of 1/sqrt(rho dt), eq. 7.10)
    np.testing.assert_allclose(c.noise_std_, c.etas_, rtol=0.05)
    np.testing.assert_allclose(c.noise_base.numpy(), 1 / np.sqrt(2.0 * 0.05), rtol=1e-6)


def test_decay_rate_shrinks_noise_across_iterations():
    c = MPPI(point_mass, 2, 2, n_samples=4000, horizon=2, decay_steps=10, decay_rate=0.8, Q=[1, 1],
             diagnostics=True)
    c.set_goal([1.0, 0.0])
    c.command(np.zeros(2))
    assert c.noise_std_[-1] == pytest.approx(0.8**10, rel=0.05)
    assert all(a > b for a, b in zip(c.noise_std_, c.noise_std_[1:], strict=False))


def _avoid_run(gamma):
    dyn = with_uncertainty_region(point_mass, centre=(0.3, 0.0), radius=0.08, peak_var=0.01)
    c = MPPI(dyn, 2, 2, n_samples=64, horizon=4, decay_steps=2, Q=[1, 1], gamma=gamma,
             u_min=[-1, -1], u_max=[1, 1], rho=1.0, dt=1.0, temperature=0.01, seed=0)
    # as in Experiment 3, the uncertainty penalty is switched off after a number of pushes
    # (here 40), so the sigma tail around the region cannot hold the box off the goal
    return run_closed_loop(c, lambda x, u: x + 0.03 * np.clip(u, -1, 1), np.zeros(2),
                           np.array([0.6, 0.0]), max_steps=120, tol=0.02,
                           gamma_schedule=lambda step: gamma if step < 40 else 0.0)


def test_gamma_avoids_high_variance_region_and_zero_goes_straight():
    straight, averse = _avoid_run(0.0), _avoid_run(2.0)
    assert straight.reached and averse.reached
    assert np.abs(straight.states[:, 1]).max() < 0.04  # straight line along y = 0
    near = np.linalg.norm(averse.states - [0.3, 0.0], axis=1).min()
    assert near > 0.08, near  # keeps at least one radius away from the region's centre
    assert averse.mean_sigma < 0.5 * straight.mean_sigma


def test_nan_model_output_raises_naming_the_input():
    def bad(x, u):
        mean = x + 0.03 * u
        mean = torch.where(x[:, :1] > 0.05, torch.full_like(mean, float("nan")), mean)
        return mean, torch.zeros_like(x)

    c = MPPI(bad, 2, 2, n_samples=8, horizon=1, decay_steps=0, Q=[1, 1])
    c.set_goal([1.0, 0.0])
    c.command(np.zeros(2))  # every input has x <= 0.05: fine
    with pytest.raises(ForwardModelError, match=r"x=\[0\.07") as err:
        c.command(np.array([0.07, 0.0]))
    assert isinstance(err.value, MantraError)
    assert "u=" in str(err.value) and "non-finite" in str(err.value)


def test_negative_variance_and_bad_shapes_are_reported():
    c = MPPI(lambda x, u: (x, -torch.ones_like(x)), 2, 2, n_samples=4, horizon=1, decay_steps=0, Q=[1, 1])
    c.set_goal([1.0, 0.0])
    with pytest.raises(ForwardModelError, match="variances >= 0"):
        c.command(np.zeros(2))
    c = MPPI(lambda x, u: (x[:, :1], x), 2, 2, n_samples=4, horizon=1, decay_steps=0, Q=[1, 1])
    c.set_goal([1.0, 0.0])
    with pytest.raises(ForwardModelError, match=r"\(B, dx\)"):
        c.command(np.zeros(2))


def test_controls_never_nan_and_within_bounds_under_huge_costs():
    # some samples overflow the cost to inf: the others still give a finite update
    def explosive(x, u):
        return torch.where(u[:, :1] > 0.5, torch.full_like(x, 1e30), x + 0.03 * u), torch.zeros_like(x)

    c = MPPI(explosive, 2, 2, n_samples=64, horizon=2, decay_steps=3, u_min=[-1, -1],
             u_max=[1, 1], Q=[1e10, 1e10])
    c.set_goal([1.0, 0.0])
    for _ in range(5):
        u = c.command(np.zeros(2))
        assert np.isfinite(u).all() and np.all(np.abs(u) <= 1.0)

    # every sample overflows: a clear error, not NaN controls
    c = MPPI(lambda x, u: (torch.full_like(x, 1e30), torch.zeros_like(x)), 2, 2, n_samples=8,
             Q=[1e10, 1e10])
    c.set_goal([0.0, 0.0])
    with pytest.raises(ForwardModelError, match="infinite cost"):
        c.command(np.zeros(2))


def test_seeded_determinism():
    def run(seed):
        c = make_di(seed=seed, horizon=5)
        c.set_goal([1.0, 0.0, 0.0, 0.0])
        x, us = np.zeros(4), []
        for _ in range(5):
            u = c.command(x)
            us.append(u)
            x = A @ x + B @ u
        return np.array(us)

    np.testing.assert_array_equal(run(7), run(7))
    assert not np.allclose(run(7), run(8))
    c = make_di(seed=7, horizon=5)
    c.set_goal([1.0, 0.0, 0.0, 0.0])
    first = c.command(np.zeros(4))
    c.reset()
    np.testing.assert_array_equal(c.command(np.zeros(4)), first)


def test_bad_inputs_raise_clear_errors():
    c = make_di()
    with pytest.raises(ValidationError, match="no goal"):
        c.command(np.zeros(4))
    with pytest.raises(ValidationError, match="finite"):
        c.set_goal([np.nan, 0, 0, 0])
    c.set_goal(np.zeros(4))
    with pytest.raises(ValidationError, match=r"shape \(4,\)"):
        c.command(np.zeros(3))
    with pytest.raises(ValidationError, match="finite"):
        c.command(np.array([0, np.nan, 0, 0]))
    with pytest.raises(ConfigError, match="Q"):
        MPPI(double_integrator, 4, 2, Q=[1, 1])
    with pytest.raises(ConfigError, match="u_min"):
        MPPI(double_integrator, 4, 2, u_min=[-1, -1])
    with pytest.raises(ConfigError, match="unknown parameter"):
        MPPI(double_integrator, 4, 2, n_sample=3)
    with pytest.raises(ConfigError, match="n_samples"):
        MPPI(double_integrator, 4, 2, n_samples=0)


def test_angle_errors_are_wrapped():
    c = MPPI(point_mass, 2, 2, Q=[1, 1], wrap_dims=[1])
    assert c.goal_cost([0.0, np.pi - 0.1], [0.0, -np.pi + 0.1]) == pytest.approx(0.04, rel=1e-3)


def test_tracking_mode_follows_waypoints():
    # an L-shaped reference: along x, then up in y
    ref = np.concatenate([np.stack([np.linspace(0, 0.3, 11), np.zeros(11)], 1),
                          np.stack([np.full(10, 0.3), np.linspace(0.03, 0.3, 10)], 1)])
    c = MPPI(point_mass, 2, 2, n_samples=64, horizon=3, decay_steps=2, Q=[1, 1],
             u_min=[-1, -1], u_max=[1, 1], dt=1.0, temperature=0.01)
    c.set_reference(ref)
    r = run_closed_loop(c, lambda x, u: x + 0.03 * np.clip(u, -1, 1), np.zeros(2), None,
                        max_steps=60, tol=0.02)
    assert r.reached
    # the path passes the corner instead of cutting the diagonal
    assert np.linalg.norm(r.states - [0.3, 0.0], axis=1).min() < 0.05
    assert c.reference_index >= len(ref) - 2


def test_forward_model_adapter_adds_the_predicted_change_and_wraps_angles():
    class Model:  # predicts the state change, as forward_model components do
        angle_dims_ = (1,)

        def predict(self, X, U):
            return U, X * 0 + 0.5

    f = forward_model_dynamics(Model())
    m, v = f(np.ones((2, 2)), np.array([[1.0, 3.0], [0.0, 0.0]]))
    np.testing.assert_allclose(m, [[2.0, 4.0 - 2 * np.pi], [1.0, 1.0]])
    np.testing.assert_array_equal(v, 0.5)
    with pytest.raises(MantraError, match="predict"):
        forward_model_dynamics(object())


def test_receding_horizon_shifts_the_window_and_appends_u_init():
    c = MPPI(point_mass, 2, 2, n_samples=32, horizon=4, decay_steps=1, Q=[1, 1],
             u_init=[0.25, -0.5], u_min=[-1, -1], u_max=[1, 1])
    c.set_goal([1.0, 1.0])
    np.testing.assert_array_equal(c.U.numpy(), np.tile([0.25, -0.5], (4, 1)))
    U = c.optimise(np.zeros(2)).clone()
    c.shift()
    np.testing.assert_array_equal(c.U[:-1].numpy(), U[1:].numpy())
    np.testing.assert_array_equal(c.U[-1].numpy(), [0.25, -0.5])
    # command = optimise + execute U[0] + shift; the next decision starts from the shifted window
    c.reset()
    U = c.optimise(np.zeros(2)).clone()
    c.reset()
    np.testing.assert_array_equal(c.command(np.zeros(2)), U[0].numpy())
    np.testing.assert_array_equal(c.U[:-1].numpy(), U[1:].numpy())


# -- the controller as a library: cost hook, noise given as a std, checks and diagnostics

def test_default_cost_is_eq_7_11_and_a_custom_cost_replaces_it():
    goal = torch.tensor([1.0, 0.0])
    q = torch.tensor([1.0, 1.0])

    def eq_7_11(x, u, var):  # state term, gamma = 0, R = 0, written out by hand
        e = x - goal
        return (e * e) @ q

    ours = MPPI(point_mass, 2, 2, n_samples=64, horizon=3, decay_steps=2, Q=[1, 1], seed=4)
    ours.set_goal(goal.numpy())
    hand = MPPI(point_mass, 2, 2, n_samples=64, horizon=3, decay_steps=2, Q=[1, 1], seed=4,
                cost=eq_7_11)
    hand.set_goal(goal.numpy())  # the terminal cost stays eq. 7.12
    x = np.array([0.2, -0.1])
    # the default leaves out x_0's state term (equal for all samples, it cancels in eq. 7.8)
    np.testing.assert_allclose(ours.command(x), hand.command(x), rtol=1e-5, atol=1e-6)
    # thesis_cost is the same running cost, for composing
    xb, ub = torch.rand(5, 2), torch.rand(5, 2)
    np.testing.assert_allclose(ours.thesis_cost(xb, ub, torch.zeros(5, 2)).numpy(),
                               eq_7_11(xb, ub, None).numpy(), rtol=1e-6)


def test_an_obstacle_cost_steers_around_without_faking_variance():
    # a disc obstacle on the straight line to the goal: a cost term, not a fake variance
    centre = torch.tensor([0.5, 0.02])

    def obstacle(x):
        return torch.exp(-((x - centre) ** 2).sum(1) / (2 * 0.08 ** 2))

    def make():
        return MPPI(point_mass, 2, 2, n_samples=256, horizon=8, decay_steps=2, Q=[1, 1],
                    seed=0, u_min=[-1, -1], u_max=[1, 1], rho=1.0, dt=1.0, temperature=0.01)

    def world(x, u):
        return x + 0.03 * np.clip(u, -1, 1)

    c = make()
    c.set_goal([1.0, 0.0])
    c.cost = lambda x, u, var: c.thesis_cost(x, u, var) + 5.0 * obstacle(x)
    r = run_closed_loop(c, world, np.zeros(2), None, max_steps=150, tol=0.05)
    r0 = run_closed_loop(make(), world, np.zeros(2), [1.0, 0.0], max_steps=150, tol=0.05)
    assert r.reached and r0.reached
    gap = np.linalg.norm(r.states - centre.numpy(), axis=1).min()
    gap0 = np.linalg.norm(r0.states - centre.numpy(), axis=1).min()
    assert gap0 < 0.05 < 0.2 < gap, (gap0, gap)  # straight through it, then round it


def test_custom_cost_needs_no_goal_and_must_return_one_cost_per_sample():
    target = torch.tensor([0.3, 0.3])
    c = MPPI(point_mass, 2, 2, n_samples=64, horizon=2, decay_steps=1, seed=1, Q=[1, 1],
             cost=lambda x, u, var: ((x - target) ** 2).sum(1),
             terminal_cost=lambda x: 10 * ((x - target) ** 2).sum(1))
    u = c.command(np.zeros(2))
    assert u[0] > 0 and u[1] > 0  # towards the target its cost names
    bad = MPPI(point_mass, 2, 2, n_samples=8, horizon=1, decay_steps=0, Q=[1, 1],
               cost=lambda x, u, var: x.sum())
    with pytest.raises(ConfigError, match=r"one cost per sample, \(8,\)"):
        bad.command(np.zeros(2))
    with pytest.raises(ConfigError, match="must be callable"):
        MPPI(point_mass, 2, 2, Q=[1, 1], cost="eq. 7.11")


def test_noise_sigma_is_the_perturbation_std():
    c = MPPI(point_mass, 2, 2, n_samples=4000, horizon=2, decay_steps=3, decay_rate=1.0,
             noise_sigma=[0.2, 0.05], Q=[1, 1], diagnostics=True)
    c.set_goal([1.0, 0.0])
    c.optimise(np.zeros(2))
    np.testing.assert_allclose(c.noise_base.numpy(), [0.2, 0.05], rtol=1e-6)
    assert c.etas_ == [1.0] * 4  # constant noise: decay_rate 1, eta starts at 1
    np.testing.assert_allclose(c.noise_std_, 1.0, rtol=0.05)
    with pytest.raises(ConfigError, match="noise_sigma .* or noise_scale"):
        MPPI(point_mass, 2, 2, Q=[1, 1], noise_sigma=0.1, noise_scale=[1, 1])
    with pytest.raises(ConfigError, match="noise_sigma must be > 0"):
        MPPI(point_mass, 2, 2, Q=[1, 1], noise_sigma=-0.1)
    with pytest.raises(ConfigError, match="noise_sigma has 3 entries"):
        MPPI(point_mass, 2, 2, Q=[1, 1], noise_sigma=[0.1, 0.1, 0.1])


def test_checks_and_diagnostics_can_be_switched_off():
    def bad_var(x, u):  # a negative variance: caught by the check, ignored without it
        return x + 0.03 * u, -torch.ones_like(x)

    c = MPPI(bad_var, 2, 2, n_samples=16, horizon=2, decay_steps=1, Q=[1, 1])
    c.set_goal([1.0, 0.0])
    with pytest.raises(ForwardModelError, match="variances >= 0"):
        c.command(np.zeros(2))
    off = MPPI(bad_var, 2, 2, n_samples=16, horizon=2, decay_steps=1, Q=[1, 1],
               check_predictions=False)
    off.set_goal([1.0, 0.0])
    assert np.isfinite(off.command(np.zeros(2))).all()
    assert off.rollouts_ is None and off.noise_std_ == []  # diagnostics off by default
    on = MPPI(point_mass, 2, 2, n_samples=16, horizon=2, decay_steps=1, Q=[1, 1],
              diagnostics=True)
    on.set_goal([1.0, 0.0])
    on.command(np.zeros(2))
    assert on.rollouts_.shape == (16, 3, 2) and len(on.noise_std_) == 2
    # the closed loop turns them on for a run that records rollouts, and back off after
    quiet = MPPI(point_mass, 2, 2, n_samples=16, horizon=2, decay_steps=1, Q=[1, 1])
    r = run_closed_loop(quiet, lambda x, u: x + 0.03 * u, np.zeros(2), [0.1, 0.0],
                        max_steps=3, tol=0.0, record_rollouts=True)
    assert len(r.rollouts) == 3 and quiet.diagnostics is False
