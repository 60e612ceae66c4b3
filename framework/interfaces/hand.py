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

import math
from abc import abstractmethod
from functools import cached_property
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component
from mantra.errors import KinematicsError


class BaseHand(Component):
    """Base of ``hand`` components.

    ``joint_names`` lists every movable URDF joint, in FK order; ``forward_kinematics``
    applies no hidden coupling: coupling (mimic joints, synergies) is the explicit map
    :meth:`actuation_to_joints` from actuated DoA to ``q``. ``link_names`` lists every URDF
    link; poses are URDF link frames in the hand's base frame.
    """

    kind: ClassVar[str] = "hand"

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


# -- surface sampling of collision primitives ------------------------------------------


def _sample_box(size: np.ndarray, n: int, g: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    hx, hy, hz = size / 2.0
    areas = np.array([hy * hz, hy * hz, hx * hz, hx * hz, hx * hy, hx * hy])
    face = g.choice(6, size=n, p=areas / areas.sum())
    u = g.uniform(-1.0, 1.0, size=(n, 3)) * size / 2.0
    axis = face // 2
    sign = np.where(face % 2 == 0, 1.0, -1.0)
    u[np.arange(n), axis] = sign * size[axis] / 2.0
    nrm = np.zeros((n, 3))
    nrm[np.arange(n), axis] = sign
    return u, nrm


def _sample_sphere(r: float, n: int, g: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    d = g.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return d * r, d


def _sample_cylinder(r: float, length: float, n: int, g: np.random.Generator,
                     capsule: bool) -> tuple[np.ndarray, np.ndarray]:
    side = 2 * math.pi * r * length
    ends = 4 * math.pi * r * r if capsule else 2 * math.pi * r * r
    on_side = g.uniform(size=n) < side / (side + ends)
    pts, nrm = np.empty((n, 3)), np.empty((n, 3))
    k = int(on_side.sum())
    th = g.uniform(0, 2 * math.pi, size=k)
    nrm[on_side] = np.stack([np.cos(th), np.sin(th), np.zeros(k)], 1)
    pts[on_side] = nrm[on_side] * r
    pts[on_side, 2] = g.uniform(-length / 2, length / 2, size=k)
    m = n - k
    if capsule:  # two hemispheres
        p, d = _sample_sphere(r, m, g)
        p[:, 2] += np.where(d[:, 2] >= 0, length / 2, -length / 2)
        pts[~on_side], nrm[~on_side] = p, d
    else:  # two flat caps, uniform on the disc
        rad = r * np.sqrt(g.uniform(size=m))
        th = g.uniform(0, 2 * math.pi, size=m)
        top = g.uniform(size=m) < 0.5
        pts[~on_side] = np.stack([rad * np.cos(th), rad * np.sin(th),
                                  np.where(top, length / 2, -length / 2)], 1)
        nrm[~on_side] = np.stack([np.zeros(m), np.zeros(m), np.where(top, 1.0, -1.0)], 1)
    return pts, nrm


def geometry_area(geom: Any) -> float:
    """Surface area of a collision element (meshes: through trimesh)."""
    if geom.kind == "box":
        x, y, z = geom.size
        return 2 * (x * y + y * z + x * z)
    if geom.kind == "sphere":
        return 4 * math.pi * geom.radius ** 2
    if geom.kind == "cylinder":
        return 2 * math.pi * geom.radius * (geom.length + geom.radius)
    if geom.kind == "capsule":
        return 2 * math.pi * geom.radius * geom.length + 4 * math.pi * geom.radius ** 2
    return float(_load_mesh(geom).area)


def _load_mesh(geom: Any) -> Any:
    try:
        import trimesh
    except ModuleNotFoundError:
        raise KinematicsError("sampling a mesh collision element needs trimesh: "
                              "pip install 'mantra[sim]'") from None
    mesh = trimesh.load(geom.filename, force="mesh")
    mesh.apply_scale(np.asarray(geom.scale))
    return mesh


def points_inside_geometry(geom: Any, points: np.ndarray, margin: float = 1e-9) -> np.ndarray:
    """Whether link-frame ``points (n, 3)`` are strictly inside a primitive (meshes: False)."""
    R, t = geom.origin[:3, :3], geom.origin[:3, 3]
    p = (points - t) @ R  # into the element's frame
    if geom.kind == "box":
        return np.all(np.abs(p) < np.asarray(geom.size) / 2.0 - margin, axis=1)
    if geom.kind == "sphere":
        return np.linalg.norm(p, axis=1) < geom.radius - margin
    if geom.kind == "cylinder":
        return ((np.linalg.norm(p[:, :2], axis=1) < geom.radius - margin)
                & (np.abs(p[:, 2]) < geom.length / 2.0 - margin))
    if geom.kind == "capsule":
        z = np.clip(p[:, 2], -geom.length / 2.0, geom.length / 2.0)
        return np.linalg.norm(p - np.stack([0 * z, 0 * z, z], 1), axis=1) < geom.radius - margin
    return np.zeros(len(points), dtype=bool)


def sample_geometry_surface(geom: Any, n: int, g: np.random.Generator,
                            ) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points and outward unit normals ``(n, 3)`` on a collision element, in the link frame."""
    if geom.kind == "box":
        p, d = _sample_box(np.asarray(geom.size, dtype=float), n, g)
    elif geom.kind == "sphere":
        p, d = _sample_sphere(geom.radius, n, g)
    elif geom.kind in ("cylinder", "capsule"):
        p, d = _sample_cylinder(geom.radius, geom.length, n, g, geom.kind == "capsule")
    else:
        import trimesh

        mesh = _load_mesh(geom)
        p, face = trimesh.sample.sample_surface(mesh, n, seed=int(g.integers(2 ** 31)))
        d = mesh.face_normals[face]
    R, t = geom.origin[:3, :3], geom.origin[:3, 3]
    return p @ R.T + t, d @ R.T


# -- the URDF template ----------------------------------------------------------------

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
    package_dirs: ClassVar[dict[str, str]] = {}
    palm_link: ClassVar[str] = ""
    contact_links: ClassVar[tuple[str, ...]] = ()
    doa_names: ClassVar[tuple[str, ...]] = ()
    synergies: ClassVar[dict[str, dict[str, float]]] = {}
    open_configuration: ClassVar[dict[str, float]] = {}
    pregrasp_actuation: ClassVar[tuple[float, ...]] = ()
    grasp_actuation: ClassVar[tuple[float, ...]] = ()

    # -- model ---------------------------------------------------------------------

    @property
    def urdf_path(self) -> str:
        p = Path(self.urdf_file)
        if not p.is_absolute():
            import sys

            mod = sys.modules[type(self).__module__]
            p = Path(mod.__file__ or ".").parent / p
        return str(p)

    @cached_property
    def model(self) -> Any:
        """The parsed :class:`~mantra.kinematics.urdf.URDFModel` (cached per file)."""
        from mantra.kinematics.urdf import parse_urdf

        path = self.urdf_path
        key = (path, tuple(sorted(self.package_dirs.items())))
        if key not in _MODEL_CACHE:
            _MODEL_CACHE[key] = parse_urdf(path, package_dirs=dict(self.package_dirs) or None)
        return _MODEL_CACHE[key]

    @cached_property
    def tree(self) -> Any:
        """The :class:`~mantra.kinematics.tree.KinematicTree` of the hand."""
        from mantra.kinematics.tree import KinematicTree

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
        g = np.random.default_rng(rng)
        areas = np.array([geometry_area(gm) for gm in geoms])
        pts: list[np.ndarray] = []
        nrm: list[np.ndarray] = []
        have = 0
        for _ in range(50):
            counts = g.multinomial(2 * (n - have) + 8, areas / areas.sum())
            for k, (gm, c) in enumerate(zip(geoms, counts, strict=True)):
                if not c:
                    continue
                p, d = sample_geometry_surface(gm, int(c), g)
                # drop points buried inside another element of the same link (e.g. the
                # half of a fingertip sphere inside its phalanx cylinder): not on the surface
                keep = np.ones(len(p), dtype=bool)
                for other_k, other in enumerate(geoms):
                    if other_k != k:
                        keep &= ~points_inside_geometry(other, p)
                pts.append(p[keep])
                nrm.append(d[keep])
                have += int(keep.sum())
            if have >= n:
                break
        P, N = np.concatenate(pts), np.concatenate(nrm)
        if len(P) < n:
            raise KinematicsError(f"could not sample the surface of link {link!r}: its collision "
                                  f"elements are buried inside each other")
        order = g.permutation(len(P))[:n]
        return P[order], N[order]
