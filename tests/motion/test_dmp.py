"""DMPs (Alg. 5): reproduce the demonstration, reach new goals, scale in time."""

import numpy as np
import pytest

from mantra.errors import NotFittedError, ValidationError
from mantra.motion import DMP

T = np.linspace(0.0, 1.0, 101)


def _demo():
    mj = 10 * T**3 - 15 * T**4 + 6 * T**5  # minimum-jerk profile, at rest at both ends
    return np.stack([mj + 0.2 * np.sin(2 * np.pi * T), -mj, 0.5 + 0.3 * np.sin(np.pi * T)], 1)


def test_reproduces_the_demonstration():
    demo = _demo()
    out = DMP().fit(demo, 0.01).rollout()
    assert out.shape == demo.shape
    assert np.abs(out - demo).max() < 0.01


def test_reaches_a_new_goal_keeping_the_shape():
    demo = _demo()
    dmp = DMP().fit(demo, 0.01)
    goal = np.array([2.0, -3.0, 0.5])
    out = dmp.rollout(goal=goal)
    assert np.abs(out[-1, :2] - goal[:2]).max() < 0.02
    # dimension 1 is spatially scaled by (g - y0) / (g_demo - y0_demo) = 3
    assert np.abs(out[:, 1] - 3 * demo[:, 1]).max() < 0.05
    # dimension 2 has g == y0: forcing not rescaled, so it reproduces its demo
    assert np.abs(out[:, 2] - demo[:, 2]).max() < 0.01


def test_new_start_and_temporal_scaling():
    demo = _demo()
    dmp = DMP().fit(demo, 0.01)
    slow = dmp.rollout(duration=2.0)
    assert slow.shape == (201, 3)
    assert np.abs(slow[::2] - demo).max() < 0.02  # same path, twice as slow
    moved = dmp.rollout(start=[0.5, 0.0, 0.5], goal=[1.0, -1.0, 0.5])
    assert np.allclose(moved[0], [0.5, 0.0, 0.5]) and np.abs(moved[-1] - [1.0, -1.0, 0.5]).max() < 0.02


def test_errors():
    with pytest.raises(NotFittedError):
        DMP().rollout()
    with pytest.raises(ValidationError, match="n_basis"):
        DMP(n_basis=0)
    with pytest.raises(ValidationError, match="demo"):
        DMP().fit(np.full((10, 2), np.nan), 0.01)
    with pytest.raises(ValidationError, match="start and goal"):
        DMP().fit(_demo(), 0.01).rollout(goal=[1.0, 2.0])
