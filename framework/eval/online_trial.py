"""An online grasping episode (thesis section 5.8, Alg. 8) in simulation.

The object moves across the table, carried (its pose set every frame) or pushed by the
backend's pusher; one depth camera (640x480, the noise of eq. 5.26) watches it at
``camera_hz``. Every frame goes to :class:`mantra.grasp.online.OnlineGraspSynthesizer`;
once a grasp stayed on top of its queue for 10 updates the object is released where it
is, one more frame aligns the queue with its final pose, and that grasp is executed
(reach h^t, joints to h^f, squeeze, lift, hold) with
:func:`mantra.grasp.execution.execute_synthesised_grasp`.

The campaign calls :func:`online_grasp_trial`; ``mantra grasp online`` calls
:func:`run_online_episode`; ``mantra bench grasp`` uses :func:`record_stream`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mantra import registry
from mantra.errors import BackendError, ValidationError
from mantra.eval.grasp_trial import (
    SYNTHESIS_SETTINGS,
    TrialOutcome,
    synthesis_config,
    write_trial_page,
)
from mantra.grasp.demonstration import default_demonstration
from mantra.grasp.execution import execution_metrics
from mantra.grasp.online import OnlineGraspSynthesizer, process_cloud
from mantra.grasp.pipeline import GraspRunner
from mantra.objects import get_object
from mantra.vision.camera import look_at

#: episode settings (a campaign's ``settings:`` overrides them; synthesis fields too)
DEFAULTS: dict[str, Any] = {
    "hand": "wsg50",
    "demonstration": None,  # default: the hand's default_demonstration
    "backend": "pybullet",
    "camera": "depth_camera",  # sensor plugin that watches the moving object
    "motion": "carry",  # carry | push
    "speed": 0.05,  # m/s
    "path_length": 0.1,  # m, centred on the object's rest pose
    "direction_deg": None,  # default: drawn from the seed
    "camera_hz": 30.0,
    "camera_distance": 0.55,
    "camera_height": 0.45,
    "camera_azimuth_deg": -60.0,
    "image_size": [640, 480],  # pixels (width, height)
    "noise": True,
    "max_updates": 150,
    "lift_height": 0.2,
    "hold_s": 2.0,
    "table_height": 0.0,
    "refresh_shift": 0.005,  # m, centroid trigger beyond the thesis (None: off)
    "shift_refresh": None,  # what that trigger does (rebuild | move); None: the hand's
    #                         online_shift_refresh
}

#: online-synthesis defaults of the episode (Alg. 8: S = 50; K_Q = 20; 10 rounds; 50 pts)
ONLINE_SYNTHESIS = {"n_query_samples": 150, "samples_per_link": 10}


@dataclass
class OnlineOutcome:
    """One episode: the path, the synthesiser's history and the execution."""

    success: bool
    reason: str
    converged: bool
    n_updates: int
    n_refreshes: int
    object_path: np.ndarray  # (n_updates, 3) object position per frame
    rank_history: np.ndarray  # (n_updates,) rank of the executed grasp (-1: not queued)
    top_counts: np.ndarray  # (n_updates,) updates on top of the current top grasp
    refreshed: np.ndarray  # (n_updates,) bool
    grasp: Any = None
    grasp_id: int = -1
    execution: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    picture: str | None = None
    page: str | None = None


def camera(center: Any, s: dict[str, Any], remove_table: bool = True) -> Any:
    """The ``camera`` sensor (settings; ``depth_camera`` by default) watching ``center`` (one fixed view, ``image_size``)."""
    a = np.deg2rad(float(s["camera_azimuth_deg"]))
    c = np.asarray(center, dtype=float)
    eye = c + np.array([s["camera_distance"] * np.cos(a), s["camera_distance"] * np.sin(a),
                        s["camera_height"]])
    return registry.create("sensor", str(s["camera"]), {
        "pose": look_at(eye, c).tolist(), "noise": bool(s["noise"]),
        "width": int(s["image_size"][0]), "height": int(s["image_size"][1]),
        "remove_table": remove_table, "table_height": float(s["table_height"]),
        "workspace_center": c[:2].tolist(), "workspace_radius": None})


