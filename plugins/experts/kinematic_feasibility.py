"""Kinematic feasibility expert (thesis section 5.2.4.3): a hard reachability constraint.

A grasp is accepted (log-value 0) when the arm carrying the hand reaches every waypoint
of its reach trajectory (pre-grasp, grasp, lift; :func:`mantra.motion.reach.reach_waypoints`) by
inverse kinematics on one continuous IK branch, and rejected (``-inf``) otherwise; in the
product of experts (eq. 5.21) this is rejection sampling.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.geometry import se3
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps
from mantra.kinematics.arm import Arm
from mantra.motion.reach import reach_waypoints


class KinematicFeasibilityExpert(BaseExpert):
    """Hard expert: the arm reaches the pre-grasp, grasp and lift wrist poses by IK.

    Parameters
    ----------
    arm : {"kuka_iiwa", "panda"}, default "kuka_iiwa"
        Arm from ``pybullet_data`` (see :class:`mantra.kinematics.arm.Arm`).
    base_pose : 7 floats, default [-0.55, 0, 0, 0, 0, 0, 1]
        Pose of the arm's base in the world (objects near the origin).
    mount : 7 floats, default identity
        Flange -> wrist (hand base) transform.
    approach_axis : 3 floats, default [0, 0, 1]
        Approach axis of the hand in the wrist frame.
    pregrasp_distance, lift_height : float, default 0.1
        Reach trajectory (m).
    pos_tol, rot_tol : float, default 0.005 m, 0.05 rad
        IK success thresholds.
    restarts : int, default 2
        Random IK restarts for the first waypoint.
    max_joint_jump : float, default 0.5
        Largest joint change (rad) between consecutive waypoints.
    """

    name: ClassVar[str] = "kinematic_feasibility"
    hard: ClassVar[bool] = True

    class Params(Params):
        arm: Literal["kuka_iiwa", "panda"] = "kuka_iiwa"
        base_pose: list[float] = Field(default_factory=lambda: [-0.55, 0.0, 0.0, 0, 0, 0, 1.0],
                                       min_length=7, max_length=7)
        mount: list[float] = Field(default_factory=lambda: [0.0, 0, 0, 0, 0, 0, 1.0],
                                   min_length=7, max_length=7)
        approach_axis: list[float] = Field(default_factory=lambda: [0.0, 0.0, 1.0],
                                           min_length=3, max_length=3)
        pregrasp_distance: float = Field(0.1, ge=0)
        lift_height: float = Field(0.1, ge=0)
        pos_tol: float = Field(0.005, gt=0)
        rot_tol: float = Field(0.05, gt=0)
        restarts: int = Field(2, ge=0)
        max_joint_jump: float = Field(0.5, gt=0)

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._arm: Any = None

    @property
    def arm(self) -> Any:
        if self._arm is None:
            self._arm = Arm.from_pybullet_data(self.params.arm, mount=np.asarray(self.params.mount))
        return self._arm

    def reachable(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Bool ``(B,)``: every waypoint of each grasp's reach trajectory is reachable."""
        W, _ = validate_grasps(grasps)
        p = self.params
        traj = reach_waypoints(W, p.approach_axis, p.pregrasp_distance, p.lift_height)
        B, n_wp = traj.shape[:2]
        base_inv = se3.inverse(np.asarray(p.base_pose, dtype=float))
        local = se3.compose(base_inv, traj.reshape(-1, 7)).reshape(B, n_wp, 7)
        return np.asarray(self.arm.trajectories_reachable(
            local, max_joint_jump=p.max_joint_jump, pos_tol=p.pos_tol, rot_tol=p.rot_tol,
            restarts=p.restarts, rng=0), dtype=bool)

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        return np.where(self.reachable(grasps, context), 0.0, -np.inf)


@hookimpl
def mantra_register(registry):
    registry.add("expert", KinematicFeasibilityExpert)
