"""MuJoCo simulation backend: the scene built programmatically with ``mujoco.MjSpec``.

MuJoCo compiles a whole model at once, while mantra adds and removes bodies one at a time
(objects after ``reset``, a hand per trial, pushers per push), so the backend keeps the
scene as an ``MjSpec`` and recompiles it after each change, carrying the state of the
bodies that stay over (``MjSpec.recompile``). Nothing visual is compiled: the depth camera
renders mantra's own meshes (``scene_meshes``), as for the other engines.

- Objects are free bodies built from the collision geometry of their URDF: primitives as
  MuJoCo primitives, each part of a mesh (each ``o`` group of a Wavefront file, as PyBullet
  splits a V-HACD decomposition) as its own convex mesh geom; the mass and inertia are
  those of the convex hull, as in the other engines.
- The hand is read from its URDF (links, joints, limits, inertials, collision shapes) and
  built as a body tree on a free joint. Its root is driven towards the kinematic target by
  velocity servos on the six free-joint DoF whose force (torque) is limited to
  ``hand_max_force`` (a tenth of it in N m), and every joint by a velocity servo limited
  to the joint's effort: each step the commanded velocity is ``servo_gain x (target -
  actual)``, capped at the URDF's velocity limit; MuJoCo solves the servo's damping
  implicitly (``implicitfast``) and each servo has the reflected inertia (armature) at
  which its whole effort changes the velocity by at most ``servo_band`` (``hand_band``)
  in one step, so a saturated servo on a light phalanx cannot chatter. A blocked finger
  presses with its effort limit, as under PyBullet's position motors (thesis section 5.6:
  the hand closes on the object under its effort limits). The hand does not collide with
  itself; a tendon-driven synergy (``interfaces.tendon``) sets its joints' targets and
  force limits every step.
- Pushers (chapter 7) are mocap bodies: kinematic, moved to their target each step.
- Friction: MuJoCo mixes two geoms' coefficients by their maximum; the hand and the table
  (1.0) yield to an object's own friction by geom priority, so a finger on an object
  slides with the object's coefficient, as with PyBullet's product ``1.0 x mu``. Contacts
  are MuJoCo's soft constraints, made as stiff as the step allows (time constant two steps,
  impedance 0.95-0.99), with elliptic friction cones, ``impratio`` 10 and torsional
  friction (``condim`` 4); how that changes outcomes: ``results/mujoco_agreement/``.
- Snapshots are ``mj_getState`` of the full integration state (positions, velocities,
  controls, mocap poses, the solver's warm start): a restored state repeats exactly.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

import mujoco
import numpy as np
from pydantic import Field
from scipy.spatial.transform import Rotation

from mantra import hookimpl
from mantra.errors import BackendError
from mantra.geometry.se3 import from_matrix
from mantra.interfaces.backend import (
    HandHandle,
    ObjectSpec,
    SimulationBackend,
    SimulationParams,
    finite_pose,
)
from mantra.kinematics.urdf_geometry import (
    cylinder_mesh,
    hull_inertia,
    link_meshes,
    obj_part_count,
    shape_mesh,
    table_mesh,
    transform_mesh,
)

# MuJoCo's warnings (an unstable step among them) go to MUJOCO_LOG.TXT in the working
# folder unless a handler takes them; the backend reads the warning counters instead and
# raises BackendError, so the text is dropped
if mujoco.get_mju_user_warning() is None:
    mujoco.set_mju_user_warning(lambda message: None)

# contype/conaffinity bits: the hand's geoms (2) collide with everything else (1) but
# not with each other (PyBullet's default for a multibody, SAPIEN's collision groups)
_HAND_BITS = (2, 1)
_WORLD_BITS = (1, 3)
# geom priorities: an object's friction wins over the hand's and the table's (see above)
_OBJECT_PRIORITY = 1


def _wxyz(q: np.ndarray) -> list[float]:
    return [float(q[3]), float(q[0]), float(q[1]), float(q[2])]


def _xyzw(q: np.ndarray) -> np.ndarray:
    return np.array([q[1], q[2], q[3], q[0]], dtype=float)


def _pose_of(pos: np.ndarray, quat_wxyz: np.ndarray) -> np.ndarray:
    return np.r_[np.asarray(pos, dtype=float), _xyzw(np.asarray(quat_wxyz, dtype=float))]


@dataclass
class _Body:
    """One mantra body: its MuJoCo bodies (by name) and their meshes (link frames)."""

    kind: str  # table, object, hand, pusher
    names: list[str]  # MuJoCo body names; [0] is the root
    meshes: dict[str, tuple[np.ndarray, np.ndarray]]  # body name -> mesh in its frame
    index: list[int] = field(default_factory=list)  # MuJoCo body ids (after compile)
    assets: list[str] = field(default_factory=list)  # its MuJoCo mesh assets


@dataclass
class MujocoState:
    """Snapshot: MuJoCo's full integration state plus what the backend drives."""

    physics: np.ndarray
    bodies: tuple[int, ...]
    hand_target: np.ndarray | None
    q_target: np.ndarray | None
    n_steps: int


