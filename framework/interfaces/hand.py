"""Kinematic hand models loaded from URDF (thesis chapter 4).

:class:`BaseHand` is the abstract API the kernel consumes; :class:`URDFHand` is the template
every built-in hand derives from: it parses the hand's URDF once (numpy-only parser in
:mod:`mantra.kinematics`), exposes batched FK of every link, joint limits, link collision
geometry, surface samples with outward normals (for contact models and the finger-link
normals of eq. 6.4), the palm frame, and an explicit linear synergy map from actuated DoA
to joints.

Frame conventions shared by all built-in hands (each URDF header restates them):

- the **wrist frame** is the URDF root link frame (the hand base); FK returns every link
  in it;
- the **approach axis** is +z of the wrist frame: the hand moves along +z towards the
  object (grippers: the fingers point along +z; anthropomorphic hands: +z is the palm
  normal and the fingers extend along +y);
- the **palm frame** (:meth:`URDFHand.palm_pose`) is a link rigidly attached to the base,
  at the centre of the palm surface with the same axes as the wrist frame;
- closing: parallel jaws move along the wrist's x axis (``wsg50``); the KG-3's fingers
  close towards the z axis; anthropomorphic fingers curl towards +z, in front of the palm
  (see each URDF header).
"""

from __future__ import annotations

import sys
from abc import abstractmethod
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component
from mantra.errors import KinematicsError
from mantra.geometry import se3
from mantra.interfaces.tendon import TendonDrive
from mantra.kinematics.hand_adapter import DEFAULT_LINK_DENSITY
from mantra.kinematics.link_surface import sample_union_surface
from mantra.kinematics.tree import KinematicTree
from mantra.kinematics.urdf import parse_urdf

#: how the engines may drive a hand's URDF mimic joints (:attr:`URDFHand.mimic_drive`)
MIMIC_DRIVES: tuple[str, ...] = ("rigid", "servo")
#: shortest lever arm (m) :meth:`URDFHand.joint_efforts` turns a fingertip force into a
#: joint effort at (a joint whose axis runs through the fingertip has none)
LEVER_FLOOR = 0.005
#: largest mismatch (m) of a declared loop closure's pin over the coupled stroke
LOOP_TOLERANCE = 5e-4


@dataclass(frozen=True)
class LoopPin:
    """A closed kinematic loop of a hand (:attr:`URDFHand.loop_closures`): the point
    ``point_a`` of ``link_a`` and ``point_b`` of ``link_b`` (each in its own link frame, m)
    stay one point, a pin, over the hand's coupled motion; ``residual`` (m) is the largest
    distance between them over the stroke it was solved on."""

    link_a: str
    point_a: tuple[float, float, float]
    link_b: str
    point_b: tuple[float, float, float]
    residual: float


class BaseHand(Component):
    """Base of ``hand`` components.

    ``joint_names`` lists every movable URDF joint, in FK order; ``forward_kinematics``
    applies no hidden coupling: coupling (mimic joints, synergies) is the explicit map
    :meth:`actuation_to_joints` from actuated DoA to ``q``. ``link_names`` lists every URDF
    link; poses are URDF link frames in the hand's base frame.
    """

    kind: ClassVar[str] = "hand"
    #: the demonstration the hand learns from when none is given (``mantra demo``, the
    #: active-vision episode, the online trial): a name from ``mantra grasp demos``
    #: (bundled, or shipped by a plugin: ``registry.add_demonstration``) or a file path
    #: relative to the hand's module; "" for none (the caller then asks for one)
    default_demonstration: ClassVar[str] = ""
    #: what a centroid-shift refresh of online synthesis (Alg. 8) does with this hand's
    #: object model: rebuild it from the current cloud, or move it with the object
    online_shift_refresh: ClassVar[str] = "rebuild"

    @property
    @abstractmethod
    def urdf_path(self) -> str:
        """Path of the URDF file this hand is built from."""

    @property
    @abstractmethod
    def joint_names(self) -> list[str]:
        """Movable joints, in FK order."""

    @property
    @abstractmethod
    def link_names(self) -> list[str]:
        """Every URDF link."""

    @property
    @abstractmethod
    def joint_limits(self) -> np.ndarray:
        """Array of shape (n_joints, 2): lower and upper limit of each joint."""

    @abstractmethod
    def forward_kinematics(self, q: Any) -> np.ndarray:
        """Link poses for joint vectors ``q`` ``(B, n_joints)``: ``(B, n_links, 7)``."""

    # -- coupling ------------------------------------------------------------------

    def project_to_coupling(self, q: Any) -> np.ndarray:
        """The reachable joint vectors ``(B, n_joints)`` nearest to ``q`` ``(B, n_joints)``.

        Search code (candidate sampling, annealing proposals, contact closure) passes
        every proposal through this, so a grasp never couples its joints differently
        from the hand. The base implementation knows no coupling and clips to the
        joint limits; :class:`URDFHand` projects onto its synergy map.
        """
        arr = np.atleast_2d(np.asarray(q, dtype=float))
        lim = np.asarray(self.joint_limits, dtype=float)
        return np.clip(arr, lim[:, 0], lim[:, 1])

    def coupling_residual(self, q: Any) -> np.ndarray:
        """Largest joint deviation ``(B,)`` of ``q`` ``(B, n_joints)`` from the coupling
        (0 for a configuration the hand can reach)."""
        arr = np.atleast_2d(np.asarray(q, dtype=float))
        return np.abs(arr - self.project_to_coupling(arr)).max(axis=1, initial=0.0)


