"""Building grasp demonstrations kinematically (for the bundled demos and tests).

A demonstration needs a hand posture touching the object. :func:`top_down_demonstration`
lowers the open hand along its approach axis onto an object cloud until it is
``clearance`` above it (or to a given height), then closes each degree of actuation (DoA)
from the pre-grasp to the grasp actuation, one at a time, stopping each just before any
link penetrates the cloud: the kinematic analogue of closing a real hand until contact.
The waypoints are the pre-grasp (retreated), the approach (open hand at the grasp pose)
and the grasp.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from mantra.grasp.demonstration import Demonstration
from mantra.interfaces.expert import ExpertContext, GraspBatch


class _Cloud:
    def __init__(self, points: np.ndarray, normals: np.ndarray) -> None:
        self.points, self.normals = points, normals


def _penetration(hand: Any, cloud: _Cloud, wrists: np.ndarray, joints: np.ndarray,
                 collision: Any) -> np.ndarray:
    ctx = ExpertContext(hand=hand, object_model=cloud)
    return collision.penetration(GraspBatch(wrists, joints), ctx).max(axis=1)


def close_hand(hand: Any, wrist: np.ndarray, points: np.ndarray, normals: np.ndarray,
               a_open: np.ndarray, a_closed: np.ndarray, tolerance: float = 5e-4,
               steps: int = 101) -> np.ndarray:
    """Actuation ``(n_doa,)`` closing every DoA from ``a_open`` towards ``a_closed`` until
    a link would penetrate the cloud by more than ``tolerance`` (m)."""
    from mantra import registry

    collision = registry.create("expert", "collision", {"n_per_link": 96})
    cloud = _Cloud(np.asarray(points, float), np.asarray(normals, float))
    a = np.asarray(a_open, dtype=float).copy()
    ts = np.linspace(0.0, 1.0, steps)
    for k in range(len(a)):
        if a_closed[k] == a_open[k]:
            continue
        A = np.repeat(a[None], steps, axis=0)
        A[:, k] = a_open[k] + ts * (a_closed[k] - a_open[k])
        Q = hand.actuation_to_joints(A)
        pen = _penetration(hand, cloud, np.repeat(wrist[None], steps, axis=0), Q, collision)
        bad = np.nonzero(pen > tolerance)[0]
        last = steps - 1 if len(bad) == 0 else max(int(bad[0]) - 1, 0)
        a[k] = A[last, k]
    return a


def top_down_demonstration(hand: Any, points: np.ndarray, normals: np.ndarray,
                           yaw: float = 0.0, height: float | None = None,
                           clearance: float = 0.005, retreat: float = 0.1,
                           centre_xy: Any = (0.0, 0.0), closed_actuation: Any = None
                           ) -> Demonstration:
    """A grasp from the top of an object standing on ``z = 0``.

    Parameters
    ----------
    hand : URDFHand
    points, normals : arrays of shape (N, 3)
    yaw : float
        Rotation (rad) of the hand about the world z axis.
    height : float, optional
        Wrist height; default: the lowest collision-free height of the open hand plus
        ``clearance``.
    retreat : float
        Distance of the pre-grasp waypoint above the grasp along the approach axis.
    centre_xy : 2 floats
        World ``(x, y)`` of the wrist.
    closed_actuation : array of shape (n_doa,), optional
        Actuation the fingers close towards (default ``hand.grasp_actuation``).
    """
    from mantra import registry

    collision = registry.create("expert", "collision", {"n_per_link": 96})
    cloud = _Cloud(np.asarray(points, float), np.asarray(normals, float))
    q_rot = (Rotation.from_euler("z", yaw) * Rotation.from_euler("x", np.pi)).as_quat()
    a_open = np.asarray(hand.pregrasp_actuation or (0.0,) * hand.n_actuated, dtype=float)
    a_closed = np.asarray(closed_actuation if closed_actuation is not None else
                          (hand.grasp_actuation or (1.0,) * hand.n_actuated), dtype=float)
    q_open = hand.actuation_to_joints(a_open)[0]
    cx, cy = (float(c) for c in centre_xy)
    if height is None:
        top = float(np.max(points[:, 2]))
        hs = np.linspace(top + 0.4, 0.0, 801)
        W = np.array([[cx, cy, h, *q_rot] for h in hs])
        pen = _penetration(hand, cloud, W, np.repeat(q_open[None], len(hs), axis=0), collision)
        bad = np.nonzero(pen > 0)[0]
        first = len(hs) - 1 if len(bad) == 0 else max(int(bad[0]) - 1, 0)
        height = float(hs[first]) + clearance
    wrist = np.array([cx, cy, height, *q_rot])
    a = close_hand(hand, wrist, points, normals, a_open, a_closed)
    q_grasp = hand.actuation_to_joints(a)[0]
    pre = wrist.copy()
    pre[2] += retreat
    return Demonstration(hand=hand.name, points=np.asarray(points, float),
                         normals=np.asarray(normals, float),
                         wrist_poses=np.stack([pre, wrist, wrist]),
                         joints=np.stack([q_open, q_open, q_grasp]),
                         joint_names=list(hand.joint_names), source=f"<{hand.name} top-down>")
