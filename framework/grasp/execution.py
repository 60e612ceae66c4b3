"""Grasp execution in simulation (thesis section 5.6), over the backend's engine primitives.

Both engines (``pybullet``, ``sapien``) run exactly this protocol, built on the
primitives of :class:`mantra.interfaces.backend.SimulationBackend` (place and drive the
hand, step, read poses and contacts): reach along the waypoints, move the fingers to the
grasp configuration, squeeze, let the grip settle until it is still (:func:`settle_grip`),
lift ``lift_height`` (20 cm) and hold ``hold_s`` (2 s); success means the object rose
with the hand (at least half the lift) and still touches it at the end of the hold.

A synthesised grasp is executed by :func:`execute_synthesised_grasp` (the campaign's
trial, ``mantra grasp execute`` and ``mantra demo`` all go through it): the hand reaches
the synthesised pre-grasp ``h^t`` along the synthesised approach, moves its joints to
the synthesised ``h^f`` (eq. 5.14, annealed and closed onto the object), then squeezes
along the hand's closing direction under the URDF effort limits.

With an arm (``arm=``, a :class:`mantra.motion.arm_reach.ArmReach`; the active-vision arm
condition) the hand is mounted on the arm's flange at the arm's home configuration
(:meth:`SimulationBackend.mount_hand_on_arm`), the arm is driven along the planned joint
trajectory to the pre-grasp and the grasp, and the lift is the arm's planned lift; closing,
squeezing and the hold are as above. The arm's links are bodies of the scene: what they hit
on the way (the object, the table) is pushed, and recorded (``arm_contacts_*``,
``object_moved_reach``).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from mantra.errors import BackendError, ValidationError
from mantra.geometry.se3 import (
    compose,
    inverse,
    matrices_to_poses,
    quat_angle,
    validate_poses,
)
from mantra.interfaces.backend import ObjectSpec, SimulationBackend

Pose = np.ndarray  # (7,) [tx, ty, tz, qx, qy, qz, qw]


@dataclass
class GraspOutcome:
    """Result of :func:`execute_grasp`.

    Attributes
    ----------
    success : bool
        Object lifted (``lift_height_achieved >= 0.5 * lift_height``) and in contact
        with the hand at the end of the hold.
    lift_height_achieved : float
        Rise of the object's origin (m) between the start and the end of the hold.
    n_contacts_closed, n_contacts_end : int
        Hand-object contact points after closing and at the end of the hold
        (diagnostics: success does not depend on the contacts after closing).
    slip : float
        Translation (m) of the object in the hand frame from closing to the end.
    slip_down : float
        How far (m) the object sank relative to the hand along the world's vertical over
        the same span (negative: it rose in the hand); ``slip`` counts either.
    max_penetration : float
        Deepest hand-object or hand-table interpenetration seen (m, >= 0).
    reason : str
        Why a grasp failed (``""`` on success).
    sim_time_s, wall_time_s : float
        Simulated and wall-clock duration of the execution.
    final_object_pose : list of 7 floats
    contacts_end : list of [x, y, z, penetration, normal force]
        Hand-object contact points at the end of the hold (world frame).
    error : bool
        The trial could not run (bad object file, exploding simulation...); ``reason``
        holds the error message (see :func:`grasp_trial`).
    loss_phase : str
        When a failed grasp lost the object (:func:`loss_phase`): ``never_touched``,
        ``never_rose``, ``dropped_in_lift`` or ``dropped_in_hold``; ``""`` on success.
    max_rise, rise_after_lift : float
        Highest rise (m) of the object's origin during the lift and hold, and its rise at
        the end of the lift (before the hold).
    height_trace : list of float
        The object's rise (m, 0.1 mm resolution) every :data:`TRACE_DT` s of the lift and
        hold.
    """

    success: bool
    lift_height_achieved: float
    n_contacts_closed: int
    n_contacts_end: int
    slip: float
    max_penetration: float
    slip_down: float = 0.0
    reason: str = ""
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    final_object_pose: list[float] = field(default_factory=list)
    contacts_end: list[list[float]] = field(default_factory=list)
    error: bool = False
    loss_phase: str = ""
    max_rise: float = 0.0
    rise_after_lift: float = 0.0
    height_trace: list[float] = field(default_factory=list)
    #: arm executions: the most arm-object and arm-table contact points seen at once
    #: during the reach, and how far (m) the object's origin moved before the fingers
    #: closed (pushed by the arm or the hand on the way)
    arm_contacts_object: int = 0
    arm_contacts_table: int = 0
    object_moved_reach: float = 0.0
    #: how long (s) the grip settled past its fixed time before the lift
    #: (:func:`settle_grip`; 0 when it was still then)
    settle_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def as_waypoints(trajectory: Any, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    """Reach waypoints as two arrays.

    Parameters
    ----------
    trajectory : list of (pose (7,), q (n_joints,)) or (poses (W, 7), qs (W, n_joints))
    n_joints : int

    Returns
    -------
    poses : array of shape (W, 7)
    qs : array of shape (W, n_joints)
    """
    if isinstance(trajectory, tuple) and len(trajectory) == 2 and np.ndim(trajectory[0]) == 2:
        poses, qs = trajectory
    else:
        try:
            poses = [w[0] for w in trajectory]
            qs = [w[1] for w in trajectory]
        except (TypeError, IndexError):
            raise ValidationError(
                "trajectory must be a list of (wrist pose (7,), q (n_joints,)) waypoints "
                "or a tuple (poses (W, 7), qs (W, n_joints))"
            ) from None
    P = validate_poses(np.asarray(poses, dtype=float).reshape(-1, 7), "trajectory wrist poses")
    Q = np.asarray(qs, dtype=float)
    if Q.ndim == 1 and n_joints == 0:
        Q = Q.reshape(-1, 0)
    if Q.ndim != 2 or Q.shape != (len(P), n_joints) or not np.all(np.isfinite(Q)):
        raise ValidationError(
            f"trajectory joint vectors must be finite with shape ({len(P)}, {n_joints}) "
            f"(one per waypoint, in hand.joint_names order); got {Q.shape}"
        )
    if len(P) < 1:
        raise ValidationError("trajectory needs at least one waypoint")
    return P, Q


def interpolate_pose(a: Pose, b: Pose, s: float) -> Pose:
    """Pose ``(7,)`` a fraction ``s`` of the way from ``a`` to ``b`` (linear in
    translation, slerp in rotation)."""
    r = Slerp([0.0, 1.0], Rotation.from_quat([a[3:], b[3:]]))([s])
    return np.concatenate([(1 - s) * a[:3] + s * b[:3], r.as_quat()[0]])


def segment(a: Pose, b: Pose, speed: float, ang_speed: float, timestep: float
            ) -> tuple[list[Pose], float]:
    """Poses from ``a`` to ``b``, one per ``timestep``, at ``speed`` m/s and
    ``ang_speed`` rad/s (whichever is slower), and the duration (s)."""
    dist = float(np.linalg.norm(b[:3] - a[:3]))
    ang = float(quat_angle(a[3:], b[3:]))
    duration = max(dist / speed, ang / ang_speed, timestep)
    n = max(2, int(math.ceil(duration / timestep)) + 1)
    return [interpolate_pose(a, b, s) for s in np.linspace(0.0, 1.0, n)], duration


def _track_penetration(backend: SimulationBackend, track: dict[str, float]) -> None:
    h = backend.hand
    if h is None:
        return
    c = backend.contacts(h.body)
    if len(c):
        track["max_penetration"] = max(track["max_penetration"], float(c[:, 3].max()))


def follow(backend: SimulationBackend, poses: list[Pose] | np.ndarray, q_from: np.ndarray,
           q_to: np.ndarray, duration: float, track: dict[str, float], every: int = 8,
           watch: Any = None, watch_every: int = 1, arm_from: Any = None,
           arm_to: Any = None) -> None:
    """Move the hand targets along ``poses`` (one per step, for ``duration`` s) and the
    joint targets linearly from ``q_from`` to ``q_to``; the deepest hand penetration is
    kept in ``track["max_penetration"]`` (checked every ``every`` steps). ``watch()``, if
    given, is called every ``watch_every`` steps and after the last. With an arm,
    ``arm_from`` and ``arm_to`` (arm joints) move its targets linearly as well (the hand
    targets are then ignored: the hand is on the arm)."""
    n = max(1, int(math.ceil(duration / backend.timestep)))
    P = np.asarray(poses, dtype=float)
    for k in range(n):
        s = (k + 1) / n
        pose = P[min(len(P) - 1, int(round(s * (len(P) - 1))))]
        backend.set_hand_target(pose, (1 - s) * q_from + s * q_to)
        if arm_to is not None:
            backend.set_arm_target((1 - s) * np.asarray(arm_from) + s * np.asarray(arm_to))
        backend.step(1)
        if k % every == every - 1 or k == n - 1:
            _track_penetration(backend, track)
        if watch is not None and (k % watch_every == watch_every - 1 or k == n - 1):
            watch()


def _check_finite(backend: SimulationBackend, what: str) -> None:
    for oid in backend.object_ids:
        if not np.all(np.isfinite(backend.get_object_pose(oid))):
            raise BackendError(f"simulation exploded during {what}: object {oid} pose is NaN")
    if backend.hand is not None and not np.all(np.isfinite(backend.get_hand_pose())):
        raise BackendError(f"simulation exploded during {what}: the hand pose is NaN")


#: drop (m) of the object's origin below its rest pose that means it left the table:
#: toppling lowers the origin of a manifest object by a few centimetres at most
FELL_OFF_TABLE = 0.1


#: period (s) of :attr:`GraspOutcome.height_trace`
TRACE_DT = 0.1
#: rise (m) of the object's origin below which a grasp "never rose" (issue 23's table)
NEVER_ROSE = 0.02

#: the grip is still when over one window (s) of the settle the object moved less than
#: STILL_OBJECT_M (m) in the hand frame and no hand joint more than STILL_JOINT_RAD (rad)
STILL_WINDOW_S = 0.1
STILL_OBJECT_M = 0.001
STILL_JOINT_RAD = 0.01
#: how long (s) the grip may settle past its fixed time before the lift starts anyway
SETTLE_MAX_S = 2.0


def loss_phase(success: bool, n_closed: int, max_rise: float, rise_after_lift: float,
               lift_height: float) -> str:
    """When a failed grasp lost the object, ``""`` for a success.

    ``never_touched``: no contact after closing and the object never rose
    :data:`NEVER_ROSE`; ``never_rose``: it touched but never rose that much;
    ``dropped_in_lift``: it rose, but was below half the lift height when the lift ended;
    ``dropped_in_hold``: it was lifted (at least half the lift height at the end of the
    lift) and lost during the hold.
    """
    if success:
        return ""
    if max_rise < NEVER_ROSE:
        return "never_touched" if n_closed == 0 else "never_rose"
    if rise_after_lift < 0.5 * lift_height:
        return "dropped_in_lift"
    return "dropped_in_hold"


def held(lifted: float, lift_height: float, n_end: int) -> bool:
    """Success (thesis section 5.6): the object's origin rose at least half of
    ``lift_height`` and it touches the hand at the end of the hold."""
    return lifted >= 0.5 * lift_height and n_end > 0


def failure_reason(lifted: float, lift_height: float, n_closed: int, n_end: int,
                   phase: str = "") -> str:
    """Why a grasp failed, ``""`` if it succeeded (thesis section 5.6).

    Success is: lifted (the object's origin rose at least half of ``lift_height``) and
    held (in contact with the hand at the end of the hold). Contacts right after closing
    are a diagnostic only: a grasp that touches the object only once the lift starts
    and then holds it is a success.

    Parameters
    ----------
    lifted : float
        Rise (m) of the object's origin from the start to the end of the hold.
    n_closed, n_end : int
        Hand-object contacts after closing and at the end of the hold.

    An object whose origin ends more than :data:`FELL_OFF_TABLE` below its start left
    the table (pushed off, or flung by the hand), and is reported so.
    """
    if held(lifted, lift_height, n_end):
        return ""
    if lifted < -FELL_OFF_TABLE:
        return (f"the object fell off the table (it ended {-lifted:.2f} m below its rest "
                "pose)")
    if lifted >= 0.5 * lift_height:
        return (f"the object rose {lifted:.3f} m but did not touch the hand at the end of "
                "the hold")
    if n_end > 0:
        return f"the object rose only {lifted:.3f} m of {lift_height:.3f} m"
    if phase == "never_rose":
        return (f"the hand touched the object but never lifted it (it ended {lifted:.3f} m "
                f"up of {lift_height:.3f} m)")
    if phase == "dropped_in_hold":
        return (f"the object was lifted and dropped during the hold (it ended "
                f"{lifted:.3f} m up of {lift_height:.3f} m)")
    if phase == "dropped_in_lift":  # it rose, whatever the contacts right after closing
        return (f"the object rose, then slipped out of the hand during the lift (it ended "
                f"{lifted:.3f} m up of {lift_height:.3f} m)")
    if n_closed > 0:
        return (f"the object slipped out of the hand during the lift (it rose "
                f"{lifted:.3f} m of {lift_height:.3f} m)")
    return "the hand never held the object (no contact after closing nor after the hold)"


def squeeze_target(hand: Any, q_grasp: Any, squeeze: float = 1.0) -> np.ndarray:
    """Joint targets ``(n_joints,)`` that squeeze a grasp ``q_grasp`` ``(n_joints,)``.

    ``q_grasp + squeeze * (h_closed - h_open)``, clipped to the joint limits: the grasp
    moved ``squeeze`` times the hand's own closing motion (from its default pre-grasp to
    its default grasp configuration, :meth:`URDFHand.pregrasp_configuration`,
    :meth:`URDFHand.grasp_configuration`; both on the hand's coupling) further closed.
    Driven with position control under the URDF effort limits, fingers on the object
    stop there and press with at most their effort limit (section 5.6: the hand is
    closed on the object before the lift).
    """
    q = np.asarray(q_grasp, dtype=float).reshape(-1)
    d = (np.asarray(hand.grasp_configuration(), dtype=float)
         - np.asarray(hand.pregrasp_configuration(), dtype=float))
    lim = np.asarray(hand.joint_limits, dtype=float)
    if d.shape != q.shape:
        raise ValidationError(f"q_grasp must have {d.shape[0]} joint values for hand "
                              f"{getattr(hand, 'name', hand)!r}; got {q.shape[0]}")
    if not (np.isfinite(squeeze) and squeeze >= 0):
        raise ValidationError(f"squeeze must be a finite number >= 0; got {squeeze!r}")
    return np.clip(q + squeeze * d, lim[:, 0], lim[:, 1])


def synthesised_plan(hand: Any, grasp: Any, squeeze: float = 1.0
                     ) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray, np.ndarray]:
    """What :func:`execute_synthesised_grasp` sends to the engine for ``grasp``.

    Parameters
    ----------
    hand : URDFHand
    grasp : Grasp or dict
        A :class:`~mantra.grasp.synthesis.Grasp` or one entry of a grasps JSON
        (:meth:`Grasp.to_dict`): its wrist ``trajectory`` (pre-grasp, grasp, lift),
        ``pregrasp_joints`` (``h^t``) and ``joints`` (``h^f``).
    squeeze : float, default 1.0
        See :func:`squeeze_target`.

    Returns
    -------
    waypoints : (poses (2, 7), joints (2, n_joints))
        Pre-grasp and grasp wrist poses, both with the hand at ``h^t``.
    q_grasp : array of shape (n_joints,)
        ``h^f``.
    q_squeeze : array of shape (n_joints,)
    """
    if isinstance(grasp, dict):
        try:
            tr = grasp["trajectory"]
            P = np.array([tr["pregrasp"], tr["grasp"]], dtype=float)
            pre = np.asarray(grasp["pregrasp_joints"], dtype=float)
            hf = np.asarray(grasp["joints"], dtype=float)
        except (KeyError, TypeError, ValueError) as exc:
            raise ValidationError(
                f"a grasp needs trajectory.pregrasp/grasp, pregrasp_joints and joints "
                f"({type(exc).__name__}: {exc}); write grasps with 'mantra grasp synthesize'"
            ) from None
    else:
        P = np.asarray(grasp.trajectory, dtype=float)[:2]
        pre = np.asarray(grasp.pregrasp_joints, dtype=float)
        hf = np.asarray(grasp.joints, dtype=float)
    n = len(hand.joint_names)
    if pre.shape != (n,) or hf.shape != (n,):
        raise ValidationError(
            f"the grasp's joint vectors must have {n} values for hand {hand.name!r} "
            f"({hand.joint_names}); got {pre.shape[0]} and {hf.shape[0]}")
    return (P, np.stack([pre, pre])), hf.copy(), squeeze_target(hand, hf, squeeze)


def execute_grasp(backend: SimulationBackend, trajectory: Any, q_close: Any,
                  lift_height: float = 0.2, hold_s: float = 2.0, object_id: int | None = None,
                  reach_speed: float = 0.2, close_s: float = 0.6,
                  lift_speed: float = 0.2, q_squeeze: Any = None, arm_q: Any = None,
                  arm_lift_q: Any = None, joint_speed: float = 0.5,
                  settle_max_s: float = SETTLE_MAX_S, guard: Any = None) -> GraspOutcome:
    """Execute a grasp: reach, close, squeeze, settle, lift and hold (thesis section 5.6).

    Parameters
    ----------
    backend : SimulationBackend
        A scene with a hand loaded (:meth:`~SimulationBackend.load_hand`).
    trajectory : list of (pose (7,), q (n_joints,)) or (poses (W, 7), qs (W, n_joints))
        Reach waypoints of the hand root (wrist) in the world frame and the joint
        vector at each; the hand is placed at the first and driven through the rest
        at ``reach_speed`` m/s (1 rad/s in rotation).
    q_close : array of shape (n_joints,)
        Joint targets of the grasp (``h^f``); the fingers are driven there from the last
        waypoint's joints in ``close_s / 2`` seconds, with position control and the
        URDF effort limits (they stop on the object).
    q_squeeze : array of shape (n_joints,), optional
        Joint targets beyond ``q_close`` along the closing direction (see
        :func:`squeeze_target`): the targets ramp from ``q_close`` to it in
        ``close_s / 2`` s and stay there (settle ``close_s / 2``, lift, hold), so the
        fingers press on the object with the effort limits. Default: ``q_close``.
    lift_height : float, default 0.2
        The wrist rises this much (m) at ``lift_speed``, then holds ``hold_s`` s.
    object_id : int, optional
        Object to lift (default: the only loaded object).
    arm_q : array of shape (W, n_arm_joints), optional
        With a mounted arm (:meth:`SimulationBackend.mount_hand_on_arm`): the arm's
        joints at each waypoint of ``trajectory`` (whose wrist poses are then what the arm
        reaches, for the speed); each segment lasts the longer of the wrist's distance at
        ``reach_speed`` and the largest joint change at ``joint_speed`` rad/s.
    arm_lift_q : array of shape (L, n_arm_joints), optional
        The arm's lift (after closing), waypoints after the grasp; required with
        ``arm_q``.
    settle_max_s : float, default :data:`SETTLE_MAX_S`
        After the squeeze the grip settles ``close_s / 2`` s and then, while the object
        or the fingers still move, up to this much longer (:func:`settle_grip`); 0 lifts
        after the fixed time whatever the grip does.
    guard : GuardedClose, optional
        Close with guards (:mod:`mantra.grasp.guarded_close`, mantra's): each finger
        that touches the object waits for the grasp's other fingers, in both the close
        to ``q_close`` and the squeeze. Default: every joint moves linearly in time.

    Returns
    -------
    GraspOutcome
    """
    t0 = time.perf_counter()
    h = backend.hand
    if h is None:
        raise BackendError("execute_grasp needs a hand: call load_hand(urdf_path, pose) first")
    if object_id is None:
        if len(backend.object_ids) != 1:
            raise BackendError(
                f"execute_grasp needs object_id when {len(backend.object_ids)} objects "
                "are loaded"
            )
        object_id = backend.object_ids[0]
    n = len(h.joint_names)
    P, Q = as_waypoints(trajectory, n)
    qc = np.asarray(q_close, dtype=float).reshape(-1)
    if qc.shape != (n,) or not np.all(np.isfinite(qc)):
        raise ValidationError(f"q_close must be {n} finite joint values; got shape {qc.shape}")
    qs = qc if q_squeeze is None else np.asarray(q_squeeze, dtype=float).reshape(-1)
    if qs.shape != (n,) or not np.all(np.isfinite(qs)):
        raise ValidationError(f"q_squeeze must be {n} finite joint values; got shape {qs.shape}")
    if not (lift_height > 0 and hold_s >= 0):
        raise ValidationError(
            f"lift_height must be > 0 and hold_s >= 0; got {lift_height}, {hold_s}"
        )
    A = AL = None
    if arm_q is not None:
        A = np.asarray(arm_q, dtype=float)
        AL = np.asarray(arm_lift_q, dtype=float) if arm_lift_q is not None else None
        if A.ndim != 2 or len(A) != len(P) or AL is None or AL.ndim != 2 or \
                AL.shape[1] != A.shape[1] or backend.arm_body is None:
            raise ValidationError(
                f"an arm execution needs a mounted arm, arm_q (one row per waypoint, "
                f"{len(P)}) and arm_lift_q with as many joints; got arm_q "
                f"{np.shape(arm_q)}, arm_lift_q {np.shape(arm_lift_q)}")
    dt = backend.timestep
    track = {"max_penetration": 0.0, "arm_object": 0, "arm_table": 0}
    steps0 = backend.n_steps
    pose0 = np.asarray(backend.get_object_pose(object_id), dtype=float)
    z0 = float(pose0[2])
    if A is None:
        backend.set_hand_pose(P[0])
    backend.set_hand_configuration(Q[0])
    _track_penetration(backend, track)

    def arm_contacts() -> None:
        b = backend.arm_body
        track["arm_object"] = max(track["arm_object"], len(backend.contacts(b, object_id)))
        track["arm_table"] = max(track["arm_table"], len(backend.contacts(b, backend.table_id)))

    for i in range(1, len(P)):  # reach
        poses, dur = segment(P[i - 1], P[i], reach_speed, 1.0, dt)
        if A is None:
            follow(backend, poses, Q[i - 1], Q[i], dur, track)
        else:
            dur = max(dur, float(np.max(np.abs(A[i] - A[i - 1]))) / joint_speed)
            follow(backend, poses, Q[i - 1], Q[i], dur, track, watch=arm_contacts,
                   watch_every=8, arm_from=A[i - 1], arm_to=A[i])
    if A is not None:  # let the arm settle on the grasp before the fingers close
        follow(backend, [P[-1]], Q[-1], Q[-1], 0.25, track, watch=arm_contacts,
               watch_every=8, arm_from=A[-1], arm_to=A[-1])
    moved = float(np.linalg.norm(np.asarray(backend.get_object_pose(object_id))[:3]
                                 - pose0[:3]))
    _check_finite(backend, "the reach")
    wrist = P[-1]
    if guard is None:
        follow(backend, [wrist], Q[-1], qc, close_s * 0.5, track)  # h^t -> h^f
        if q_squeeze is not None:
            follow(backend, [wrist], qc, qs, close_s * 0.5, track)  # squeeze ...
    else:
        from mantra.grasp.guarded_close import guarded_phase

        guarded_phase(backend, follow, wrist, Q[-1], qc, close_s * 0.5, track, object_id,
                      guard)
        if q_squeeze is not None:
            guarded_phase(backend, follow, wrist, qc, qs, close_s * 0.5, track, object_id,
                          guard)
    extra = settle_grip(backend, object_id, wrist, qs, close_s * 0.5, settle_max_s,
                        track)  # ... and settle the grip until it is still
    return lift_and_hold(backend, object_id, wrist, qs, lift_height=lift_height,
                         hold_s=hold_s, lift_speed=lift_speed, track=track, z0=z0,
                         steps0=steps0, t0=t0, moved=moved, arm_from=None if A is None
                         else A[-1], arm_lift_q=AL, joint_speed=joint_speed,
                         settle_s=extra)


def _grip_state(backend: SimulationBackend, object_id: int) -> tuple[np.ndarray, np.ndarray]:
    rel = compose(inverse(np.asarray(backend.get_hand_pose(), dtype=float)),
                  np.asarray(backend.get_object_pose(object_id), dtype=float))
    return rel[:3], np.asarray(backend.get_hand_configuration(), dtype=float)


def settle_grip(backend: SimulationBackend, object_id: int, wrist: Pose, qs: np.ndarray,
                settle_s: float, settle_max_s: float, track: dict[str, float]) -> float:
    """Hold the squeeze targets ``qs`` with the wrist at ``wrist`` for ``settle_s``
    seconds, then on, :data:`STILL_WINDOW_S` at a time, until the grip is still (the
    object moved less than :data:`STILL_OBJECT_M` in the hand frame and no joint more
    than :data:`STILL_JOINT_RAD` over the last window) or ``settle_max_s`` more seconds
    have passed. Returns the time (s) settled past ``settle_s``.

    Why (section 5.6 closes the hand on the object, then lifts; it does not say for how
    long): fingers driven at their effort limits push a light object about the hand
    until their forces balance, and on the DLR/HIT II that takes up to 2 s. Lifting
    after a fixed 0.3 s counted that settling as slip (``slip`` is measured from the
    closed grip). A controller lifts once the fingers have stopped; a grip that is
    still at ``settle_s`` is lifted then, exactly as before (``settle_max_s = 0`` always
    does). The last window of ``settle_s`` is the first one checked.
    """
    dt = backend.timestep
    n_total = max(1, int(math.ceil(settle_s / dt)))
    n_win = min(n_total, max(1, int(round(STILL_WINDOW_S / dt))))
    if n_total > n_win:  # durations of n - 1/2 steps make follow take exactly n
        follow(backend, [wrist], qs, qs, (n_total - n_win - 0.5) * dt, track)
    extra_steps, limit = 0, int(round(max(0.0, settle_max_s) / dt))
    while True:
        pos0, q0 = _grip_state(backend, object_id)
        follow(backend, [wrist], qs, qs, (n_win - 0.5) * dt, track)
        pos1, q1 = _grip_state(backend, object_id)
        still = (float(np.linalg.norm(pos1 - pos0)) < STILL_OBJECT_M
                 and float(np.max(np.abs(q1 - q0), initial=0.0)) < STILL_JOINT_RAD)
        if still or extra_steps + n_win > limit:
            settled = getattr(backend, "grip_settled", None)  # duck-typed engines lack it
            if settled is not None:
                settled(object_id)  # the lift starts: the engine holds the grip
            return extra_steps * dt
        extra_steps += n_win


def lift_and_hold(backend: SimulationBackend, object_id: int, wrist: Pose, qs: np.ndarray, *,
                  lift_height: float, hold_s: float, lift_speed: float,
                  track: dict[str, float], z0: float, steps0: int, t0: float,
                  moved: float = 0.0, arm_from: Any = None, arm_lift_q: Any = None,
                  joint_speed: float = 0.5, settle_s: float = 0.0) -> GraspOutcome:
    """The end of :func:`execute_grasp` once the fingers have closed and settled at
    ``qs`` with the wrist at ``wrist``: lift ``lift_height``, hold ``hold_s`` and judge
    (section 5.6). ``track`` (penetration, arm contacts), ``z0`` (the object's height
    before the reach), ``steps0`` (the backend's step count then), ``t0`` (wall clock)
    and ``moved`` (the object's displacement before closing) come from the caller; with
    an arm, ``arm_from`` (its joints at the grasp) and ``arm_lift_q`` its planned lift;
    ``settle_s`` (recorded only) is how long :func:`settle_grip` settled past its time.
    """
    h = backend.hand
    assert h is not None
    dt = backend.timestep
    A_last, AL = arm_from, (None if arm_lift_q is None else np.asarray(arm_lift_q, dtype=float))
    _check_finite(backend, "closing")
    n_closed = len(backend.contacts(h.body, object_id))
    hand_closed = np.asarray(backend.get_hand_pose(), dtype=float)
    obj_closed = np.asarray(backend.get_object_pose(object_id), dtype=float)
    rel_closed = compose(inverse(hand_closed), obj_closed)
    up = wrist.copy()
    up[2] += lift_height
    poses, dur = segment(wrist, up, lift_speed, 1.0, dt)
    trace: list[float] = []

    def watch() -> None:
        trace.append(float(backend.get_object_pose(object_id)[2]) - z0)

    every = max(1, int(round(TRACE_DT / dt)))
    if AL is None:
        follow(backend, poses, qs, qs, dur, track, watch=watch, watch_every=every)  # lift
    else:  # the arm's planned lift, at the same wrist speed
        prev = A_last
        for row in AL:
            seg = max(dur / len(AL), float(np.max(np.abs(row - prev))) / joint_speed)
            follow(backend, [up], qs, qs, seg, track, watch=watch, watch_every=every,
                   arm_from=prev, arm_to=row)
            prev = row
    rise_after_lift = trace[-1]
    follow(backend, [up], qs, qs, hold_s, track, every=16, watch=watch,
           watch_every=every, arm_from=None if AL is None else AL[-1],
           arm_to=None if AL is None else AL[-1])  # hold
    _check_finite(backend, "the lift")
    obj = backend.get_object_pose(object_id)
    c_end = backend.contacts(h.body, object_id)
    n_end = len(c_end)
    rel_end = compose(inverse(backend.get_hand_pose()), obj)
    lifted = float(obj[2]) - z0
    slip = float(np.linalg.norm(rel_end[:3] - rel_closed[:3]))
    # how far the object sank in the hand along the world's vertical from the closed grip
    # to the end (negative: it rose in the hand, squeezed up, rather than slipping out)
    hand_end = np.asarray(backend.get_hand_pose(), dtype=float)
    slip_down = float((hand_end[2] - hand_closed[2]) - (float(obj[2]) - obj_closed[2]))
    phase = loss_phase(held(lifted, lift_height, n_end), n_closed, max(trace), rise_after_lift, lift_height)
    reason = failure_reason(lifted, lift_height, n_closed, n_end, phase)
    n_steps = backend.n_steps - steps0
    return GraspOutcome(
        success=reason == "", lift_height_achieved=lifted, n_contacts_closed=n_closed,
        n_contacts_end=n_end, slip=slip, slip_down=slip_down,
        max_penetration=track["max_penetration"], reason=reason, sim_time_s=n_steps * dt,
        wall_time_s=time.perf_counter() - t0, final_object_pose=[float(x) for x in obj],
        contacts_end=[[float(x) for x in row] for row in c_end], loss_phase=phase,
        max_rise=float(max(trace)), rise_after_lift=float(rise_after_lift),
        height_trace=[round(x, 4) for x in trace],
        arm_contacts_object=int(track["arm_object"]), arm_contacts_table=int(track["arm_table"]),
        object_moved_reach=moved, settle_s=float(settle_s),
    )


#: the numbers of an execution a campaign trial records
EXECUTION_METRICS = ("lift_height_achieved", "slip", "slip_down", "max_penetration",
                     "n_contacts_closed", "n_contacts_end", "max_rise", "rise_after_lift", "object_moved_reach",
                     "arm_contacts_object", "arm_contacts_table", "settle_s")


def execution_metrics(execution: dict[str, Any]) -> dict[str, Any]:
    """What a campaign trial records of an execution (a :meth:`GraspOutcome.to_dict`):
    :data:`EXECUTION_METRICS` as floats, ``loss_phase`` and ``height_trace``."""
    out: dict[str, Any] = {k: float(execution[k]) for k in EXECUTION_METRICS
                           if k in execution}
    if "loss_phase" in execution:
        out["loss_phase"] = str(execution["loss_phase"])
    if execution.get("height_trace"):
        out["height_trace"] = [float(x) for x in execution["height_trace"]]
    return out


def grasp_trial(backend: SimulationBackend, spec: ObjectSpec, hand: Any, trajectory: Any,
                q_close: Any, arm: Any = None, **kwargs: Any) -> GraspOutcome:
    """One campaign trial: empty the scene, place ``spec`` at its rest pose, load
    ``hand`` (URDF path or hand component) at the first waypoint and
    :func:`execute_grasp` (``kwargs`` go there).

    With ``arm`` (a :class:`mantra.motion.arm_reach.ArmReach`) the hand is mounted on
    the arm at its home configuration and the arm reaches along ``arm.q`` (``trajectory``
    is then ignored: the wrist poses are the arm's, the hand at the first joint vector of
    ``trajectory`` until the grasp).

    A :class:`BackendError` (missing or collision-less object file, exploding
    simulation) does not propagate: it becomes a failed outcome with
    ``error=True`` and the message as ``reason``, so a campaign records the trial
    and goes on. Invalid arguments (``ValidationError``) still raise.
    """
    t0 = time.perf_counter()
    try:
        backend.reset()
        backend.load_object(spec)
        names = None
        if hasattr(hand, "joint_names"):
            names = list(hand.joint_names)
        P, Q = as_waypoints(trajectory, len(names) if names is not None else
                            np.asarray(q_close).reshape(-1).shape[0])
        if arm is None:
            backend.load_hand(hand, P[0], names)
            return execute_grasp(backend, trajectory, q_close, **kwargs)
        a = arm.arm
        backend.load_hand(hand, arm.wrist[0], names)
        backend.mount_hand_on_arm(a.urdf_path, matrices_to_poses(a.base[None])[0],
                                  a.flange_link, matrices_to_poses(a.mount[None])[0],
                                  list(a.joint_names), arm.q[0])
        arm_traj = (arm.wrist, np.repeat(Q[:1], len(arm.q), axis=0))
        return execute_grasp(backend, arm_traj, q_close, arm_q=arm.q,
                             arm_lift_q=arm.q_lift, **kwargs)
    except BackendError as exc:
        return GraspOutcome(
            success=False, lift_height_achieved=0.0, n_contacts_closed=0,
            n_contacts_end=0, slip=0.0, max_penetration=0.0, reason=str(exc),
            wall_time_s=time.perf_counter() - t0, error=True,
        )


def execute_synthesised_grasp(backend: SimulationBackend, spec: ObjectSpec, hand: Any,
                              grasp: Any, squeeze: float = 1.0, arm: Any = None,
                              closing: str = "linear", **kwargs: Any) -> GraspOutcome:
    """Execute a synthesised grasp as the thesis does (section 5.6): a campaign trial
    (:func:`grasp_trial`) of the plan of :func:`synthesised_plan`.

    The hand is placed at the synthesised pre-grasp wrist pose with its joints at
    ``h^t``, reaches the grasp pose, moves the joints to ``h^f``, squeezes along its
    closing direction (``squeeze``, :func:`squeeze_target`), lifts and holds
    (``kwargs``: :func:`execute_grasp`'s ``lift_height``, ``hold_s``, speeds). With
    ``arm`` (an :class:`~mantra.motion.arm_reach.ArmReach` planned for this grasp) the
    arm carries the hand from its home configuration instead (:func:`grasp_trial`).
    ``closing="guarded"`` closes with guards on the fingers of the grasp's demonstrated
    contact links (its ``meta["contact_links"]``; :mod:`mantra.grasp.guarded_close`).
    """
    traj, hf, hs = synthesised_plan(hand, grasp, squeeze)
    if closing != "linear":
        from mantra.grasp.guarded_close import check_closing, guarded_close_for

        check_closing(closing, hand)
        meta = (grasp.get("meta") if isinstance(grasp, dict) else grasp.meta) or {}
        kwargs["guard"] = guarded_close_for(hand, meta.get("contact_links"), traj[1][0], hf)
    return grasp_trial(backend, spec, hand, traj, hf, arm=arm, q_squeeze=hs, **kwargs)
