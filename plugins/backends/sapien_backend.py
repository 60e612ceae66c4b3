"""SAPIEN 3 simulation backend: PhysX on the CPU, no renderer.

SAPIEN's renderer needs Vulkan, which is not available on a headless machine, so
nothing visual is ever built: objects are assembled from their URDF collision shapes
with an actor builder, hands are loaded from a collision-only copy of their URDF, and the
depth camera renders mantra's own meshes (``scene_meshes``). The hand root is held by a
stiff 6-DoF PhysX drive to a world-frame target; finger joints are position drives with
the URDF effort as force limit and the URDF velocity as maximum joint velocity. State
snapshots use PhysX's own ``pack``/``unpack`` (exact).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from mantra.geometry.se3 import compose, from_matrix

with warnings.catch_warnings():  # headless: SAPIEN falls back to its own libvulkan, unused
    warnings.filterwarnings("ignore", message="Failed to find system libvulkan")
    import sapien
from pydantic import Field

from mantra import hookimpl
from mantra.errors import BackendError
from mantra.interfaces.backend import (
    HandHandle,
    ObjectSpec,
    SimulationBackend,
    SimulationParams,
    finite_pose,
)
from mantra.kinematics.urdf_geometry import (
    collision_only_urdf,
    cylinder_mesh,
    hull_inertia,
    link_meshes,
    obj_part_count,
    table_mesh,
    transform_mesh,
)

# SAPIEN cylinders lie along x; URDF cylinders along z: rotate +90 deg about y
_X_TO_Z = np.array([0.0, 0.0, 0.0, 0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)])


def _to_sapien(p: np.ndarray) -> sapien.Pose:
    return sapien.Pose(p=[float(x) for x in p[:3]],
                       q=[float(p[6]), float(p[3]), float(p[4]), float(p[5])])


def _from_sapien(pose: sapien.Pose) -> np.ndarray:
    w, x, y, z = (float(v) for v in pose.q)
    return np.array([*(float(v) for v in pose.p), x, y, z, w])


def _matrix_pose(T: np.ndarray) -> np.ndarray:
    return from_matrix(T)


@dataclass
class _Body:
    entities: list[Any]  # sapien entities (one per link)
    components: list[Any]  # their physx rigid components
    meshes: dict[int, tuple[np.ndarray, np.ndarray]]  # index in entities -> mesh (link frame)


@dataclass
class SapienState:
    """Snapshot: PhysX packed state plus the backend's drive targets."""

    packed: bytes
    bodies: tuple[int, ...]
    hand_target: np.ndarray | None
    q_target: np.ndarray | None
    pusher_targets: dict[int, np.ndarray]
    n_steps: int


