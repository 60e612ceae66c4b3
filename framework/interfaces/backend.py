"""Backends: physics simulation (and compute executors) that run what mantra plans.

A simulation backend holds one scene: a static table whose top is the plane
``z = 0``, rigid objects loaded from an :class:`ObjectSpec`, and at most one
free-floating hand. The hand's root link (the wrist frame of the grasp synthesiser) is
driven by a stiff 6-DoF constraint towards a kinematic target, so it follows a wrist
trajectory while still being stopped by contacts; its joints are position-controlled
with the effort and velocity limits of its URDF.

This module holds the engine interface only: its primitives (load, drive the hand,
step, snapshots, read poses and contacts, render, and the per-step pusher of
:meth:`SimulationBackend.place_pusher` / :meth:`~SimulationBackend.move_pusher`) and its
data types. Grasp execution (thesis section 5.6) is built on them in
:mod:`mantra.grasp.execution`, pushing in :mod:`mantra.control.push`, so both engines run
exactly the same protocols.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from mantra.component import Component, Params
from mantra.errors import BackendError, ValidationError
from mantra.interfaces.hand import MIMIC_DRIVES
from mantra.kinematics.urdf_geometry import mesh_object_urdf, read_urdf_geometry

Pose = np.ndarray  # (7,) [tx, ty, tz, qx, qy, qz, qw]


def _unit_pose(v: list[float]) -> list[float]:
    a = np.asarray(v, dtype=float)
    if a.shape != (7,) or not np.all(np.isfinite(a)) or np.linalg.norm(a[3:]) < 1e-9:
        raise ValueError("pose must be 7 finite numbers [tx, ty, tz, qx, qy, qz, qw]")
    a[3:] /= np.linalg.norm(a[3:])
    return [float(x) for x in a]


class RestPose(BaseModel):
    """One stable rest pose of an object on the table (top at ``z = 0``).

    Parameters
    ----------
    pose : list of 7 floats
        ``[tx, ty, tz, qx, qy, qz, qw]`` of the object frame, settled.
    frequency : float in [0, 1]
        Share of the drops onto the table that came to rest in this pose (up to a turn
        about the vertical and a shift on the table).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    pose: list[float]
    frequency: float = Field(ge=0, le=1)

    @field_validator("pose")
    @classmethod
    def _pose7(cls, v: list[float]) -> list[float]:
        return _unit_pose(v)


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
    rest_poses : list of RestPose, optional
        Every stable rest pose found on the table, with how often a drop ends in it
        (``mantra objects import``); ``pose`` is one of them, the most frequent.
    licence : str, default ""
        Licence of the geometry (informative, e.g. ``CC-BY-4.0``).
    provenance : dict, optional
        Where the geometry came from and how it was turned into this object (source
        file and its sha256, detected units, collision method, ...; informative).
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
    rest_poses: list[RestPose] | None = None
    licence: str = ""
    provenance: dict[str, Any] | None = None

    @field_validator("pose")
    @classmethod
    def _pose7(cls, v: list[float]) -> list[float]:
        return _unit_pose(v)

    @property
    def kind(self) -> Literal["urdf", "mesh"]:
        return "urdf" if Path(self.path).suffix.lower() == ".urdf" else "mesh"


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
    #: how the engine drives the hand's URDF mimic joints: ``"hand"`` as the hand declares
    #: (:attr:`~mantra.interfaces.hand.URDFHand.mimic_drive`; ``"rigid"`` for a URDF path),
    #: ``"rigid"`` (a rigid transmission: each follower kept at ``multiplier * leader +
    #: offset`` by the engine, as a belt, linkage or wire does, its own servo pressing on
    #: top) or ``"servo"`` (only the followers' own position servos: a contact can hold
    #: one back on its own)
    mimic_drive: Literal["hand", "rigid", "servo"] = "hand"


@dataclass(frozen=True)
class MimicPair:
    """One URDF mimic relation the engine enforces: ``q[follower] = multiplier *
    q[leader] + offset`` (joint names)."""

    leader: str
    follower: str
    multiplier: float
    offset: float


