"""An online grasping episode (thesis section 5.8, Alg. 8) in simulation.

The object moves across the table, carried (its pose set every frame) or pushed by the
backend's pusher; one depth camera (640x480, the noise of eq. 5.26) watches it at
``camera_hz``. Every frame goes to :class:`mantra.grasp.online.OnlineGraspSynthesizer`;
once a grasp stayed on top of its queue for 10 updates it is executed, in one of two
named conditions (the ``execution`` setting):

* ``static`` (the default, the stored runs): the object is released where it is, one more
  frame aligns the queue with its final pose, and that grasp is executed on the object at
  rest (reach h^t, joints to h^f, squeeze, lift, hold) with
  :func:`mantra.grasp.execution.execute_synthesised_grasp`;
* ``moving``: the mover carries on (same motion, same speed, same line) while the hand
  reaches and closes; the hand follows the object as a
  :class:`mantra.grasp.object_tracking.CloudTracker` sees it in the same depth stream
  (no ground-truth pose), and the mover stops at the first hand-object contact, as a
  person letting go (:func:`mantra.grasp.moving_execution.execute_on_moving_object`);
* ``moving_untracked``: the same, but the tracker is given no frame, so the hand goes to
  the grasp where it was planned while the object moves on (what the moving execution
  would be without the tracking: an ablation).
  Section 5.8 grasps an object a person moves; it does not say whether it still moved
  during the execution.

With ``path_end: stop`` (the default) the mover stops at the path's end, and an episode
that converges later has an object at rest even under ``moving``; ``continue`` carries
the object on along the same line until it is released (``static``: at convergence;
``moving``: at the first contact).

The campaign calls :func:`online_grasp_trial`; ``mantra grasp online`` calls
:func:`run_online_episode`; ``mantra bench grasp`` uses :func:`record_stream`.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mantra import registry
from mantra.config import check_backend_params
from mantra.errors import BackendError, ValidationError
from mantra.eval.grasp_trial import (
    SYNTHESIS_SETTINGS,
    TrialOutcome,
    synthesis_config,
    write_trial_page,
)
from mantra.geometry import se3
from mantra.grasp.demonstration import default_demonstration
from mantra.grasp.execution import execution_metrics
from mantra.grasp.object_tracking import CloudTracker
from mantra.grasp.online import OnlineGraspSynthesizer, process_cloud
from mantra.grasp.pipeline import GraspRunner
from mantra.objects import get_object
from mantra.vision.camera import look_at

#: episode settings (a campaign's ``settings:`` overrides them; synthesis fields too)
DEFAULTS: dict[str, Any] = {
    "hand": "wsg50",
    "demonstration": None,  # default: the hand's default_demonstration
    "backend": "pybullet",
    "backend_params": {},  # parameters of the backend plugin, e.g. {mimic_drive: servo}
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
    "execution": "static",  # static: release, then grasp at rest; moving: grasp it moving;
    #                         moving_untracked: moving, the hand not following it
    "path_end": "stop",  # stop: the mover stops at the path's end; continue: it carries on
    #                      along the same line at the same speed until it is released
}

#: ``execution`` settings: what happens once a grasp converged (see the module doc)
EXECUTIONS = ("static", "moving", "moving_untracked")
#: what a campaign method / condition of the online trial may set (a campaign pairs
#: seeds across methods, so conditions to compare trial by trial are methods)
METHOD_PARAMS = ("density", "hand", "execution", "backend_params")
CONDITION_PARAMS = ("motion", "speed", "noise", "execution", "path_end", "shift_refresh")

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
    #: whether the mover was still moving when the grasp converged
    moving_at_convergence: bool = False
    #: ``execution: moving``: the tracking (:func:`_execute_moving`), else empty
    moving: dict[str, Any] = field(default_factory=dict)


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
    """Moves the object one camera frame at a time (:meth:`advance`) or one physics step
    at a time (:meth:`carry`) along a straight path, carried or pushed; stops at the
    path's end (unless ``path_end`` is ``continue``) or when :meth:`release` is called."""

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
        if s["path_end"] not in ("stop", "continue"):
            raise ValidationError(f"path_end must be 'stop' or 'continue'; got {s['path_end']!r}")
        self.continues = s["path_end"] == "continue" and self.step_len > 0
        self.speed = speed
        self.k = 0
        self.dist = 0.0  # m travelled along the path
        self.released = False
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
        if self.continues:
            return not self.released
        return self.k < self.n_moves

    def advance(self) -> None:
        """One camera frame of motion (1 / camera_hz seconds)."""
        if not self.moving:
            return
        self.k += 1
        self.dist = self.step_len * self.k
        if self.pusher is None:
            p = self.start + self.u * self.step_len * self.k
            self.backend.set_object_pose(self.oid, np.concatenate([p, self.quat]))
            return
        dt = float(getattr(self.backend.params, "timestep", 1 / 240))
        n = max(1, int(round(1.0 / (float(self.s["camera_hz"]) * dt))))
        for i in range(n):
            p = self.p0 + self.u * self.step_len * (self.k - 1 + (i + 1) / n)
            self.backend.move_pusher(self.pusher, np.concatenate([p, [0, 0, 0, 1]]))

    def carry(self, dt: float) -> None:
        """``dt`` seconds more of motion, for one physics step the caller takes next (a
        moving execution): the carried object is put ``speed * dt`` further along the
        path, the pusher's target moved as far; nothing once stopped."""
        if not self.moving:
            return
        end = math.inf if self.continues else self.step_len * self.n_moves
        self.dist = min(self.dist + self.speed * float(dt), end)
        if self.pusher is None:
            p = self.start + self.u * self.dist
            self.backend.set_object_pose(self.oid, np.concatenate([p, self.quat]))
        else:
            p = self.p0 + self.u * self.dist
            self.backend.move_pusher(self.pusher, np.concatenate([p, [0, 0, 0, 1]]))
        if not self.continues and self.dist >= end:
            self.k = self.n_moves

    def release(self, settle: bool = True) -> None:
        """Stop moving; the pusher backs off and leaves, the object settles (120 steps,
        unless ``settle`` is False: a moving execution lets go while the hand acts)."""
        self.k = self.n_moves
        self.released = True
        if self.pusher is not None:
            self.backend.remove_pusher(self.pusher)
            self.pusher = None
            if settle:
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
    if s["execution"] not in EXECUTIONS:
        raise ValidationError(f"execution must be one of {', '.join(EXECUTIONS)}; got "
                              f"{s['execution']!r}")
    if s["shift_refresh"] not in ("move", "rebuild"):
        raise ValidationError(f"shift_refresh must be 'move' or 'rebuild'; got "
                              f"{s['shift_refresh']!r}")
    check_backend_params(s["backend"], s["backend_params"], "online trial")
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
    if s["path_end"] == "continue":  # the object may go on for the whole episode
        far = float(s["speed"]) * (int(s["max_updates"]) / float(s["camera_hz"]) + 1.0)
        r = max(r, far - 0.5 * float(s["path_length"]) + 0.12)
    processing = {"workspace_lower": [c[0] - r, c[1] - r, s["table_height"] - 0.05],
                  "workspace_upper": [c[0] + r, c[1] + r, s["table_height"] + 0.4],
                  "table_height": s["table_height"], "refresh_shift": s["refresh_shift"],
                  "shift_refresh": s["shift_refresh"]}
    syn = OnlineGraspSynthesizer(model, hand, experts, cfg, processing, rng)
    # the camera delivers the whole frame (table included): the synthesiser crops it
    cam = camera(c, s, remove_table=False)
    backend = registry.create("backend", s["backend"], dict(s["backend_params"] or {}))
    path: list[np.ndarray] = []
    poses: list[np.ndarray] = []  # the object's true pose per frame (evaluation only)
    recent: deque[tuple[float, np.ndarray]] = deque(maxlen=TRACK_WINDOW)
    moving_info: dict[str, Any] = {}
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
            poses.append(np.asarray(backend.get_object_pose(oid), dtype=float))
            path.append(poses[-1][:3])
            recent.append((len(path) / float(s["camera_hz"]), frame))
            grasp = syn.update(frame)
            if on_update is not None:
                on_update(syn, syn.history[-1])
            if grasp is not None:
                break
        converged = grasp is not None
        moving_at_convergence = bool(mover.moving)
        if grasp is not None and s["execution"] != "static":
            out, moving_info = _execute_moving(runner, backend, oid, syn, cam, mover, s, rng,
                                               poses, recent)
            t_exec = out.wall_time_s
        elif grasp is not None:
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
        moving_at_convergence=moving_at_convergence if converged else False,
        moving=moving_info,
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


