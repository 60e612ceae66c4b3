"""Executing a grasp on an object that is still moving (thesis section 5.8).

Section 5.8 synthesises grasps online on an object "manually relocated by a human"
(Alg. 8, Fig. 5.15). :func:`execute_on_moving_object` executes a grasp synthesised on
the latest cloud while the object keeps moving: the hand follows the object as a
:class:`mantra.grasp.object_tracking.CloudTracker` sees it in the depth stream, which it
keeps reading during the reach (no ground-truth pose, no external pose estimator).

The protocol (beyond the thesis, which does not describe its execution):

* the hand is placed at the synthesised pre-grasp ``h^t`` retargeted to where the tracker
  predicts the object at the end of the first physics step, then approaches the grasp
  *in the object's frame*: at every step the wrist target is the pre-grasp -> grasp
  interpolation (the synthesised approach, at ``reach_speed``) composed with the
  tracker's prediction of the object's motion at the end of that step. At the planned
  contact time (the end of the reach) the wrist is at the synthesised grasp on the
  object's predicted pose, the approach relative to the object is the one the experts
  scored;
* a camera frame is read every ``1 / camera_hz`` s; the hand's own points are removed
  (:func:`~mantra.grasp.object_tracking.remove_hand_points` at the hand's measured
  posture) and the tracker updates unless the hand hides the object;
* the mover stops at the first hand-object contact, as a person carrying an object to
  a robot lets go when it touches the object; from then the hand completes the approach
  and closes on the object's pose predicted at that contact (the tracker no longer
  steers). If the fingers reach ``h^f`` without touching it, the mover stops there (no
  one carries an object out of a closed hand);
* then squeeze, lift and hold exactly as :func:`mantra.grasp.execution.execute_grasp`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from mantra.errors import BackendError, ValidationError
from mantra.geometry import se3
from mantra.grasp.execution import (
    SETTLE_MAX_S,
    GraspOutcome,
    _check_finite,
    _track_penetration,
    follow,
    interpolate_pose,
    lift_and_hold,
    segment,
    settle_grip,
    synthesised_plan,
)
from mantra.grasp.object_tracking import CloudTracker, remove_hand_points


@dataclass
class MovingTrace:
    """What the tracker did during a moving execution.

    Attributes
    ----------
    t_start : float
        Time (s, the episode's clock) the reach started.
    t_contact : float
        First hand-object contact, or the end of the reach if there was none before
        the fingers closed (``touched`` False).
    touched : bool
    t_release : float
        When the mover stopped.
    predicted_motion : list of 7 floats
        The tracker's motion (reference -> object) predicted at ``t_contact``: where the
        hand believed the object was at contact.
    frames_t, frames_used : lists
        Times of the camera frames read during the execution and whether the tracker
        used each one (False: the hand hid the object).
    predicted_centroids : list of [x, y, z]
        The tracker's predicted reference centroid at each of those frames.
    predicted_motions : list of 7-float lists
        The tracker's predicted motion (reference -> object) at each of those frames.
    wrist_at_contact : list of 7 floats
        The hand's measured wrist pose at ``t_contact``.
    velocity : list of 3 floats
        The tracker's velocity (m/s) at the start of the reach.
    true_pose_at_contact : list of 7 floats
        The object's true pose at ``t_contact`` (``ground_truth``; evaluation only).
    """

    t_start: float
    t_contact: float = math.nan
    touched: bool = False
    t_release: float = math.nan
    predicted_motion: list[float] = field(default_factory=list)
    frames_t: list[float] = field(default_factory=list)
    frames_used: list[bool] = field(default_factory=list)
    predicted_centroids: list[list[float]] = field(default_factory=list)
    predicted_motions: list[list[float]] = field(default_factory=list)
    wrist_at_contact: list[float] = field(default_factory=list)
    velocity: list[float] = field(default_factory=list)
    true_pose_at_contact: list[float] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def execute_on_moving_object(backend: Any, hand: Any, grasp: Any, tracker: CloudTracker, *,
                             t_start: float, move: Callable[[float], None],
                             release: Callable[[], None],
                             sense: Callable[[], np.ndarray | None],
                             object_id: int | None = None, squeeze: float = 1.0,
                             lift_height: float = 0.2, hold_s: float = 2.0,
                             reach_speed: float = 0.2, close_s: float = 0.6,
                             lift_speed: float = 0.2, camera_hz: float = 30.0,
                             self_filter_radius: float = 0.01,
                             settle_max_s: float = SETTLE_MAX_S,
                             ground_truth: Callable[[], Any] | None = None
                             ) -> tuple[GraspOutcome, MovingTrace]:
    """Execute ``grasp`` on an object that keeps moving (see the module doc).

    Parameters
    ----------
    backend : SimulationBackend
        The episode's scene, the object loaded and moving, no hand yet.
    hand : URDFHand
    grasp : Grasp
        Synthesised in the frame of ``tracker.reference`` (the cloud of its object model).
    tracker : CloudTracker
        Already fed the frames up to ``t_start``.
    t_start : float
        The episode's time (s) now.
    move : callable
        ``move(dt)`` carries the object on by ``dt`` seconds (the caller's mover; it is
        called before each physics step until the release).
    release : callable
        ``release()`` stops the mover (the person lets go).
    sense : callable
        ``sense()`` returns the processed cloud ``(N, 3)`` of a new camera frame (cropped,
        table removed, voxelised; hand points still in), or ``None`` if nothing is left.
    object_id : int, optional
        Default: the only loaded object.
    squeeze, lift_height, hold_s, reach_speed, close_s, lift_speed, settle_max_s
        As :func:`mantra.grasp.execution.execute_grasp`.
    camera_hz : float, default 30.0
    self_filter_radius : float, default 0.01
        See :func:`~mantra.grasp.object_tracking.remove_hand_points`.
    ground_truth : callable, optional
        ``ground_truth()`` returns the object's true pose ``(7,)``; read only at the
        contact, into ``trace.true_pose_at_contact``, to measure the tracking error. It
        never steers the hand.

    Returns
    -------
    outcome : GraspOutcome
        ``object_moved_reach`` is how far the object moved from the start of the reach to
        the end of closing (it is moving).
    trace : MovingTrace
    """
    t_wall = time.perf_counter()
    if object_id is None:
        if len(backend.object_ids) != 1:
            raise BackendError(f"execute_on_moving_object needs object_id when "
                               f"{len(backend.object_ids)} objects are loaded")
        object_id = backend.object_ids[0]
    if not (camera_hz > 0 and lift_height > 0 and hold_s >= 0):
        raise ValidationError(f"camera_hz and lift_height must be > 0, hold_s >= 0; got "
                              f"{camera_hz}, {lift_height}, {hold_s}")
    (P, Q), hf, hs = synthesised_plan(hand, grasp, squeeze)
    pre, target, q_pre = P[0], P[1], Q[0]
    dt = float(backend.timestep)
    _, reach_s = segment(pre, target, reach_speed, 1.0, dt)
    n_reach = max(1, int(math.ceil(reach_s / dt)))
    n_close = max(1, int(math.ceil(close_s * 0.5 / dt)))
    every = max(1, int(round(1.0 / (camera_hz * dt))))
    trace = MovingTrace(t_start=float(t_start), velocity=tracker.velocity.tolist())
    t = float(t_start)
    names = list(hand.joint_names)
    backend.load_hand(hand, se3.compose(tracker.predict(t + dt), pre), names)
    backend.set_hand_configuration(q_pre)
    pose0 = np.asarray(backend.get_object_pose(object_id), dtype=float)
    track = {"max_penetration": 0.0, "arm_object": 0, "arm_table": 0}
    steps0 = backend.n_steps
    _track_penetration(backend, track)
    frozen: np.ndarray | None = None  # the object's predicted motion at the contact
    k = 0
    wrist = se3.compose(tracker.predict(t), target)
    for phase, n in (("reach", n_reach), ("close", n_close)):
        for i in range(n):
            s = (i + 1) / n
            rel = interpolate_pose(pre, target, s) if phase == "reach" else target
            q = q_pre if phase == "reach" else (1 - s) * q_pre + s * hf
            M = tracker.predict(t + dt) if frozen is None else frozen
            wrist = se3.compose(M, rel)
            backend.set_hand_target(wrist, q)
            if frozen is None:
                move(dt)
            backend.step(1)
            t += dt
            k += 1
            if k % 8 == 0:
                _track_penetration(backend, track)
            if frozen is None and len(backend.contacts(backend.hand.body, object_id)):
                frozen = tracker.predict(t)
                release()
                trace.touched, trace.t_contact, trace.t_release = True, t, t
                trace.predicted_motion = frozen.tolist()
                trace.wrist_at_contact = list(map(float, backend.get_hand_pose()))
                if ground_truth is not None:
                    trace.true_pose_at_contact = list(map(float, ground_truth()))
            if frozen is None and k % every == 0:
                _sense_frame(backend, hand, tracker, sense, t, trace, self_filter_radius)
            if phase == "reach" and i == n - 1 and frozen is None:
                # the planned contact: the end of the reach (overwritten by a real one)
                trace.t_contact = t
                trace.predicted_motion = tracker.predict(t).tolist()
                trace.wrist_at_contact = list(map(float, backend.get_hand_pose()))
                if ground_truth is not None:
                    trace.true_pose_at_contact = list(map(float, ground_truth()))
    if frozen is None:  # closed without touching: the mover stops now
        release()
        trace.t_release = t
    _check_finite(backend, "the reach on the moving object")
    moved = float(np.linalg.norm(np.asarray(backend.get_object_pose(object_id))[:3]
                                 - pose0[:3]))
    follow(backend, [wrist], hf, hs, close_s * 0.5, track)  # squeeze ...
    extra = settle_grip(backend, object_id, wrist, hs, close_s * 0.5, settle_max_s,
                        track)  # ... and settle the grip until it is still
    out = lift_and_hold(backend, object_id, wrist, hs, lift_height=lift_height,
                        hold_s=hold_s, lift_speed=lift_speed, track=track,
                        z0=float(pose0[2]), steps0=steps0, t0=t_wall, moved=moved,
                        settle_s=extra)
    return out, trace


def _sense_frame(backend: Any, hand: Any, tracker: CloudTracker,
                 sense: Callable[[], np.ndarray | None], t: float, trace: MovingTrace,
                 radius: float) -> None:
    """One camera frame during the execution: self-filter, then the tracker."""
    cloud = sense()
    used = False
    if cloud is not None and len(cloud):
        P = remove_hand_points(cloud, hand, backend.get_hand_pose(),
                               backend.get_hand_configuration(), radius)
        used = tracker.observe(P, t)
    trace.frames_t.append(float(t))
    trace.frames_used.append(bool(used))
    trace.predicted_centroids.append(tracker.predicted_centroid(t).tolist())
    trace.predicted_motions.append(tracker.predict(t).tolist())