def obj_parts(filename: str) -> list[np.ndarray]:
    """Vertices ``(n_i, 3)`` of each ``o`` group of a Wavefront ``.obj`` (the vertices its
    faces use): the convex parts PyBullet collides separately."""
    verts: list[list[float]] = []
    groups: list[set[int]] = []
    with open(filename, errors="replace") as f:
        for line in f:
            if line.startswith("v "):
                verts.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("o "):
                groups.append(set())
            elif line.startswith("f "):
                if not groups:
                    groups.append(set())
                for tok in line.split()[1:]:
                    i = int(tok.split("/")[0])
                    groups[-1].add(i - 1 if i > 0 else len(verts) + i)
    V = np.asarray(verts, dtype=float)
    return [V[sorted(g)] for g in groups if len(g) >= 4]


def link_inertials(path: str | Path) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """``{link: (mass, com (3,), inertia (3, 3) about the com in the link frame)}`` of
    the ``<inertial>`` elements of a URDF (links without one are left out)."""
    from mantra.kinematics.urdf import rpy_to_matrix

    out = {}
    for link in ET.parse(path).getroot().findall("link"):
        el = link.find("inertial")
        if el is None:
            continue
        m = el.find("mass")
        mass = float(m.get("value", 0.0)) if m is not None else 0.0
        o = el.find("origin")
        xyz = np.fromstring(o.get("xyz", "0 0 0"), sep=" ") if o is not None else np.zeros(3)
        rpy = np.fromstring(o.get("rpy", "0 0 0"), sep=" ") if o is not None else np.zeros(3)
        i = el.find("inertia")
        c = {k: float(i.get(k, 0.0)) if i is not None else 0.0
             for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
        inertia = np.array([[c["ixx"], c["ixy"], c["ixz"]], [c["ixy"], c["iyy"], c["iyz"]],
                            [c["ixz"], c["iyz"], c["izz"]]])
        R = rpy_to_matrix(rpy)
        out[link.get("name", "")] = (mass, xyz, R @ inertia @ R.T)
    return out


def _rigid_inertia(mass: float, inertia: np.ndarray) -> bool:
    """Whether ``inertia`` (3, 3) is one a rigid body of ``mass`` can have."""
    if not (mass > 0 and np.all(np.isfinite(inertia))):
        return False
    ev = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    return bool(ev.min() > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-6))


