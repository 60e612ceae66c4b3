"""An analytic planar quasi-static push model: a simulated world without a backend.

State ``x = [x, y, theta]`` (box pose on the table), action ``u = [px, py, a]`` in the
object frame (section 7.2.1): push direction ``(px, py)`` and contact location
``a in [0, 1]`` along the box edge the push meets. The box moves quasi-statically under
a point pusher in sticking contact, with the ellipsoidal limit-surface approximation of
Lynch, Maekawa and Tanie (1992)::

    v_o = ((c^2 + rx^2) v_x + rx ry v_y,  rx ry v_x + (c^2 + ry^2) v_y) / (c^2 + rx^2 + ry^2)
    omega = (rx v_oy - ry v_ox) / c^2

for pusher velocity ``v`` and contact point ``r`` in the object frame and ``c`` the
limit surface's characteristic length. Integrated over ``n_substeps`` with the pusher
moving in a straight world-frame line of length ``push_length * min(|(px, py)|, 1)``
(so a short direction vector is a short push and ``(0, 0)`` no push). This is a stand-in for
the backends' pusher (and for the ``physics`` forward model): named as what it is, used
by the experiments and tests that need a world but no simulator.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from mantra.component import Params
from mantra.errors import ValidationError


class PlanarPushParams(Params):
    half_extents: tuple[float, float] = (0.05, 0.05)
    push_length: float = Field(
        0.05, gt=0.0, description="pusher travel per push (m) at |(px, py)| >= 1; shorter below")
    limit_surface_c: float | None = Field(
        None, gt=0.0, description="characteristic length c; None = 0.6 * half diagonal")
    n_substeps: int = Field(10, ge=1)
    through_centre: bool = Field(
        False, description="push through the centre of friction: pure translation along "
                           "(px, py), no rotation (Experiments 3-4: 'pushed at its CoR')")
    contact_noise: float = Field(0.0, ge=0.0, description="std of the contact location a per push")
    c_noise: float = Field(0.0, ge=0.0, description="relative std of c per push (friction spread)")
    n_rollouts: int = Field(16, ge=1, description="perturbed rollouts per predict() (mean, var)")
    seed: int = 0


def contact_points(u: np.ndarray, half_extents: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Unit push directions ``(B, 2)`` and contact points ``(B, 2)`` in the object frame
    for actions ``u`` ``(B, 3)``: the push meets the face whose outward normal opposes it
    most; ``a`` runs along that face from its negative to its positive end."""
    hx, hy = half_extents
    d = u[:, :2]
    n = np.linalg.norm(d, axis=1, keepdims=True)
    d = np.where(n > 1e-12, d / np.maximum(n, 1e-12), 0.0)
    a = np.clip(u[:, 2], 0.0, 1.0)
    along_x = np.abs(d[:, 0]) >= np.abs(d[:, 1])  # push mostly along x -> an x face
    r = np.empty_like(d)
    r[:, 0] = np.where(along_x, -np.sign(d[:, 0]) * hx, -hx + 2 * hx * a)
    r[:, 1] = np.where(along_x, -hy + 2 * hy * a, -np.sign(d[:, 1]) * hy)
    r[along_x & (d[:, 0] == 0), 0] = -hx
    return d, r


def push(x: np.ndarray, u: np.ndarray, params: PlanarPushParams,
         c_scale: np.ndarray | None = None, a_shift: np.ndarray | None = None) -> np.ndarray:
    """Deterministic next states ``(B, 3)`` of boxes ``x`` ``(B, 3)`` pushed by ``u`` ``(B, 3)``."""
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float).copy()
    if a_shift is not None:
        u[:, 2] = u[:, 2] + a_shift
    hx, hy = params.half_extents
    c = params.limit_surface_c or 0.6 * float(np.hypot(hx, hy))
    c2 = (c * (c_scale if c_scale is not None else 1.0)) ** 2
    d, r = contact_points(u, params.half_extents)
    rx, ry = r[:, 0], r[:, 1]
    out = x.copy()
    th0 = x[:, 2]
    # pusher moves along a fixed world direction (the object-frame direction at the start)
    dw = np.stack([np.cos(th0) * d[:, 0] - np.sin(th0) * d[:, 1],
                   np.sin(th0) * d[:, 0] + np.cos(th0) * d[:, 1]], 1)
    travel = params.push_length * np.minimum(np.linalg.norm(u[:, :2], axis=1), 1.0)
    ds = travel / params.n_substeps
    if params.through_centre:
        out[:, :2] += dw * travel[:, None]
        return out
    return integrate_limit_surface(out, dw, ds, rx, ry, c2, params.n_substeps)


