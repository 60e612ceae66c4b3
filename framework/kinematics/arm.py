"""Robot arms with a hand mounted at the flange: FK, IK and reach-trajectory reachability.

Arms are plain kernel classes (not a registry kind): ``Arm.from_pybullet_data("kuka_iiwa")``
or ``Arm.from_pybullet_data("panda")``; any URDF works through :meth:`Arm.from_urdf`.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.geometry.se3 import matrices_to_poses
from mantra.geometry.so3 import quat_to_matrix
from mantra.kinematics.ik import IKResult, solve_ik
from mantra.kinematics.link_surface import geometry_area, sample_union_surface
from mantra.kinematics.tree import KinematicTree
from mantra.kinematics.urdf import parse_urdf

#: arms shipped with pybullet_data: (relative URDF path, flange link)
PYBULLET_ARMS = {
    "kuka_iiwa": ("kuka_iiwa/model.urdf", "lbr_iiwa_link_7"),
    "panda": ("franka_panda/panda.urdf", "panda_link8"),
}

#: home configurations (rad) of the pybullet_data arms: elbow up, the flange 0.5-0.7 m
#: above the base and about 0.2 m in front of it (0.35 m behind the object, outside the
#: objects' workspace, when the arm stands at the table's edge, ActiveVisionConfig.arm_base)
HOME_CONFIGURATIONS = {
    "kuka_iiwa": (0.0, -0.7, 0.0, -2.1, 0.0, 0.6, 0.0),
    "panda": (0.0, -1.2, 0.0, -2.8, 0.0, 1.6, 0.785),
}


def pose_to_matrix(pose: Any) -> np.ndarray:
    """One pose ``[t, qx, qy, qz, qw]`` to a 4x4 matrix."""
    p = np.asarray(pose, dtype=float)
    if p.shape != (7,) or not np.all(np.isfinite(p)):
        raise KinematicsError(f"a pose must be 7 finite numbers [t, qx, qy, qz, qw]; got {pose!r}")
    T = np.eye(4)
    T[:3, :3] = quat_to_matrix(p[3:] / np.linalg.norm(p[3:]))
    T[:3, 3] = p[:3]
    return T


@dataclass
class TrajectoryReachability:
    """Result of :meth:`Arm.trajectory_reachable`.

    Attributes
    ----------
    reachable : bool
        Every waypoint solved and consecutive solutions close in joint space.
    q : array of shape (n_waypoints, n_arm_joints)
    success : bool array of shape (n_waypoints,)
    max_joint_jump : float
        Largest joint change between consecutive waypoints (rad).
    """

    reachable: bool
    q: np.ndarray
    success: np.ndarray
    max_joint_jump: float


class Arm:
    """A serial arm (the chain from its root to ``flange_link``) with an optional hand mount.

    Parameters
    ----------
    urdf_path : str
    flange_link : str
        Link at which the hand is mounted.
    mount : array of shape (4, 4) or pose (7,), optional
        Fixed transform flange -> hand base (wrist) frame. Default identity.
    base : array of shape (4, 4) or pose (7,), optional
        Pose of the arm's root link in the world; wrist poses and IK targets are in the
        world frame. Default identity (world = arm base frame).

    Attributes
    ----------
    missing_meshes : list of str
        One message per collision mesh of the URDF whose file was not found (dropped).
    """

    def __init__(self, urdf_path: str, flange_link: str, mount: Any = None,
                 base: Any = None) -> None:
        # arm URDFs often reference meshes that are not shipped; drop those collision
        # elements (listed in missing_meshes) instead of refusing the arm: IK and FK do not
        # need them
        self.urdf_path = str(urdf_path)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            self.model = parse_urdf(urdf_path, mesh_policy="warn")
        self.missing_meshes = [str(w.message) for w in caught]
        self.tree = KinematicTree(self.model, end_link=flange_link)
        self.flange_link = flange_link
        self.set_mount(mount)
        self.set_base(base)
        self.name = os.path.basename(os.path.dirname(self.urdf_path)) or self.model.name
        #: the arm's home configuration (``from_pybullet_data``: HOME_CONFIGURATIONS);
        #: default the middle of the joint limits
        lim = self.joint_limits
        self.home = np.where(np.isfinite(lim).all(axis=1), lim.mean(axis=1), 0.0)
        self._surface: dict[tuple[int, int, float], tuple[np.ndarray, np.ndarray]] = {}

    @classmethod
    def from_urdf(cls, urdf_path: str, flange_link: str, mount: Any = None,
                  base: Any = None) -> Arm:
        return cls(urdf_path, flange_link, mount, base)

    @classmethod
    def from_pybullet_data(cls, name: str, mount: Any = None, base: Any = None) -> Arm:
        """``"kuka_iiwa"`` or ``"panda"`` from the ``pybullet_data`` package."""
        if name not in PYBULLET_ARMS:
            raise KinematicsError(f"unknown pybullet_data arm {name!r}; available: "
                                  f"{', '.join(sorted(PYBULLET_ARMS))}")
        try:
            import pybullet_data
        except ModuleNotFoundError:
            raise KinematicsError("Arm.from_pybullet_data needs pybullet_data: "
                                  "pip install 'mantra[sim]'") from None
        rel, flange = PYBULLET_ARMS[name]
        arm = cls(os.path.join(pybullet_data.getDataPath(), rel), flange, mount, base)
        arm.name = name
        arm.home = np.asarray(HOME_CONFIGURATIONS[name], dtype=float)
        return arm

    @staticmethod
    def _transform(value: Any, what: str) -> np.ndarray:
        if value is None:
            return np.eye(4)
        m = np.asarray(value, dtype=float)
        T = pose_to_matrix(m) if m.shape == (7,) else m
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise KinematicsError(f"{what} must be a 4x4 transform or a 7-pose; got shape {np.shape(value)}")
        return T

    def set_mount(self, mount: Any) -> None:
        """Set the flange -> wrist transform (4x4 matrix or 7-pose; None for identity)."""
        self.mount = self._transform(mount, "mount")

    def set_base(self, base: Any) -> None:
        """Set the world pose of the arm's root link (4x4 matrix or 7-pose; None: identity)."""
        self.base = self._transform(base, "base")
        self._base_inv = np.linalg.inv(self.base)

    def to_base_frame(self, poses: Any) -> np.ndarray:
        """World poses ``(B, 7)`` expressed in the arm's root frame."""
        P = np.atleast_2d(np.asarray(poses, dtype=float))
        if P.ndim != 2 or P.shape[1] != 7 or not np.all(np.isfinite(P)):
            raise KinematicsError(f"poses must be finite, of shape (B, 7); got shape {np.shape(poses)}")
        if np.allclose(self.base, np.eye(4)):
            return P
        T = np.zeros((len(P), 4, 4))
        T[:, :3, :3] = quat_to_matrix(P[:, 3:] / np.linalg.norm(P[:, 3:], axis=1, keepdims=True))
        T[:, :3, 3], T[:, 3, 3] = P[:, :3], 1.0
        return matrices_to_poses(self._base_inv @ T)

    @property
    def joint_names(self) -> list[str]:
        return self.tree.joint_names

    @property
    def joint_limits(self) -> np.ndarray:
        return self.tree.joint_limits

    @property
    def n_joints(self) -> int:
        return self.tree.n_joints

    def wrist_pose(self, q: Any) -> np.ndarray:
        """Wrist (hand base) pose ``(B, 7)`` in the world frame for ``q (B, n_joints)``."""
        arr, _ = self.tree.validate_q(q)
        T = self.base @ self.tree.link_matrices(arr)[:, self.tree.link_index(self.flange_link)] @ self.mount
        return matrices_to_poses(T)

    def moving_links(self) -> list[str]:
        """Links of the chain with collision geometry that some joint moves (the base links
        fixed to the root never move, whatever the trajectory)."""
        return [ln for k, ln in enumerate(self.tree.link_names)
                if not self.tree._static[k] and self.model.link(ln).collisions]

    def link_surface(self, links: list[str] | None = None, spacing: float = 0.01,
                     seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Points on the collision surfaces of ``links`` (default :meth:`moving_links`),
        about one per ``spacing`` x ``spacing`` m of surface (at least 16 per link), in
        their link frames (:func:`mantra.kinematics.link_surface.sample_union_surface`,
        the sampler of the hands' link surfaces); deterministic for a ``seed``.

        Returns
        -------
        points : array of shape (M, 3)
        link_index : int array of shape (M,)
            Index into ``tree.link_names`` of each point's link.
        """
        if not spacing > 0:
            raise KinematicsError(f"The 'spacing' parameter of an arm's link surface must be "
                                  f"> 0. Got {spacing!r} instead.")
        names = self.moving_links() if links is None else list(links)
        key = (hash(tuple(names)), int(seed), float(spacing))
        if key not in self._surface:
            g = np.random.default_rng(seed)
            pts, idx = [], []
            for ln in names:
                geoms = self.model.link(ln).collisions
                if not geoms:
                    continue
                area = float(sum(geometry_area(gm) for gm in geoms))
                n = max(16, int(np.ceil(area / spacing ** 2)))
                p, _ = sample_union_surface(geoms, n, g, f"arm link {ln!r}")
                pts.append(p)
                idx.append(np.full(len(p), self.tree.link_index(ln)))
            if not pts:
                raise KinematicsError(f"none of the links {names} of arm {self.name!r} has "
                                      "collision geometry")
            self._surface[key] = (np.concatenate(pts), np.concatenate(idx))
        return self._surface[key]

    def link_points(self, q: Any, links: list[str] | None = None, spacing: float = 0.01
                    ) -> np.ndarray:
        """World points ``(B, M, 3)`` of the link surfaces (:meth:`link_surface`) at the
        configurations ``q (B, n_joints)``."""
        arr, _ = self.tree.validate_q(q)
        P, li = self.link_surface(links, spacing)
        T = self.base @ self.tree.link_matrices(arr)  # (B, n_links, 4, 4) in the world
        Tl = T[:, li]  # (B, M, 4, 4); T[:, li, :3, 3] would move the indexed axes first
        R, t = Tl[..., :3, :3], Tl[..., :3, 3]
        return np.einsum("bmij,mj->bmi", R, P) + t

    def inverse_kinematics(self, wrist_poses: Any, q0: Any | None = None, **kwargs: Any) -> IKResult:
        """Batched DLS IK (Alg. 4) of the wrist frame; keywords go to :func:`solve_ik`.

        Parameters
        ----------
        wrist_poses : array-like of shape (B, 7) or (7,)
            Wrist targets in the world frame.
        q0 : array-like of shape (B, n_joints) or (n_joints,), optional
            Warm start.
        """
        targets = self.to_base_frame(wrist_poses)
        return solve_ik(self.tree, self.flange_link, targets, q0, tool=self.mount, **kwargs)

    def trajectory_reachable(self, waypoints: Any, q0: Any | None = None, *,
                             max_joint_jump: float = 0.5, **kwargs: Any) -> TrajectoryReachability:
        """Whether a whole wrist trajectory (e.g. reach-to-grasp + lift) is reachable.

        The first waypoint is solved from ``q0`` with random restarts; each next waypoint is
        warm-started from the previous solution without restarts, so the arm follows one
        continuous IK branch. Consecutive solutions farther apart than ``max_joint_jump``
        (rad, infinity norm) count as unreachable (a branch switch is not a smooth motion).

        Parameters
        ----------
        waypoints : array-like of shape (n_waypoints, 7)
            Wrist poses in the world frame.
        """
        W = np.asarray(waypoints, dtype=float)
        if W.ndim != 2 or W.shape[1] != 7 or len(W) == 0:
            raise KinematicsError(f"waypoints must have shape (n_waypoints, 7); got {W.shape}")
        qs = np.empty((len(W), self.n_joints))
        ok = np.zeros(len(W), dtype=bool)
        first = self.inverse_kinematics(W[:1], q0, **kwargs)
        qs[0], ok[0] = first.q[0], first.success[0]
        follow = {k: v for k, v in kwargs.items() if k != "restarts"}
        for i in range(1, len(W)):
            r = self.inverse_kinematics(W[i:i + 1], qs[i - 1:i], restarts=0, **follow)
            qs[i], ok[i] = r.q[0], r.success[0]
        jump = float(np.max(np.abs(np.diff(qs, axis=0)))) if len(W) > 1 else 0.0
        return TrajectoryReachability(bool(ok.all() and jump <= max_joint_jump), qs, ok, jump)

    def trajectories_reachable(self, trajectories: Any, q0: Any | None = None, *,
                               max_joint_jump: float = 0.5, **kwargs: Any) -> np.ndarray:
        """Batched :meth:`trajectory_reachable` for ``(B, n_waypoints, 7)``: bool ``(B,)``.

        All B first waypoints are solved in one batch, then each later waypoint for all
        trajectories at once, warm-started from the previous waypoint's solutions.
        """
        W = np.asarray(trajectories, dtype=float)
        if W.ndim != 3 or W.shape[2] != 7:
            raise KinematicsError(f"trajectories must have shape (B, n_waypoints, 7); got {W.shape}")
        r = self.inverse_kinematics(W[:, 0], q0, **kwargs)
        ok, q_prev = r.success.copy(), r.q
        follow = {k: v for k, v in kwargs.items() if k != "restarts"}
        for i in range(1, W.shape[1]):
            r = self.inverse_kinematics(W[:, i], q_prev, restarts=0, **follow)
            jump = np.max(np.abs(r.q - q_prev), axis=1)
            ok &= r.success & (jump <= max_joint_jump)
            q_prev = r.q
        return ok