class MujocoBackend(SimulationBackend):
    """MuJoCo physics (CPU, no renderer).

    Parameters
    ----------
    timestep : float, default 1/240
    solver_iterations : int, default 100
        Iterations of MuJoCo's Newton solver per step.
    gravity : float, default -9.81
    hand_max_force : float, default 300.0
        Force (N) of the servos pulling the hand root to its target (torque: a tenth of
        it, in N m).
    default_effort : float, default 50.0
        Joint force/torque limit used when the URDF gives none.
    table_half_extent : float, default 0.5
    servo_gain : float, default 50.0
        Velocity commanded per unit of position error (1/s) by the hand's servos (root
        and joints); below ``1 / timestep``.
    servo_band : float, default 0.5
        Velocity error (rad/s or m/s) at which a joint servo gives its whole effort.
    hand_band : float, default 0.15
        The same for the hand root (m/s; its rotation: 4 times it, in rad/s).
    cone : {"elliptic", "pyramidal"}, default "elliptic"
        Friction cone (MuJoCo recommends elliptic cones for grasping).
    impratio : float, default 10.0
        Ratio of frictional to normal constraint impedance (> 1 makes friction stiffer,
        less slip in a held grasp).
    torsional_friction : float, default 0.001
        Torsional friction (m) of object contacts (PyBullet's spinning friction).
    noslip_iterations : int, default 0
        Iterations of MuJoCo's noslip solver (``option.noslip_iterations``), run after the
        main solver on the friction dimensions only: MuJoCo's documented remedy for the
        creep of soft contacts in a held grasp ("preventing slip"). 0 (off) is what every
        MuJoCo store was made with; ``results/friction_anchor/`` measures both.
    mimic_drive : {"hand", "rigid", "servo"}, default "hand"
        The hand's URDF mimic joints (see :class:`SimulationParams`): ``"rigid"`` adds a
        joint equality ``q_follower = m q_leader + offset`` per relation (solref twice the
        timestep); the followers keep their own servos as well.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("mujoco",)

    name: ClassVar[str] = "mujoco"

    class Params(SimulationParams):
        solver_iterations: int = Field(100, ge=1)
        servo_gain: float = Field(50.0, gt=0)
        servo_band: float = Field(0.5, gt=0)
        hand_band: float = Field(0.15, gt=0)
        cone: Literal["elliptic", "pyramidal"] = "elliptic"
        impratio: float = Field(10.0, ge=1)
        torsional_friction: float = Field(0.001, ge=0)
        noslip_iterations: int = Field(0, ge=0)
        contact_timeconst: float | None = Field(None, gt=0)

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._spec: Any = None
        self._model: Any = None
        self._data: Any = None
        self._bodies: dict[int, _Body] = {}
        self._next_id = 0
        self._table = -1
        self._objects: list[int] = []
        self._hand: HandHandle | None = None
        self._hand_target: np.ndarray | None = None
        self._q_target: np.ndarray | None = None
        self._pushers: dict[int, str] = {}
        self._n_steps = 0
        self._hand_info: dict[str, Any] = {}
        self._owner = np.zeros(0, dtype=int)
        self._stale = True
        self._new_meshes: list[str] = []  # mesh assets of the body being built

    # -- engine lifetime ------------------------------------------------------------

    @property
    def model(self) -> Any:
        if self._model is None:
            self.reset()
        return self._model

    @property
    def data(self) -> Any:
        if self._data is None:
            self.reset()
        return self._data

    def close(self) -> None:
        self._spec = self._model = self._data = None

    def reset(self) -> None:
        p = self.params
        s = mujoco.MjSpec()
        s.modelname = "mantra"
        s.option.timestep = p.timestep
        s.option.gravity = [0.0, 0.0, p.gravity]
        s.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        s.option.iterations = p.solver_iterations
        s.option.cone = (mujoco.mjtCone.mjCONE_ELLIPTIC if p.cone == "elliptic"
                         else mujoco.mjtCone.mjCONE_PYRAMIDAL)
        s.option.impratio = p.impratio
        s.option.noslip_iterations = p.noslip_iterations
        # a NaN state is reported (BackendError), not silently reset to the initial one
        s.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        s.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
        s.compiler.degree = False  # joint ranges in radians, as the URDF gives them
        s.compiler.boundmass = 1e-4
        s.compiler.boundinertia = 1e-9
        self._spec = s
        self._new_meshes = []
        self._bodies.clear()
        self._next_id = 0
        self._objects = []
        self._hand = None
        self._hand_info = {}
        self._hand_target = self._q_target = None
        self._pushers.clear()
        self._n_steps = 0
        h = p.table_half_extent
        table = s.worldbody.add_body(name="b0")
        table.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[h, h, 0.025], pos=[0, 0, -0.025],
                       friction=[1.0, p.torsional_friction, 0.0], condim=4,
                       contype=_WORLD_BITS[0], conaffinity=_WORLD_BITS[1],
                       **self._contact_softness())
        self._table = self._new_body("table", ["b0"], {"b0": table_mesh(h)})
        self._model = self._data = None
        self._compile()

    def _new_body(self, kind: str, names: list[str],
                  meshes: dict[str, tuple[np.ndarray, np.ndarray]]) -> int:
        bid = self._next_id
        self._next_id += 1
        self._bodies[bid] = _Body(kind, names, meshes, assets=self._new_meshes)
        self._new_meshes = []
        return bid

    def _compile_new(self, bid: int) -> None:
        """Compile with the new body ``bid``; if MuJoCo refuses it, take it out again so
        the scene stays as it was."""
        try:
            self._compile()
        except BackendError:
            rec = self._bodies.pop(bid)
            self._spec.delete(self._spec.body(rec.names[0]))
            for a in list(self._spec.actuators):
                if a.name.startswith(f"h{bid}/"):
                    self._spec.delete(a)
            for mesh in rec.assets:
                self._spec.delete(self._spec.mesh(mesh))
            if bid in self._objects:
                self._objects.remove(bid)
            if self._hand is not None and self._hand.body == bid:
                self._hand = None
                self._hand_info = {}
            raise

    def _compile(self) -> None:
        """(Re)compile the spec, keeping the state of the bodies that were there."""
        try:
            if self._model is None:
                self._model = self._spec.compile()
                self._data = mujoco.MjData(self._model)
            else:
                self._model, self._data = self._spec.recompile(self._model, self._data)
        except ValueError as exc:  # MuJoCo's compiler errors
            raise BackendError(f"MuJoCo could not build the scene: {exc}") from None
        m = self._model
        self._owner = np.full(m.nbody, -1, dtype=int)
        for bid, rec in self._bodies.items():
            rec.index = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in rec.names]
            self._owner[rec.index] = bid
        if self._hand is not None:
            self._index_hand()
        mujoco.mj_forward(m, self._data)

    # -- properties -----------------------------------------------------------------

    @property
    def table_id(self) -> int:
        _ = self.model
        return self._table

    # -- geometry -------------------------------------------------------------------

    def _add_shapes(self, body: Any, shapes: list[Any], prefix: str, friction: list[float],
                    bits: tuple[int, int], priority: int = 0) -> None:
        """MuJoCo geoms of URDF collision ``shapes`` on ``body`` (a mesh: one convex geom
        per part)."""
        kw = {"friction": friction, "contype": bits[0], "conaffinity": bits[1],
              "priority": priority, "condim": 4, **self._contact_softness()}
        G = mujoco.mjtGeom
        for k, s in enumerate(shapes):
            pose = from_matrix(s.origin)
            at = {"pos": pose[:3].tolist(), "quat": _wxyz(pose[3:])}
            if s.kind == "box":
                body.add_geom(type=G.mjGEOM_BOX, size=[x / 2 for x in s.size], **at, **kw)
            elif s.kind == "sphere":
                body.add_geom(type=G.mjGEOM_SPHERE, size=[s.radius, 0, 0], **at, **kw)
            elif s.kind in ("cylinder", "capsule"):
                t = G.mjGEOM_CYLINDER if s.kind == "cylinder" else G.mjGEOM_CAPSULE
                body.add_geom(type=t, size=[s.radius, s.length / 2, 0], **at, **kw)
            else:
                if obj_part_count(s.filename) > 1:
                    parts = [P * np.asarray(s.scale) @ s.origin[:3, :3].T + s.origin[:3, 3]
                             for P in obj_parts(s.filename)]
                else:
                    parts = [shape_mesh(s)[0]]
                for i, V in enumerate(parts):
                    name = f"{prefix}_{k}_{i}"
                    self._new_meshes.append(name)
                    self._spec.add_mesh(name=name, uservert=np.asarray(V, float).ravel().tolist())
                    body.add_geom(type=G.mjGEOM_MESH, meshname=name, **kw)

    def _contact_softness(self) -> dict[str, list[float]]:
        """``solref``/``solimp`` of every geom: the stiffest contacts the step allows
        (MuJoCo's time constant of at least two steps, impedance 0.95-0.99)."""
        tc = self.params.contact_timeconst or 2.0 * self.params.timestep
        return {"solref": [tc, 1.0], "solimp": [0.95, 0.99, 0.001, 0.5, 2.0]}

    # -- loading --------------------------------------------------------------------

    def load_object(self, spec: ObjectSpec) -> int:
        _, geom, pose = self._object_geometry(spec)
        _ = self.model
        link = geom.links[geom.root]
        bid = self._next_id
        name = f"b{bid}"
        body = self._spec.worldbody.add_body(name=name)
        body.add_freejoint(name=f"{name}_free")
        self._add_shapes(body, link.collisions, name,
                         [spec.friction, self.params.torsional_friction, 0.0], _WORLD_BITS,
                         _OBJECT_PRIORITY)
        Vc = np.concatenate([m[0] for m in link_meshes(geom, collision=True).values()])
        _, inertia = hull_inertia(Vc, spec.mass)
        body.mass = spec.mass
        body.ipos = list(link.com)
        body.inertia = inertia.tolist()
        body.explicitinertial = True
        self._new_body("object", [name], {name: link_meshes(geom)[geom.root]})
        self._objects.append(bid)
        self._compile_new(bid)
        self.set_object_pose(bid, pose)
        return bid

    def _add_hand(self, urdf_path: str, joint_names: list[str] | None, geom: Any,
                  pose: np.ndarray) -> HandHandle:
        _ = self.model
        p = self.params
        bid = self._next_id
        prefix = f"h{bid}"
        inertials = link_inertials(urdf_path)
        children: dict[str, list[Any]] = {}
        for j in geom.joints:
            children.setdefault(j.parent, []).append(j)
        names: dict[str, str] = {}  # link -> MuJoCo body name
        friction = [1.0, p.torsional_friction, 0.0]

        def build(parent_body: Any, link: str, joint: Any) -> None:
            bname = f"{prefix}/{link}"
            names[link] = bname
            if joint is None:
                body = parent_body.add_body(name=bname, pos=pose[:3].tolist(),
                                            quat=_wxyz(pose[3:]))
                body.add_freejoint(name=f"{prefix}_free")
            else:
                o = from_matrix(joint.origin)
                body = parent_body.add_body(name=bname, pos=o[:3].tolist(), quat=_wxyz(o[3:]))
                if joint.type in ("revolute", "prismatic", "continuous"):
                    t = (mujoco.mjtJoint.mjJNT_SLIDE if joint.type == "prismatic"
                         else mujoco.mjtJoint.mjJNT_HINGE)
                    limited = (joint.type != "continuous" and math.isfinite(joint.lower)
                               and math.isfinite(joint.upper))
                    jt = body.add_joint(name=f"{prefix}/{joint.name}", type=t,
                                        axis=np.asarray(joint.axis, float).tolist())
                    if limited:
                        jt.range = [float(joint.lower), float(joint.upper)]
                        jt.limited = mujoco.mjtLimited.mjLIMITED_TRUE
                    else:
                        jt.limited = mujoco.mjtLimited.mjLIMITED_FALSE
                    jt.armature = float(armature[joint.name])
            mass, com, inertia = inertials.get(link, (0.0, np.zeros(3), np.zeros((3, 3))))
            if mass > 0:
                body.mass = mass
                body.ipos = np.asarray(com, float).tolist()
                if _rigid_inertia(mass, inertia):
                    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                        inertia[0, 1], inertia[0, 2], inertia[1, 2]]
                else:  # a point-like placeholder: a small sphere of that mass
                    body.inertia = [mass * 1e-4] * 3
            else:
                body.mass = 1e-4
                body.inertia = [1e-9] * 3
            body.explicitinertial = True
            self._add_shapes(body, geom.links[link].collisions, bname.replace("/", "_"),
                             friction, _HAND_BITS)
            for cj in children.get(link, []):
                build(body, cj.child, cj)

        movable = {j.name for j in geom.movable_joints}
        order, lower, upper, eff, vel = self._hand_joints(geom, urdf_path, joint_names,
                                                          movable, p.default_effort)
        held = [j.name for j in geom.movable_joints if j.name not in order]
        info = {j.name: j for j in geom.movable_joints}
        all_joints = order + held
        effort = np.r_[eff, np.full(len(held), p.default_effort)]
        # joints a closed loop moves (URDFHand.passive_joints): their servos exert nothing
        effort[[k for k, n in enumerate(all_joints) if n in self._passive]] = 0.0
        vmax = np.r_[vel, np.zeros(len(held))]
        # a servo's velocity error at full effort: at most its velocity limit, so a blocked
        # joint commanded at that limit presses with its whole effort
        band = np.where(vmax > 0, np.minimum(p.servo_band, vmax), p.servo_band)
        # the servo's reflected inertia (a motor's rotor): at its effort limit a servo
        # changes the joint's velocity by at most its band per step, so a saturated servo
        # cannot overshoot its command (a light phalanx under a full effort would gain
        # metres per second in one step and chatter around it)
        armature = dict(zip(all_joints, effort * p.timestep / band, strict=True))
        build(self._spec.worldbody, geom.root, None)
        for jn, e, bd in zip(all_joints, effort, band, strict=True):
            a = self._spec.add_actuator(name=f"{prefix}/servo/{jn}",
                                        trntype=mujoco.mjtTrn.mjTRN_JOINT,
                                        target=f"{prefix}/{jn}")
            a.set_to_velocity(kv=float(e / bd))
            if e > 0:  # a passive joint's (effort 0) stays at kv = 0: it exerts nothing
                a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
                a.forcerange = [-float(e), float(e)]
        f = p.hand_max_force
        for k in range(6):  # the root's six DoF: world translation, body-frame rotation
            a = self._spec.add_actuator(name=f"{prefix}/root/{k}",
                                        trntype=mujoco.mjtTrn.mjTRN_JOINT,
                                        target=f"{prefix}_free")
            g = [0.0] * 6
            g[k] = 1.0
            a.gear = g
            a.set_to_velocity(kv=f / p.hand_band if k < 3 else f / 10.0 / (4 * p.hand_band))
            a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            a.forcerange = [-f, f] if k < 3 else [-f / 10.0, f / 10.0]
        for mp in self._mimic:  # rigid transmissions: q_follower = m q_leader + offset
            eq = self._spec.add_equality()
            eq.name = f"{prefix}/mimic/{mp.follower}"
            eq.type = mujoco.mjtEq.mjEQ_JOINT
            eq.name1, eq.name2 = f"{prefix}/{mp.follower}", f"{prefix}/{mp.leader}"
            data = np.zeros(len(eq.data))
            data[:2] = [mp.offset, mp.multiplier]
            eq.data = data
            eq.solref = [2.0 * p.timestep, 1.0]
        for pin in self._loops:  # closed loops the URDF's tree leaves open
            eq = self._spec.add_equality()
            eq.name = f"{prefix}/loop/{pin.link_a}/{pin.link_b}"
            eq.type = mujoco.mjtEq.mjEQ_CONNECT
            eq.objtype = mujoco.mjtObj.mjOBJ_BODY
            eq.name1, eq.name2 = names[pin.link_a], names[pin.link_b]
            data = np.zeros(len(eq.data))
            data[:6] = [*pin.point_a, *pin.point_b]  # body frames are the link frames
            eq.data = data
            eq.solref = [2.0 * p.timestep, 1.0]
        meshes = {names[k]: v for k, v in link_meshes(geom).items()}
        root_name = names[geom.root]
        body_names = [root_name] + [n for n in names.values() if n != root_name]
        self._new_body("hand", body_names, meshes)
        self._hand_info = {"prefix": prefix, "joints": all_joints, "n": len(order),
                           "vel": vmax, "band": band}
        self._hand = HandHandle(bid, tuple(order), lower, upper, eff)
        self._compile_new(bid)
        q0 = np.clip(np.zeros(len(order)), lower, upper)
        held_q = np.array([np.clip(0.0, info[n].lower, info[n].upper) for n in held])
        self._hand_info["held_q"] = held_q
        self._hand_target = pose
        self.set_hand_pose(pose)
        self.set_hand_configuration(q0)
        return self._hand

    def _index_hand(self) -> None:
        """MuJoCo addresses of the hand's joints and servos (after a compile)."""
        m, hi = self._model, self._hand_info
        pre = hi["prefix"]
        jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{pre}/{n}") for n in hi["joints"]]
        hi["qadr"] = m.jnt_qposadr[jid]
        hi["dadr"] = m.jnt_dofadr[jid]
        hi["act"] = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR,
                                                f"{pre}/servo/{n}") for n in hi["joints"]],
                             dtype=int)
        hi["root_act"] = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR,
                                                     f"{pre}/root/{k}") for k in range(6)],
                                  dtype=int)
        free = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{pre}_free")
        hi["root_q"] = int(m.jnt_qposadr[free])
        hi["root_d"] = int(m.jnt_dofadr[free])
        hi["effort"] = np.array(m.actuator_forcerange[hi["act"], 1], dtype=float)
        # the root's servo inertia (see the joints' armature in _add_hand)
        p = self.params
        f, band = p.hand_max_force, p.hand_band
        m.dof_armature[hi["root_d"]:hi["root_d"] + 3] = f * p.timestep / band
        m.dof_armature[hi["root_d"] + 3:hi["root_d"] + 6] = f / 10.0 * p.timestep / (4 * band)

    # -- hand -----------------------------------------------------------------------

    def set_hand_configuration(self, q: Any) -> None:
        self._need_hand()
        a = self._q(q)
        hi, d = self._hand_info, self.data
        full = np.r_[a, hi.get("held_q", np.zeros(0))]
        d.qpos[hi["qadr"]] = full
        d.qvel[hi["dadr"]] = 0.0
        self._apply_q_target(a)
        mujoco.mj_kinematics(self._model, d)

    def _apply_q_target(self, q: np.ndarray) -> None:
        self._q_target = q.copy()

    def set_hand_pose(self, pose: Any) -> None:
        self._need_hand()
        p = finite_pose(pose, "hand pose")
        hi, d = self._hand_info, self.data
        d.qpos[hi["root_q"]:hi["root_q"] + 7] = np.r_[p[:3], _wxyz(p[3:])]
        d.qvel[hi["root_d"]:hi["root_d"] + 6] = 0.0
        self._hand_target = p
        mujoco.mj_kinematics(self._model, d)

    def _drive_hand_to(self, pose: np.ndarray) -> None:
        pass  # the target (self._hand_target, set by set_hand_target) is read in step()

    def get_hand_pose(self) -> np.ndarray:
        self._need_hand()
        q = self.data.qpos[self._hand_info["root_q"]:self._hand_info["root_q"] + 7]
        return _pose_of(q[:3], q[3:])

    def get_hand_configuration(self) -> np.ndarray:
        self._need_hand()
        hi = self._hand_info
        return np.array(self.data.qpos[hi["qadr"][:hi["n"]]], dtype=float)

    def _servo(self) -> None:
        """The hand's servo commands for the next step (see the module docstring)."""
        hi, d, m, p = self._hand_info, self._data, self._model, self.params
        g = p.servo_gain
        # root: world-frame translation, body-frame rotation (the free joint's DoF)
        q = d.qpos[hi["root_q"]:hi["root_q"] + 7]
        T = self._hand_target
        R = Rotation.from_quat(_xyzw(q[3:]))
        w = (Rotation.from_quat(T[3:]) * R.inv()).as_rotvec()
        d.ctrl[hi["root_act"]] = np.r_[g * (T[:3] - q[:3]), R.inv().apply(g * w)]
        # joints
        qj = d.qpos[hi["qadr"]]
        target = np.r_[self._coupled_targets(self._q_target), hi["held_q"]]
        if self._tendon is not None:
            td = self._tendon
            t_q, force = td.servo(qj[td.index], self._q_target[td.index])
            target = target.copy()
            target[td.index] = t_q
            lim = hi["effort"].copy()
            lim[td.index] = force
            m.actuator_forcerange[hi["act"], 0] = -lim
            m.actuator_forcerange[hi["act"], 1] = lim
        want = g * (target - qj)
        vmax = hi["vel"]
        want = np.where(vmax > 0, np.clip(want, -vmax, vmax), want)
        d.ctrl[hi["act"]] = want

    # -- objects --------------------------------------------------------------------

    def _free_adr(self, object_id: int) -> int:
        m = self.model
        body = self._bodies[object_id].index[0]
        return int(m.jnt_qposadr[m.body_jntadr[body]])

    def get_object_pose(self, object_id: int) -> np.ndarray:
        if object_id not in self._bodies:
            raise BackendError(f"no body with id {object_id}; loaded objects: {self._objects}")
        rec = self._bodies[object_id]
        if rec.kind == "object":
            a = self._free_adr(object_id)
            q = self.data.qpos[a:a + 7]
            return _pose_of(q[:3], q[3:])
        self._sync()
        i = rec.index[0]
        return _pose_of(self._data.xpos[i], self._data.xquat[i])

    def set_object_pose(self, object_id: int, pose: Any) -> None:
        if object_id not in self._objects:
            raise BackendError(f"no object with id {object_id}; loaded objects: {self._objects}")
        p = finite_pose(pose, "object pose")
        a = self._free_adr(object_id)
        d = self.data
        d.qpos[a:a + 7] = np.r_[p[:3], _wxyz(p[3:])]
        m = self._model
        dof = m.jnt_dofadr[m.body_jntadr[self._bodies[object_id].index[0]]]
        d.qvel[dof:dof + 6] = 0.0
        mujoco.mj_kinematics(m, d)

    def _sync(self) -> None:
        """Body poses of the present positions (``mj_step`` leaves them one step old)."""
        if self._stale:
            mujoco.mj_kinematics(self.model, self._data)
            self._stale = False

    def contacts(self, body_a: int, body_b: int | None = None) -> np.ndarray:
        m, d = self.model, self.data
        n = d.ncon
        if n == 0:
            return np.zeros((0, 5))
        con = d.contact
        owners = self._owner[m.geom_bodyid[np.asarray(con.geom[:n])]]
        a, b = owners[:, 0], owners[:, 1]
        keep = ((a == body_a) | (b == body_a)) & (a != b) & (np.asarray(con.efc_address[:n]) >= 0)
        if body_b is not None:
            keep &= (a == body_b) | (b == body_b)
        rows = []
        f6 = np.zeros(6)
        for i in np.flatnonzero(keep):
            mujoco.mj_contactForce(m, d, int(i), f6)
            rows.append([*con.pos[i], max(0.0, -float(con.dist[i])), max(0.0, float(f6[0]))])
        return np.array(rows, dtype=float).reshape(-1, 5)

    def link_contacts(self, body_a: int, body_b: int) -> dict[str, float]:
        m, d = self.model, self.data
        n = d.ncon
        out: dict[str, float] = {}
        if n == 0:
            return out
        con = d.contact
        bodies = m.geom_bodyid[np.asarray(con.geom[:n])]  # (n, 2) MuJoCo body ids
        owners = self._owner[bodies]
        f6 = np.zeros(6)
        for i in range(n):
            if int(con.efc_address[i]) < 0:
                continue
            for side in (0, 1):
                if owners[i, side] == body_a and owners[i, 1 - side] == body_b:
                    name = m.body(int(bodies[i, side])).name
                    link = name.split("/", 1)[1] if "/" in name else name  # h{id}/link
                    mujoco.mj_contactForce(m, d, i, f6)
                    out[link] = out.get(link, 0.0) + max(0.0, float(f6[0]))
        return out

    def scene_meshes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        self._sync()
        d = self._data
        out = []
        for rec in self._bodies.values():
            for name, i in zip(rec.names, rec.index, strict=True):
                if name in rec.meshes:
                    V, F = rec.meshes[name]
                    out.append(transform_mesh(_pose_of(d.xpos[i], d.xquat[i]), V, F))
        return out

    # -- stepping and state ---------------------------------------------------------

    def step(self, n: int = 1) -> None:
        m, d = self.model, self.data
        for _ in range(int(n)):
            if self._hand is not None:
                self._servo()
            mujoco.mj_step(m, d)
        self._n_steps += int(n)
        self._stale = True
        bad = (d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
               + d.warning[mujoco.mjtWarning.mjWARN_BADQPOS].number
               + d.warning[mujoco.mjtWarning.mjWARN_BADQVEL].number)
        for bid in self._dynamic_bodies():
            pose = self.get_hand_pose() if bid == getattr(self._hand, "body", None) \
                else self.get_object_pose(bid)
            self._check_step(bid, pose if bad == 0 else np.full(7, np.nan))

    def get_state(self) -> MujocoState:
        m, d = self.model, self.data
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        buf = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, buf, spec)
        return MujocoState(buf, tuple(sorted(self._bodies)), *self._target_copies(),
                           self._n_steps)

    def set_state(self, state: MujocoState) -> None:
        if not isinstance(state, MujocoState):
            raise BackendError(f"set_state needs a state from get_state(); got {type(state)}")
        m, d = self.model, self.data
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        if (state.bodies != tuple(sorted(self._bodies))
                or state.physics.shape != (mujoco.mj_stateSize(m, spec),)):
            raise BackendError(
                "set_state: the snapshot was taken with other bodies in the scene (or before "
                "a reset); load the same objects and hand, then take a new snapshot"
            )
        mujoco.mj_setState(m, d, state.physics, spec)
        mujoco.mj_forward(m, d)
        self._stale = False
        self._restore_targets(state.hand_target, state.q_target, state.n_steps)

    # -- pusher ---------------------------------------------------------------------

    def _load_pusher(self, radius: float, height: float, pose: np.ndarray) -> int:
        _ = self.model
        bid = self._next_id
        name = f"b{bid}"
        body = self._spec.worldbody.add_body(name=name, mocap=True, pos=pose[:3].tolist(),
                                             quat=_wxyz(pose[3:]))
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[radius, height / 2, 0],
                      friction=[0.3, self.params.torsional_friction, 0.0], condim=4,
                      priority=_OBJECT_PRIORITY + 1, **self._contact_softness(),
                      contype=_WORLD_BITS[0], conaffinity=_WORLD_BITS[1])
        self._new_body("pusher", [name], {name: cylinder_mesh(radius, height)})
        self._pushers[bid] = name
        self._compile_new(bid)
        self._move_pusher(bid, pose)
        return bid

    def _mocap(self, pusher: int) -> int:
        return int(self._model.body_mocapid[self._bodies[pusher].index[0]])

    def _move_pusher(self, pusher: int, pose: np.ndarray) -> None:
        k = self._mocap(pusher)
        self._data.mocap_pos[k] = pose[:3]
        self._data.mocap_quat[k] = _wxyz(pose[3:])

    def _pusher_pose(self, pusher: int) -> np.ndarray:
        k = self._mocap(pusher)
        return _pose_of(self._data.mocap_pos[k], self._data.mocap_quat[k])

    def _remove_body(self, body: int) -> None:
        rec = self._bodies.pop(body)
        self._pushers.pop(body, None)
        if self._hand is not None and body == self._hand.body:
            self._hand = None
            self._hand_info = {}
            self._hand_target = self._q_target = None
            prefix = f"h{body}/"
            for a in list(self._spec.actuators):
                if a.name.startswith(prefix):
                    self._spec.delete(a)
            for eq in list(self._spec.equalities):
                if eq.name.startswith(prefix):
                    self._spec.delete(eq)
        self._spec.delete(self._spec.body(rec.names[0]))
        for mesh in rec.assets:
            self._spec.delete(self._spec.mesh(mesh))
        if body in self._objects:
            self._objects.remove(body)
        self._compile()


@hookimpl
def mantra_register(registry):
    registry.add("backend", MujocoBackend)