def _path(start: np.ndarray, s: dict[str, Any], rng: np.random.Generator
          ) -> tuple[np.ndarray, np.ndarray]:
    """Start position and unit direction of the straight path through ``start``."""
    d = s["direction_deg"]
    ang = rng.uniform(0, 2 * np.pi) if d is None else np.deg2rad(float(d))
    u = np.array([np.cos(ang), np.sin(ang), 0.0])
    return start - 0.5 * float(s["path_length"]) * u, u


class MovingObject:
    """Moves the object one camera frame at a time along a straight path, carried or
    pushed; stops at the path's end or when :meth:`release` is called."""

    def __init__(self, backend: Any, oid: int, spec: Any, s: dict[str, Any],
                 rng: np.random.Generator) -> None:
        self.backend, self.oid, self.s = backend, oid, s
        rest = np.asarray(spec.pose, dtype=float)
        self.start, self.u = _path(rest[:3], s, rng)
        self.quat = rest[3:]
        speed, hz, length = (float(s[k]) for k in ("speed", "camera_hz", "path_length"))
        if not (np.isfinite(speed) and speed >= 0 and np.isfinite(length) and length >= 0):
            raise ValidationError(
                f"speed ({s['speed']!r} m/s) and path_length ({s['path_length']!r} m) must be "
                "finite and >= 0 (0 for an object that stays where it is)")
        if not (np.isfinite(hz) and hz > 0):
            raise ValidationError(f"camera_hz must be a finite number > 0; got {s['camera_hz']!r}")
        self.step_len = speed / hz
        # a static object (speed or path length 0) is never moved
        self.n_moves = int(round(length / self.step_len)) if self.step_len > 0 else 0
        self.k = 0
        self.pusher: int | None = None
        backend.set_object_pose(oid, np.concatenate([self.start, self.quat]))
        if s["motion"] == "push":
            ext = max(getattr(spec, "extents", None) or [0.1, 0.1, 0.1])
            self.p0 = self.start - self.u * (0.5 * ext + 0.015)
            self.p0[2] = 0.03
            self.pusher = backend.place_pusher(np.concatenate([self.p0, [0, 0, 0, 1]]))
            self.pose = self.p0.copy()
            backend.step(60)  # settle
        elif s["motion"] != "carry":
            raise ValidationError(f"motion must be 'carry' or 'push'; got {s['motion']!r}")

    @property
    def moving(self) -> bool:
        return self.k < self.n_moves

    def advance(self) -> None:
        """One camera frame of motion (1 / camera_hz seconds)."""
        if not self.moving:
            return
        self.k += 1
        if self.pusher is None:
            p = self.start + self.u * self.step_len * self.k
            self.backend.set_object_pose(self.oid, np.concatenate([p, self.quat]))
            return
        dt = float(getattr(self.backend.params, "timestep", 1 / 240))
        n = max(1, int(round(1.0 / (float(self.s["camera_hz"]) * dt))))
        for i in range(n):
            p = self.p0 + self.u * self.step_len * (self.k - 1 + (i + 1) / n)
            self.backend.move_pusher(self.pusher, np.concatenate([p, [0, 0, 0, 1]]))

    def release(self) -> None:
        """Stop moving; the pusher backs off and leaves, the object settles."""
        self.k = self.n_moves
        if self.pusher is not None:
            self.backend.remove_pusher(self.pusher)
            self.pusher = None
            self.backend.step(120)


def _settings(settings: dict[str, Any]) -> tuple[dict[str, Any], Any]:

    unknown = sorted(set(settings) - set(DEFAULTS) - set(SYNTHESIS_SETTINGS))
    if unknown:
        raise ValidationError(f"unknown online-trial settings {unknown}; allowed: "
                              f"{', '.join(sorted(DEFAULTS) + sorted(SYNTHESIS_SETTINGS))}")
    s = {**DEFAULTS, **{k: v for k, v in settings.items() if k in DEFAULTS}}

    s["demonstration"] = s["demonstration"] or default_demonstration(s["hand"])
    if s["shift_refresh"] is None:
        s["shift_refresh"] = registry.get("hand", s["hand"]).online_shift_refresh
    if s["shift_refresh"] not in ("move", "rebuild"):
        raise ValidationError(f"shift_refresh must be 'move' or 'rebuild'; got "
                              f"{s['shift_refresh']!r}")
    cfg = synthesis_config({**ONLINE_SYNTHESIS, **settings})
    return s, cfg


