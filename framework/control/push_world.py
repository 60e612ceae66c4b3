"""A box pushed on the table of a simulation backend (thesis section 7.2.1, Experiments 1-2).

The 3-D backends stand in for the thesis' real robot: a box from the object manifest lies
on the table and a vertical cylinder (the backend's per-step pusher) pushes it.

State ``x = [x, y, theta]``: the box's position on the table and its yaw (world frame).
Action ``u = [px, py, a]`` in the object frame, the convention of the ``physics`` forward
model (``plugins/forward_models/physics.py``) so that model and world agree:
``(px, py)`` is the push direction (normalised; ``(0, 0)`` is "no push"), ``a in [0, 1]``
the contact location along the edge whose outward normal opposes the direction most,
running counter-clockwise around the box (on the ``-x`` edge, pushing along ``+x``,
``a = 0`` is the ``+y`` corner and ``a = 0.5`` the middle).

One push (:meth:`PushWorld.push`): the pusher is placed ``approach`` m (along the push
direction) behind the point where it first touches the edge at the contact location,
moves in a straight world-frame line at ``speed`` for ``approach + push_length`` m, one
backend step per move (:meth:`~mantra.interfaces.backend.SimulationBackend.move_pusher`),
is withdrawn, the box settles for ``settle_steps`` steps and its pose is read.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pydantic import Field

from mantra.component import Params
from mantra.errors import BackendError, ValidationError
from mantra.interfaces.backend import ObjectSpec, SimulationBackend
from mantra.objects import get_object
from mantra.registry import registry

#: largest |px|, |py| and the range of a (with a tolerance for float round-off)
_TOL = 1e-9


class PushWorldParams(Params):
    """Settings of :class:`PushWorld`."""

    backend: str = Field("pybullet", description="backend plugin (mantra.registry kind 'backend')")
    backend_params: dict[str, Any] = Field(default_factory=dict)
    object: str = Field("box_070_070_070", description="object manifest id of the pushed box")
    objects: str | None = Field(None, description="object set of 'object': a registered set "
                                "name or a manifest YAML (default: the built-in set)")
    pusher_radius: float = Field(0.01, gt=0)
    push_length: float = Field(0.05, gt=0, description="pusher travel after first contact (m)")
    approach: float = Field(0.01, ge=0, description="run-up before first contact (m)")
    speed: float = Field(0.1, gt=0, description="pusher speed (m/s)")
    settle_steps: int = Field(48, ge=0, description="steps after withdrawal before reading")
    max_tilt: float = Field(0.3, gt=0, description="roll/pitch (rad) beyond which the box "
                                                   "counts as toppled")
    seed: int = 0


def push_contact(U: np.ndarray, size: tuple[float, float]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Object-frame push direction, contact point and edge normal of actions ``U (n, 3)``.

    The one copy of the action convention: the ``physics`` forward model simulates its
    pushes with it too. Returns ``d (n, 2)`` unit directions, ``p (n, 2)`` contact
    points, ``nrm (n, 2)`` outward normals of the contacted edge and ``valid (n,)``
    (False for a zero direction).
    """
    w, h = size
    corners = np.array([[w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2], [-w / 2, -h / 2]])
    normals = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    norm = np.linalg.norm(U[:, :2], axis=1)
    valid = norm > 1e-9
    d = np.where(valid[:, None], U[:, :2] / np.maximum(norm, 1e-300)[:, None], [1.0, 0.0])
    face = np.argmin(d @ normals.T, axis=1)
    a = np.clip(U[:, 2], 0.0, 1.0)[:, None]
    p = corners[face] + a * (corners[(face + 1) % 4] - corners[face])
    return d, p, normals[face], valid


def unit_direction(U: Any) -> Any:
    """Push actions ``(n, 3)`` with the direction ``(px, py)`` scaled to unit length (rows
    with ``(0, 0)``, "no push", unchanged); numpy arrays or torch tensors.

    The world executes only the direction of ``(px, py)`` (:func:`push_contact`), so
    ``(0.1, 0.1)`` and ``(0.7, 0.7)`` are the same push. A forward model fitted on raw
    actions must learn that invariance from a few hundred pushes and does not (an E-MDN
    on 300 pushes predicted 2 cm for ``(0.1, 0.1)`` and 5 cm for ``(0.7, 0.7)``); MPPI's
    averaged controls (eq. 7.9) are short vectors, so it planned with predictions for
    pushes the world never makes. Models are therefore trained on, and queried with,
    unit directions.
    """
    if type(U).__module__.startswith("torch"):
        import torch

        nt = torch.linalg.vector_norm(U[..., :2], dim=-1, keepdim=True)
        dt = torch.where(nt > _TOL, U[..., :2] / torch.clamp(nt, min=_TOL), U[..., :2])
        return torch.cat([dt, U[..., 2:]], dim=-1)
    A = np.asarray(U, dtype=float)
    n = np.linalg.norm(A[..., :2], axis=-1, keepdims=True)
    d = np.where(n > _TOL, A[..., :2] / np.maximum(n, _TOL), A[..., :2])
    return np.concatenate([d, A[..., 2:]], axis=-1)


def yaw_of(pose: np.ndarray) -> float:
    """Yaw (rad) of a pose ``[tx, ty, tz, qx, qy, qz, qw]``."""
    qx, qy, qz, qw = (float(v) for v in pose[3:7])
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def tilt_of(pose: np.ndarray) -> float:
    """Angle (rad) between the box's z axis and the vertical."""
    qx, qy = float(pose[3]), float(pose[4])
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy))))


