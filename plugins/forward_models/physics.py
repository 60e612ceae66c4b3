"""``physics``: planar quasi-static pushing simulated in pymunk (the thesis' Box2D model).

Top-down 2-D world: a rectangular box on a frictional plane, pushed by a small circular
pusher. Support friction is modelled as in pymunk's "tank" example: a pivot joint and a
gear joint between the box and the static world with ``max_bias = 0`` (they only resist
velocity) and maximum force ``mu_g m g`` and torque ``mu_g m g r_c`` (``r_c`` = mean
distance of the support area from the centre, uniform pressure): a decoupled
approximation of the limit surface (section 2.3.1). The pusher is a kinematic body moving
at constant speed; pusher-box friction is ``contact_friction``. Quasi-static: when the
pusher stops, the box's velocity is zeroed (no sliding on momentum).

Action ``u = [px, py, a]`` in the object frame (section 7.2.1): ``(px, py)`` is the push
direction (normalised here; a zero vector is "no push"), ``a`` in ``[0, 1]`` the contact
location along the edge the pusher meets, the edge whose outward normal opposes the
direction most; ``a`` runs counter-clockwise around the box, so on the ``-x`` edge (pushing
along ``+x``) ``a = 0`` is the ``+y`` corner and ``a = 0.5`` the middle. Every push moves
the pusher ``push_distance`` beyond first contact.

The prediction (the interface's convention) is the state change in the world frame: the
object-frame displacement rotated by the state's ``theta``. Mean and variance come from
``n_rollouts`` perturbed rollouts: contact friction ``mu_c exp(friction_sd z1)`` and
contact location ``a + contact_sd z2`` with fixed standard-normal draws ``z`` (common
random numbers: the same input always gives the same prediction, and a controller sees a
smooth cost), plus ``min_variance``.

``fit`` (with ``calibrate=True``) estimates, on up to ``calibration_samples`` transitions:
(1) the push distance, by scaling it so that the median predicted translation matches the
median observed one; (2) the contact friction, by a grid search minimising the squared
error of the nominal rollouts (each output divided by its data standard deviation);
(3) one multiplier of both perturbation scales, by a grid search minimising the Gaussian
NLL of the observed changes. ``calibrate=False`` keeps the given parameters.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from pydantic import Field, field_validator

from mantra import Params, hookimpl
from mantra.control.push_world import push_contact
from mantra.errors import ValidationError
from mantra.interfaces.forward_model import BaseForwardModel, TransitionDataset, wrap_angle

_MM = 1000.0  # simulate in millimetres: pymunk's default slop/bias suit that scale
_G = 9.81
_FRICTION_GRID = (0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0)
_SCALE_GRID = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0)


def _mean_radius(size: tuple[float, float], n: int = 64) -> float:
    """Mean distance from the centre of a uniform ``w x h`` rectangle (midpoint rule)."""
    w, h = size
    gx = (np.arange(n) + 0.5) / n - 0.5
    X, Y = np.meshgrid(gx * w, gx * h)
    return float(np.mean(np.hypot(X, Y)))


class PhysicsForwardModel(BaseForwardModel):
    """Quasi-static planar pushing in pymunk with perturbed rollouts (state change model).

    Parameters
    ----------
    box_size : [width, height] in metres, default [0.1, 0.1]
        Box extent along its x and y axes.
    pusher_radius : float, default 0.01
    push_distance : float, default 0.03
        Pusher travel after first contact (fitted when ``calibrate``).
    push_speed : float, default 0.4
        Pusher speed (m/s); still quasi-static (the box stops with the pusher).
    ground_friction : float, default 0.5
        Support friction ``mu_g`` (sets forces; the quasi-static motion depends on the
        torque/force ratio and the contact friction).
    contact_friction : float, default 0.3
        Pusher-box friction ``mu_c`` (fitted when ``calibrate``).
    friction_sd, contact_sd : float, default 0.3, 0.05
        Perturbation scales: log-normal sd of ``mu_c`` and sd of ``a``.
    n_rollouts : int, default 2
        Perturbed rollouts per prediction (the fewest that give a variance: MPPI asks for
        6,300 predictions per decision in Experiment 2; 16 give a smoother variance at
        8x the time).
    dt : float, default 0.01
        Simulation step (s).
    min_variance : float, default 1e-8
        Added to the rollout variance of each output.
    calibrate : bool, default True
        Fit push distance, contact friction and perturbation scale in ``fit``.
    calibration_samples : int, default 48
        Transitions used by the calibration.
    random_state : int or None, default 0
        Seed of the perturbation draws and the calibration subset.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("pymunk",)

    name: ClassVar[str] = "physics"
    check_params: ClassVar[dict[str, Any]] = {"n_rollouts": 4, "calibration_samples": 12}

    @classmethod
    def params_from_push_world(cls, *, box_size: tuple[float, float] | None,
                               pusher_radius: float, push_length: float) -> dict[str, Any]:
        """The world's box, pusher and push length (the calibration refines the push
        distance and the friction from the data)."""
        kw: dict[str, Any] = {"pusher_radius": float(pusher_radius),
                              "push_distance": float(push_length)}
        if box_size is not None:
            kw["box_size"] = [float(box_size[0]), float(box_size[1])]
        return kw

    class Params(Params):
        box_size: list[float] = Field(default_factory=lambda: [0.1, 0.1])
        pusher_radius: float = Field(0.01, gt=0)
        push_distance: float = Field(0.03, gt=0)
        push_speed: float = Field(0.4, gt=0)
        ground_friction: float = Field(0.5, gt=0)
        contact_friction: float = Field(0.3, ge=0)
        friction_sd: float = Field(0.3, ge=0)
        contact_sd: float = Field(0.05, ge=0)
        n_rollouts: int = Field(2, ge=2)
        dt: float = Field(0.01, gt=0, le=0.05)
        min_variance: float = Field(1e-8, gt=0)
        calibrate: bool = True
        calibration_samples: int = Field(48, ge=2)
        random_state: int | None = 0

        @field_validator("box_size")
        @classmethod
        def _box(cls, v: list[float]) -> list[float]:
            if len(v) != 2 or min(v) <= 0:
                raise ValueError("box_size must be [width, height], both > 0")
            return [float(x) for x in v]

    # -- fitting ----------------------------------------------------------------------

    def _fit(self, dataset: TransitionDataset) -> None:
        p = self.params
        if dataset.dx != 3 or dataset.du != 3:
            raise ValidationError(
                f"forward model 'physics' models planar pushing: state [x, y, theta] (dx=3) "
                f"and action [px, py, a] (du=3); got dx={dataset.dx}, du={dataset.du}"
            )
        rng = np.random.default_rng(p.random_state)
        self.z_ = rng.standard_normal((p.n_rollouts, 2))
        self.push_distance_ = p.push_distance
        self.contact_friction_ = p.contact_friction
        self.perturbation_scale_ = 1.0
        if p.calibrate:
            self._calibrate(dataset, rng)

    def _calibrate(self, ds: TransitionDataset, rng: np.random.Generator) -> None:
        k = min(self.params.calibration_samples, ds.n)
        sub = ds.subset(np.sort(rng.choice(ds.n, size=k, replace=False)))
        obs = sub.delta
        valid = np.linalg.norm(sub.U[:, :2], axis=1) > 1e-9
        # (1) push distance: translation scales ~linearly with it
        self._fit_push_distance(sub, obs, valid)
        # (2) contact friction: least squares of the nominal rollouts
        scale = np.where(obs.std(0) > 1e-12, obs.std(0), 1.0)
        errs = []
        for mu in _FRICTION_GRID:
            self.contact_friction_ = mu
            pred = self._rollouts(sub.X, sub.U, nominal=True)[:, 0]
            r = pred - obs
            r[:, 2] = wrap_angle(r[:, 2])
            errs.append(float(np.mean((r / scale) ** 2)))
        self.contact_friction_ = float(_FRICTION_GRID[int(np.argmin(errs))])
        self._fit_push_distance(sub, obs, valid)  # again, at the fitted friction
        # (3) perturbation scale: Gaussian NLL of the observations
        nll = []
        for s in _SCALE_GRID:
            self.perturbation_scale_ = s
            mean, var = self._moments(sub.X, sub.U)
            r = obs - mean
            r[:, 2] = wrap_angle(r[:, 2])
            nll.append(float(np.mean(0.5 * (r**2 / var + np.log(2 * np.pi * var)))))
        self.perturbation_scale_ = float(_SCALE_GRID[int(np.argmin(nll))])
        self.calibration_ = {"push_distance": self.push_distance_,
                             "contact_friction": self.contact_friction_,
                             "perturbation_scale": self.perturbation_scale_,
                             "friction_mse": errs, "scale_nll": nll}

    def _fit_push_distance(self, sub: TransitionDataset, obs: np.ndarray,
                           valid: np.ndarray) -> None:
        """Scale the push distance so the median nominal translation matches the data."""
        pred = self._rollouts(sub.X, sub.U, nominal=True)[:, 0]
        po, pp = np.linalg.norm(obs[valid, :2], axis=1), np.linalg.norm(pred[valid, :2], axis=1)
        if po.size and np.median(pp) > 1e-9 and np.median(po) > 1e-9:
            self.push_distance_ = float(self.push_distance_ * np.median(po) / np.median(pp))

    # -- prediction -------------------------------------------------------------------

    def _predict_numpy(self, X: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._moments(X, U)

    def _moments(self, X: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = self._rollouts(X, U)  # (B, R, 3) world-frame changes
        if d.shape[0] == 0:
            return np.zeros((0, 3)), np.zeros((0, 3))
        return d.mean(1), d.var(1) + self.params.min_variance

    def _rollouts(self, X: np.ndarray, U: np.ndarray, nominal: bool = False) -> np.ndarray:
        """World-frame state changes ``(B, R, 3)`` of ``R`` perturbed rollouts per input
        (``R = 1``, unperturbed, with ``nominal``)."""
        p = self.params
        B = X.shape[0]
        if nominal:
            z = np.zeros((1, 2))
        else:
            z = self.z_ * self.perturbation_scale_
        R = z.shape[0]
        mu = self.contact_friction_ * np.exp(p.friction_sd * z[:, 0])  # (R,)
        Ur = np.repeat(U, R, axis=0)
        Ur[:, 2] = Ur[:, 2] + p.contact_sd * np.tile(z[:, 1], B)
        obj = simulate_pushes(Ur, np.tile(mu, B), size=(p.box_size[0], p.box_size[1]),
                              pusher_radius=p.pusher_radius, push_distance=self.push_distance_,
                              speed=p.push_speed, ground_friction=p.ground_friction, dt=p.dt)
        obj = obj.reshape(B, R, 3)
        c, s = np.cos(X[:, 2])[:, None], np.sin(X[:, 2])[:, None]
        out = np.empty_like(obj)
        out[..., 0] = c * obj[..., 0] - s * obj[..., 1]
        out[..., 1] = s * obj[..., 0] + c * obj[..., 1]
        out[..., 2] = obj[..., 2]
        return out

    # -- files ------------------------------------------------------------------------

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        return {"z": self.z_}, {"push_distance": self.push_distance_,
                               "contact_friction": self.contact_friction_,
                               "perturbation_scale": self.perturbation_scale_}

    def _set_state(self, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
        self.z_ = np.asarray(arrays["z"], dtype=np.float64)
        if self.z_.shape != (self.params.n_rollouts, 2):
            raise ValueError(f"perturbation draws have shape {self.z_.shape}")
        self.push_distance_ = float(meta["push_distance"])
        self.contact_friction_ = float(meta["contact_friction"])
        self.perturbation_scale_ = float(meta["perturbation_scale"])


def simulate_pushes(U: np.ndarray, contact_friction: np.ndarray, *, size: tuple[float, float],
                    pusher_radius: float, push_distance: float, speed: float,
                    ground_friction: float, dt: float, max_per_space: int = 4096
                    ) -> np.ndarray:
    """Object-frame changes ``(n, 3)`` of pushes ``U (n, 3)`` of a box starting at the
    origin, one pusher-box friction per push ``(n,)``.

    All pushes run in one pymunk space per ``max_per_space`` (boxes far apart on a grid,
    so they never touch): one ``space.step`` advances every rollout.
    """
    n = U.shape[0]
    out = np.zeros((n, 3))
    for s in range(0, n, max_per_space):
        sl = slice(s, min(n, s + max_per_space))
        out[sl] = _simulate_chunk(U[sl], contact_friction[sl], size, pusher_radius,
                                  push_distance, speed, ground_friction, dt)
    return out


def _simulate_chunk(U: np.ndarray, mu_c: np.ndarray, size: tuple[float, float], radius: float,
                    push_distance: float, speed: float, mu_g: float, dt: float) -> np.ndarray:
    import pymunk

    n = U.shape[0]
    d, contact, normal, valid = push_contact(U, size)
    w, h = size[0] * _MM, size[1] * _MM
    r = radius * _MM
    gap = 0.1 * r
    cos_in = -(d * normal).sum(1)  # > 0: d opposes the edge normal
    travel = gap / cos_in + push_distance * _MM  # mm, until the pusher stops
    stop = np.ceil(travel / (speed * _MM) / dt).astype(int)
    stop[~valid] = 0
    mass = 1.0
    force = mu_g * mass * _G * _MM
    torque = force * _mean_radius((w, h))
    spacing = 4.0 * (max(w, h) + r) + push_distance * _MM * 4
    k = int(math.ceil(math.sqrt(n)))
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.iterations = 20
    boxes, parts = [], []
    for i in range(n):
        o = (spacing * (i % k), spacing * (i // k))
        box = pymunk.Body(mass, pymunk.moment_for_box(mass, (w, h)))
        box.position = o
        shape = pymunk.Poly.create_box(box, (w, h))
        shape.friction = 1.0
        pivot = pymunk.PivotJoint(space.static_body, box, o, (0.0, 0.0))
        pivot.max_bias, pivot.max_force = 0.0, force
        gear = pymunk.GearJoint(space.static_body, box, 0.0, 1.0)
        gear.max_bias, gear.max_force = 0.0, torque
        pusher = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        # the pusher touches the edge at the contact point when its centre is at p + n r;
        # it starts gap / cos_in before that along d
        start = contact[i] * _MM + normal[i] * r - d[i] * (gap / cos_in[i])
        pusher.position = (o[0] + start[0], o[1] + start[1])
        pusher.velocity = (speed * _MM * d[i, 0], speed * _MM * d[i, 1]) if valid[i] \
            else (0.0, 0.0)
        tip = pymunk.Circle(pusher, r)
        tip.friction = float(mu_c[i])
        space.add(box, shape, pivot, gear, pusher, tip)
        boxes.append((box, o))
        parts.append((box, shape, pivot, gear, pusher, tip))
    # each rollout is read out and removed from the space when its pusher stops
    # (quasi-static: no sliding on momentum afterwards), so a rollout's result does not
    # depend on how long the other rollouts of the batch run
    res = np.zeros((n, 3))
    order = np.argsort(stop, kind="stable")
    j = 0
    while j < n and stop[order[j]] <= 0:
        j += 1  # no push: zero change
    for step in range(1, int(stop.max(initial=0)) + 1):
        space.step(dt)
        while j < n and stop[order[j]] <= step:
            i = int(order[j])
            box, o = boxes[i]
            res[i] = ((box.position[0] - o[0]) / _MM, (box.position[1] - o[1]) / _MM,
                      box.angle)
            space.remove(*parts[i])
            j += 1
    res[:, 2] = wrap_angle(res[:, 2])
    return res


@hookimpl
def mantra_register(registry):
    registry.add("forward_model", PhysicsForwardModel)
