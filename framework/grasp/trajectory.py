"""Reach trajectories of grasps: pre-grasp, grasp, lift (thesis section 5.5, "Modularity").

A synthesised grasp is executed as a wrist trajectory: from a pre-grasp pose retreated
along the hand's approach axis, to the grasp, then lifted along the world ``z`` axis.
This is the batched three-waypoint form used to score reachability of many grasps at once;
:func:`mantra.motion.reach.reach_trajectory` gives the dense single-grasp motion for
execution (:meth:`mantra.grasp.synthesis.Grasp.execution_waypoints`), with the same
conventions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.geometry import se3

#: names of the waypoints returned by :func:`reach_trajectory`
WAYPOINTS = ("pregrasp", "grasp", "lift")


def reach_trajectory(wrist_poses: Any, approach_axis: Any = (0.0, 0.0, 1.0),
                     pregrasp_distance: float = 0.1, lift_height: float = 0.1) -> np.ndarray:
    """Wrist waypoints ``(B, 3, 7)``: pre-grasp, grasp, lift.

    Parameters
    ----------
    wrist_poses : array of shape (B, 7) or (7,)
        Grasp wrist poses (world).
    approach_axis : 3 floats, default (0, 0, 1)
        Direction, in the wrist frame, in which the hand moves onto the object.
    pregrasp_distance : float, default 0.1
        Retreat (m) of the pre-grasp pose against the approach axis.
    lift_height : float, default 0.1
        Lift (m) along world +z after closing.
    """
    W, single = np.asarray(wrist_poses, dtype=float), False
    if W.ndim == 1:
        W, single = W[None], True
    W = se3.validate_poses(W, "wrist_poses")
    a = np.asarray(approach_axis, dtype=float)
    a = a / np.linalg.norm(a)
    R = se3.to_matrix(W)[:, :3, :3]
    pre = W.copy()
    pre[:, :3] -= pregrasp_distance * (R @ a)
    lift = W.copy()
    lift[:, 2] += lift_height
    out = np.stack([pre, W, lift], axis=1)
    return out[0] if single else out
