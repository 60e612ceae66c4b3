"""The uncertainty-averse trajectory optimiser (Alg. 15): constraints, uncertainty
reduction, fixed end points, determinism, bad input."""

import numpy as np
import pytest

from mantra.control.trajectory_optimiser import (
    StateConstraints,
    optimise_trajectory,
    path_length,
    straight_line,
)
from mantra.errors import ConfigError, ValidationError


def sigma(X):
    """A known uncertainty field: a bump just above the straight start-goal line."""
    X = np.asarray(X)
    return 0.01 + np.exp(-((X[:, 0] - 0.3) ** 2 + (X[:, 1] - 0.02) ** 2) / (2 * 0.08**2))


CONS = StateConstraints(x_min=[-0.1, -0.15, -4.0], x_max=[0.7, 0.15, 4.0],
                        forbidden_discs=[(0.45, -0.1, 0.05)])
START, GOAL = np.zeros(3), np.array([0.6, 0.0, 0.0])


def test_lowers_uncertainty_within_constraints_with_fixed_end_points():
    r = optimise_trajectory(START, GOAL, sigma, CONS, beta=1.0, n_waypoints=25, max_iters=150)
    assert CONS.satisfied(r.states).all()
    np.testing.assert_array_equal(r.states[0], START)
    np.testing.assert_array_equal(r.states[-1], GOAL)
    assert r.sigma.mean() < 0.25 * sigma(r.initial_states).mean()
    assert r.costs[-1] < r.costs[0]
    # the bump sits above the line, the detour goes below it, to the y bound at most
    assert r.states[:, 1].min() < -0.08 and r.states[:, 1].min() >= -0.15
    # the straight line crosses the forbidden disc's neighbourhood? the result avoids the disc
    d = np.hypot(r.states[:, 0] - 0.45, r.states[:, 1] + 0.1)
    assert d.min() >= 0.05 - 1e-9


def test_constraint_projection():
    X = np.array([[0.45, -0.1, 0.0], [0.46, -0.1, 0.0], [2.0, 0.0, 9.0]])
    Y = CONS.enforce(X)
    assert CONS.satisfied(Y).all()
    assert not CONS.satisfied(X).any()
    assert np.hypot(Y[1, 0] - 0.45, Y[1, 1] + 0.1) == pytest.approx(0.05)
    np.testing.assert_allclose(Y[2], [0.7, 0.0, 4.0])


def test_without_uncertainty_the_line_stays_straight():
    flat = lambda X: np.full(len(X), 0.1)  # noqa: E731
    r = optimise_trajectory(START, GOAL, flat, CONS, beta=1.0, n_waypoints=15, max_iters=50)
    np.testing.assert_allclose(r.states, straight_line(START, GOAL, 15), atol=0.02)
    assert path_length(r.states) == pytest.approx(0.6, rel=0.05)


def test_seeded_determinism():
    a = optimise_trajectory(START, GOAL, sigma, CONS, max_iters=20, seed=4)
    b = optimise_trajectory(START, GOAL, sigma, CONS, max_iters=20, seed=4)
    c = optimise_trajectory(START, GOAL, sigma, CONS, max_iters=20, seed=5)
    np.testing.assert_array_equal(a.states, b.states)
    assert not np.allclose(a.states, c.states)


def test_bad_input():
    with pytest.raises(ValidationError, match="start"):
        optimise_trajectory([0.45, -0.1, 0.0], GOAL, sigma, CONS)
    with pytest.raises(ValidationError, match="finite"):
        optimise_trajectory([np.nan, 0, 0], GOAL, sigma, CONS)
    with pytest.raises(ConfigError, match="noise_std"):
        optimise_trajectory(START, GOAL, sigma, CONS, noise_std=[0.1, 0.1])
    with pytest.raises(ValidationError, match="uncertainty function"):
        optimise_trajectory(START, GOAL, lambda X: np.full(len(X), np.nan), CONS)
    with pytest.raises(ValueError, match="x_min"):
        StateConstraints(x_min=[0.0])
