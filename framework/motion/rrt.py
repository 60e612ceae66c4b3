"""RRT-Connect in joint space (section 4.5.1.1, single-query sampling-based planning).

Two trees grow from the start and the goal (Kuffner & LaValle 2000): one tree extends a
step towards a random sample, the other greedily connects towards the new vertex; the
trees swap roles every iteration. Collision checks go through a plain batched callable
``is_free(q (B, d)) -> bool (B,)``, so any checker (analytic obstacles, a physics
backend, the collision expert) plugs in. Edges are checked at ``resolution`` spacing.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from mantra.errors import ValidationError

Checker = Callable[[np.ndarray], np.ndarray]


class _Tree:
    def __init__(self, root: np.ndarray, cap: int) -> None:
        self.q = np.empty((cap, root.shape[0]))
        self.parent = np.full(cap, -1)
        self.q[0], self.n = root, 1

    def add(self, q: np.ndarray, parent: int) -> int:
        if self.n == len(self.q):
            self.q = np.concatenate([self.q, np.empty_like(self.q)])
            self.parent = np.concatenate([self.parent, np.full(len(self.parent), -1)])
        self.q[self.n], self.parent[self.n] = q, parent
        self.n += 1
        return self.n - 1

    def nearest(self, q: np.ndarray) -> int:
        return int(np.argmin(np.sum((self.q[: self.n] - q) ** 2, axis=1)))

    def path_to_root(self, i: int) -> list[np.ndarray]:
        out = []
        while i >= 0:
            out.append(self.q[i].copy())
            i = int(self.parent[i])
        return out


def _edge_free(is_free: Checker, a: np.ndarray, b: np.ndarray, resolution: float) -> bool:
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / resolution)) + 1)
    s = np.linspace(0.0, 1.0, n)[1:, None]
    pts = a + s * (b - a)
    return bool(np.all(np.asarray(is_free(pts), dtype=bool)))


def rrt_connect(start: Any, goal: Any, is_free: Checker, lower: Any, upper: Any, *,
                step_size: float = 0.1, resolution: float | None = None,
                max_iter: int = 5000, rng: np.random.Generator | int | None = None,
                ) -> np.ndarray | None:
    """Plan a collision-free joint-space path from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array-like of shape (d,)
    is_free : callable ``(B, d) -> (B,) bool``
        True where a configuration is collision-free (batched).
    lower, upper : array-like of shape (d,)
        Sampling bounds (joint limits).
    step_size : float
        Largest extension per step (Euclidean, joint units).
    resolution : float, optional
        Edge collision-check spacing (default ``step_size / 5``).
    max_iter : int
        Iterations before giving up.

    Returns
    -------
    path : array of shape (n, d) from ``start`` to ``goal``, or None if none was found.
    """
    q_s, q_g = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    d = q_s.shape[0] if q_s.ndim == 1 else -1
    for nm, v in (("start", q_s), ("goal", q_g), ("lower", lo), ("upper", hi)):
        if v.shape != (d,) or not np.all(np.isfinite(v)):
            raise ValidationError(f"{nm} must be a finite vector of shape ({d},); got {v.shape}")
    if np.any(lo >= hi):
        raise ValidationError("lower must be < upper in every dimension")
    if not step_size > 0:
        raise ValidationError(f"The 'step_size' parameter must be > 0. Got {step_size!r} instead.")
    res = step_size / 5.0 if resolution is None else float(resolution)
    ok = np.asarray(is_free(np.stack([q_s, q_g])), dtype=bool)
    if not ok[0]:
        raise ValidationError(f"the start configuration {q_s.tolist()} is in collision")
    if not ok[1]:
        raise ValidationError(f"the goal configuration {q_g.tolist()} is in collision")
    g = np.random.default_rng(rng)
    ta, tb = _Tree(q_s, 256), _Tree(q_g, 256)
    a_is_start = True

    def extend(tree: _Tree, target: np.ndarray) -> tuple[str, int]:
        i = tree.nearest(target)
        q_near = tree.q[i]
        diff = target - q_near
        dist = float(np.linalg.norm(diff))
        reached = dist <= step_size
        q_new = target if reached else q_near + diff * (step_size / dist)
        if not _edge_free(is_free, q_near, q_new, res):
            return "trapped", -1
        return ("reached" if reached else "advanced"), tree.add(q_new.copy(), i)

    for _ in range(max_iter):
        q_rand = g.uniform(lo, hi)
        status, i_new = extend(ta, q_rand)
        if status == "trapped":
            ta, tb, a_is_start = tb, ta, not a_is_start
            continue
        q_new = ta.q[i_new]
        while True:  # CONNECT: greedy extension of the other tree
            status_b, j = extend(tb, q_new)
            if status_b != "advanced":
                break
        if status_b == "reached":
            pa, pb = ta.path_to_root(i_new), tb.path_to_root(j)
            path = pa[::-1] + pb[1:]
            arr = np.array(path)
            return arr if a_is_start else arr[::-1]
        ta, tb, a_is_start = tb, ta, not a_is_start
    return None


def shortcut_path(path: np.ndarray, is_free: Checker, *, iterations: int = 100,
                  resolution: float = 0.02, rng: np.random.Generator | int | None = None,
                  ) -> np.ndarray:
    """Shorten a path by replacing random sub-paths with collision-free straight segments."""
    g = np.random.default_rng(rng)
    p = [np.asarray(q, dtype=float) for q in path]
    for _ in range(iterations):
        if len(p) < 3:
            break
        i, j = sorted(g.choice(len(p), size=2, replace=False))
        if j - i < 2:
            continue
        if _edge_free(is_free, p[i], p[j], resolution):
            p = p[: i + 1] + p[j:]
    return np.array(p)
