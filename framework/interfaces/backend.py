"""Backends: physics simulation (and compute executors) that run what mantra plans.

A simulation backend holds one scene: a static table whose top is the plane
``z = 0``, rigid objects loaded from an :class:`ObjectSpec`, and at most one
free-floating hand. The hand's root link (the wrist frame of the grasp synthesiser) is
driven by a stiff 6-DoF constraint towards a kinematic target, so it follows a wrist
trajectory while still being stopped by contacts; its joints are position-controlled
with the effort and velocity limits of its URDF.

Grasp execution (thesis section 5.6) is implemented once here, on top of a few engine
primitives each plugin provides, so both engines run exactly the same protocol:
reach along the waypoints, close the fingers, lift ``lift_height`` (20 cm) and hold
``hold_s`` (2 s); success means the object rose with the hand and still touches it.
"""

from __future__ import annotations

import math
import time
from abc import abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from mantra.component import Component, Params
from mantra.errors import BackendError, ValidationError

Pose = np.ndarray  # (7,) [tx, ty, tz, qx, qy, qz, qw]


class ObjectSpec(BaseModel):
    """A rigid test object: where its geometry is and how it behaves.

    Parameters
    ----------
    id : str
        Unique name (the manifest key).
    path : str
        A URDF file (one link), or a mesh file (``.obj``, ``.stl``, ``.ply``) that is
        used as both visual and collision geometry.
    scale : float, default 1.0
        Uniform scale applied to the geometry.
    mass : float, default 0.1
        Mass in kg (overrides the URDF's); the inertia is that of the convex hull
        (what the engines collide) with uniform density.
    friction : float, default 1.0
        Lateral (Coulomb) friction coefficient.
    pose : list of 7 floats
        Rest pose on the table (``[tx, ty, tz, qx, qy, qz, qw]``); the object is
        always placed here (thesis 5.6.1: same initial pose for every trial).
    shape : str
        Free-form tag (``box``, ``cylinder``, ``sphere``, ``convex``, ``nonconvex``...).
    source : str
        Where the geometry comes from (``primitive``, ``pybullet_data``, ``file``).
    extents : list of 3 floats, optional
        Axis-aligned size (m) at ``scale`` (informative).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str
    path: str
    scale: float = Field(1.0, gt=0)
    mass: float = Field(0.1, gt=0)
    friction: float = Field(1.0, ge=0)
    pose: list[float] = Field(default_factory=lambda: [0.0, 0, 0, 0, 0, 0, 1])
    shape: str = ""
    source: str = ""
    extents: list[float] | None = None

    @field_validator("pose")
    @classmethod
    def _pose7(cls, v: list[float]) -> list[float]:
        a = np.asarray(v, dtype=float)
        if a.shape != (7,) or not np.all(np.isfinite(a)) or np.linalg.norm(a[3:]) < 1e-9:
            raise ValueError("pose must be 7 finite numbers [tx, ty, tz, qx, qy, qz, qw]")
        a[3:] /= np.linalg.norm(a[3:])
        return [float(x) for x in a]

    @property
    def kind(self) -> Literal["urdf", "mesh"]:
        return "urdf" if Path(self.path).suffix.lower() == ".urdf" else "mesh"


@dataclass
class GraspOutcome:
    """Result of :meth:`SimulationBackend.execute_grasp`.

    Attributes
    ----------
    success : bool
        Object lifted (``lift_height_achieved >= 0.5 * lift_height``) and in contact
        with the hand at the end of the hold.
    lift_height_achieved : float
        Rise of the object's origin (m) between the start and the end of the hold.
    n_contacts_closed, n_contacts_end : int
        Hand-object contact points after closing and at the end of the hold.
    slip : float
        Translation (m) of the object in the hand frame from closing to the end.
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
        holds the error message (see :meth:`SimulationBackend.grasp_trial`).
    """

    success: bool
    lift_height_achieved: float
    n_contacts_closed: int
    n_contacts_end: int
    slip: float
    max_penetration: float
    reason: str = ""
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    final_object_pose: list[float] = field(default_factory=list)
    contacts_end: list[list[float]] = field(default_factory=list)
    error: bool = False

    def to_dict(self) -> dict[str, Any]:
        from dataclasses import asdict

        return asdict(self)


@dataclass(frozen=True)
class HandHandle:
    """What :meth:`SimulationBackend.load_hand` returns: engine body id and joint order."""

    body: int
    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    effort: np.ndarray


def finite_pose(pose: Any, what: str = "pose") -> Pose:
    """``pose`` as a finite ``(7,)`` array with a unit quaternion, else ValidationError."""
    a = np.asarray(pose, dtype=float)
    if a.shape != (7,) or not np.all(np.isfinite(a)) or np.linalg.norm(a[3:]) < 1e-9:
        raise ValidationError(
            f"{what} must be 7 finite numbers [tx, ty, tz, qx, qy, qz, qw] with a non-zero "
            f"quaternion; got {np.asarray(pose).tolist()}"
        )
    a = a.copy()
    a[3:] /= np.linalg.norm(a[3:])
    return a


def hand_source(hand: Any, joint_names: list[str] | None) -> tuple[str, list[str] | None]:
    """``(urdf_path, joint_names)`` from a URDF path or a hand component (anything with
    ``urdf_path`` and ``joint_names``, e.g. ``registry.get("hand", "wsg50")()``)."""
    if hasattr(hand, "urdf_path"):
        names = joint_names if joint_names is not None else list(hand.joint_names)
        return str(hand.urdf_path), names
    return str(hand), joint_names


def _as_waypoints(trajectory: Any, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    """``[(pose (7,), q (n,)), ...]`` or ``(poses (W, 7), qs (W, n))`` -> two arrays."""
    from mantra.geometry.se3 import validate_poses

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


def _interp_pose(a: Pose, b: Pose, s: float) -> Pose:
    from scipy.spatial.transform import Rotation, Slerp

    r = Slerp([0.0, 1.0], Rotation.from_quat([a[3:], b[3:]]))([s])
    return np.concatenate([(1 - s) * a[:3] + s * b[:3], r.as_quat()[0]])


class BaseBackend(Component):
    """Base of ``backend`` components (simulation engines and compute executors)."""

    kind: ClassVar[str] = "backend"

    @abstractmethod
    def reset(self) -> None:
        """Return to an empty state (for a simulator: only the table, top at ``z = 0``)."""

    @abstractmethod
    def step(self, n: int = 1) -> None:
        """Advance the simulation by ``n`` fixed time steps (deterministic).

        Raises :class:`BackendError` if the state became NaN (exploding simulation).
        """

    @abstractmethod
    def get_state(self) -> Any:
        """A snapshot that :meth:`set_state` restores exactly."""

    @abstractmethod
    def set_state(self, state: Any) -> None:
        """Restore a snapshot taken by :meth:`get_state`.

        For simulators, a restored snapshot determines the future: the same actions
        after ``set_state(s)`` give bit-identical states every time. They may differ
        slightly (~1e-6 m in PyBullet, ~1e-5 m in SAPIEN) from a run that never
        restored, because engine solver caches are not part of a snapshot.
        """

    def close(self) -> None:
        """Release the engine."""


class SimulationParams(Params):
    """Parameters every physics backend has (plugins subclass this for their ``Params``
    and document the fields in their own docstring)."""

    timestep: float = Field(1.0 / 240.0, gt=0, le=0.05)
    gravity: float = -9.81
    hand_max_force: float = Field(300.0, gt=0)
    default_effort: float = Field(50.0, gt=0)
    table_half_extent: float = Field(0.5, gt=0)


class SimulationBackend(BaseBackend):
    """Base of physics-simulation backends (``pybullet``, ``sapien``).

    Engine plugins implement the abstract methods; grasp execution and pushing are
    template methods built on them. Constructing a backend is cheap; the engine starts
    on first use (or :meth:`reset`).
    """

    #: simulation step (s); plugins set it from their params
    timestep: float = 1.0 / 240.0
    #: what the plugins keep of the scene: the hand, the object ids (load order), the
    #: hand root's kinematic target, the joint targets and the number of steps taken
    _hand: HandHandle | None = None
    _objects: list[int]
    _hand_target: Pose | None = None
    _q_target: np.ndarray | None = None
    _n_steps: int = 0

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self.timestep = float(getattr(self.params, "timestep", self.timestep))
        self._objects = []

    @abstractmethod
    def load_object(self, spec: ObjectSpec) -> int:
        """Add a rigid object at ``spec.pose``; returns its id. Missing file or no
        collision geometry -> :class:`BackendError`."""

    @abstractmethod
    def load_hand(self, urdf_path: Any, base_pose: Any,
                  joint_names: list[str] | None = None) -> HandHandle:
        """Add the free-floating hand (replacing any previous one) with its root at
        ``base_pose``; ``joint_names`` fixes the order of ``q`` (default: URDF order of
        the movable joints). ``urdf_path`` may also be a hand component: its
        ``urdf_path`` and ``joint_names`` are used."""

    @abstractmethod
    def set_hand_configuration(self, q: Any) -> None:
        """Teleport the hand joints to ``q`` and hold them there."""

    @abstractmethod
    def set_hand_pose(self, pose: Any) -> None:
        """Teleport the hand root to ``pose`` (and move its kinematic target there)."""

    @abstractmethod
    def get_hand_pose(self) -> Pose:
        """Actual pose of the hand root ``(7,)``."""

    @abstractmethod
    def get_hand_configuration(self) -> np.ndarray:
        """Actual joint positions ``(n_joints,)``."""

    @abstractmethod
    def get_object_pose(self, object_id: int) -> Pose:
        """Pose ``(7,)`` of an object."""

    @abstractmethod
    def set_object_pose(self, object_id: int, pose: Any) -> None:
        """Teleport an object (zero velocity)."""

    @abstractmethod
    def contacts(self, body_a: int, body_b: int | None = None) -> np.ndarray:
        """Contact points of ``body_a`` (with ``body_b``, or anything): array (k, 5) of
        ``[x, y, z, penetration (m, >= 0), normal force (N)]``."""

    @abstractmethod
    def scene_meshes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Every body's visual meshes in the world frame: ``[(V (n, 3), F (m, 3)), ...]``
        (the table first)."""

    @property
    @abstractmethod
    def table_id(self) -> int:
        """Body id of the table."""

    @property
    def hand(self) -> HandHandle | None:
        """The loaded hand, or ``None``."""
        return self._hand

    @property
    def object_ids(self) -> list[int]:
        """Ids of the loaded objects, in load order."""
        return list(self._objects)

    # -- engine-independent parts of loading and driving ------------------------------

    def _object_geometry(self, spec: ObjectSpec) -> tuple[Path, Any, Pose]:
        """``(urdf_path, geometry, pose)`` of an object, checked before an engine sees it.

        A mesh object is wrapped in a one-link URDF first; the geometry is a
        :class:`mantra.kinematics.urdf_geometry.UrdfGeometry` scaled by ``spec.scale``.
        """
        from mantra.kinematics.urdf_geometry import mesh_object_urdf, read_urdf_geometry

        path = Path(spec.path)
        if spec.kind == "mesh":
            if not path.is_file():
                raise BackendError(
                    f"object {spec.id!r}: mesh file {str(path)!r} does not exist; "
                    "fix 'path' in its ObjectSpec/manifest entry"
                )
            path = mesh_object_urdf(path)
        geom = read_urdf_geometry(path, spec.scale)
        if not geom.has_collision():
            raise BackendError(
                f"object {spec.id!r} ({spec.path!r}) has no collision geometry; add a "
                "<collision> element to its URDF"
            )
        if len(geom.links) != 1:
            raise BackendError(
                f"object {spec.id!r} must be a single rigid link; {spec.path!r} has "
                f"{len(geom.links)} links"
            )
        return path, geom, finite_pose(spec.pose, f"pose of object {spec.id!r}")

    def _hand_geometry(self, urdf_path: Any, base_pose: Any, joint_names: list[str] | None
                       ) -> tuple[str, list[str] | None, Any, Pose]:
        """``(urdf_path, joint_names, geometry, base_pose)`` of a hand to load (a URDF
        path or a hand component, see :func:`hand_source`), checked."""
        from mantra.kinematics.urdf_geometry import read_urdf_geometry

        urdf_path, joint_names = hand_source(urdf_path, joint_names)
        geom = read_urdf_geometry(urdf_path)
        if not geom.has_collision():
            raise BackendError(f"hand {urdf_path!r} has no collision geometry")
        return urdf_path, joint_names, geom, finite_pose(base_pose, "hand base_pose")

    @staticmethod
    def _hand_joints(geom: Any, urdf_path: str, joint_names: list[str] | None,
                     available: Any, default_effort: float
                     ) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Joint order of a hand and its URDF limits in that order.

        ``available`` holds the names the engine can drive. Returns ``(order, lower,
        upper, effort, velocity)``: effort is ``default_effort`` where the URDF gives no
        positive finite one, velocity is 0 where it gives no positive finite one.
        """
        movable = [j.name for j in geom.movable_joints]
        order = list(joint_names) if joint_names is not None else movable
        unknown = [n for n in order if n not in available]
        if unknown:
            raise BackendError(
                f"hand {urdf_path!r} has no movable joints {unknown}; movable joints: {movable}"
            )
        info = {j.name: j for j in geom.movable_joints}
        effort = np.array([info[n].effort if math.isfinite(info[n].effort) and info[n].effort > 0
                           else default_effort for n in order])
        velocity = np.array([info[n].velocity if math.isfinite(info[n].velocity)
                             and info[n].velocity > 0 else 0.0 for n in order])
        return (order, np.array([info[n].lower for n in order]),
                np.array([info[n].upper for n in order]), effort, velocity)

    def _need_hand(self) -> HandHandle:
        if self.hand is None:
            raise BackendError("no hand loaded: call load_hand(urdf_path, base_pose) first")
        return self.hand

    def _q(self, q: Any) -> np.ndarray:
        """``q`` as a finite array of one value per hand joint, else ValidationError."""
        h = self._need_hand()
        a = np.asarray(q, dtype=float).reshape(-1)
        if a.shape != (len(h.joint_names),) or not np.all(np.isfinite(a)):
            raise ValidationError(
                f"hand configuration must be {len(h.joint_names)} finite values "
                f"({list(h.joint_names)}); got {np.asarray(q).tolist()}"
            )
        return a

    def set_hand_target(self, pose: Any, q: Any) -> None:
        """Move the hand root's kinematic target to ``pose`` and the joint position
        targets to ``q`` (``None``: keep them); the hand gets there by stepping."""
        self._need_hand()
        p = finite_pose(pose, "hand target pose")
        self._drive_hand_to(p)
        self._hand_target = p
        if q is not None:
            self._apply_q_target(self._q(q))

    @abstractmethod
    def _drive_hand_to(self, pose: Pose) -> None:
        """Move the kinematic target the hand root is driven towards to ``pose``."""

    @abstractmethod
    def _apply_q_target(self, q: np.ndarray) -> None:
        """Set the joint position targets of the hand to ``q`` (one per joint)."""

    def _dynamic_bodies(self) -> list[int]:
        """Ids of the bodies that move by themselves: the objects and the hand."""
        return self._objects + ([self._hand.body] if self._hand else [])

    def _target_copies(self) -> tuple[Pose | None, np.ndarray | None]:
        """Copies of the hand target and joint targets, for a state snapshot."""
        return (None if self._hand_target is None else self._hand_target.copy(),
                None if self._q_target is None else self._q_target.copy())

    def _restore_targets(self, hand_target: Pose | None, q_target: np.ndarray | None,
                         n_steps: int) -> None:
        """Drive the hand to the targets of a snapshot again (after the engine state
        was restored) and restore the step count."""
        if self._hand is not None and hand_target is not None:
            self._drive_hand_to(hand_target)
            self._hand_target = hand_target.copy()
            if q_target is not None:
                self._apply_q_target(q_target)
        self._n_steps = n_steps

    def _check_step(self, body: int, pose: Pose) -> None:
        """Raise if ``pose`` of ``body`` after a step is not finite."""
        if not np.all(np.isfinite(pose)):
            raise BackendError(
                f"simulation exploded (NaN state of body {body}) after step "
                f"{self._n_steps}; reduce the timestep or check masses/penetrations"
            )

    # -- template methods -----------------------------------------------------------

    def _check_finite(self, what: str) -> None:
        for oid in self.object_ids:
            if not np.all(np.isfinite(self.get_object_pose(oid))):
                raise BackendError(f"simulation exploded during {what}: object {oid} pose is NaN")
        if self.hand is not None and not np.all(np.isfinite(self.get_hand_pose())):
            raise BackendError(f"simulation exploded during {what}: the hand pose is NaN")

    def _follow(self, poses: list[Pose] | np.ndarray, q_from: np.ndarray, q_to: np.ndarray,
               duration: float, track: dict[str, float], every: int = 8) -> None:
        """Move the targets along ``poses`` (one per step) and ``q`` linearly."""
        n = max(1, int(math.ceil(duration / self.timestep)))
        P = np.asarray(poses, dtype=float)
        for k in range(n):
            s = (k + 1) / n
            pose = P[min(len(P) - 1, int(round(s * (len(P) - 1))))]
            self.set_hand_target(pose, (1 - s) * q_from + s * q_to)
            self.step(1)
            if k % every == every - 1 or k == n - 1:
                self._track_penetration(track)

    def _track_penetration(self, track: dict[str, float]) -> None:
        h = self.hand
        if h is None:
            return
        c = self.contacts(h.body)
        if len(c):
            track["max_penetration"] = max(track["max_penetration"], float(c[:, 3].max()))

    def _segment(self, a: Pose, b: Pose, speed: float, ang_speed: float) -> tuple[list[Pose], float]:
        from mantra.geometry.se3 import quat_angle

        dist = float(np.linalg.norm(b[:3] - a[:3]))
        ang = float(quat_angle(a[3:], b[3:]))
        duration = max(dist / speed, ang / ang_speed, self.timestep)
        n = max(2, int(math.ceil(duration / self.timestep)) + 1)
        return [_interp_pose(a, b, s) for s in np.linspace(0.0, 1.0, n)], duration

    def execute_grasp(self, trajectory: Any, q_close: Any, lift_height: float = 0.2,
                      hold_s: float = 2.0, object_id: int | None = None,
                      reach_speed: float = 0.2, close_s: float = 0.6,
                      lift_speed: float = 0.2) -> GraspOutcome:
        """Execute a grasp: reach, close, lift and hold (thesis section 5.6).

        Parameters
        ----------
        trajectory : list of (pose (7,), q (n_joints,)) or (poses (W, 7), qs (W, n_joints))
            Reach waypoints of the hand root (wrist) in the world frame and the joint
            vector at each; the hand is placed at the first and driven through the rest
            at ``reach_speed`` m/s (1 rad/s in rotation).
        q_close : array of shape (n_joints,)
            Joint targets of the closed hand; the fingers are driven there with position
            control and the URDF effort limits for ``close_s`` seconds (they stop on
            the object).
        lift_height : float, default 0.2
            The wrist rises this much (m) at ``lift_speed``, then holds ``hold_s`` s.
        object_id : int, optional
            Object to lift (default: the only loaded object).

        Returns
        -------
        GraspOutcome
        """
        t0 = time.perf_counter()
        h = self.hand
        if h is None:
            raise BackendError("execute_grasp needs a hand: call load_hand(urdf_path, pose) first")
        if object_id is None:
            if len(self.object_ids) != 1:
                raise BackendError(
                    f"execute_grasp needs object_id when {len(self.object_ids)} objects "
                    "are loaded"
                )
            object_id = self.object_ids[0]
        n = len(h.joint_names)
        P, Q = _as_waypoints(trajectory, n)
        qc = np.asarray(q_close, dtype=float).reshape(-1)
        if qc.shape != (n,) or not np.all(np.isfinite(qc)):
            raise ValidationError(f"q_close must be {n} finite joint values; got shape {qc.shape}")
        if not (lift_height > 0 and hold_s >= 0):
            raise ValidationError(
                f"lift_height must be > 0 and hold_s >= 0; got {lift_height}, {hold_s}"
            )
        from mantra.geometry.se3 import compose, inverse

        track = {"max_penetration": 0.0}
        steps0 = getattr(self, "_n_steps", 0)
        z0 = float(self.get_object_pose(object_id)[2])
        self.set_hand_pose(P[0])
        self.set_hand_configuration(Q[0])
        self._track_penetration(track)
        for i in range(1, len(P)):  # reach
            poses, dur = self._segment(P[i - 1], P[i], reach_speed, 1.0)
            self._follow(poses, Q[i - 1], Q[i], dur, track)
        self._check_finite("the reach")
        wrist = P[-1]
        self._follow([wrist], Q[-1], qc, close_s * 0.5, track)  # close ...
        self._follow([wrist], qc, qc, close_s * 0.5, track)  # ... and settle the grip
        self._check_finite("closing")
        n_closed = len(self.contacts(h.body, object_id))
        rel_closed = compose(inverse(self.get_hand_pose()), self.get_object_pose(object_id))
        up = wrist.copy()
        up[2] += lift_height
        poses, dur = self._segment(wrist, up, lift_speed, 1.0)
        self._follow(poses, qc, qc, dur, track)  # lift
        self._follow([up], qc, qc, hold_s, track, every=16)  # hold
        self._check_finite("the lift")
        obj = self.get_object_pose(object_id)
        c_end = self.contacts(h.body, object_id)
        n_end = len(c_end)
        rel_end = compose(inverse(self.get_hand_pose()), obj)
        lifted = float(obj[2]) - z0
        slip = float(np.linalg.norm(rel_end[:3] - rel_closed[:3]))
        if n_closed == 0:
            reason = "the hand did not touch the object after closing"
        elif n_end == 0:
            reason = "the object fell out of the hand"
        elif lifted < 0.5 * lift_height:
            reason = f"the object rose only {lifted:.3f} m of {lift_height:.3f} m"
        else:
            reason = ""
        n_steps = getattr(self, "_n_steps", 0) - steps0
        return GraspOutcome(
            success=reason == "", lift_height_achieved=lifted, n_contacts_closed=n_closed,
            n_contacts_end=n_end, slip=slip, max_penetration=track["max_penetration"],
            reason=reason, sim_time_s=n_steps * self.timestep,
            wall_time_s=time.perf_counter() - t0, final_object_pose=[float(x) for x in obj],
            contacts_end=[[float(x) for x in row] for row in c_end],
        )

    def grasp_trial(self, spec: ObjectSpec, hand: Any, trajectory: Any, q_close: Any,
                    **kwargs: Any) -> GraspOutcome:
        """One campaign trial: empty the scene, place ``spec`` at its rest pose, load
        ``hand`` (URDF path or hand component) at the first waypoint and
        :meth:`execute_grasp`.

        A :class:`BackendError` (missing or collision-less object file, exploding
        simulation) does not propagate: it becomes a failed outcome with
        ``error=True`` and the message as ``reason``, so a campaign records the trial
        and goes on. Invalid arguments (``ValidationError``) still raise.
        """
        t0 = time.perf_counter()
        try:
            self.reset()
            self.load_object(spec)
            names = None
            if hasattr(hand, "joint_names"):
                names = list(hand.joint_names)
            P, _ = _as_waypoints(trajectory, len(names) if names is not None else
                                 np.asarray(q_close).reshape(-1).shape[0])
            self.load_hand(hand, P[0], names)
            return self.execute_grasp(trajectory, q_close, **kwargs)
        except BackendError as exc:
            return GraspOutcome(
                success=False, lift_height_achieved=0.0, n_contacts_closed=0,
                n_contacts_end=0, slip=0.0, max_penetration=0.0, reason=str(exc),
                wall_time_s=time.perf_counter() - t0, error=True,
            )

    @abstractmethod
    def _load_pusher(self, radius: float, height: float, pose: Pose) -> int:
        """Add a kinematically driven vertical cylinder (the pusher); returns its id."""

    @abstractmethod
    def _move_pusher(self, pusher: int, pose: Pose) -> None:
        """Move the pusher's kinematic target to ``pose``."""

    @abstractmethod
    def _remove_body(self, body: int) -> None:
        """Remove a body (used for the pusher)."""

    def push(self, object_id: int, direction: Any, contact_point: Any, distance: float = 0.1,
             speed: float = 0.05, pusher_radius: float = 0.01, approach: float = 0.03,
             record_every: int = 4) -> np.ndarray:
        """Planar push of ``object_id`` on the table (thesis chapter 7).

        A vertical cylinder (the pusher, radius ``pusher_radius``) starts ``approach`` m
        behind ``contact_point`` (world frame; its height sets the pusher's) along
        ``-direction`` and moves in a straight line along ``direction`` (projected on
        the table plane) for ``approach + distance`` m at ``speed`` m/s, then the pusher
        is removed.

        Returns
        -------
        array of shape (T, 7)
            Object poses, every ``record_every`` steps from the start of the push.
        """
        d = np.asarray(direction, dtype=float).reshape(-1)[:3].copy()
        c = np.asarray(contact_point, dtype=float).reshape(-1)
        if d.shape != (3,) or c.shape != (3,) or not np.all(np.isfinite(np.r_[d, c])):
            raise ValidationError("push direction and contact_point must be finite 3-vectors")
        d[2] = 0.0
        if np.linalg.norm(d) < 1e-9:
            raise ValidationError("push direction must have a non-zero horizontal part")
        if not (distance > 0 and speed > 0 and pusher_radius > 0):
            raise ValidationError("push distance, speed and pusher_radius must be > 0")
        d /= np.linalg.norm(d)
        height = max(2.0 * c[2], 0.02)
        start = np.r_[c[:2] - (approach + pusher_radius) * d[:2], height / 2 + 1e-3, 0, 0, 0, 1]
        pusher = self._load_pusher(pusher_radius, height, start)
        total = approach + distance
        n = max(1, int(math.ceil(total / speed / self.timestep)))
        traj = [self.get_object_pose(object_id)]
        try:
            for k in range(n):
                p = start.copy()
                p[:2] += (k + 1) / n * total * d[:2]
                self._move_pusher(pusher, p)
                self.step(1)
                if (k + 1) % record_every == 0:
                    traj.append(self.get_object_pose(object_id))
        finally:
            self._remove_body(pusher)
        traj.append(self.get_object_pose(object_id))
        return np.asarray(traj)
