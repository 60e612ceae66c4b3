"""A planar push world whose dynamics depend on where the box is: a rough friction patch.

Experiments 3 and 4 (thesis section 7.3.3-7.3.4, Fig. 7.5-7.6) steer a box around a
region where the forward model is uncertain. That only matters if the world behaves
differently there, so this world puts a disc of different table friction between the
start and the goal. Everywhere else it is the analytic quasi-static push of
:mod:`mantra.control.planar_push` with the pusher aimed through the box centre ("in
simulation the box is pushed at its CoR, thus it will not rotate", Fig. 7.5).

The physics (quasi-static pushing, Mason 1986; Lynch, Maekawa and Tanie 1992):

* The box rests on ``n_support x n_support`` support points of equal pressure. Point
  ``i`` has friction coefficient ``mu_i``: 1 on the table (the unit), on the patch
  ``patch_friction * exp(patch_roughness * N(0, 1))``, a fresh draw per point and push
  (the patch is rough: which asperities carry the load is not known, so its local
  friction is a random field).
* The centre of friction is the friction-weighted centroid of the support points,
  ``e = sum mu_i s_i / sum mu_i`` (object frame); the limit surface's characteristic
  length scales with ``sum mu_i |s_i - e| / sum mu_i``, the ratio of the largest
  frictional torque to the largest frictional force for uniform pressure.
* The pusher moves in a straight world line through the box centre, in sticking contact.
  The ellipsoidal limit-surface motion of :func:`mantra.control.planar_push.push` is
  integrated about the centre of friction: a push whose line passes through ``e``
  translates the box; a push that misses it by ``d`` turns the box by about
  ``d * travel / c^2`` and lets it drift sideways.

So off the patch (every ``mu_i = 1``, ``e = 0``) a push translates the box by
``push_length`` along its direction, exactly; with the box wholly on a uniform patch
(``patch_roughness = 0``) too, since scaling every ``mu_i`` by one factor scales the
limit surface and leaves the motion unchanged (quasi-static: friction magnitude alone
does not make the box slide less). The patch changes a push when the box straddles its
edge (the centre of friction moves towards the patch: a deterministic turn) and when the
box is on the rough patch (a random turn and sideways drift per push). Because pushes
through the centre never turn the box off the patch, an orientation picked up on the
patch stays to the goal: crossing the patch costs orientation error that the controller
cannot undo.

Like the backend push world, the world executes only the direction of ``(px, py)``
(:func:`~mantra.control.push_world.unit_direction`): every push travels ``push_length``;
the contact location ``a`` is not used (the push goes through the centre).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from mantra.component import Params
from mantra.control.planar_push import integrate_limit_surface
from mantra.errors import ValidationError
from mantra.interfaces.forward_model import TransitionDataset


class FrictionPatchParams(Params):
    half_extents: tuple[float, float] = (0.05, 0.05)
    push_length: float = Field(0.02, gt=0.0, description="pusher travel per push (m)")
    limit_surface_c: float | None = Field(
        None, gt=0.0, description="characteristic length c off the patch; None = 0.6 * half "
                                  "diagonal (as mantra.control.planar_push)")
    n_substeps: int = Field(10, ge=1)
    n_support: int = Field(7, ge=2, description="support points per side of the box")
    patch_centre: tuple[float, float] = (0.3, 0.0)
    patch_radius: float = Field(0.1, gt=0.0, description="radius of the patch disc (m)")
    patch_friction: float = Field(3.0, gt=0.0, description="mean friction coefficient on "
                                  "the patch over the table's")
    patch_roughness: float = Field(1.0, ge=0.0, description="log-std of the local friction "
                                   "coefficient on the patch, per support point and push")
    n_rollouts: int = Field(16, ge=1, description="perturbed rollouts per dynamics() call")
    seed: int = 0


def _support_grid(half_extents: tuple[float, float], n: int) -> np.ndarray:
    """Cell centres of an ``n x n`` grid over the box footprint, object frame ``(n*n, 2)``."""
    hx, hy = half_extents
    gx = (np.arange(n) + 0.5) / n * 2 * hx - hx
    gy = (np.arange(n) + 0.5) / n * 2 * hy - hy
    X, Y = np.meshgrid(gx, gy)
    return np.stack([X.ravel(), Y.ravel()], 1)


def _through_centre_contact(d: np.ndarray, half_extents: tuple[float, float]) -> np.ndarray:
    """Where the line through the box centre along unit direction ``d`` ``(B, 2)`` enters
    the box: the contact point ``(B, 2)``, object frame."""
    hx, hy = half_extents
    with np.errstate(divide="ignore"):
        t = np.minimum(np.where(np.abs(d[:, 0]) > 1e-12, hx / np.abs(d[:, 0]), np.inf),
                       np.where(np.abs(d[:, 1]) > 1e-12, hy / np.abs(d[:, 1]), np.inf))
    t = np.where(np.isfinite(t), t, 0.0)
    return -d * t[:, None]


class FrictionPatchWorld:
    """The friction-patch world (module docstring): ``step`` for one box, ``dynamics``
    for the mean and variance of the next state over ``n_rollouts`` noisy pushes."""

    def __init__(self, **params: Any) -> None:
        self.params = FrictionPatchParams(**params)
        self.rng = np.random.default_rng(self.params.seed)
        p = self.params
        self._support = _support_grid(p.half_extents, p.n_support)
        self._c0 = p.limit_surface_c or 0.6 * float(np.hypot(*p.half_extents))
        # the uniform footprint's torque-to-force ratio: c scales relative to it
        self._arm0 = float(np.linalg.norm(self._support, axis=1).mean())

    # ------------------------------------------------------------------ geometry
    def patch_fraction(self, x: Any) -> np.ndarray:
        """Fraction ``(B,)`` of the box footprint on the patch for poses ``x`` ``(B, 3)``."""
        w = self._world_support(np.atleast_2d(np.asarray(x, dtype=float)))
        return self._on_patch(w).mean(1)

    def on_patch(self, x: Any) -> np.ndarray:
        """Whether the box *centre* is on the patch ``(B,)`` (the lesioned region)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        c = np.asarray(self.params.patch_centre)
        return np.hypot(x[:, 0] - c[0], x[:, 1] - c[1]) <= self.params.patch_radius

    def _world_support(self, x: np.ndarray) -> np.ndarray:
        cs, sn = np.cos(x[:, 2])[:, None], np.sin(x[:, 2])[:, None]
        s = self._support[None]
        return np.stack([x[:, None, 0] + cs * s[..., 0] - sn * s[..., 1],
                         x[:, None, 1] + sn * s[..., 0] + cs * s[..., 1]], -1)

    def _on_patch(self, pts: np.ndarray) -> np.ndarray:
        c = np.asarray(self.params.patch_centre)
        return np.hypot(pts[..., 0] - c[0], pts[..., 1] - c[1]) <= self.params.patch_radius

    # ------------------------------------------------------------------ physics
    def push(self, x: np.ndarray, u: np.ndarray, noise: np.ndarray | None = None) -> np.ndarray:
        """Next states ``(B, 3)`` of boxes ``x`` ``(B, 3)`` pushed by ``u`` ``(B, 3)``.

        ``noise`` ``(B, n_support^2)``: standard normal draws of the patch's local friction
        (None: a noise-free patch, ``patch_roughness`` unused).
        """
        p = self.params
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        d = u[:, :2]
        n = np.linalg.norm(d, axis=1, keepdims=True)
        moving = n[:, 0] > 1e-12
        d = np.where(n > 1e-12, d / np.maximum(n, 1e-12), 0.0)
        # friction of every support point: 1 on the table, the rough patch's draw on it
        on = self._on_patch(self._world_support(x))
        mu_patch = np.full(on.shape, p.patch_friction)
        if noise is not None and p.patch_roughness > 0:
            mu_patch = mu_patch * np.exp(p.patch_roughness * noise)
        mu = np.where(on, mu_patch, 1.0)
        # centre of friction and the limit surface's c (uniform pressure)
        e = (mu[..., None] * self._support[None]).sum(1) / mu.sum(1, keepdims=True)
        arm = (mu * np.linalg.norm(self._support[None] - e[:, None], axis=2)).sum(1) / mu.sum(1)
        c2 = (self._c0 * arm / self._arm0) ** 2
        r = _through_centre_contact(d, p.half_extents) - e  # contact about the CoF
        rx, ry = r[:, 0], r[:, 1]
        th0 = x[:, 2]
        dw = np.stack([np.cos(th0) * d[:, 0] - np.sin(th0) * d[:, 1],
                       np.sin(th0) * d[:, 0] + np.cos(th0) * d[:, 1]], 1)
        ds = np.where(moving, p.push_length / p.n_substeps, 0.0)
        # the limit surface about the CoF; the box centre sits at -e from it
        return integrate_limit_surface(x.copy(), dw, ds, rx, ry, c2, p.n_substeps, offset=e)

    def _check(self, x: Any, u: Any) -> tuple[np.ndarray, np.ndarray]:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        u = np.atleast_2d(np.asarray(u, dtype=float))
        if x.shape[1] != 3 or u.shape[1] != 3 or x.shape[0] != u.shape[0]:
            raise ValidationError(
                f"friction-patch world takes states (B, 3) and actions (B, 3); got {x.shape} "
                f"and {u.shape}")
        if not (np.isfinite(x).all() and np.isfinite(u).all()):
            raise ValidationError("friction-patch states and actions must be finite (got NaN/inf)")
        return x, u

    def _noise(self, n: int) -> np.ndarray:
        return self.rng.standard_normal((n, len(self._support)))

    def step(self, x: Any, u: Any) -> np.ndarray:
        """One push of one box: ``x`` ``(3,)``, ``u`` ``(3,)`` -> next state ``(3,)``."""
        xb, ub = self._check(x, u)
        return self.push(xb, ub, self._noise(1))[0]

    def reset(self, pose: Any) -> np.ndarray:
        """Place the box at ``pose`` ``(3,)`` (the push world's ``reset``)."""
        return np.asarray(pose, dtype=float).copy()

    def close(self) -> None:
        """Nothing to release (the backend push world's ``close``)."""

    def dynamics(self, x: Any, u: Any) -> tuple[np.ndarray, np.ndarray]:
        """Mean and variance ``(B, 3)`` of the next state over ``n_rollouts`` noisy pushes
        (the world's own aleatoric uncertainty: zero off the patch)."""
        xb, ub = self._check(x, u)
        B, R = len(xb), self.params.n_rollouts
        nxt = self.push(np.repeat(xb, R, 0), np.repeat(ub, R, 0),
                        self._noise(B * R)).reshape(B, R, 3)
        mean = nxt.mean(1)
        dth = np.remainder(nxt[:, :, 2] - mean[:, None, 2] + np.pi, 2 * np.pi) - np.pi
        var = nxt.var(1)
        var[:, 2] = (dth**2).mean(1)
        return mean, var