def check_action(u: Any) -> np.ndarray:
    """``u`` as a float array ``(3,)``, else a ValidationError saying what is allowed."""
    a = np.asarray(u, dtype=float).reshape(-1)
    if a.shape != (3,):
        raise ValidationError(f"push action must be [px, py, a] (3 numbers); got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ValidationError(f"push action must be finite; got {a.tolist()}")
    if np.abs(a[:2]).max() > 1.0 + _TOL or not (-_TOL <= a[2] <= 1.0 + _TOL):
        raise ValidationError(
            f"push action {a.tolist()} out of range: px, py must be in [-1, 1] (direction) and "
            "a in [0, 1] (contact location along the edge)")
    return a


class PushWorld:
    """The box-on-a-table push world on a backend.

    Parameters
    ----------
    sim : SimulationBackend, optional
        An existing backend, reset (emptied) and given the box (default: ``mantra.registry`` backend ``params.backend``
        built with ``params.backend_params``).
    **params
        Fields of :class:`PushWorldParams`.

    Attributes
    ----------
    size : (float, float)
        Box extent along its x and y axes (m), from the manifest.
    n_pushes : int
        Pushes executed since construction.
    """

    def __init__(self, sim: SimulationBackend | None = None, **params: Any) -> None:
        self.params = p = PushWorldParams(**params)
        if sim is None:

            sim = registry.get("backend", p.backend)(**p.backend_params)
        self.backend: SimulationBackend = sim
        spec = get_object(p.object, p.objects)
        if spec.extents is None:
            raise ValidationError(f"push world object {p.object!r} has no extents in the manifest")
        self.spec: ObjectSpec = spec
        self.size = (float(spec.extents[0]), float(spec.extents[1]))
        self.height = float(spec.extents[2])
        self.rng = np.random.default_rng(p.seed)
        self.n_pushes = 0
        self.backend.reset()
        self.object_id = self.backend.load_object(spec)
        self.backend.step(10)

    # ------------------------------------------------------------------ state
    def state(self) -> np.ndarray:
        """Current box state ``[x, y, theta]`` ``(3,)``."""
        pose = np.asarray(self.backend.get_object_pose(self.object_id), dtype=float)
        return np.array([pose[0], pose[1], yaw_of(pose)])

    def reset(self, x: Any) -> np.ndarray:
        """Teleport the box, at rest and upright, to ``x = [x, y, theta]``; returns it."""
        s = np.asarray(x, dtype=float).reshape(-1)
        if s.shape != (3,) or not np.isfinite(s).all():
            raise ValidationError(f"push world state must be finite [x, y, theta]; got {s.tolist()}")
        lim = self.backend.params.table_half_extent - max(self.size) if hasattr(
            self.backend, "params") else math.inf
        if max(abs(s[0]), abs(s[1])) > lim:
            raise ValidationError(f"box position {s[:2].tolist()} is off the table "
                                  f"(|x|, |y| must be <= {lim:.3f} m)")
        z = float(self.spec.pose[2])
        half = 0.5 * s[2]
        self.backend.set_object_pose(self.object_id,
                                     [s[0], s[1], z, 0.0, 0.0, math.sin(half), math.cos(half)])
        self.backend.step(2)
        return self.state()

    # ------------------------------------------------------------------ pushing
    def push(self, u: Any) -> np.ndarray:
        """Execute one push ``u = [px, py, a]`` (object frame); returns the new state ``(3,)``.

        Raises
        ------
        ValidationError
            NaN or out-of-range action.
        BackendError
            The box toppled (tilt above ``max_tilt``) or the engine failed.
        """
        a = check_action(u)
        p = self.params
        d, c, nrm, valid = push_contact(a[None], self.size)
        if not valid[0]:
            return self.state()
        x = self.state()
        # object-frame start: pusher touching the edge at c is at c + n r; back off along d
        cos_in = float(-(d[0] @ nrm[0]))  # > 0: d opposes the edge normal
        back = p.approach / max(cos_in, 1e-3)
        start_o = c[0] + nrm[0] * (p.pusher_radius + 1e-3) - d[0] * back
        cs, sn = math.cos(x[2]), math.sin(x[2])
        R = np.array([[cs, -sn], [sn, cs]])
        start = x[:2] + R @ start_o
        dw = R @ d[0]
        total = back + p.push_length
        n = max(1, int(math.ceil(total / p.speed / self.backend.timestep)))
        zc = self.height / 2 + 1e-3
        pose = np.array([start[0], start[1], zc, 0.0, 0.0, 0.0, 1.0])
        pusher = self.backend.place_pusher(pose, radius=p.pusher_radius, height=self.height)
        try:
            for k in range(n):
                q = pose.copy()
                q[:2] = start + (k + 1) / n * total * dw
                self.backend.move_pusher(pusher, q)
        finally:
            self.backend.remove_pusher(pusher)
        if p.settle_steps:
            self.backend.step(p.settle_steps)
        self.n_pushes += 1
        obj = np.asarray(self.backend.get_object_pose(self.object_id), dtype=float)
        if tilt_of(obj) > p.max_tilt:
            raise BackendError(f"the box toppled during push {a.tolist()} from {x.tolist()} "
                               f"(tilt {tilt_of(obj):.2f} rad > max_tilt {p.max_tilt}); use a "
                               "flatter box or a lower pusher")
        return np.array([obj[0], obj[1], yaw_of(obj)])

    def step(self, x: Any, u: Any) -> np.ndarray:
        """``world_step`` of :func:`mantra.control.closed_loop.run_closed_loop`: one push
        from the box's current pose (the sensed state ``x`` is not used to move it)."""
        return self.push(u)

    def close(self) -> None:
        self.backend.close()
