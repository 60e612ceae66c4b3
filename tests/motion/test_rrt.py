"""RRT-Connect finds collision-free paths around obstacles (2-D and 7-D joint spaces)."""

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.motion import rrt_connect, shortcut_path


def _check_path(path, start, goal, is_free, res=0.005):
    assert np.allclose(path[0], start) and np.allclose(path[-1], goal)
    for a, b in zip(path[:-1], path[1:], strict=False):
        n = int(np.ceil(np.linalg.norm(b - a) / res)) + 1
        pts = a + np.linspace(0, 1, n)[:, None] * (b - a)
        assert is_free(pts).all(), "path crosses an obstacle"


def test_2d_wall_with_a_gap():
    # wall at x in [0.45, 0.55] except a gap at y in [0.8, 0.9]
    def is_free(q):
        q = np.atleast_2d(q)
        wall = (np.abs(q[:, 0] - 0.5) < 0.05) & ~((q[:, 1] > 0.8) & (q[:, 1] < 0.9))
        return ~wall

    start, goal = np.array([0.1, 0.2]), np.array([0.9, 0.2])
    path = rrt_connect(start, goal, is_free, [0, 0], [1, 1], step_size=0.05, rng=0)
    assert path is not None
    _check_path(path, start, goal, is_free)
    assert path[:, 1].max() > 0.8  # it went through the gap
    short = shortcut_path(path, is_free, rng=0)
    _check_path(short, start, goal, is_free)
    assert np.sum(np.linalg.norm(np.diff(short, axis=0), axis=1)) <= \
        np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)) + 1e-12


def test_7d_ball_obstacle_between_start_and_goal():
    d = 7
    centre = np.zeros(d)

    def is_free(q):
        return np.linalg.norm(np.atleast_2d(q) - centre, axis=1) > 0.8

    start, goal = -np.ones(d) * 0.6, np.ones(d) * 0.6
    assert not is_free(np.linspace(start, goal, 50)).all()  # the straight line collides
    path = rrt_connect(start, goal, is_free, -np.pi * np.ones(d), np.pi * np.ones(d),
                       step_size=0.3, rng=1)
    assert path is not None
    _check_path(path, start, goal, is_free, res=0.01)


def test_blocked_goal_and_bad_input():
    free = lambda q: np.linalg.norm(np.atleast_2d(q), axis=1) > 0.5  # noqa: E731
    with pytest.raises(ValidationError, match="goal configuration"):
        rrt_connect([1.0, 1.0], [0.0, 0.0], free, [-2, -2], [2, 2])
    with pytest.raises(ValidationError, match="shape"):
        rrt_connect([1.0, 1.0], [1.0, 1.0, 1.0], free, [-2, -2], [2, 2])
    # goal enclosed by a ring: no path, None after max_iter
    ring = lambda q: ~(np.abs(np.linalg.norm(np.atleast_2d(q), axis=1) - 0.5) < 0.1)  # noqa: E731
    assert rrt_connect([1.5, 0.0], [0.0, 0.0], ring, [-2, -2], [2, 2], max_iter=200, rng=0) is None


def test_iiwa_plans_around_a_workspace_obstacle():
    from mantra.kinematics.arm import Arm

    arm = Arm.from_pybullet_data("kuka_iiwa")
    tree = arm.tree
    base = np.array([0.0, 0.8, 0.0, -1.0, 0.0, 0.8, 0.0])
    centre = tree.link_matrices(base[None])[0, -1, :3, 3]  # the wrist at joint 1 = 0
    radius = 0.15

    def is_free(q):
        T = tree.link_matrices(np.atleast_2d(q))[:, :, :3, 3]  # (B, n_links, 3)
        pts = np.concatenate([T, 0.5 * (T[:, 1:] + T[:, :-1])], axis=1)
        return np.all(np.linalg.norm(pts - centre, axis=2) > radius + 0.04, axis=1)

    start, goal = base.copy(), base.copy()
    start[0], goal[0] = -1.0, 1.0
    assert not is_free(np.linspace(start, goal, 50)).all()  # sweeping joint 1 hits it
    lim = arm.joint_limits
    path = rrt_connect(start, goal, is_free, lim[:, 0], lim[:, 1], step_size=0.2, rng=0)
    assert path is not None
    _check_path(path, start, goal, is_free, res=0.01)
    assert np.all(path >= lim[:, 0]) and np.all(path <= lim[:, 1])
