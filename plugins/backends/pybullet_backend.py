"""PyBullet simulation backend (DIRECT mode, no GUI), the engine of thesis section 5.6.

The hand root is a free body held by a JOINT_FIXED constraint to a moving world frame
(its kinematic target); finger joints use POSITION_CONTROL with the URDF effort as the
maximum force and the URDF velocity as the maximum speed. Poses returned are URDF link
frames (pybullet reports a base's centre-of-mass frame; the inertial offset is undone).

An arm carrying the hand (:meth:`PybulletBackend.mount_hand_on_arm`) is a fixed-base body
whose joints use POSITION_CONTROL at their URDF effort limits; the hand root
is then held by a JOINT_FIXED constraint to the arm's flange instead of the world target,
and arm and hand do not collide with each other (they touch at the mount).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field, field_validator
from scipy.spatial.transform import Rotation

from mantra import hookimpl
from mantra.errors import BackendError, ValidationError
from mantra.geometry.se3 import compose, inverse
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
    table_mesh,
    transform_mesh,
)
from mantra.plugins.backends.quiet_import import import_pybullet

pb = import_pybullet()

#: force (N) a loop pin may apply (:attr:`mantra.interfaces.hand.URDFHand.loop_closures`):
#: a pin of the mechanism, it must not give before its links do
LOOP_MAX_FORCE = 1e5


@dataclass
class _Body:
    """What the backend remembers of a body: its meshes and the COM offset."""

    meshes: dict[int, tuple[np.ndarray, np.ndarray]]  # link index (-1 base) -> mesh in link frame
    com_in_link: np.ndarray  # pose (7,) of the base inertial frame in the base link frame


@dataclass
class _Arm:
    """The arm carrying the hand: body, joint indices, flange constraint."""

    body: int
    joints: list[int]
    effort: np.ndarray
    velocity: np.ndarray
    constraint: int


@dataclass
class PybulletState:
    """Snapshot: pybullet's in-memory state id plus what the backend drives."""

    engine_state: int
    bodies: tuple[int, ...]
    hand_target: np.ndarray | None
    q_target: np.ndarray | None
    n_steps: int