# -- the URDF template ----------------------------------------------------------------


def resolve_declared_path(cls: type, attr: str) -> Path:
    """The path in class attribute ``attr`` of ``cls``, relative ones resolved against the
    folder of the module that declared the attribute.

    Raises
    ------
    KinematicsError
        The attribute is empty, or it is relative and the declaring module has no file
        (a class defined in ``__main__`` of ``python -c``, a notebook or a REPL).
    """
    owner = next((c for c in cls.__mro__ if attr in vars(c)), cls)
    value = str(getattr(cls, attr, "") or "")
    if not value:
        raise KinematicsError(
            f"hand class {cls.__qualname__!r} sets no {attr}; set it to the URDF's path "
            f"(or mjcf_file to an MJCF's), absolute or relative to the module that defines "
            f"the class")
    p = Path(value)
    if p.is_absolute():
        return p
    mod = sys.modules.get(owner.__module__)
    file = getattr(mod, "__file__", None) if mod is not None else None
    if not file:
        raise KinematicsError(
            f"cannot resolve the relative {attr} {value!r} of hand class "
            f"{owner.__qualname__!r}: it is defined in module {owner.__module__!r}, which has "
            f"no file (a notebook, a REPL or 'python -c'); give an absolute path, e.g. "
            f"{attr} = str(Path('{value}').resolve())")
    return Path(file).resolve().parent / p


_MODEL_CACHE: dict[tuple[str, tuple[tuple[str, str], ...]], Any] = {}


