"""Reach-to-grasp trajectories: approach along the hand's approach axis, close, lift.

The wrist frame's +z is the approach axis of every built-in hand (see
:mod:`mantra.interfaces.hand`), so the pre-grasp wrist pose is the grasp pose moved back by
``approach_distance`` along its own -z; the lift moves the grasped object up along the
world +z (the frame ``wrist_pose`` is given in).

Two forms, one geometry (thesis section 5.5, "Modularity"): :func:`reach_waypoints`, the
batched three key wrist poses (pre-grasp, grasp, lift) used to score the reachability of
many grasps at once and stored with every synthesised grasp; :func:`reach_trajectory`, the
dense single-grasp motion with hand joints for execution
(:meth:`mantra.grasp.synthesis.Grasp.execution_waypoints`), interpolated between them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.geometry import se3

#: names of the waypoints returned by :func:`reach_waypoints`
WAYPOINTS = ("pregrasp", "grasp", "lift")


def reach_waypoints(wrist_poses: Any, approach_axis: Any = (0.0, 0.0, 1.0),
                    pregrasp_distance: float = 0.1, lift_height: float = 0.1) -> np.ndarray:
    """Wrist waypoints ``(B, 3, 7)``: pre-grasp, grasp, lift (see :data:`WAYPOINTS`).

    Parameters
    ----------
    wrist_poses : array of shape (B, 7) or (7,)
        Grasp wrist poses (world). A single pose gives ``(3, 7)``.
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
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-9:
        raise ValidationError(
            f"approach_axis must be a finite non-zero 3-vector (the direction the hand "
            f"moves onto the object, wrist frame); got {np.asarray(approach_axis).tolist()}; "
            "the built-in hands approach along [0, 0, 1]")
    a = a / np.linalg.norm(a)
    for nm, v in (("pregrasp_distance", pregrasp_distance), ("lift_height", lift_height)):
        if not (np.isfinite(v) and v >= 0):
            raise ValidationError(f"{nm} must be a finite distance >= 0 (m); got {v!r}")
    R = se3.to_matrix(W)[:, :3, :3]
    pre = W.copy()
    pre[:, :3] -= pregrasp_distance * (R @ a)
    lift = W.copy()
    lift[:, 2] += lift_height
    out = np.stack([pre, W, lift], axis=1)
    return out[0] if single else out


def reach_trajectory(wrist_pose: Any, q_pregrasp: Any, q_grasp: Any,
                     approach_distance: float = 0.1, lift_height: float = 0.1, *,
                     n_approach: int = 5, n_close: int = 3, n_lift: int = 3,
                     reach_only: bool = False) -> list[tuple[np.ndarray, np.ndarray]]:
    """Waypoints ``(wrist pose (7,), hand joints (n_joints,))`` of a reach-to-grasp motion.

    1. pre-grasp: ``approach_distance`` back along the wrist's -z, hand at ``q_pregrasp``;
    2. ``n_approach`` straight-line steps to ``wrist_pose`` (hand still open);
    3. ``n_close`` steps closing the hand from ``q_pregrasp`` to ``q_grasp`` in place;
    4. ``n_lift`` steps lifting the wrist by ``lift_height`` along the world +z.

    Parameters
    ----------
    wrist_pose : array-like of shape (7,)
        Grasp wrist pose ``[t, qx, qy, qz, qw]`` in the world (or arm base) frame.
    q_pregrasp, q_grasp : array-like of shape (n_joints,)
    approach_distance, lift_height : float, metres, >= 0
    reach_only : bool, default False
        Return only stages 1-2 (what a simulation backend's ``execute_grasp`` takes: it
        closes the hand and lifts by itself).

    Returns
    -------
    list of (pose, q), length ``1 + n_approach + n_close + n_lift`` (``1 + n_approach``
    with ``reach_only``)
    """
    W = se3.validate_poses(np.asarray(wrist_pose, dtype=float), "wrist_pose")
    if W.ndim != 1:
        raise ValidationError(f"wrist_pose must be one pose of shape (7,); got {np.shape(wrist_pose)}")
    q0, q1 = np.asarray(q_pregrasp, dtype=float), np.asarray(q_grasp, dtype=float)
    if q0.ndim != 1 or q0.shape != q1.shape or not (np.all(np.isfinite(q0)) and np.all(np.isfinite(q1))):
        raise ValidationError(f"q_pregrasp and q_grasp must be finite vectors of one length; "
                              f"got shapes {q0.shape} and {q1.shape}")
    for nm, v in (("approach_distance", approach_distance), ("lift_height", lift_height)):
        if not np.isfinite(v) or v < 0:
            raise ValidationError(f"The '{nm}' parameter must be >= 0. Got {v!r} instead.")
    for nm, k in (("n_approach", n_approach), ("n_close", n_close), ("n_lift", n_lift)):
        if k < 1:
            raise ValidationError(f"The '{nm}' parameter must be >= 1. Got {k!r} instead.")
    back = reach_waypoints(W, (0.0, 0.0, 1.0), approach_distance, lift_height)[0]
    out: list[tuple[np.ndarray, np.ndarray]] = [(back, q0.copy())]
    for s in np.linspace(0.0, 1.0, n_approach + 1)[1:]:
        p = back.copy()
        p[:3] = (1 - s) * back[:3] + s * W[:3]
        out.append((p, q0.copy()))
    if reach_only:
        return out
    for s in np.linspace(0.0, 1.0, n_close + 1)[1:]:
        out.append((W.copy(), (1 - s) * q0 + s * q1))
    for s in np.linspace(0.0, 1.0, n_lift + 1)[1:]:
        p = W.copy()
        p[2] += s * lift_height
        out.append((p, q1.copy()))
    return out


def trajectory_arrays(traj: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Stack a trajectory into wrist poses ``(n, 7)`` and joints ``(n, n_joints)``."""
    return np.stack([p for p, _ in traj]), np.stack([q for _, q in traj])