class SimulationBackend(BaseBackend):
    """Base of physics-simulation backends (``pybullet``, ``sapien``).

    Engine plugins implement the abstract methods; grasp execution
    (:mod:`mantra.grasp.execution`) and pushing (:mod:`mantra.control.push`) are
    functions built on them. Constructing a backend is cheap; the engine starts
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
    #: what load_hand was given (a hand component or a URDF path) and the component's
    #: declared joint efforts
    _hand_source: Any = None
    _declared_efforts: dict[str, float] | None = None
    _tendon: Any = None
    #: the mimic relations the engine enforces as rigid transmissions (``mimic_drive``)
    _mimic: tuple[MimicPair, ...] = ()
    #: (the hand handle they index, [(leader, follower, multiplier, offset)] as positions
    #: in its joint order), made by :meth:`_coupled_targets`
    _mimic_index: tuple[Any, list[tuple[int, int, float, float]]] = (None, [])
    #: the hand's closed loops (:meth:`URDFHand.loop_pins`) and the joints no motor drives
    #: (:attr:`URDFHand.passive_joints`): engines that close loops read them at _add_hand
    _loops: tuple[Any, ...] = ()
    _passive: frozenset[str] = frozenset()

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self.timestep = float(getattr(self.params, "timestep", self.timestep))
        self._objects = []

    @abstractmethod
    def load_object(self, spec: ObjectSpec) -> int:
        """Add a rigid object at ``spec.pose``; returns its id. Missing file or no
        collision geometry -> :class:`BackendError`."""

    def load_hand(self, urdf_path: Any, base_pose: Any,
                  joint_names: list[str] | None = None) -> HandHandle:
        """Add the free-floating hand (replacing any previous one) with its root at
        ``base_pose``; ``joint_names`` fixes the order of ``q`` (default: URDF order of
        the movable joints). ``urdf_path`` may also be a hand component: its
        ``urdf_path`` and ``joint_names`` are used.

        Checks the input, removes the previous hand and calls :meth:`_add_hand`."""
        source = self._hand_source = urdf_path  # a component, kept for state restores
        urdf_path, joint_names, geom, pose = self._hand_geometry(urdf_path, base_pose,
                                                                 joint_names)
        # a hand component's declared grip force (URDFHand.joint_efforts) overrides the
        # URDF's effort limits in every engine
        self._declared_efforts = (dict(zip(source.joint_names, source.joint_efforts(),
                                           strict=True))
                                  if hasattr(source, "joint_efforts") else None)
        # an adaptive synergy the hand declares: its joints are torque-driven by one
        # tendon (the engines read self._tendon; indices follow source.joint_names)
        self._tendon = source.tendon() if hasattr(source, "tendon") else None
        if self._tendon is not None and joint_names != list(source.joint_names):
            raise BackendError(f"hand {source.name!r} drives a tendon: load it with its own "
                               "joint order (joint_names=None)")
        self._mimic = self._mimic_pairs(source, geom)
        self._loops = tuple(source.loop_pins()) if hasattr(source, "loop_pins") else ()
        self._passive = frozenset(getattr(source, "passive_joints", ()))
        if self._passive and not self._loops:
            raise BackendError(f"hand {source.name!r} declares passive_joints but no "
                               "loop_closures: nothing would move them")
        if self._hand is not None:
            self._remove_body(self._hand.body)
        return self._add_hand(urdf_path, joint_names, geom, pose)

    def _coupled_targets(self, q: np.ndarray) -> np.ndarray:
        """The servo targets of joint targets ``q`` (the hand's order): each rigid mimic
        follower's replaced by ``multiplier * q[leader] + offset`` (within its limits),
        so that no servo pushes against a transmission (a squeeze target clipped joint by
        joint, :func:`~mantra.grasp.execution.squeeze_target`, is off the coupling)."""
        h = self._hand
        if not self._mimic or h is None:
            return q
        if self._mimic_index[0] is not h:  # once per loaded hand: this runs every step
            index = {n: k for k, n in enumerate(h.joint_names)}
            self._mimic_index = (h, [(index[mp.leader], index[mp.follower], mp.multiplier,
                                      mp.offset) for mp in self._mimic
                                     if mp.leader in index and mp.follower in index])
        out = np.array(q, dtype=float, copy=True)
        for kl, kf, m, off in self._mimic_index[1]:
            out[kf] = np.clip(m * out[kl] + off, h.lower[kf], h.upper[kf])
        return out

    def _mimic_pairs(self, source: Any, geom: Any) -> tuple[MimicPair, ...]:
        """The URDF mimic relations between movable joints to enforce rigidly: all of
        them when ``params.mimic_drive`` is ``"rigid"`` (or ``"hand"`` and the hand
        declares ``mimic_drive = "rigid"``, or is a bare URDF path), none for ``"servo"``."""
        mode = getattr(self.params, "mimic_drive", "hand")
        if mode == "hand":
            mode = str(getattr(source, "mimic_drive", "rigid"))
        if mode not in MIMIC_DRIVES:
            raise BackendError(f"hand {getattr(source, 'name', source)!r} declares mimic_drive "
                               f"{mode!r}; it must be 'rigid' or 'servo'")
        if mode == "servo":
            return ()
        movable = {j.name for j in geom.movable_joints}
        pairs = []
        for j in geom.movable_joints:
            if j.mimic_joint in movable and j.mimic_joint != j.name:
                if not (math.isfinite(j.mimic_multiplier) and abs(j.mimic_multiplier) > 1e-9
                        and math.isfinite(j.mimic_offset)):
                    raise BackendError(
                        f"joint {j.name!r} mimics {j.mimic_joint!r} with multiplier "
                        f"{j.mimic_multiplier} and offset {j.mimic_offset}: the multiplier "
                        "must be finite and non-zero, the offset finite (fix the URDF's "
                        "<mimic>, or load the hand with mimic_drive: servo)")
                pairs.append(MimicPair(j.mimic_joint, j.name, float(j.mimic_multiplier),
                                       float(j.mimic_offset)))
        return tuple(pairs)

    @abstractmethod
    def _add_hand(self, urdf_path: str, joint_names: list[str] | None, geom: Any,
                  pose: Pose) -> HandHandle:
        """Load the checked hand (its URDF ``geom``etry read) at ``pose``, keep it as
        ``self._hand`` and return its handle (see :meth:`load_hand`)."""

    def grip_settled(self, object_id: int) -> None:
        """The hand has closed on ``object_id`` and the grip is still; the lift starts next
        (:func:`mantra.grasp.execution.settle_grip` calls it). An engine whose friction
        needs telling that contacts now hold, not slide, switches here (PyBullet's friction
        anchors, its ``friction_anchor: hold``). The default does nothing."""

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

    def link_contacts(self, body_a: int, body_b: int) -> dict[str, float]:
        """Normal force (N) summed per link of ``body_a`` over its contacts with
        ``body_b``: ``{link name: force}``, links that touch only (the guarded close of
        :mod:`mantra.grasp.guarded_close` reads it). Engines that cannot tell the links of
        a contact apart raise :class:`BackendError`."""
        raise BackendError(
            f"the {type(self).__name__} engine reports no contacts per link, which "
            f"closing: guarded needs; use closing: linear or the pybullet, mujoco or sapien backend")

    @abstractmethod
    def scene_meshes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Every body's visual meshes in the world frame: ``[(V (n, 3), F (m, 3)), ...]``
        (the table first)."""

    def render_depth(self, K: np.ndarray, width: int, height: int, pose: Any, near: float,
                     far: float) -> np.ndarray:
        """Depth image from the engine's own renderer (a hook for sensors; optional).

        Parameters
        ----------
        K : array of shape (3, 3)
            Pinhole intrinsics (px).
        width, height : int
            Image size (px).
        pose : array of shape (7,)
            Camera-to-world pose, OpenCV camera frame (z along the line of sight).
        near, far : float
            Clipping planes (m).

        Returns
        -------
        array of shape (height, width)
            Depth along the optical axis (m), NaN where nothing was hit.
        """
        raise BackendError(
            f"backend {self.name!r} has no renderer of its own; render its scene_meshes() "
            "instead (the depth camera's 'raycast' renderer)"
        )

    # -- an arm carrying the hand (optional; the active-vision arm condition) ----------

    def mount_hand_on_arm(self, urdf_path: str, base_pose: Any, flange_link: str,
                          mount: Any, joint_names: list[str], q: Any) -> int:
        """Load a fixed-base arm at ``base_pose`` with its ``joint_names`` at ``q`` and
        fix the loaded hand's root to the arm's ``flange_link`` at ``mount`` (the wrist's
        pose in the flange frame): from then on the hand goes where the arm takes it
        (:meth:`set_arm_target`), its own kinematic target is ignored, and the arm's
        links collide with the object and the table. Returns the arm's body id.
        Engines that cannot raise :class:`BackendError`."""
        raise BackendError(f"backend {self.name!r} cannot mount the hand on an arm; use "
                           "the pybullet backend or the floating hand (arm: null)")

    def set_arm_target(self, q: Any) -> None:
        """Drive the arm's joints towards ``q`` (position control at the URDF efforts)."""
        raise BackendError(f"backend {self.name!r} has no arm (mount_hand_on_arm)")

    def get_arm_configuration(self) -> np.ndarray:
        """The arm's joint positions ``(n_arm_joints,)``."""
        raise BackendError(f"backend {self.name!r} has no arm (mount_hand_on_arm)")

    @property
    def arm_body(self) -> int | None:
        """Body id of the arm carrying the hand, ``None`` for a floating hand."""
        return None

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
        urdf_path, joint_names = hand_source(urdf_path, joint_names)
        geom = read_urdf_geometry(urdf_path)
        if not geom.has_collision():
            raise BackendError(f"hand {urdf_path!r} has no collision geometry")
        return urdf_path, joint_names, geom, finite_pose(base_pose, "hand base_pose")

    def _hand_joints(self, geom: Any, urdf_path: str, joint_names: list[str] | None,
                     available: Any, default_effort: float
                     ) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Joint order of a hand and its URDF limits in that order.

        ``available`` holds the names the engine can drive. Returns ``(order, lower,
        upper, effort, velocity)``: effort is the hand component's declared one
        (:meth:`URDFHand.joint_efforts`, when :meth:`load_hand` was given a component),
        else the URDF's; ``default_effort`` where neither gives a positive finite one.
        Velocity is 0 where the URDF gives no positive finite one.
        """
        movable = [j.name for j in geom.movable_joints]
        order = list(joint_names) if joint_names is not None else movable
        unknown = [n for n in order if n not in available]
        if unknown:
            raise BackendError(
                f"hand {urdf_path!r} has no movable joints {unknown}; movable joints: {movable}"
            )
        info = {j.name: j for j in geom.movable_joints}
        declared = getattr(self, "_declared_efforts", None) or {}
        urdf_effort = {n: declared.get(n, info[n].effort) for n in order}
        effort = np.array([e if math.isfinite(e) and e > 0 else default_effort
                           for e in urdf_effort.values()])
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

    @property
    def n_steps(self) -> int:
        """Simulation steps taken since the last :meth:`reset` (restored by
        :meth:`set_state`)."""
        return self._n_steps

    # -- the pusher (thesis chapter 7): per-step primitives for closed-loop control ----

    # Template methods: the checks live here, each engine supplies _load_pusher,
    # _move_pusher, _pusher_pose and _remove_body, and keeps its pushers in _pushers.
    _pushers: dict[int, Any]

    def place_pusher(self, pose: Any, radius: float = 0.01, height: float = 0.04) -> int:
        """Add a pusher: a kinematically driven cylinder (``radius`` and ``height`` in m)
        centred at ``pose`` ``(7,)``, its axis along the pose's z (identity quaternion:
        vertical); returns its body id. It collides with the objects (friction 0.3) and
        moves only when driven by :meth:`move_pusher`. Several pushers may coexist.
        Bad pose or sizes -> :class:`ValidationError`."""
        return self._load_pusher(float(radius), float(height),
                                 self._pusher_args(pose, radius, height))

    def move_pusher(self, pusher: int, pose: Any) -> None:
        """One control step: move the pusher's kinematic target to ``pose`` ``(7,)``
        and advance the simulation by one time step (the pusher pushes whatever is in
        its way). Unknown pusher -> :class:`BackendError`; NaN pose ->
        :class:`ValidationError` (nothing reaches the engine)."""
        self._need_pusher(pusher, self._pushers)
        self._move_pusher(pusher, finite_pose(pose, "pusher pose"))
        self.step(1)

    def get_pusher_pose(self, pusher: int) -> Pose:
        """Actual pose ``(7,)`` of the pusher (it may lag its target by a step)."""
        self._need_pusher(pusher, self._pushers)
        return self._pusher_pose(pusher)

    def remove_pusher(self, pusher: int) -> None:
        """Take the pusher out of the scene (snapshots taken with it no longer apply)."""
        self._need_pusher(pusher, self._pushers)
        self._remove_body(pusher)

    @abstractmethod
    def _load_pusher(self, radius: float, height: float, pose: Pose) -> int:
        """Create the pusher body at the checked ``pose``; register it in ``_pushers``."""

    @abstractmethod
    def _move_pusher(self, pusher: int, pose: Pose) -> None:
        """Set the known pusher's kinematic target to the checked ``pose``."""

    @abstractmethod
    def _pusher_pose(self, pusher: int) -> Pose:
        """Actual pose ``(7,)`` of the known pusher."""

    @abstractmethod
    def _remove_body(self, body: int) -> None:
        """Take a body (a pusher among them) out of the scene."""

    @staticmethod
    def _pusher_args(pose: Any, radius: float, height: float) -> Pose:
        """``pose`` checked (finite, unit quaternion) and the sizes checked > 0."""
        p = finite_pose(pose, "pusher pose")
        if not (math.isfinite(radius) and radius > 0 and math.isfinite(height) and height > 0):
            raise ValidationError(
                f"pusher radius and height must be finite and > 0; got {radius}, {height}"
            )
        return p

    def _need_pusher(self, pusher: int, pushers: Any) -> None:
        if pusher not in pushers:
            raise BackendError(
                f"no pusher with id {pusher}; pushers in the scene: {sorted(pushers)} "
                "(place one with place_pusher(pose))"
            )