#: frames of the tracker's velocity fit (0.27 s at 30 Hz)
TRACK_WINDOW = 8


def _execute_moving(runner: GraspRunner, backend: Any, oid: int, syn: OnlineGraspSynthesizer,
                    cam: Any, mover: MovingObject, s: dict[str, Any],
                    rng: np.random.Generator, poses: list[np.ndarray],
                    recent: deque[tuple[float, np.ndarray]]) -> tuple[Any, dict[str, Any]]:
    """``execution: moving``: the converged grasp executed while the mover carries on.

    The grasp was planned on the object model's cloud (moved by the model pose), built at
    the last refresh: that cloud is the tracker's reference, at that frame's time. The
    tracker is fed the last :data:`TRACK_WINDOW` frames of the stream, then
    :meth:`GraspRunner.execute_moving` reads on from the camera. The object's true pose
    is read only to measure the tracking error at contact (``tracking_error``: the
    reference centroid where the tracker predicted it against where it was). With
    ``execution: moving_untracked`` the tracker gets no frame: it predicts the object
    where the reference was, and the hand executes the grasp as planned.
    """
    hz = float(s["camera_hz"])
    i_ref = max(i for i, h in enumerate(syn.history) if h.refreshed)
    ref = se3.transform_points(syn.model_pose, syn.object_model.points)
    tracker = CloudTracker(ref, (i_ref + 1) / hz, window=TRACK_WINDOW)
    tracked = s["execution"] == "moving"
    for t, frame in (recent if tracked else ()):
        try:
            tracker.observe(_processed(syn, frame), t)
        except ValidationError:
            continue
    t_now = len(poses) / hz
    truth: list[np.ndarray] = []

    def sense() -> np.ndarray | None:
        truth.append(np.asarray(backend.get_object_pose(oid), dtype=float))
        if not tracked:
            return None
        try:
            return _processed(syn, cam.observe(backend, rng).points)
        except ValidationError:  # the hand hides the object: nothing to track
            return None

    grasp = syn.grasp(syn.top_id)
    out, trace = runner.execute_moving(
        backend, grasp, tracker, t_start=t_now, move=mover.carry,
        release=lambda: mover.release(settle=False), sense=sense,
        ground_truth=lambda: np.asarray(backend.get_object_pose(oid), dtype=float),
        lift_height=s["lift_height"], hold_s=s["hold_s"], camera_hz=hz)
    # evaluation only: the reference centroid, truly and as predicted
    c_ref = ref.mean(axis=0)
    X_ref_inv = se3.inverse(poses[i_ref])

    def true_centroid(X: Any) -> np.ndarray:
        return se3.transform_points(se3.compose(np.asarray(X, dtype=float), X_ref_inv),
                                    c_ref[None])[0]

    pred_c = se3.transform_points(np.asarray(trace.predicted_motion), c_ref[None])[0]
    err = float(np.linalg.norm(pred_c - true_centroid(trace.true_pose_at_contact)))
    info = {"tracking_error": err, "touched": trace.touched,
            "t_contact_after_start": trace.t_contact - trace.t_start,
            "tracked_speed": float(np.linalg.norm(trace.velocity)),
            "frames": len(trace.frames_t), "frames_used": int(sum(trace.frames_used)),
            "trace": {**trace.to_dict(),
                      "true_centroids": [true_centroid(X).tolist() for X in truth],
                      "reference_centroid": c_ref.tolist(),
                      # the object's origin as it truly went and as the tracker saw it
                      "true_origins": [list(map(float, X[:3])) for X in truth],
                      "predicted_origins": [
                          se3.compose(np.asarray(M), poses[i_ref])[:3].tolist()
                          for M in trace.predicted_motions]}}
    return out, info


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
    backend = registry.create("backend", s["backend"], dict(s["backend_params"] or {}))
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
    """Campaign trial function: method params choose the density (``density``), the
    hand (``hand``), the ``execution`` (static | moving; a method, so that both share
    the seeds) and the engine's ``backend_params`` (e.g. ``{mimic_drive: servo}``);
    condition params ``motion``, ``speed``, ``noise``, ``execution``, ``path_end`` (stop |
    continue) and ``shift_refresh``; the campaign's settings override :data:`DEFAULTS`."""
    m, c = task.method, task.condition
    unknown_m = sorted(set(m) - set(METHOD_PARAMS))
    unknown_c = sorted(set(c) - set(CONDITION_PARAMS))
    if unknown_m or unknown_c:
        raise ValidationError(
            f"online_grasp trial: unknown method params {unknown_m} / condition params "
            f"{unknown_c}; methods take {', '.join(METHOD_PARAMS)}; conditions take "
            f"{', '.join(CONDITION_PARAMS)}")
    settings = {**task.settings, **{k: v for k, v in m.items() if k != "density"}, **c}
    res = run_online_episode(task.key.object, seed=task.seed, density=m.get("density", "gmm"),
                             manifest=getattr(task, "manifest", None), **settings)
    metrics: dict[str, Any] = dict(res.timings)
    metrics.update({"converged": res.converged, "n_updates": res.n_updates,
                    "n_refreshes": res.n_refreshes, "reason": res.reason})
    if res.grasp is not None:
        metrics["best_log_value"] = float(res.grasp.log_value)
        metrics["wrist_pose"] = [float(x) for x in res.grasp.wrist_pose]
    metrics.update(execution_metrics(res.execution))
    metrics["execution"] = settings.get("execution", DEFAULTS["execution"])
    metrics["moving_at_convergence"] = res.moving_at_convergence
    if res.moving:
        m = res.moving
        metrics.update({"tracking_error": m["tracking_error"], "touched": m["touched"],
                        "t_contact_after_start": m["t_contact_after_start"],
                        "tracked_speed": m["tracked_speed"], "track_frames": m["frames"],
                        "track_frames_used": m["frames_used"]})
    return {"success": res.success, "metrics": metrics}
