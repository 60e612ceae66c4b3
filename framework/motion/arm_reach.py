"""The reach of an arm carrying the hand: home -> pre-grasp -> grasp, then the lift.

The floating hand of chapter 5's trials starts at its pre-grasp; a robot's hand starts
where its arm is. The trajectory tau whose safety section 6.1.4 estimates is the whole
reach: the arm moves from its home configuration to the pre-grasp in joint space (a
straight line in joint space, the motion a robot controller interpolates), then the wrist
follows the straight approach to the grasp pose (IK along Cartesian waypoints, Alg. 4, one
continuous branch: :meth:`mantra.kinematics.arm.Arm.trajectory_reachable`); after closing,
the wrist rises ``lift_height`` along the world +z (IK again).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.kinematics.arm import Arm

#: stage of each reach waypoint
STAGES = ("home", "transit", "pregrasp", "approach")


@dataclass
class ArmReach:
    """A planned arm reach (see the module docstring).

    Attributes
    ----------
    arm : Arm
        The arm, with its base and hand mount.
    q : array of shape (W, n_arm_joints)
        Joint waypoints, home first, the grasp last.
    wrist : array of shape (W, 7)
        Wrist (hand base) poses of ``q`` in the world (FK, not the IK targets).
    stage : list of str
        :data:`STAGES` entry of each waypoint (the last one, the grasp, is ``approach``).
    i_pregrasp : int
        Index of the pre-grasp waypoint.
    q_lift : array of shape (L, n_arm_joints)
        The lift after closing, from the grasp (excluded) up.
    reachable : bool
        Every IK target solved on one branch, and no moving link below the table top.
    reason : str
        Why not, ``""`` when reachable.
    """

    arm: Arm
    q: np.ndarray
    wrist: np.ndarray
    stage: list[str]
    i_pregrasp: int
    q_lift: np.ndarray
    reachable: bool
    reason: str = ""

    @property
    def n_waypoints(self) -> int:
        return len(self.q)

    def to_dict(self) -> dict[str, Any]:
        """What a trial records of the reach (JSON-able)."""
        return {"arm": self.arm.name, "arm_base": [float(x) for x in _pose(self.arm.base)],
                "arm_q": np.round(self.q, 5).tolist(),
                "arm_q_lift": np.round(self.q_lift, 5).tolist(),
                "arm_reachable": self.reachable, "arm_reason": self.reason,
                "arm_pregrasp_index": int(self.i_pregrasp)}

    @classmethod
    def from_dict(cls, d: dict[str, Any], mount: Any) -> ArmReach:
        """The reach a trial recorded (:meth:`to_dict`), to execute it again: the arm
        from pybullet_data at its recorded base with the hand at ``mount`` (the hand's
        :meth:`~mantra.interfaces.hand.URDFHand.flange_mount_pose`), the wrist poses by
        FK of the recorded joints. The stages are not recorded; every waypoint gets
        ``transit`` (execution does not read them)."""
        arm = Arm.from_pybullet_data(d["arm"], mount=mount, base=np.asarray(d["arm_base"]))
        q = np.asarray(d["arm_q"], dtype=float)
        return cls(arm, q, arm.wrist_pose(q), ["transit"] * len(q),
                   int(d["arm_pregrasp_index"]), np.asarray(d["arm_q_lift"], dtype=float),
                   bool(d.get("arm_reachable", True)), str(d.get("arm_reason", "")))


def _pose(T: np.ndarray) -> np.ndarray:
    from mantra.geometry.se3 import matrices_to_poses

    return matrices_to_poses(np.asarray(T)[None])[0]


def joint_path(q_from: np.ndarray, q_to: np.ndarray, max_step: float) -> np.ndarray:
    """Joint-space straight line ``(n, n_joints)`` from ``q_from`` (excluded) to ``q_to``
    (included), no joint moving more than ``max_step`` rad between waypoints."""
    d = np.asarray(q_to, dtype=float) - np.asarray(q_from, dtype=float)
    n = max(1, int(np.ceil(np.max(np.abs(d)) / max_step)))
    s = np.linspace(0.0, 1.0, n + 1)[1:, None]
    return q_from + s * d


def plan_arm_reach(arm: Arm, pregrasp: Any, grasp: Any, *, lift_height: float = 0.2,
                   q_home: Any = None, table_height: float | None = 0.0,
                   n_approach: int = 10, n_lift: int = 10, max_joint_step: float = 0.05,
                   max_joint_jump: float = 0.5, pos_tol: float = 0.005,
                   rot_tol: float = 0.05, restarts: int = 8, seed: int = 0) -> ArmReach:
    """Plan home -> ``pregrasp`` -> ``grasp`` (wrist poses ``(7,)``, world) and the lift.

    Parameters
    ----------
    arm : Arm
        With its ``base`` (world pose of its root) and ``mount`` (flange -> wrist).
    pregrasp, grasp : array-like of shape (7,)
        Wrist poses: the grasp's own pre-grasp (its ``trajectory[0]``) and grasp pose.
    lift_height : float, default 0.2
        The wrist rises this much after closing (m).
    q_home : array-like of shape (n_arm_joints,), optional
        Default ``arm.home``.
    table_height : float or None, default 0.0
        A moving link's surface below this height anywhere on the reach makes it
        unreachable (the arm would pass through the table); None: no check.
    n_approach, n_lift : int
        Cartesian IK waypoints of the approach and of the lift.
    max_joint_step : float, default 0.05
        Largest joint change (rad) between transit waypoints: fine enough that the swept
        link surfaces leave no gaps wider than a few centimetres at the hand.
    max_joint_jump, pos_tol, rot_tol, restarts
        :meth:`Arm.trajectory_reachable` (IK branch continuity and tolerances).

    Returns
    -------
    ArmReach
    """
    q_home = arm.home if q_home is None else np.asarray(q_home, dtype=float)
    if q_home.shape != (arm.n_joints,) or not np.all(np.isfinite(q_home)):
        raise KinematicsError(f"the arm's home configuration must be {arm.n_joints} finite "
                              f"joint values ({arm.joint_names}); got {np.shape(q_home)}")
    pre = np.asarray(pregrasp, dtype=float)
    gr = np.asarray(grasp, dtype=float)
    s = np.linspace(0.0, 1.0, n_approach + 1)[:, None]
    approach = np.repeat(gr[None], n_approach + 1, axis=0)  # the grasp's orientation...
    approach[:, :3] = (1 - s) * pre[:3] + s * gr[:3]  # ... on the straight approach
    if not np.allclose(pre[3:], gr[3:]):  # a pre-grasp turned from the grasp: slerp
        from scipy.spatial.transform import Rotation, Slerp

        approach[:, 3:] = Slerp([0.0, 1.0], Rotation.from_quat([pre[3:], gr[3:]]))(
            s[:, 0]).as_quat()
    lift = np.repeat(gr[None], n_lift, axis=0)
    lift[:, 2] += np.linspace(0.0, lift_height, n_lift + 1)[1:]
    targets = np.concatenate([approach, lift])
    r = arm.trajectory_reachable(targets, q_home, max_joint_jump=max_joint_jump,
                                 pos_tol=pos_tol, rot_tol=rot_tol, restarts=restarts, rng=seed)
    q_pre = r.q[0]
    transit = joint_path(q_home, q_pre, max_joint_step)
    Q = np.concatenate([q_home[None], transit, r.q[1:n_approach + 1]])
    stage = (["home"] + ["transit"] * (len(transit) - 1) + ["pregrasp"]
             + ["approach"] * n_approach)
    reason = ""
    low = (float(arm.link_points(Q, spacing=0.03)[..., 2].min())
           if table_height is not None else np.inf)
    if not r.success[: n_approach + 1].all():
        reason = (f"the arm does not reach {int((~r.success[:n_approach + 1]).sum())} of the "
                  f"{n_approach + 1} approach waypoints (IK, pos_tol {pos_tol} m)")
    elif table_height is not None and low < table_height:
        reason = (f"the arm's links pass {table_height - low:.3f} m below the table top "
                  "on the reach (from home to the grasp)")
    elif not r.success.all():
        reason = f"the arm cannot lift the hand {lift_height} m from the grasp (IK)"
    elif r.max_joint_jump > max_joint_jump:
        reason = (f"the IK solutions along the approach jump {r.max_joint_jump:.2f} rad "
                  f"(> {max_joint_jump}): no continuous motion")
    return ArmReach(arm, Q, arm.wrist_pose(Q), stage, len(transit), r.q[n_approach + 1:],
                    not reason, reason)
