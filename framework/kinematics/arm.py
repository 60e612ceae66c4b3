"""Robot arms with a hand mounted at the flange: FK, IK and reach-trajectory reachability.

Arms are plain kernel classes (not a registry kind): ``Arm.from_pybullet_data("kuka_iiwa")``
or ``Arm.from_pybullet_data("panda")``; any URDF works through :meth:`Arm.from_urdf`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.kinematics.ik import IKResult, quat_to_matrix, solve_ik
from mantra.kinematics.tree import KinematicTree, matrices_to_poses
from mantra.kinematics.urdf import parse_urdf

#: arms shipped with pybullet_data: (relative URDF path, flange link)
PYBULLET_ARMS = {
    "kuka_iiwa": ("kuka_iiwa/model.urdf", "lbr_iiwa_link_7"),
    "panda": ("franka_panda/panda.urdf", "panda_link8"),
}


def pose_to_matrix(pose: Sequence[float]) -> np.ndarray:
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
    """

    def __init__(self, urdf_path: str, flange_link: str, mount: Any = None) -> None:
        # arm URDFs often reference meshes that are not shipped; drop those collision
        # elements with a warning instead of refusing the arm (kinematics does not need them)
        self.urdf_path = str(urdf_path)
        self.model = parse_urdf(urdf_path, mesh_policy="ignore")
        self.tree = KinematicTree(self.model, end_link=flange_link)
        self.flange_link = flange_link
        self.set_mount(mount)

    @classmethod
    def from_urdf(cls, urdf_path: str, flange_link: str, mount: Any = None) -> Arm:
        return cls(urdf_path, flange_link, mount)

    @classmethod
    def from_pybullet_data(cls, name: str, mount: Any = None) -> Arm:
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
        return cls(os.path.join(pybullet_data.getDataPath(), rel), flange, mount)

    def set_mount(self, mount: Any) -> None:
        """Set the flange -> wrist transform (4x4 matrix or 7-pose; None for identity)."""
        if mount is None:
            self.mount = np.eye(4)
        else:
            m = np.asarray(mount, dtype=float)
            self.mount = pose_to_matrix(m) if m.shape == (7,) else m
            if self.mount.shape != (4, 4) or not np.all(np.isfinite(self.mount)):
                raise KinematicsError(f"mount must be a 4x4 transform or a 7-pose; got {np.shape(mount)}")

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
        """Wrist (hand base) pose ``(B, 7)`` in the arm's base frame for ``q (B, n_joints)``."""
        arr, _ = self.tree.validate_q(q)
        T = self.tree.link_matrices(arr)[:, self.tree.link_index(self.flange_link)] @ self.mount
        return matrices_to_poses(T)

    def inverse_kinematics(self, wrist_poses: Any, q0: Any | None = None, **kwargs: Any) -> IKResult:
        """Batched DLS IK (Alg. 4) of the wrist frame; keywords go to :func:`solve_ik`."""
        return solve_ik(self.tree, self.flange_link, wrist_poses, q0, tool=self.mount, **kwargs)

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
            Wrist poses in the arm base frame.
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