def run_online_episode(object_id: str, *, seed: int = 0, density: str = "gmm",
                       manifest: str | None = None, picture: str | Path | None = None,
                       page: str | Path | None = None,
                       on_update: Callable[[Any, Any], None] | None = None,
                       **settings: Any) -> OnlineOutcome:
    """One online grasping episode on object ``object_id`` (see the module doc).

    Parameters
    ----------
    object_id : str
        An id of the object manifest.
    seed : int
        Drives the path direction, the sensor noise and the synthesis.
    density : str
        Density of the contact and query models.
    manifest : path, optional
    picture, page : path, optional
        Write the episode's figure (object path, rank history) / a 3-D scene page.
    on_update : callable, optional
        Called as ``on_update(synthesizer, record)`` after every update (progress bars).
    **settings
        Overrides of :data:`DEFAULTS` and of the synthesis parameters.
    """
    s, cfg = _settings(settings)
    rng = np.random.default_rng(seed)
    runner = GraspRunner(registry.create("hand", s["hand"], {}), density=density,
                         synthesis=cfg, table_height=s["table_height"])
    model = runner.learn(s["demonstration"])
    hand = runner.hand
    spec = get_object(object_id, manifest)
    experts = runner.expert_set()
    c = np.asarray(spec.pose, dtype=float)[:3]
    r = 0.5 * float(s["path_length"]) + 0.12
    processing = {"workspace_lower": [c[0] - r, c[1] - r, s["table_height"] - 0.05],
                  "workspace_upper": [c[0] + r, c[1] + r, s["table_height"] + 0.4],
                  "table_height": s["table_height"], "refresh_shift": s["refresh_shift"],
                  "shift_refresh": s["shift_refresh"]}
    syn = OnlineGraspSynthesizer(model, hand, experts, cfg, processing, rng)
    # the camera delivers the whole frame (table included): the synthesiser crops it
    cam = camera(c, s, remove_table=False)
    backend = registry.create("backend", s["backend"], {})
    path: list[np.ndarray] = []
    t_sense = 0.0
    grasp: Any = None
    out: Any = None
    t_exec = 0.0
    try:
        backend.reset()
        oid = backend.load_object(spec)
        mover = MovingObject(backend, oid, spec, s, rng)
        for _ in range(int(s["max_updates"])):
            mover.advance()
            t = time.perf_counter()
            frame = cam.observe(backend, rng).points
            t_sense += time.perf_counter() - t
            path.append(np.asarray(backend.get_object_pose(oid), dtype=float)[:3])
            grasp = syn.update(frame)
            if on_update is not None:
                on_update(syn, syn.history[-1])
            if grasp is not None:
                break
        converged = grasp is not None
        if grasp is not None:
            mover.release()
            # one more frame: the queue follows the object to its rest, and the grasp is
            # scored on where the object is. Always, not only if it was still moving: the
            # model may be up to refresh_shift old (the object stopped between two
            # refreshes). The converged grasp is executed, moved, even if the re-scoring
            # put another one on top
            converged_id = syn.top_id
            syn.align(_processed(syn, cam.observe(backend, rng).points))
            grasp = syn.grasp(converged_id)
            final = np.asarray(backend.get_object_pose(oid), dtype=float)
            at_rest = spec.model_copy(update={"pose": [float(x) for x in final]})
            # the synthesised grasp: reach h^t, joints to h^f, squeeze, lift, hold
            took: dict[str, float] = {}
            out, _ = runner.execute(backend, at_rest, grasp, lift_height=s["lift_height"],
                                    hold_s=s["hold_s"], timings=took)
            t_exec = took["execution_s"]
    finally:
        backend.close()
    top = syn.top_id
    res = OnlineOutcome(
        success=bool(out.success) if out is not None else False,
        reason=(out.reason if out is not None else
                f"no grasp stayed on top for {cfg.stable_rounds} updates in "
                f"{len(syn.history)} updates"),
        converged=converged, n_updates=len(syn.history), n_refreshes=syn.n_refreshes,
        object_path=np.asarray(path), rank_history=syn.rank_history(top),
        top_counts=np.array([h.top_count for h in syn.history]),
        refreshed=np.array([h.refreshed for h in syn.history]), grasp=grasp, grasp_id=top,
        execution=out.to_dict() if out is not None else {},
        timings={**{f"time_{k}_s": v for k, v in syn.timings.items()},
                 "time_sensing_s": t_sense,
                 **({"time_execution_s": t_exec} if out is not None else {})})
    if out is not None and out.error:
        raise BackendError(out.reason)
    if picture is not None:
        from mantra.eval.online_plot import plot_episode

        res.picture = str(plot_episode(picture, res, title=f"{object_id}, {s['hand']}"))
    if page is not None:
        res.page = str(_write_page(page, res, syn, hand, spec))
    return res