class SapienBackend(SimulationBackend):
    """SAPIEN 3 (PhysX 5, CPU) physics.

    Parameters
    ----------
    timestep : float, default 1/240
    solver_position_iterations : int, default 30
    gravity : float, default -9.81
    hand_max_force : float, default 300.0
        Force limit (N) of the drive pulling the hand root to its target.
    hand_stiffness : float, default 20000.0
        Linear stiffness (N/m) of that drive (angular: 1/40 of it, in N m / rad).
    joint_stiffness : float, default 2000.0
        Stiffness of the finger position drives (N/m or N m/rad).
    default_effort : float, default 50.0
        Joint force/torque limit used when the URDF gives none.
    table_half_extent : float, default 0.5
    mimic_drive : {"hand", "rigid", "servo"}, default "hand"
        The hand's URDF mimic joints (see :class:`SimulationParams`). PhysX joints in
        SAPIEN 3 have no gear for prismatic joints, so ``"rigid"`` ties each follower's
        drive, every step, to ``m q_leader + offset`` of the leader's actual position
        (plus any commanded difference), 10x as stiff and strong as its own drive: the
        leader's drive presses, the follower holds the coupling.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("sapien",)

    name: ClassVar[str] = "sapien"

    class Params(SimulationParams):
        solver_position_iterations: int = Field(30, ge=1)
        hand_stiffness: float = Field(20000.0, gt=0)
        joint_stiffness: float = Field(2000.0, gt=0)

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._scene: Any = None
        self._bodies: dict[int, _Body] = {}
        self._next_id = 0
        self._table = -1
        self._hand: HandHandle | None = None
        self._articulation: Any = None
        self._joints: list[Any] = []
        self._drive: Any = None
        self._hand_target: np.ndarray | None = None
        self._q_target: np.ndarray | None = None
        self._pushers: dict[int, np.ndarray] = {}
        self._recipes: dict[int, tuple[str, tuple]] = {}
        self._n_steps = 0

    # -- engine lifetime ------------------------------------------------------------

    @property
    def scene(self) -> Any:
        if self._scene is None:
            self.reset()
        return self._scene

    def reset(self) -> None:
        sapien.physx.set_scene_config(
            gravity=np.array([0, 0, self.params.gravity], dtype=np.float32),
            enable_enhanced_determinism=True,
        )
        self._scene = sapien.Scene([sapien.physx.PhysxCpuSystem()])
        self._scene.set_timestep(self.params.timestep)
        self._bodies.clear()
        self._next_id = 0
        self._objects = []
        self._hand = None
        self._articulation = self._drive = None
        self._joints = []
        self._mimic_drives: list[tuple[Any, ...]] = []
        self._hand_target = self._q_target = None
        self._pushers.clear()
        self._recipes = {}
        self._n_steps = 0
        h = self.params.table_half_extent
        b = self._scene.create_actor_builder()
        b.add_box_collision(pose=sapien.Pose([0, 0, -0.025]), half_size=[h, h, 0.025],
                            material=self._material(1.0))
        ent = b.build_static(name="table")
        self._table = self._add_body([ent], {0: table_mesh(h)})

    def close(self) -> None:
        self._scene = None

    def _material(self, friction: float) -> Any:
        return self._scene.create_physical_material(friction, friction, 0.0)

    def _add_body(self, entities: list[Any], meshes: dict[int, tuple[np.ndarray, np.ndarray]]) -> int:
        comps = [next(c for c in e.components
                      if isinstance(c, sapien.physx.PhysxRigidBaseComponent)) for e in entities]
        bid = self._next_id
        self._next_id += 1
        self._bodies[bid] = _Body(entities, comps, meshes)
        return bid

    # -- properties -----------------------------------------------------------------

    @property
    def table_id(self) -> int:
        _ = self.scene
        return self._table


    # -- loading --------------------------------------------------------------------

    def load_object(self, spec: ObjectSpec) -> int:
        _, geom, pose = self._object_geometry(spec)
        link = geom.links[geom.root]
        scene = self.scene
        b = scene.create_actor_builder()
        mat = self._material(spec.friction)
        for s in link.collisions:
            p = _matrix_pose(s.origin)
            if s.kind == "box":
                b.add_box_collision(pose=_to_sapien(p), half_size=[x / 2 for x in s.size],
                                    material=mat)
            elif s.kind == "sphere":
                b.add_sphere_collision(pose=_to_sapien(p), radius=s.radius, material=mat)
            elif s.kind == "cylinder":

                b.add_cylinder_collision(pose=_to_sapien(compose(p, _X_TO_Z)), radius=s.radius,
                                         half_length=s.length / 2, material=mat)
            elif obj_part_count(s.filename) > 1:  # one convex hull per part, as pybullet
                b.add_multiple_convex_collisions_from_file(
                    filename=s.filename, pose=_to_sapien(p), scale=list(s.scale), material=mat)
            else:
                b.add_convex_collision_from_file(filename=s.filename, pose=_to_sapien(p),
                                                 scale=list(s.scale), material=mat)
        Vc = np.concatenate([m[0] for m in link_meshes(geom, collision=True).values()])
        _, inertia = hull_inertia(Vc, spec.mass)
        b.set_mass_and_inertia(spec.mass, sapien.Pose(list(link.com)), inertia.tolist())
        b.set_initial_pose(_to_sapien(pose))
        ent = b.build(name=spec.id)
        bid = self._add_body([ent], {0: link_meshes(geom)[geom.root]})
        self._recipes[bid] = ("object", (spec,))
        # never sleep: a sleeping body ignores moved drive targets, and sleep flags are
        # not part of the packed state (restored runs would diverge)
        self._bodies[bid].components[0].set_sleep_threshold(0.0)
        self._objects.append(bid)
        return bid

    def _add_hand(self, urdf_path: str, joint_names: list[str] | None, geom: Any,
                  pose: np.ndarray) -> HandHandle:
        scene = self.scene
        loader = scene.create_urdf_loader()
        loader.fix_root_link = False
        loader.set_material(1.0, 1.0, 0.0)
        art = loader.load(str(collision_only_urdf(urdf_path)))
        if art is None:
            raise BackendError(f"SAPIEN could not load hand {urdf_path!r} as an articulation")
        art.set_root_pose(_to_sapien(pose))
        art.set_solver_position_iterations(self.params.solver_position_iterations)
        art.set_sleep_threshold(0.0)
        active = {j.name: j for j in art.get_active_joints()}
        order, lower, upper, eff, vel = self._hand_joints(
            geom, urdf_path, joint_names, active, self.params.default_effort)
        k = self.params.joint_stiffness
        self._joints = [active[n] for n in order]
        for j, e, v in zip(self._joints, eff, vel, strict=True):
            if j.name in self._passive:  # moved by a closed loop only: no motor
                j.set_drive_property(0.0, 0.0, 0.0, "force")
                continue
            j.set_drive_property(k, 0.1 * k ** 0.5 * 4, float(e), "force")
            if v > 0:
                j.set_max_velocity(float(v))
        active_index = {j.name: i for i, j in enumerate(art.get_active_joints())}
        if self._tendon is not None:  # the tendon's joints: the ligament as PhysX's
            td = self._tendon        # (implicit) drive spring, the tension in its target
            limit = float(np.abs(td.radius).max() * td.t_max + 10 * td.stiffness)
            for i in td.index:
                self._joints[i].set_drive_property(td.stiffness, 2 * (td.stiffness * 2e-5) ** 0.5,
                                                   limit, "force")
            self._tendon_dofs = np.array([active_index[order[i]] for i in td.index])
        # rigid mimic transmissions: (leader dof, follower joint, its limits, m, offset)
        self._mimic_drives = []
        followers = set()
        for mp in self._mimic:
            if mp.follower in self._passive:  # the loop carries it, not a transmission
                continue
            if mp.leader in active_index and mp.follower in active_index:
                fj = active[mp.follower]
                k_f = order.index(mp.follower) if mp.follower in order else -1
                e = float(eff[k_f]) if k_f >= 0 else self.params.default_effort
                fj.set_drive_property(10.0 * k, 0.4 * (10.0 * k) ** 0.5, 10.0 * e, "force")
                lim = fj.get_limit()[0] if len(fj.get_limit()) else (-np.inf, np.inf)
                self._mimic_drives.append((active_index[mp.leader], fj, float(lim[0]),
                                           float(lim[1]), mp.multiplier, mp.offset))
                followers.add(mp.follower)
        for j in art.get_active_joints():  # joints left out of q are held where they are
            if j.name not in order and j.name not in followers:
                passive = j.name in self._passive
                j.set_drive_property(0.0 if passive else k, 0.0 if passive else 0.4 * k ** 0.5,
                                     0.0 if passive else self.params.default_effort, "force")
        links = art.get_links()
        by_name = {lk.name: lk for lk in links}
        for pin in self._loops:  # closed loops the URDF's tree leaves open: a drive
            # between the two links whose three translations are locked (a spherical pin;
            # link poses are the URDF link frames, the mass frames are separate; the drive
            # is a component of link_b's entity and goes with the articulation)
            d = scene.create_drive(by_name[pin.link_a], sapien.Pose(list(pin.point_a)),
                                   by_name[pin.link_b], sapien.Pose(list(pin.point_b)))
            for ax in ("x", "y", "z"):
                getattr(d, f"set_limit_{ax}")(0.0, 0.0)
        for lk in links:  # no self-collision inside the hand
            for s in lk.get_collision_shapes():
                g = s.get_collision_groups()
                s.set_collision_groups([g[0], g[1], g[2] | (1 << 29), 0x6A4D])
        meshes_by_name = link_meshes(geom)
        meshes = {i: meshes_by_name[lk.name] for i, lk in enumerate(links)
                  if lk.name in meshes_by_name}
        bid = self._add_body([lk.entity for lk in links], meshes)
        self._recipes[bid] = ("hand", (self._hand_source, pose, joint_names))
        self._articulation = art
        root = art.get_root()
        self._drive = scene.create_drive(None, sapien.Pose(), root, sapien.Pose())
        ks, f = self.params.hand_stiffness, self.params.hand_max_force
        mass = sum(lk.get_mass() for lk in links)
        d = 2.0 * math.sqrt(ks * mass) * 1.5
        for ax in ("x", "y", "z"):
            getattr(self._drive, f"set_drive_property_{ax}")(ks, d, f, "force")
        self._drive.set_drive_property_slerp(ks / 40.0, d / 40.0, f / 10.0, "force")
        self._hand = HandHandle(bid, tuple(order), lower, upper, eff)
        self.set_hand_pose(pose)
        self.set_hand_configuration(np.clip(np.zeros(len(order)), self._hand.lower,
                                            self._hand.upper))
        return self._hand

    # -- hand -----------------------------------------------------------------------

    def _full_qpos(self, q: np.ndarray) -> np.ndarray:
        full = np.asarray(self._articulation.get_qpos(), dtype=float).copy()
        active = self._articulation.get_active_joints()
        index = {j.name: i for i, j in enumerate(active)}
        for j, v in zip(self._joints, q, strict=True):
            full[index[j.name]] = v
        return full

    def set_hand_configuration(self, q: Any) -> None:
        a = self._q(q)
        self._articulation.set_qpos(self._full_qpos(a).astype(np.float32))
        self._articulation.set_qvel(np.zeros(self._articulation.dof, dtype=np.float32))
        self._apply_q_target(a)

    def _apply_q_target(self, q: np.ndarray) -> None:
        tendon = set() if self._tendon is None else set(self._tendon.index.tolist())
        for k, (j, v) in enumerate(zip(self._joints, q, strict=True)):
            if k not in tendon:  # the tendon's joints are driven in step()
                j.set_drive_target(float(v))
        self._q_target = q.copy()

    def _drive_tendon(self) -> None:
        """Move the tendon joints' drive targets to ``q_open + r T / k`` for the present
        tension (``interfaces.tendon``): the drive spring is the ligament, so each joint
        gets ``r T - k (q - q_open)``."""
        td, art = self._tendon, self._articulation
        q = np.asarray(art.get_qpos(), dtype=float)[self._tendon_dofs]
        t = td.tension(q, self._q_target[td.index])
        for i, v in zip(td.index, td.q_open + td.radius * t / td.stiffness, strict=True):
            self._joints[i].set_drive_target(float(v))

    def _drive_mimic(self) -> None:
        """Each rigid mimic follower's drive target: ``m q_leader + offset`` of the
        leader's actual position (within the follower's limits)."""
        qpos = np.asarray(self._articulation.get_qpos(), dtype=float)
        for dof, fj, lo, hi, m, off in self._mimic_drives:
            fj.set_drive_target(float(np.clip(m * qpos[dof] + off, lo, hi)))

    def set_hand_pose(self, pose: Any) -> None:
        self._need_hand()
        p = finite_pose(pose, "hand pose")
        self._articulation.set_root_pose(_to_sapien(p))
        self._articulation.set_root_linear_velocity([0.0, 0.0, 0.0])
        self._articulation.set_root_angular_velocity([0.0, 0.0, 0.0])
        self._articulation.set_qvel(np.zeros(self._articulation.dof, dtype=np.float32))
        self._drive.set_drive_target(_to_sapien(p))
        self._hand_target = p

    def _drive_hand_to(self, pose: np.ndarray) -> None:
        self._drive.set_drive_target(_to_sapien(pose))

    def get_hand_pose(self) -> np.ndarray:
        self._need_hand()
        return _from_sapien(self._articulation.get_root_pose())

    def get_hand_configuration(self) -> np.ndarray:
        self._need_hand()
        qpos = np.asarray(self._articulation.get_qpos(), dtype=float)
        index = {j.name: i for i, j in enumerate(self._articulation.get_active_joints())}
        return np.array([qpos[index[j.name]] for j in self._joints])

    # -- objects --------------------------------------------------------------------

    def _body(self, body: int) -> _Body:
        if body not in self._bodies:
            raise BackendError(f"no body with id {body}; loaded objects: {self._objects}")
        return self._bodies[body]

    def get_object_pose(self, object_id: int) -> np.ndarray:
        return _from_sapien(self._body(object_id).entities[0].get_pose())

    def set_object_pose(self, object_id: int, pose: Any) -> None:
        if object_id not in self._objects:
            raise BackendError(f"no object with id {object_id}; loaded objects: {self._objects}")
        p = finite_pose(pose, "object pose")
        rec = self._bodies[object_id]
        rec.entities[0].set_pose(_to_sapien(p))
        c = rec.components[0]
        c.set_linear_velocity([0.0, 0.0, 0.0])
        c.set_angular_velocity([0.0, 0.0, 0.0])

    def _owner(self) -> dict[int, int]:
        return {id(c): bid for bid, rec in self._bodies.items() for c in rec.components}

    def contacts(self, body_a: int, body_b: int | None = None) -> np.ndarray:
        owner = self._owner()
        rows = []
        for con in self.scene.get_contacts():
            a, b = owner.get(id(con.bodies[0])), owner.get(id(con.bodies[1]))
            if body_a not in (a, b) or a == b:
                continue
            other = b if a == body_a else a
            if body_b is not None and other != body_b:
                continue
            for pt in con.points:
                if pt.separation > 1e-4:  # speculative contact, not touching yet
                    continue
                rows.append([*pt.position, max(0.0, -pt.separation),
                             float(np.linalg.norm(pt.impulse)) / self.timestep])
        return np.array(rows, dtype=float).reshape(-1, 5)

    def link_contacts(self, body_a: int, body_b: int) -> dict[str, float]:
        rec = self._body(body_a)
        name = {id(c): e.name for e, c in zip(rec.entities, rec.components, strict=True)}
        owner = self._owner()
        out: dict[str, float] = {}
        for con in self.scene.get_contacts():
            for side in (0, 1):
                mine, other = con.bodies[side], con.bodies[1 - side]
                if owner.get(id(mine)) != body_a or owner.get(id(other)) != body_b:
                    continue
                f = sum(float(np.linalg.norm(pt.impulse)) / self.timestep for pt in con.points
                        if pt.separation <= 1e-4)  # as contacts(): touching points only
                if f > 0:
                    out[name[id(mine)]] = out.get(name[id(mine)], 0.0) + f
        return out

    def scene_meshes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        _ = self.scene
        out = []
        for rec in self._bodies.values():
            for i, (V, F) in rec.meshes.items():
                out.append(transform_mesh(_from_sapien(rec.entities[i].get_pose()), V, F))
        return out

    # -- stepping and state ---------------------------------------------------------

    def step(self, n: int = 1) -> None:
        scene = self.scene
        for _ in range(int(n)):
            for bid, target in self._pushers.items():
                self._bodies[bid].components[0].set_kinematic_target(_to_sapien(target))
            if self._tendon is not None and self._hand is not None:
                self._drive_tendon()
            if self._mimic_drives and self._hand is not None:
                self._drive_mimic()
            scene.step()
        self._n_steps += int(n)
        for bid in self._dynamic_bodies():
            self._check_step(bid, _from_sapien(self._bodies[bid].entities[0].get_pose()))

    def get_state(self) -> SapienState:
        return SapienState(
            self.scene.physx_system.pack(), tuple(sorted(self._bodies)),
            *self._target_copies(), {k: v.copy() for k, v in self._pushers.items()}, self._n_steps,
        )

    def set_state(self, state: SapienState) -> None:
        if not isinstance(state, SapienState):
            raise BackendError(f"set_state needs a state from get_state(); got {type(state)}")
        if state.bodies != tuple(sorted(self._bodies)):
            raise BackendError(
                "set_state: the snapshot was taken with other bodies in the scene; load "
                "the same objects and hand, then take a new snapshot"
            )
        # PhysX keeps solver and contact caches that pack() does not save, so the steps
        # after unpack() would depend on the history before it. Rebuilding the scene
        # with the same bodies first makes a restored state determine its future.
        recipes = sorted(self._recipes.items())
        self.reset()
        for bid, (what, args) in recipes:
            self._next_id = bid
            if what == "object":
                self.load_object(*args)
            elif what == "hand":
                self.load_hand(*args)
            else:
                self._load_pusher(*args)
        self.scene.physx_system.unpack(state.packed)
        self._pushers = {k: v.copy() for k, v in state.pusher_targets.items()}
        self._restore_targets(state.hand_target, state.q_target, state.n_steps)

    # -- pusher ---------------------------------------------------------------------

    def _load_pusher(self, radius: float, height: float, pose: np.ndarray) -> int:
        b = self.scene.create_actor_builder()
        b.add_cylinder_collision(pose=_to_sapien(compose(np.r_[0, 0, 0, 0, 0, 0, 1.0], _X_TO_Z)),
                                 radius=radius, half_length=height / 2,
                                 material=self._material(0.3))
        b.set_initial_pose(_to_sapien(pose))
        ent = b.build_kinematic(name="pusher")
        bid = self._add_body([ent], {0: cylinder_mesh(radius, height)})
        self._pushers[bid] = pose.copy()
        self._recipes[bid] = ("pusher", (radius, height, pose))
        return bid

    def _move_pusher(self, pusher: int, pose: np.ndarray) -> None:
        self._pushers[pusher] = np.asarray(pose, dtype=float).copy()

    def _pusher_pose(self, pusher: int) -> np.ndarray:
        return _from_sapien(self._bodies[pusher].entities[0].get_pose())

    def _remove_body(self, body: int) -> None:
        rec = self._bodies.pop(body)
        self._pushers.pop(body, None)
        self._recipes.pop(body, None)
        if self._hand is not None and body == self._hand.body:
            self._scene.remove_articulation(self._articulation)
            self._hand = None
            self._articulation = self._drive = None
            self._hand_target = self._q_target = None
        else:
            for e in rec.entities:
                self._scene.remove_entity(e)


@hookimpl
def mantra_register(registry):
    registry.add("backend", SapienBackend)