def patch_random_pushes(n: int, world: FrictionPatchWorld, *,
                        workspace: tuple[float, float, float, float],
                        reset_every: int = 10, reset_theta: float | None = 0.0,
                        seed: int = 0) -> TransitionDataset:
    """Experiment 1's random pushes with periodic resets, in the friction-patch world.

    The box is reset to a uniform position in ``workspace = (x_min, x_max, y_min, y_max)``
    (orientation ``reset_theta``; None: uniform) every ``reset_every`` pushes and when it
    leaves the workspace; push directions are uniform on the circle, ``a`` uniform in
    [0, 1] (unused by the world). Actions are stored as unit directions, the pushes the
    world executes.
    """
    if n < 2 or reset_every < 1:
        raise ValidationError(f"patch_random_pushes needs n >= 2 and reset_every >= 1; got "
                              f"{n}, {reset_every}")
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = workspace
    ang = rng.uniform(-np.pi, np.pi, n)
    U = np.stack([np.cos(ang), np.sin(ang), rng.uniform(0.0, 1.0, n)], 1)
    X, Xn = np.empty((n, 3)), np.empty((n, 3))
    x = np.zeros(3)
    for i in range(n):
        if i % reset_every == 0 or not (x0 <= x[0] <= x1 and y0 <= x[1] <= y1):
            th = rng.uniform(-np.pi, np.pi) if reset_theta is None else float(reset_theta)
            x = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), th])
        X[i] = x
        x = world.step(x, U[i])
        Xn[i] = x
    return TransitionDataset(X, U, Xn, angle_dims=(2,))