def _processed(syn: OnlineGraspSynthesizer, frame: np.ndarray) -> np.ndarray:

    return process_cloud(frame, syn.processing)


def _write_page(path: str | Path, res: OnlineOutcome, syn: OnlineGraspSynthesizer,
                hand: Any, spec: Any) -> Path:

    ex = res.execution
    # what was sent to the engine
    executed = GraspRunner(hand).executed(res.grasp) if res.grasp is not None else {}
    tr = TrialOutcome(res.success, res.reason, res.timings, len(syn.object_model.points)
                      if syn.object_model is not None else 0, 1 if res.grasp else 0,
                      res.grasp, ex, None, executed)
    return write_trial_page(path, tr, syn.object_model, syn.models[0],
                            [res.grasp] if res.grasp is not None else [], hand, None,
                            note=f"online: {res.n_updates} updates, {res.n_refreshes} refreshes")


def record_depth_stream(object_id: str, n_frames: int, *, seed: int = 0,
                        **settings: Any) -> tuple[Any, list[Any]]:
    """The camera and its depth images (:class:`~mantra.interfaces.sensor.DepthImage`,
    noisy if the settings' ``noise``) of ``object_id`` carried across the table, one per
    camera frame, as an episode with these settings sees them: what a depth camera
    delivers, before back-projection (the ``bench grasp`` stream)."""
    s, _ = _settings(settings)
    rng = np.random.default_rng(seed)
    spec = get_object(object_id)
    cam = camera(np.asarray(spec.pose, dtype=float)[:3], s, remove_table=False)
    if not (hasattr(cam, "capture_depth") and hasattr(cam, "back_project")):
        raise ValidationError(f"camera sensor {s['camera']!r} delivers no depth images "
                              "(capture_depth / back_project); use depth_camera")
    backend = registry.create("backend", s["backend"], {})
    try:
        backend.reset()
        oid = backend.load_object(spec)
        mover = MovingObject(backend, oid, spec, s, rng)
        frames = []
        for _ in range(n_frames):
            mover.advance()
            frames.append(cam.capture_depth(backend, rng=rng))
        return cam, frames
    finally:
        backend.close()


def record_stream(object_id: str, n_frames: int, *, seed: int = 0,
                  **settings: Any) -> list[np.ndarray]:
    """The frames ``[(N_i, 3)]`` (world points, table included) of ``object_id`` carried
    across the table, one per camera frame: :func:`record_depth_stream` back-projected,
    the clouds an episode feeds the synthesiser."""
    cam, frames = record_depth_stream(object_id, n_frames, seed=seed, **settings)
    return [np.asarray(cam.back_project(f.depth, f.pose), dtype=float) for f in frames]


def online_grasp_trial(task: Any) -> dict[str, Any]:
    """Campaign trial function: method params choose the density (``density``) and the
    hand (``hand``); condition params ``motion`` and ``speed``; the campaign's settings
    override :data:`DEFAULTS`."""
    m, c = task.method, task.condition
    unknown_m = sorted(set(m) - {"density", "hand"})
    unknown_c = sorted(set(c) - {"motion", "speed", "noise"})
    if unknown_m or unknown_c:
        raise ValidationError(
            f"online_grasp trial: unknown method params {unknown_m} / condition params "
            f"{unknown_c}; methods take density, hand; conditions take motion, speed, noise")
    settings = {**task.settings, **{k: v for k, v in m.items() if k == "hand"}, **c}
    res = run_online_episode(task.key.object, seed=task.seed, density=m.get("density", "gmm"),
                             manifest=getattr(task, "manifest", None), **settings)
    metrics: dict[str, Any] = dict(res.timings)
    metrics.update({"converged": res.converged, "n_updates": res.n_updates,
                    "n_refreshes": res.n_refreshes, "reason": res.reason})
    if res.grasp is not None:
        metrics["best_log_value"] = float(res.grasp.log_value)
        metrics["wrist_pose"] = [float(x) for x in res.grasp.wrist_pose]
    metrics.update(execution_metrics(res.execution))
    return {"success": res.success, "metrics": metrics}