def integrate_limit_surface(x: np.ndarray, dw: np.ndarray, ds: Any, rx: np.ndarray,
                            ry: np.ndarray, c2: Any, n_substeps: int,
                            offset: np.ndarray | None = None) -> np.ndarray:
    """Advance boxes ``x`` (B, 3) in place by ``n_substeps`` pusher steps of length ``ds``
    along the world direction ``dw`` (B, 2): the ellipsoidal limit surface with a sticking
    contact (Lynch et al. 1992) at ``(rx, ry)`` in the object frame about the centre of
    friction, ``c2`` its squared characteristic length. ``offset`` (B, 2): where the
    centre of friction sits from the box centre in the object frame (None: at it); the
    centre then moves by ``v_cof + omega x (-offset)``. Returns ``x``, angles wrapped."""
    for _ in range(n_substeps):
        th = x[:, 2]
        cs, sn = np.cos(th), np.sin(th)
        vx = (cs * dw[:, 0] + sn * dw[:, 1]) * ds  # pusher step in the object frame
        vy = (-sn * dw[:, 0] + cs * dw[:, 1]) * ds
        den = c2 + rx**2 + ry**2
        ox = ((c2 + rx**2) * vx + rx * ry * vy) / den
        oy = (rx * ry * vx + (c2 + ry**2) * vy) / den
        om = (rx * oy - ry * ox) / c2
        if offset is not None:
            ox, oy = ox + om * offset[:, 1], oy - om * offset[:, 0]
        x[:, 0] += cs * ox - sn * oy
        x[:, 1] += sn * ox + cs * oy
        x[:, 2] += om
    x[:, 2] = np.remainder(x[:, 2] + np.pi, 2 * np.pi) - np.pi
    return x


class PlanarPushModel:
    """The analytic push model as a world (``step``) and as a dynamics (``dynamics``).

    ``dynamics`` returns the mean and variance of the *next state* over ``n_rollouts``
    perturbed pushes (contact location and limit surface spread), like the ``physics``
    forward model does with a physics engine; with zero noise the variance is zero. (It
    is the controllers' dynamics contract, :mod:`mantra.control.dynamics`, not a
    ``forward_model`` component, whose ``predict`` gives state changes.)
    """

    def __init__(self, **params: Any) -> None:
        self.params = PlanarPushParams(**params)
        self.rng = np.random.default_rng(self.params.seed)

    def _check(self, x: Any, u: Any) -> tuple[np.ndarray, np.ndarray]:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        u = np.atleast_2d(np.asarray(u, dtype=float))
        if x.shape[1] != 3 or u.shape[1] != 3 or x.shape[0] != u.shape[0]:
            raise ValidationError(
                f"planar push takes states (B, 3) and actions (B, 3); got {x.shape} and {u.shape}")
        if not (np.isfinite(x).all() and np.isfinite(u).all()):
            raise ValidationError("planar push states and actions must be finite (got NaN/inf)")
        return x, u

    def perturbations(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``n`` draws of (limit-surface scale, contact shift) from the world's noise."""
        p = self.params
        c_scale = np.exp(p.c_noise * self.rng.standard_normal(n)) if p.c_noise else np.ones(n)
        a_shift = p.contact_noise * self.rng.standard_normal(n) if p.contact_noise else np.zeros(n)
        return c_scale, a_shift

    def step(self, x: Any, u: Any) -> np.ndarray:
        """One (noisy) push of one box: ``x`` ``(3,)``, ``u`` ``(3,)`` -> next state ``(3,)``."""
        xb, ub = self._check(x, u)
        c_scale, a_shift = self.perturbations(1)
        return push(xb, ub, self.params, c_scale, a_shift)[0]

    def dynamics(self, x: Any, u: Any) -> tuple[np.ndarray, np.ndarray]:
        """Mean and variance ``(B, 3)`` of the next state over perturbed rollouts."""
        xb, ub = self._check(x, u)
        p = self.params
        if not (p.c_noise or p.contact_noise):
            nxt = push(xb, ub, p)
            return nxt, np.zeros_like(nxt)
        B, R = xb.shape[0], p.n_rollouts
        c_scale, a_shift = self.perturbations(B * R)
        nxt = push(np.repeat(xb, R, 0), np.repeat(ub, R, 0), p, c_scale, a_shift).reshape(B, R, 3)
        mean = nxt.mean(1)
        dth = np.remainder(nxt[:, :, 2] - mean[:, None, 2] + np.pi, 2 * np.pi) - np.pi
        var = nxt.var(1)
        var[:, 2] = (dth**2).mean(1)
        return mean, var