class URDFHand(BaseHand):
    """Template of a hand described by a URDF file shipped with its plugin.

    Subclasses set:

    - ``urdf_file``: path of the URDF (absolute, or relative to the subclass' module);
    - ``package_dirs`` (optional): ``{package: directory}`` for ``package://`` mesh URIs;
    - ``palm_link``: link rigidly attached to the base at the palm centre;
    - ``contact_links``: links that can touch an object (fingertips, phalanges, palm);
    - ``doa_names``: names of the actuated degrees of actuation (DoA);
    - ``synergies``: ``{doa: {joint: displacement at full actuation}}`` -- the columns of
      the synergy matrix ``S`` (n_joints, n_doa);
    - ``open_configuration``: ``{joint: value}`` at zero actuation (others: 0, clipped);
    - ``pregrasp_actuation`` / ``grasp_actuation``: DoA values in [0, 1] of the default
      pre-grasp and grasp configurations.

    The synergy map is ``q = clip(q_open + S a, lower, upper)`` for ``a`` in ``[0, 1]^n_doa``.
    The default pre-grasp and grasp configurations are the two ends ``h_c^t``, ``h_c^f`` of
    the hand configuration model of section 5.2.3.
    """

    urdf_file: ClassVar[str] = ""
    #: an MJCF (MuJoCo XML) file instead of ``urdf_file``: converted once into the URDF
    #: of the same tree in the cache (:func:`mantra.kinematics.mjcf.mjcf_to_urdf`), which
    #: everything else then reads (declarations of :mod:`hand_adapter` included)
    mjcf_file: ClassVar[str] = ""
    package_dirs: ClassVar[dict[str, str]] = {}
    palm_link: ClassVar[str] = ""
    contact_links: ClassVar[tuple[str, ...]] = ()
    doa_names: ClassVar[tuple[str, ...]] = ()
    synergies: ClassVar[dict[str, dict[str, float]]] = {}
    open_configuration: ClassVar[dict[str, float]] = {}
    pregrasp_actuation: ClassVar[tuple[float, ...]] = ()
    grasp_actuation: ClassVar[tuple[float, ...]] = ()
    #: grip force from the hand's data sheet: the force (N) one finger exerts at its tip
    #: at its drive limit (for a parallel gripper: what one jaw exerts). Declared, it
    #: decides how hard every finger joint is driven in both engines (see
    #: :meth:`joint_efforts`); ``None`` keeps the URDF's ``<limit effort>``.
    fingertip_force: ClassVar[float | None] = None
    #: drive limit (N m) of every revolute joint, for a hand whose data sheet gives a joint
    #: torque (one motor model at every joint, as the Allegro's 0.7 N m). Declared, it
    #: decides the revolute joints' efforts in both engines over :attr:`fingertip_force`,
    #: whose lever arms are those of the stretched finger: a joint whose axis runs along
    #: the stretched finger (the Allegro's abduction and thumb-rotation joints) has a
    #: lever of a few millimetres there, and ``fingertip_force * lever`` drove it at
    #: 0.045 N m, a fifteenth of its motor, so it gave way sideways under the squeeze
    joint_torque: ClassVar[float | None] = None
    #: where :attr:`fingertip_force` or :attr:`joint_torque` comes from (data sheet, paper), shown by
    #: ``mantra hand check``
    grip_force_source: ClassVar[str] = ""
    #: the DoA the engines drive as one tendon (an adaptive synergy, Catalano et al.
    #: 2014; :mod:`mantra.interfaces.tendon`): a finger that touches stops and the others
    #: close on under the shared tension. ``None``: every joint its own position servo
    tendon_synergy: ClassVar[str | None] = None
    #: how the engines drive the URDF's ``<mimic>`` joints: ``"rigid"``, a rigid
    #: transmission (the follower stays at ``multiplier * leader + offset`` whatever
    #: touches it, as the belt of a parallel gripper or a four-bar linkage makes it), or
    #: ``"servo"``, each follower its own position servo to the coupled target (a contact
    #: can hold one back alone). With servos the two jaws of a parallel gripper are two
    #: independent force sources once they press: the object and both jaws then slide
    #: together along the closing axis during the lift (2-2.5 cm for the WSG 50 in
    #: Table 6.1) as no synchronised gripper lets them. A campaign can override it
    #: (``backend_params: {mimic_drive: ...}``).
    mimic_drive: ClassVar[str] = "rigid"  # one of MIMIC_DRIVES
    #: where the hand sits on an arm's flange (the arm condition of active vision,
    #: :func:`mantra.motion.arm_reach.plan_arm_reach`): the pose ``[t, qx, qy, qz, qw]`` of
    #: the wrist frame in the flange frame (flange +z pointing out of the arm). ``None``:
    #: the approach axis along the flange's +z and the hand's rearmost point on the flange
    #: face (:meth:`flange_mount_pose`), right for a gripper
    flange_mount: ClassVar[tuple[float, ...] | None] = None
    # -- a published URDF used as it is (:mod:`mantra.kinematics.hand_adapter`) --------
    #: the link that is the hand's base, whose frame is the wrist frame ("": the URDF's
    #: root); links outside its subtree (a floating ``world`` root and its helper joints)
    #: are dropped
    wrist_link: ClassVar[str] = ""
    #: the hand's approach direction (mantra's +z: the palm normal of an anthropomorphic
    #: hand, the finger direction of a gripper) in ``wrist_link``'s own frame; ``None``:
    #: the URDF already follows mantra's convention
    approach_axis: ClassVar[tuple[float, float, float] | None] = None
    #: the direction the fingers extend (mantra's +y) in ``wrist_link``'s frame, for an
    #: anthropomorphic hand; ``None``: any axis orthogonal to the approach
    finger_axis: ClassVar[tuple[float, float, float] | None] = None
    #: the palm centre (on the palm surface) in ``wrist_link``'s frame: a link named
    #: ``palm_link`` with the wrist's axes is added there (``None``: ``palm_link`` is in
    #: the URDF)
    palm_position: ClassVar[tuple[float, float, float] | None] = None
    #: ``"collision_volume"``: links without a usable ``<inertial>`` get their mass from
    #: their collision volume at ``link_density`` (kg/m^3); tensors no rigid body has are
    #: replaced by the collision volume's at the published mass. ``""``: as published
    inertial_fix: ClassVar[str] = ""
    link_density: ClassVar[float] = DEFAULT_LINK_DENSITY
    #: options of :func:`mantra.grasp.recording.record_demonstration` this hand needs
    #: (``approach``, ``yaw`` (deg), ``depth``, ``preshape_margin``, ``adaptive``,
    #: ``closed_actuation``) and ``object``: the defaults of ``mantra grasp record`` and
    #: of ``mantra hand check``'s lift test
    record_options: ClassVar[dict[str, Any]] = {}
    #: closed kinematic loops of the real mechanism that a URDF's tree cannot express (a
    #: four-bar linkage, whose last joint the tree leaves out): pairs ``(link_a, link_b)``
    #: the mechanism pins together. mantra finds each pin from the hand's own coupled
    #: kinematics (:meth:`loop_pins`) and the engines close the loop (PyBullet with a
    #: point constraint, MuJoCo with a ``connect`` equality, SAPIEN with a drive whose
    #: translations are locked), so a contact
    #: cannot fold the linkage, as the independent servos of ``mimic_drive: "servo"``
    #: alone let it
    loop_closures: ClassVar[tuple[tuple[str, str], ...]] = ()
    #: joints no motor drives, moved by the closed loops only (the passive joints of a
    #: linkage); every other joint keeps its servo
    passive_joints: ClassVar[tuple[str, ...]] = ()

    def loop_pins(self) -> tuple[LoopPin, ...]:
        """The pin of each :attr:`loop_closures` pair.

        Over the synergy map's stroke (every DoA from 0 to 1 together, and 64 random
        actuations) the pin is the point pair ``p_a`` (``link_a`` frame), ``p_b``
        (``link_b`` frame) with ``T_a(q) p_a = T_b(q) p_b``: linear least squares in
        ``(p_a, p_b)``, minimum norm (a pin's axis leaves a line of solutions). A pair the
        coupled motion does not keep pinned within :data:`LOOP_TOLERANCE` is not a loop of
        this hand: :class:`KinematicsError` names it.
        """
        return self._loop_pins

    @cached_property
    def _loop_pins(self) -> tuple[LoopPin, ...]:
        if not self.loop_closures:
            return ()
        if not self.n_actuated:
            raise KinematicsError(f"hand {self.name!r} declares loop_closures but no DoA: "
                                  "the pins are solved over the synergy map's stroke")
        for j in self.passive_joints:
            self.joint_index(j)
        t = np.linspace(0.0, 1.0, 21)[:, None]
        a = np.concatenate([np.repeat(t, self.n_actuated, axis=1), np.random.default_rng(0)
                            .uniform(0.0, 1.0, (64, self.n_actuated))])
        q = self.actuation_to_joints(a)
        out = []
        for pair in self.loop_closures:
            if len(pair) != 2 or pair[0] == pair[1]:
                raise KinematicsError(f"hand {self.name!r}: loop_closures entry {pair!r} "
                                      "must be two different link names")
            la, lb = pair
            T = se3.to_matrix(self.link_poses(q, [la, lb]).reshape(-1, 7)).reshape(len(q), 2, 4, 4)
            A = np.concatenate([T[:, 0, :3, :3], -T[:, 1, :3, :3]], axis=2).reshape(-1, 6)
            b = (T[:, 1, :3, 3] - T[:, 0, :3, 3]).reshape(-1)
            x = np.linalg.lstsq(A, b, rcond=None)[0]
            r = float(np.max(np.linalg.norm((A @ x - b).reshape(-1, 3), axis=1)))
            if r > LOOP_TOLERANCE:
                raise KinematicsError(
                    f"hand {self.name!r}: links {la!r} and {lb!r} do not keep a common point "
                    f"over the coupled stroke (off by up to {r * 1000:.1f} mm, tolerance "
                    f"{LOOP_TOLERANCE * 1000:.1f} mm): they are not a closed loop of this "
                    "kinematics; fix the pair in loop_closures or the synergies")
            out.append(LoopPin(la, (float(x[0]), float(x[1]), float(x[2])), lb,
                               (float(x[3]), float(x[4]), float(x[5])), r))
        return tuple(out)

    def flange_mount_pose(self) -> np.ndarray:
        """The wrist's pose ``(7,)`` in an arm's flange frame: :attr:`flange_mount`, or
        the approach axis along the flange's +z with the hand's rearmost point (over its
        link surfaces at the pre-grasp configuration) on the flange face."""
        if self.flange_mount is not None:
            m = np.asarray(self.flange_mount, dtype=float)
            if m.shape != (7,) or not np.all(np.isfinite(m)):
                raise KinematicsError(f"hand {self.name!r} declares flange_mount "
                                      f"{self.flange_mount!r}; it must be 7 finite numbers "
                                      "[t, qx, qy, qz, qw]")
            return np.r_[m[:3], m[3:] / np.linalg.norm(m[3:])]
        from mantra.geometry.hand_surface import link_surface, world_link_poses

        surf = link_surface(self, None, n_per_link=256)
        q = np.asarray(self.pregrasp_configuration(), dtype=float)[None]
        P = surf.world_points(world_link_poses(self, np.array([[0, 0, 0, 0, 0, 0, 1.0]]), q))
        return np.array([0.0, 0.0, max(0.0, -float(P[0, :, 2].min())), 0, 0, 0, 1.0])

    # -- model ---------------------------------------------------------------------

    @property
    def urdf_path(self) -> str:
        """Absolute path of the URDF.

        A relative ``urdf_file`` is resolved against the folder of the module of the class
        that *declared* it (the first class in the MRO whose own ``__dict__`` sets
        ``urdf_file``), so a subclass defined elsewhere (a notebook, ``python -c``, another
        package) that only changes e.g. ``grasp_actuation`` keeps its parent's URDF.
        """
        return self.adaptation.path

    @property
    def source_urdf_path(self) -> str:
        """Absolute path of the URDF as published (:attr:`urdf_path` is the file the
        kernel and the engines load: this one, or the cached file derived from it by
        the class' declarations, :mod:`mantra.kinematics.hand_adapter`). For a hand
        declared by ``mjcf_file``: the URDF converted from it (:attr:`source_mjcf_path`)."""
        if self.source_mjcf_path is not None:
            from mantra.kinematics.mjcf import mjcf_to_urdf

            return str(mjcf_to_urdf(self.source_mjcf_path))
        return str(resolve_declared_path(type(self), "urdf_file"))

    @property
    def source_mjcf_path(self) -> str | None:
        """Absolute path of the hand's MJCF file (``mjcf_file``), ``None`` for a URDF hand."""
        cls = type(self)
        if not cls.mjcf_file:
            return None
        if cls.urdf_file:
            raise KinematicsError(
                f"hand class {cls.__qualname__!r} sets both urdf_file {cls.urdf_file!r} and "
                f"mjcf_file {cls.mjcf_file!r}; keep one of them")
        return str(resolve_declared_path(cls, "mjcf_file"))

    def declaration(self) -> Any:
        """The :class:`~mantra.kinematics.hand_adapter.HandDeclaration` of this class."""
        from mantra.kinematics.hand_adapter import HandDeclaration

        def vec(v: Any) -> tuple[float, float, float] | None:
            return None if v is None else (float(v[0]), float(v[1]), float(v[2]))

        return HandDeclaration(
            wrist_link=self.wrist_link, approach_axis=vec(self.approach_axis),
            finger_axis=vec(self.finger_axis), palm_position=vec(self.palm_position),
            palm_link=self.palm_link, inertial_fix=self.inertial_fix,
            link_density=float(self.link_density))

    @cached_property
    def adaptation(self) -> Any:
        """The :class:`~mantra.kinematics.hand_adapter.Adaptation` of the published URDF
        (its path, and what was changed; nothing without declarations)."""
        from mantra.kinematics.hand_adapter import adapt_hand_urdf

        return adapt_hand_urdf(self.source_urdf_path, self.declaration(),
                               dict(self.package_dirs) or None,
                               needed_links=(self.palm_link, *self.contact_links))

    @cached_property
    def model(self) -> Any:
        """The parsed :class:`~mantra.kinematics.urdf.URDFModel` (cached per file)."""
        path = self.urdf_path
        key = (path, tuple(sorted(self.package_dirs.items())))
        if key not in _MODEL_CACHE:
            _MODEL_CACHE[key] = parse_urdf(path, package_dirs=dict(self.package_dirs) or None)
        return _MODEL_CACHE[key]

    @cached_property
    def tree(self) -> Any:
        """The :class:`~mantra.kinematics.tree.KinematicTree` of the hand."""
        return KinematicTree(self.model)

    @property
    def joint_names(self) -> list[str]:
        return list(self.tree.joint_names)

    @property
    def link_names(self) -> list[str]:
        return list(self.tree.link_names)

    @property
    def base_link(self) -> str:
        """The root link: its frame is the wrist frame."""
        return str(self.tree.root)

    @property
    def n_joints(self) -> int:
        return int(self.tree.n_joints)

    @property
    def n_actuated(self) -> int:
        """Number of actuated DoA (columns of the synergy matrix)."""
        return len(self.doa_names)

    @property
    def joint_limits(self) -> np.ndarray:
        return self.tree.joint_limits.copy()

    def link_index(self, link: str) -> int:
        return int(self.tree.link_index(link))

    # -- grip force ----------------------------------------------------------------

    def joint_levers(self) -> np.ndarray:
        """Lever arm (m) of each joint ``(n_joints,)``: for a revolute joint the distance
        from its axis to the farthest link frame it moves (the fingertip), with every
        joint at 0 (clipped to its limits: the stretched finger of a data sheet's
        fingertip force); 1 for a prismatic joint (its effort is already a force)."""
        by_name = {j.name: j for j in self.model.joints}
        children: dict[str, list[str]] = {}
        for j in self.model.joints:
            children.setdefault(j.parent, []).append(j.child)
        lim = self.joint_limits
        q0 = np.clip(np.zeros(self.n_joints), lim[:, 0], lim[:, 1])
        fk = self.forward_kinematics(q0)[0]
        names = self.link_names
        out = np.ones(self.n_joints)
        for i, jn in enumerate(self.joint_names):
            j = by_name[jn]
            if j.type not in ("revolute", "continuous"):
                continue
            below, stack = [], [j.child]
            while stack:  # every link the joint moves
                ln = stack.pop()
                below.append(ln)
                stack.extend(children.get(ln, []))
            pose = fk[names.index(j.child)]  # the child frame sits on the joint axis
            axis = se3.to_matrix(pose)[:3, :3] @ (np.asarray(j.axis, float)
                                                  / np.linalg.norm(j.axis))
            d = fk[[names.index(ln) for ln in below], :3] - pose[:3]
            perp = d - np.outer(d @ axis, axis)
            out[i] = float(np.linalg.norm(perp, axis=1).max())
        return out

    def joint_efforts(self) -> np.ndarray:
        """Effort limit of each joint ``(n_joints,)`` (N m revolute, N prismatic) the
        engines drive it with: ``fingertip_force * lever`` (:meth:`joint_levers`) when the
        hand declares :attr:`fingertip_force`, else the URDF's ``<limit effort>`` (0 where
        it gives none: the engine's default then applies). A joint whose lever is under
        5 mm gets the effort of a 5 mm lever. With :attr:`joint_torque` declared, every
        revolute joint gets that torque instead (prismatic joints keep the above)."""
        by_name = {j.name: j for j in self.model.joints}
        if self.fingertip_force is None:
            eff = np.array([float(by_name[n].effort) for n in self.joint_names])
        else:
            if not (np.isfinite(self.fingertip_force) and self.fingertip_force > 0):
                raise KinematicsError(f"hand {self.name!r}: fingertip_force must be a positive "
                                      f"number of newtons; got {self.fingertip_force!r}")
            eff = float(self.fingertip_force) * np.maximum(self.joint_levers(), LEVER_FLOOR)
        if self.joint_torque is not None:
            if not (np.isfinite(self.joint_torque) and self.joint_torque > 0):
                raise KinematicsError(f"hand {self.name!r}: joint_torque must be a positive "
                                      f"number of newton metres; got {self.joint_torque!r}")
            rev = np.array([by_name[n].type in ("revolute", "continuous")
                            for n in self.joint_names])
            eff = np.where(rev, float(self.joint_torque), eff)
        return eff

    def tendon(self) -> TendonDrive | None:
        """The tendon of :attr:`tendon_synergy` (``None`` when the hand declares none)."""
        if self.tendon_synergy is None:
            return None
        return TendonDrive.from_hand(self, self.tendon_synergy)

    def fingertip_forces(self) -> np.ndarray:
        """Force (N) each joint's effort limit gives at the tip it moves, ``(n_joints,)``:
        ``joint_efforts / joint_levers`` (what ``mantra hand check`` reports)."""
        return self.joint_efforts() / np.maximum(self.joint_levers(), LEVER_FLOOR)

    def joint_index(self, joint: str) -> int:
        return int(self.tree.joint_index(joint))

    # -- kinematics ----------------------------------------------------------------

    def forward_kinematics(self, q: Any) -> np.ndarray:
        """Poses of every link in the wrist (base) frame.

        Parameters
        ----------
        q : array-like of shape (B, n_joints) or (n_joints,)
            A single vector is promoted to a batch of one.

        Returns
        -------
        poses : array of shape (B, n_links, 7)
            ``[tx, ty, tz, qx, qy, qz, qw]`` in :attr:`link_names` order.
        """
        return self.tree.forward_kinematics(q)

    def link_poses(self, q: Any, links: list[str]) -> np.ndarray:
        """Poses ``(B, len(links), 7)`` of the named links."""
        idx = [self.link_index(lk) for lk in links]
        return self.forward_kinematics(q)[:, idx]

    def link_points_in_wrist(self, q: Any, link: str, points: Any, normals: Any = None,
                             ) -> tuple[np.ndarray, np.ndarray | None]:
        """Map link-frame points (and normals) to the wrist frame for configurations ``q``.

        Used e.g. for the finger-link normals ``F_tau`` of eq. 6.4 at the last time step
        of a trajectory, or contact-model points.

        Parameters
        ----------
        q : array-like of shape (B, n_joints) or (n_joints,)
        link : str
        points : array-like of shape (n, 3)
        normals : array-like of shape (n, 3), optional

        Returns
        -------
        points : array of shape (B, n, 3)
        normals : array of shape (B, n, 3), or None
        """
        arr, _ = self.tree.validate_q(q)
        T = self.tree.link_matrices(arr)[:, self.link_index(link)]
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        out = P @ np.swapaxes(T[:, :3, :3], 1, 2) + T[:, None, :3, 3]
        if normals is None:
            return out, None
        N = np.asarray(normals, dtype=float).reshape(-1, 3)
        return out, N @ np.swapaxes(T[:, :3, :3], 1, 2)

    def jacobian(self, q: Any, link: str, point: Any = None) -> np.ndarray:
        """Geometric Jacobian ``(B, 6, n_joints)`` of ``link`` (rows: linear, angular)."""
        return self.tree.jacobian(q, link, point)

    def sample_configurations(self, n: int, rng: np.random.Generator | int | None = None,
                              ) -> np.ndarray:
        """``n`` uniform joint vectors ``(n, n_joints)`` inside the joint limits."""
        return self.tree.sample_configurations(n, rng)

    def palm_pose(self) -> np.ndarray:
        """Pose ``(7,)`` of the palm frame in the wrist frame (independent of ``q``)."""
        li = self.link_index(self.palm_link)
        if self.tree._ancestors[li].any():
            raise KinematicsError(f"palm link {self.palm_link!r} of hand {self.name!r} moves "
                                  f"with the joints; it must be fixed to the base")
        return self.forward_kinematics(np.zeros(self.n_joints))[0, li]

    # -- actuation -----------------------------------------------------------------

    @cached_property
    def synergy_matrix(self) -> np.ndarray:
        """``S`` of shape (n_joints, n_doa): joint displacement per unit of each DoA."""
        S = np.zeros((self.n_joints, self.n_actuated))
        for k, doa in enumerate(self.doa_names):
            for joint, gain in self.synergies.get(doa, {}).items():
                S[self.joint_index(joint), k] = gain
        return S

    @cached_property
    def q_open(self) -> np.ndarray:
        """Joint vector ``(n_joints,)`` at zero actuation."""
        q = np.zeros(self.n_joints)
        for joint, v in self.open_configuration.items():
            q[self.joint_index(joint)] = v
        return np.clip(q, self.joint_limits[:, 0], self.joint_limits[:, 1])

    def actuation_to_joints(self, a: Any) -> np.ndarray:
        """Synergy map: DoA ``a (B, n_doa)`` in ``[0, 1]`` to joints ``(B, n_joints)``.

        A single vector is promoted to a batch of one. The result is inside the joint
        limits and satisfies the URDF's mimic relations (coupled joints).
        """
        arr = np.asarray(a, dtype=float)
        if arr.ndim == 1:
            arr = arr[None, :]
        m = self.n_actuated
        if arr.ndim != 2 or arr.shape[1] != m:
            raise KinematicsError(
                f"actuation for hand {self.name!r} must have shape (B, {m}) -- one value per "
                f"DoA {list(self.doa_names)}; got shape {np.shape(a)}")
        if not np.all(np.isfinite(arr)):
            raise KinematicsError(f"actuation for hand {self.name!r} contains NaN/inf")
        if np.any(arr < -1e-9) or np.any(arr > 1 + 1e-9):
            raise KinematicsError(f"actuation for hand {self.name!r} must lie in [0, 1] "
                                  f"(0 open, 1 closed); got values in [{arr.min()}, {arr.max()}]")
        q = self.q_open + arr @ self.synergy_matrix.T
        return np.clip(q, self.joint_limits[:, 0], self.joint_limits[:, 1])

    @cached_property
    def _synergy_pinv(self) -> np.ndarray:
        return np.linalg.pinv(self.synergy_matrix)

    def joints_to_actuation(self, q: Any) -> np.ndarray:
        """Least-squares inverse of the synergy map: DoA ``(B, n_doa)`` in ``[0, 1]``
        whose joints are nearest to ``q`` ``(B, n_joints)`` (Euclidean in joint units)."""
        arr = np.atleast_2d(np.asarray(q, dtype=float))
        if arr.ndim != 2 or arr.shape[1] != self.n_joints or not np.all(np.isfinite(arr)):
            raise KinematicsError(
                f"joints for hand {self.name!r} must be finite with shape (B, {self.n_joints})"
                f" ({self.joint_names}); got shape {np.shape(q)}")
        a = (arr - self.q_open) @ self._synergy_pinv.T
        return np.clip(a, 0.0, 1.0)

    def project_to_coupling(self, q: Any) -> np.ndarray:
        """Joints ``(B, n_joints)`` the synergy map reaches nearest to ``q``: the map of
        :meth:`joints_to_actuation` (mimic joints equal, synergy ratios kept, inside
        the limits). A hand without DoA only clips to its limits."""
        if self.n_actuated == 0:
            return super().project_to_coupling(q)
        return self.actuation_to_joints(self.joints_to_actuation(q))

    def mimic_residual(self, q: Any) -> np.ndarray:
        """Largest violation ``(B,)`` of the URDF's mimic relations
        ``q_j = multiplier * q_m + offset`` by ``q`` ``(B, n_joints)``."""
        arr = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.zeros(len(arr))
        for j in self.model.joints:
            if j.mimic_joint is not None and j.name in self.joint_names:
                a, m = self.joint_index(j.name), self.joint_index(j.mimic_joint)
                r = np.abs(arr[:, a] - (j.mimic_multiplier * arr[:, m] + j.mimic_offset))
                out = np.maximum(out, r)
        return out

    def pregrasp_configuration(self) -> np.ndarray:
        """Default pre-grasp joint vector ``(n_joints,)`` (hand open)."""
        a = self.pregrasp_actuation or (0.0,) * self.n_actuated
        return self.actuation_to_joints(np.asarray(a))[0]

    def grasp_configuration(self) -> np.ndarray:
        """Default grasp joint vector ``(n_joints,)`` (hand closed)."""
        a = self.grasp_actuation or (1.0,) * self.n_actuated
        return self.actuation_to_joints(np.asarray(a))[0]

    # -- geometry ------------------------------------------------------------------

    def collision_geometry(self, link: str) -> list[Any]:
        """Collision elements (:class:`~mantra.kinematics.urdf.Geometry`) of ``link``, link frame."""
        self.link_index(link)
        return list(self.model.link(link).collisions)

    def link_hull_vertices(self, link: str) -> np.ndarray:
        """The vertices ``(V, 3)`` of the convex hulls of ``link``'s collision elements, in
        the link frame (``(0, 3)`` without geometry): its exact extreme points in every
        direction (:func:`mantra.geometry.hand_surface.link_hull_points`)."""
        import trimesh

        from mantra.kinematics.urdf_geometry import shape_mesh

        out = []
        for g in self.collision_geometry(link):
            V, _ = shape_mesh(g)
            if len(V) >= 4:
                try:
                    V = np.asarray(trimesh.convex.convex_hull(V).vertices, dtype=float)
                except Exception:  # noqa: BLE001 - a flat element: keep its vertices
                    pass
            out.append(np.asarray(V, dtype=float))
        return np.concatenate(out) if out else np.zeros((0, 3))

    def sample_link_surface(self, link: str, n: int,
                            rng: np.random.Generator | int | None = None,
                            ) -> tuple[np.ndarray, np.ndarray]:
        """Points on a link's collision surface and their outward normals, in the link frame.

        Samples are uniform over the surface of the union of the link's collision elements:
        elements are sampled in proportion to area and points buried inside another element
        of the same link are rejected.

        Returns
        -------
        points, normals : arrays of shape (n, 3)
        """
        geoms = self.collision_geometry(link)
        if not geoms:
            raise KinematicsError(
                f"link {link!r} of hand {self.name!r} has no collision geometry; links that "
                f"have some: {[lk.name for lk in self.model.links if lk.collisions]}")
        if n < 1:
            raise KinematicsError(f"the number of surface samples must be >= 1; got {n}")
        return sample_union_surface(geoms, n, np.random.default_rng(rng), f"link {link!r}")