class PybulletBackend(SimulationBackend):
    """PyBullet physics in DIRECT mode.

    Parameters
    ----------
    timestep : float, default 1/240
        Fixed simulation step (s).
    solver_iterations : int, default 100
    gravity : float, default -9.81
    hand_max_force : float, default 300.0
        Force (N) of the constraint pulling the hand root to its target.
    default_effort : float, default 50.0
        Joint force/torque limit used when the URDF gives none.
    table_half_extent : float, default 0.5
        Half side (m) of the square table; its top is ``z = 0``.
    mimic_drive : {"hand", "rigid", "servo"}, default "hand"
        The hand's URDF mimic joints (see :class:`SimulationParams`): ``"rigid"`` adds one
        gear constraint per mimic relation (``q_leader - q_follower / m = -offset / m``,
        position error corrected at ERP 0.2), as strong as 10x the pair's larger effort;
        the followers keep their own servos to the coupled targets as well, so a parallel
        gripper's jaws each still press with their declared force.
    friction_anchor : {"hold", "always", "off"}, default "hold"
        Bullet's friction anchors (its positional friction drift correction) on the
        object and the hand's links. Bullet solves friction on velocities, so without them
        a held object creeps through a grip far inside its friction cone: the Robotiq
        2F-85's pads (20 N each, friction 0.8) let a 100-250 g flat object sink 12-16 mm
        during the lift and the 2 s hold, at about 4 mm/s. Anchors also resist the sliding
        a closing hand and a pushed box need (from loading, ``"always"``, the DLR/HIT II's
        recorded box grasp never rises and the push world's box turns 3.6 degrees on a
        centred push), so ``"hold"`` anchors from :meth:`grip_settled` on, when the lift
        starts. ``results/friction_anchor/`` replays committed grasps with each; every
        store made before this default ran with ``"off"``.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("pybullet", "pybullet_data")

    name: ClassVar[str] = "pybullet"

    class Params(SimulationParams):
        solver_iterations: int = Field(100, ge=1)
        friction_anchor: Literal["off", "hold", "always"] = Field(
            "hold", description="Bullet's friction anchors (positional friction drift "
            "correction) on the objects and the hand's links: 'hold' from the moment the "
            "grip has settled (before the lift), 'always' from loading, 'off' never (see the "
            "class docstring)")
        torsional_friction: float = Field(
            0.001, ge=0, description="Bullet's spinning friction (m) of the objects: the "
            "torsional friction of their contacts with the hand and the table, combined "
            "with the other body's friction (1.0 for the hand's links and the table). "
            "0.001 m, mantra's first choice, is a hard point contact; a soft fingertip's "
            "patch resists more (MuJoCo's default torsional friction is 0.005 m)")

        @field_validator("friction_anchor", mode="before")
        @classmethod
        def _anchor_bool(cls, v: Any) -> Any:  # 4b41f99 took a bool: true meant 'always'
            return {True: "always", False: "off"}.get(v, v) if isinstance(v, bool) else v

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._cid: int | None = None
        self._bodies: dict[int, _Body] = {}
        self._table = -1
        self._hand: HandHandle | None = None
        self._hand_joint_idx: list[int] = []
        self._hand_constraint = -1
        self._hand_target: np.ndarray | None = None
        self._q_target: np.ndarray | None = None
        self._vel_limits = np.zeros(0)
        self._pushers: dict[int, int] = {}
        self._n_steps = 0
        self._saved: list[int] = []
        self._arm: _Arm | None = None
        self._linkage: list[int] = []  # the hand's mimic gears and loop pins

    # -- engine lifetime ------------------------------------------------------------

    def _anchor_friction(self, bodies: list[int]) -> None:
        c = self.client
        for body in bodies:
            for j in range(-1, pb.getNumJoints(body, physicsClientId=c)):
                pb.changeDynamics(body, j, frictionAnchor=1, physicsClientId=c)

    def grip_settled(self, object_id: int) -> None:
        if self.params.friction_anchor == "hold":
            hand = [self._hand.body] if self._hand is not None else []
            self._anchor_friction([object_id, *hand])

    @property
    def client(self) -> int:
        if self._cid is None:
            self._cid = pb.connect(pb.DIRECT)
            self.reset()
        return self._cid

    def close(self) -> None:
        if self._cid is not None:
            pb.disconnect(self._cid)
            self._cid = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown
            pass

    def reset(self) -> None:
        c = self.client if self._cid is not None else None
        if c is None:
            self._cid = pb.connect(pb.DIRECT)
            c = self._cid
        for sid in self._saved:  # free the snapshots of the old scene
            try:
                pb.removeState(sid, physicsClientId=c)
            except pb.error:
                pass
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0, 0, self.params.gravity, physicsClientId=c)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.params.timestep, numSolverIterations=self.params.solver_iterations,
            deterministicOverlappingPairs=1, physicsClientId=c,
        )
        self._bodies.clear()
        self._objects = []
        self._hand = None
        self._hand_constraint = -1
        self._linkage = []
        self._hand_target = self._q_target = None
        self._pushers.clear()
        self._n_steps = 0
        self._saved = []
        self._arm = None
        h = self.params.table_half_extent
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[h, h, 0.025], physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[h, h, 0.025], physicsClientId=c)
        self._table = pb.createMultiBody(0, col, vis, [0, 0, -0.025], physicsClientId=c)
        pb.changeDynamics(self._table, -1, lateralFriction=1.0, physicsClientId=c)
        V, F = table_mesh(h)  # top at z = 0 in the world; the body origin is 2.5 cm lower
        self._bodies[self._table] = _Body({-1: (V + [0.0, 0.0, 0.025], F)},
                                          np.array([0, 0, 0.0, 0, 0, 0, 1]))

    # -- properties -----------------------------------------------------------------

    @property
    def table_id(self) -> int:
        _ = self.client
        return self._table


    # -- loading --------------------------------------------------------------------

    def _com_in_link(self, body: int) -> np.ndarray:
        info = pb.getDynamicsInfo(body, -1, physicsClientId=self.client)
        return np.r_[info[3], info[4]]

    def _load_urdf(self, path: Path, pose: np.ndarray, scale: float, fixed: bool = False) -> int:
        try:
            body = pb.loadURDF(
                str(path), pose[:3].tolist(), pose[3:].tolist(), useFixedBase=fixed,
                globalScaling=scale, flags=pb.URDF_USE_INERTIA_FROM_FILE,
                physicsClientId=self.client,
            )
        except pb.error as exc:
            raise BackendError(f"pybullet could not load {str(path)!r}: {exc}") from None
        return body

    def load_object(self, spec: ObjectSpec) -> int:
        path, geom, pose = self._object_geometry(spec)
        meshes = link_meshes(geom)
        body = self._load_urdf(path, np.array([0, 0, 0.0, 0, 0, 0, 1]), spec.scale)
        Vc = np.concatenate([m[0] for m in link_meshes(geom, collision=True).values()])
        com, inertia = hull_inertia(Vc, spec.mass)
        pb.changeDynamics(body, -1, mass=spec.mass, lateralFriction=spec.friction,
                          localInertiaDiagonal=inertia.tolist(),
                          spinningFriction=self.params.torsional_friction,
                          rollingFriction=0.0, physicsClientId=self.client)
        if self.params.friction_anchor == "always":
            pb.changeDynamics(body, -1, frictionAnchor=1, physicsClientId=self.client)
        self._bodies[body] = _Body({-1: meshes[geom.root]}, self._com_in_link(body))
        self._objects.append(body)
        self.set_object_pose(body, pose)
        return body

    def _add_hand(self, urdf_path: str, joint_names: list[str] | None, geom: Any,
                  pose: np.ndarray) -> HandHandle:
        c = self.client
        body = self._load_urdf(Path(urdf_path), pose, 1.0)
        names = {pb.getJointInfo(body, j, physicsClientId=c)[1].decode(): j
                 for j in range(pb.getNumJoints(body, physicsClientId=c))}
        movable = {j.name for j in geom.movable_joints}
        order, lower, upper, eff, self._vel_limits = self._hand_joints(
            geom, urdf_path, joint_names, movable & set(names), self.params.default_effort)
        self._hand_joint_idx = [names[n] for n in order]
        link_index = {pb.getJointInfo(body, j, physicsClientId=c)[12].decode(): j
                      for j in range(pb.getNumJoints(body, physicsClientId=c))}
        link_index[geom.root] = -1
        meshes = {link_index[k]: v for k, v in link_meshes(geom).items()}
        self._bodies[body] = _Body(meshes, self._com_in_link(body))
        for j in range(pb.getNumJoints(body, physicsClientId=c)):  # no default velocity motors
            pb.setJointMotorControl2(body, j, pb.VELOCITY_CONTROL, force=0, physicsClientId=c)
            pb.changeDynamics(body, j, lateralFriction=1.0, physicsClientId=c)
        self._hand = HandHandle(body, tuple(order), lower, upper, eff)
        if self.params.friction_anchor == "always":
            self._anchor_friction([body])
        effort = dict(zip(order, eff, strict=True))
        self._linkage = []
        for mp in self._mimic:  # rigid transmissions (a belt, a linkage, a wire)
            gear = pb.createConstraint(body, names[mp.leader], body, names[mp.follower],
                                       pb.JOINT_GEAR, [1, 0, 0], [0, 0, 0], [0, 0, 0],
                                       physicsClientId=c)
            # PyBullet's gear keeps q_A + ratio q_B = relativePositionTarget (A the leader)
            strength = 10.0 * max(effort.get(mp.leader, self.params.default_effort),
                                  effort.get(mp.follower, self.params.default_effort))
            pb.changeConstraint(gear, gearRatio=-1.0 / mp.multiplier,
                                relativePositionTarget=-mp.offset / mp.multiplier,
                                maxForce=float(strength), erp=0.2, physicsClientId=c)
            self._linkage.append(gear)
        for pin in self._loops:  # closed loops the URDF's tree leaves open
            ends = []
            for link, point in ((pin.link_a, pin.point_a), (pin.link_b, pin.point_b)):
                j = link_index[link]
                d = pb.getDynamicsInfo(body, j, physicsClientId=c)  # frames are COM-relative
                ends.append((j, compose(inverse(np.r_[d[3], d[4]]), np.r_[point, 0, 0, 0, 1])))
            (ja, pa), (jb, pbb) = ends
            cid = pb.createConstraint(body, ja, body, jb, pb.JOINT_POINT2POINT, [0, 0, 0],
                                      pa[:3].tolist(), pbb[:3].tolist(), physicsClientId=c)
            pb.changeConstraint(cid, maxForce=LOOP_MAX_FORCE, physicsClientId=c)
            self._linkage.append(cid)
        link_in_com = inverse(self._bodies[body].com_in_link)
        self._hand_constraint = pb.createConstraint(
            body, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], link_in_com[:3].tolist(),
            pose[:3].tolist(), link_in_com[3:].tolist(), pose[3:].tolist(), physicsClientId=c,
        )
        self._hand_target = pose
        self.set_hand_configuration(np.clip(np.zeros(len(order)), self._hand.lower,
                                            self._hand.upper))
        self.set_hand_target(pose, self._q_target)
        return self._hand

    # -- hand -----------------------------------------------------------------------

    def set_hand_configuration(self, q: Any) -> None:
        h = self._need_hand()
        a = self._q(q)
        for j, v in zip(self._hand_joint_idx, a, strict=True):
            pb.resetJointState(h.body, j, float(v), 0.0, physicsClientId=self.client)
        self._apply_q_target(a)

    def _apply_q_target(self, q: np.ndarray) -> None:
        h = self._need_hand()
        c = self.client
        tendon = set() if self._tendon is None else set(self._tendon.index.tolist())
        servo = self._coupled_targets(q)
        for k, j in enumerate(self._hand_joint_idx):
            if k in tendon:  # torque-driven by the tendon in step()
                continue
            if h.joint_names[k] in self._passive:  # moved by a closed loop only
                continue
            kw = {"maxVelocity": float(self._vel_limits[k])} if self._vel_limits[k] > 0 else {}
            pb.setJointMotorControl2(h.body, j, pb.POSITION_CONTROL,
                                     targetPosition=float(servo[k]), force=float(h.effort[k]),
                                     physicsClientId=c, **kw)
        self._q_target = q.copy()

    def set_hand_pose(self, pose: Any) -> None:
        h = self._need_hand()
        if self._arm is not None:
            raise BackendError("the hand is mounted on the arm: move the arm "
                               "(set_arm_target), not the hand")
        p = finite_pose(pose, "hand pose")
        self._reset_base(h.body, p)
        self._move_constraint(self._hand_constraint, p, self.params.hand_max_force)
        self._hand_target = p

    def _drive_hand_to(self, pose: np.ndarray) -> None:
        if self._arm is not None:
            return  # the hand goes where the arm takes it
        self._move_constraint(self._hand_constraint, pose, self.params.hand_max_force)

    # -- an arm carrying the hand ---------------------------------------------------

    def mount_hand_on_arm(self, urdf_path: str, base_pose: Any, flange_link: str,
                          mount: Any, joint_names: list[str], q: Any) -> int:
        h = self._need_hand()
        c = self.client
        if self._arm is not None:
            raise BackendError("an arm is already mounted; reset() the scene first")
        base = finite_pose(base_pose, "arm base pose")
        m = finite_pose(mount, "hand mount pose")
        body = self._load_urdf(Path(urdf_path), base, 1.0, fixed=True)
        info = [pb.getJointInfo(body, j, physicsClientId=c)
                for j in range(pb.getNumJoints(body, physicsClientId=c))]
        by_joint = {i[1].decode(): i for i in info}
        by_link = {i[12].decode(): i[0] for i in info}
        missing = [n for n in joint_names if n not in by_joint]
        if missing or flange_link not in by_link:
            raise BackendError(f"arm {urdf_path!r} has no joints {missing} or no link "
                               f"{flange_link!r}; joints: {sorted(by_joint)}")
        joints = [by_joint[n][0] for n in joint_names]
        qa = np.asarray(q, dtype=float).reshape(-1)
        if qa.shape != (len(joints),) or not np.all(np.isfinite(qa)):
            raise BackendError(f"arm configuration must be {len(joints)} finite values; "
                               f"got {np.asarray(q).tolist()}")
        effort = np.array([by_joint[n][10] if by_joint[n][10] > 0 else 300.0
                           for n in joint_names])
        velocity = np.array([by_joint[n][11] if by_joint[n][11] > 0 else 1.5
                             for n in joint_names])
        for j, v in zip(joints, qa, strict=True):
            pb.resetJointState(body, j, float(v), 0.0, physicsClientId=c)
        for j in range(len(info)):
            pb.changeDynamics(body, j, lateralFriction=1.0, physicsClientId=c)
        # links past the flange (the panda's own gripper) are not part of the arm
        flange = by_link[flange_link]
        chain = {flange}
        k = flange
        while k >= 0:
            k = info[k][16]  # parent index
            chain.add(k)
        for j in range(len(info)):
            if j not in chain:
                pb.setCollisionFilterGroupMask(body, j, 0, 0, physicsClientId=c)
                pb.changeVisualShape(body, j, rgbaColor=[0, 0, 0, 0], physicsClientId=c)
        for la in range(-1, len(info)):  # arm and hand meet at the mount
            for lh in range(-1, pb.getNumJoints(h.body, physicsClientId=c)):
                pb.setCollisionFilterPair(body, h.body, la, lh, 0, physicsClientId=c)
        flange_pose = self._link_pose(body, flange)
        wrist = compose(flange_pose, m)
        self._reset_base(h.body, wrist)
        if self._hand_constraint >= 0:
            pb.removeConstraint(self._hand_constraint, physicsClientId=c)
            self._hand_constraint = -1
        st = pb.getDynamicsInfo(body, flange, physicsClientId=c)
        # constraint frames are relative to the links' centre-of-mass frames
        parent = compose(inverse(np.r_[st[3], st[4]]), m)
        child = inverse(self._bodies[h.body].com_in_link)
        cid = pb.createConstraint(body, flange, h.body, -1, pb.JOINT_FIXED, [0, 0, 0],
                                  parent[:3].tolist(), child[:3].tolist(),
                                  parent[3:].tolist(), child[3:].tolist(), physicsClientId=c)
        pb.changeConstraint(cid, maxForce=10.0 * self.params.hand_max_force,
                            physicsClientId=c)
        self._bodies[body] = _Body({}, self._com_in_link(body))
        self._arm = _Arm(body, joints, effort, velocity, cid)
        self._hand_target = wrist
        self.set_arm_target(qa)
        return body

    def set_arm_target(self, q: Any) -> None:
        a = self._arm
        if a is None:
            raise BackendError("no arm mounted: call mount_hand_on_arm first")
        qa = np.asarray(q, dtype=float).reshape(-1)
        if qa.shape != (len(a.joints),) or not np.all(np.isfinite(qa)):
            raise ValidationError(f"arm targets must be {len(a.joints)} finite values; got "
                                  f"{np.asarray(q).tolist()}")
        pb.setJointMotorControlArray(a.body, a.joints, pb.POSITION_CONTROL,
                                     targetPositions=qa.tolist(), forces=a.effort.tolist(),
                                     physicsClientId=self.client)

    def get_arm_configuration(self) -> np.ndarray:
        a = self._arm
        if a is None:
            raise BackendError("no arm mounted: call mount_hand_on_arm first")
        st = pb.getJointStates(a.body, a.joints, physicsClientId=self.client)
        return np.array([x[0] for x in st])

    @property
    def arm_body(self) -> int | None:
        return None if self._arm is None else self._arm.body

    def _move_constraint(self, cid: int, p: np.ndarray, force: float) -> None:
        pb.changeConstraint(cid, p[:3].tolist(), p[3:].tolist(), maxForce=force,
                            physicsClientId=self.client)

    def get_hand_pose(self) -> np.ndarray:
        return self._link_pose(self._need_hand().body, -1)

    def get_hand_configuration(self) -> np.ndarray:
        h = self._need_hand()
        return np.array([pb.getJointState(h.body, j, physicsClientId=self.client)[0]
                         for j in self._hand_joint_idx])

    # -- objects --------------------------------------------------------------------

    def _link_pose(self, body: int, link: int) -> np.ndarray:
        c = self.client
        if link == -1:
            pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            return compose(np.r_[pos, orn], inverse(self._bodies[body].com_in_link))
        st = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=c)
        return np.r_[st[4], st[5]]

    def _reset_base(self, body: int, p: np.ndarray) -> None:
        com = compose(p, self._bodies[body].com_in_link)
        c = self.client
        pb.resetBasePositionAndOrientation(body, com[:3].tolist(), com[3:].tolist(),
                                          physicsClientId=c)
        pb.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=c)

    def get_object_pose(self, object_id: int) -> np.ndarray:
        if object_id not in self._bodies:
            raise BackendError(f"no body with id {object_id}; loaded objects: {self._objects}")
        return self._link_pose(object_id, -1)

    def set_object_pose(self, object_id: int, pose: Any) -> None:
        if object_id not in self._objects:
            raise BackendError(f"no object with id {object_id}; loaded objects: {self._objects}")
        self._reset_base(object_id, finite_pose(pose, "object pose"))

    def contacts(self, body_a: int, body_b: int | None = None) -> np.ndarray:
        kw = {} if body_b is None else {"bodyB": body_b}
        pts = pb.getContactPoints(bodyA=body_a, physicsClientId=self.client, **kw)
        if not pts:
            return np.zeros((0, 5))
        return np.array([[*p[5], max(0.0, -p[8]), p[9]] for p in pts])

    def link_contacts(self, body_a: int, body_b: int) -> dict[str, float]:
        c = self.client
        force: dict[int, float] = {}
        for p in pb.getContactPoints(bodyA=body_a, bodyB=body_b, physicsClientId=c):
            force[p[3]] = force.get(p[3], 0.0) + float(p[9])
        # one name lookup per touching link, not per contact point
        return {(pb.getBodyInfo(body_a, physicsClientId=c)[0] if link < 0 else
                 pb.getJointInfo(body_a, link, physicsClientId=c)[12]).decode(): f
                for link, f in force.items()}

    def scene_meshes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        _ = self.client
        out = []
        for body, rec in self._bodies.items():
            for link, (V, F) in rec.meshes.items():
                out.append(transform_mesh(self._link_pose(body, link), V, F))
        return out

    def render_depth(self, K: np.ndarray, width: int, height: int, pose: Any, near: float,
                     far: float) -> np.ndarray:
        """Depth image with PyBullet's TINY renderer (see the interface's docstring)."""
        T = finite_pose(pose, "camera pose")
        R = Rotation.from_quat(T[3:]).as_matrix()
        # OpenGL view matrix: camera looks along -z with y up (OpenCV y, z flipped)
        Rgl = R @ np.diag([1.0, -1.0, -1.0])
        view = np.eye(4)
        view[:3, :3] = Rgl.T
        view[:3, 3] = -Rgl.T @ T[:3]
        n, f, w, h = near, far, width, height
        proj = np.array([
            [2 * K[0, 0] / w, 0, 1 - 2 * (K[0, 2] + 0.5) / w, 0],
            [0, 2 * K[1, 1] / h, 2 * (K[1, 2] + 0.5) / h - 1, 0],
            [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)],
            [0, 0, -1, 0],
        ])
        img = pb.getCameraImage(w, h, viewMatrix=view.T.ravel().tolist(),
                                projectionMatrix=proj.T.ravel().tolist(),
                                renderer=pb.ER_TINY_RENDERER, physicsClientId=self.client)
        buf = np.asarray(img[3], dtype=float).reshape(h, w)
        z = f * n / (f - (f - n) * buf)
        z[buf >= 1.0] = np.nan
        return z

    # -- stepping and state ---------------------------------------------------------

    def _drive_tendon(self) -> None:
        """Apply the tendon's joint torques (``interfaces.tendon``) for the next step."""
        h, td, c = self._need_hand(), self._tendon, self.client
        idx = [self._hand_joint_idx[k] for k in td.index]
        st = pb.getJointStates(h.body, idx, physicsClientId=c)
        q = np.array([s[0] for s in st])
        target, force = td.servo(q, self._q_target[td.index])
        pb.setJointMotorControlArray(h.body, idx, pb.POSITION_CONTROL,
                                     targetPositions=target.tolist(), forces=force.tolist(),
                                     physicsClientId=c)

    def step(self, n: int = 1) -> None:
        c = self.client
        for _ in range(int(n)):
            if self._tendon is not None and self._hand is not None:
                self._drive_tendon()
            pb.stepSimulation(physicsClientId=c)
        self._n_steps += int(n)
        for body in self._dynamic_bodies():
            pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            self._check_step(body, np.r_[pos, orn])

    def get_state(self) -> PybulletState:
        sid = pb.saveState(physicsClientId=self.client)
        self._saved.append(sid)
        return PybulletState(sid, tuple(sorted(self._bodies)), *self._target_copies(),
                             self._n_steps)

    def set_state(self, state: PybulletState) -> None:
        if not isinstance(state, PybulletState):
            raise BackendError(f"set_state needs a state from get_state(); got {type(state)}")
        if state.bodies != tuple(sorted(self._bodies)) or state.engine_state not in self._saved:
            raise BackendError(
                "set_state: the snapshot was taken with other bodies in the scene (or before "
                "a reset); load the same objects and hand, then take a new snapshot"
            )
        pb.restoreState(stateId=state.engine_state, physicsClientId=self.client)
        self._restore_targets(state.hand_target, state.q_target, state.n_steps)

    # -- pusher ---------------------------------------------------------------------

    def _load_pusher(self, radius: float, height: float, pose: np.ndarray) -> int:
        c = self.client
        col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=radius, height=height,
                                      physicsClientId=c)
        body = pb.createMultiBody(1.0, col, -1, pose[:3].tolist(), pose[3:].tolist(),
                                  physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=0.3, physicsClientId=c)
        cid = pb.createConstraint(body, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                  pose[:3].tolist(), physicsClientId=c)
        pb.changeConstraint(cid, pose[:3].tolist(), maxForce=500.0, physicsClientId=c)
        self._pushers[body] = cid
        self._bodies[body] = _Body({-1: cylinder_mesh(radius, height)},
                                   np.array([0, 0, 0.0, 0, 0, 0, 1]))
        return body

    def _move_pusher(self, pusher: int, pose: np.ndarray) -> None:
        pb.changeConstraint(self._pushers[pusher], pose[:3].tolist(), pose[3:].tolist(),
                            maxForce=500.0, physicsClientId=self.client)

    def _pusher_pose(self, pusher: int) -> np.ndarray:
        return self._link_pose(pusher, -1)

    def _remove_body(self, body: int) -> None:
        c = self.client
        if body in self._pushers:
            pb.removeConstraint(self._pushers.pop(body), physicsClientId=c)
        if self._hand is not None and body == self._hand.body:
            if self._arm is not None:
                pb.removeConstraint(self._arm.constraint, physicsClientId=c)
                self._arm.constraint = -1
            if self._hand_constraint >= 0:
                pb.removeConstraint(self._hand_constraint, physicsClientId=c)
            for gear in self._linkage:
                pb.removeConstraint(gear, physicsClientId=c)
            self._linkage = []
            self._hand = None
            self._hand_target = self._q_target = None
        pb.removeBody(body, physicsClientId=c)
        self._bodies.pop(body, None)
        self._saved = []  # snapshots no longer match the scene


@hookimpl
def mantra_register(registry):
    registry.add("backend", PybulletBackend)
