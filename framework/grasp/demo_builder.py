"""Building grasp demonstrations kinematically (for the bundled demos and tests).

A demonstration needs a hand posture touching the object. :func:`approach_demonstration`
places the hand at a given wrist pose (pre-shaped, optionally just short of contact) and
closes it: :func:`close_hand` closes each degree of actuation (DoA) from the pre-grasp to
the grasp actuation, one at a time, stopping each just before any link penetrates the
cloud (the kinematic analogue of closing a real hand until contact);
:func:`adaptive_close` instead stops only the joints that move a touching link, the
analogue of an adaptive synergy (needed by one-DoA hands such as the SoftHand).
:func:`top_down_demonstration` lowers the hand from above onto an object standing on the
table until it is ``clearance`` above it (or to a given height). The waypoints are the
pre-grasp (retreated along the approach axis), the approach (pre-shaped hand at the grasp
pose) and the grasp.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from mantra.geometry.hand_penetration import HandPenetration, PointCloud
from mantra.geometry.hand_surface import link_surface
from mantra.grasp.demonstration import Demonstration
from mantra.interfaces.expert import GraspBatch


def _penetration(hand: Any, cloud: PointCloud, wrists: np.ndarray, joints: np.ndarray,
                 measure: HandPenetration) -> np.ndarray:
    return measure.depth(hand, cloud, GraspBatch(wrists, joints).world_link_poses(hand)).max(
        axis=1)


def close_hand(hand: Any, wrist: np.ndarray, points: np.ndarray, normals: np.ndarray,
               a_open: np.ndarray, a_closed: np.ndarray, tolerance: float = 5e-4,
               steps: int = 101, table_height: float | None = None) -> np.ndarray:
    """Actuation ``(n_doa,)`` closing every DoA from ``a_open`` towards ``a_closed`` until
    a link would penetrate the cloud (or go below ``z = table_height``) by more than
    ``tolerance`` (m)."""

    measure = HandPenetration(n_per_link=96, table_height=table_height)
    cloud = PointCloud(np.asarray(points, float), np.asarray(normals, float))
    a = np.asarray(a_open, dtype=float).copy()
    ts = np.linspace(0.0, 1.0, steps)
    for k in range(len(a)):
        if a_closed[k] == a_open[k]:
            continue
        A = np.repeat(a[None], steps, axis=0)
        A[:, k] = a_open[k] + ts * (a_closed[k] - a_open[k])
        Q = hand.actuation_to_joints(A)
        pen = _penetration(hand, cloud, np.repeat(wrist[None], steps, axis=0), Q, measure)
        bad = np.nonzero(pen > tolerance)[0]
        last = steps - 1 if len(bad) == 0 else max(int(bad[0]) - 1, 0)
        a[k] = A[last, k]
    return a


def _ancestor_joints(hand: Any) -> dict[str, list[int]]:
    """For every link, the indices (in ``hand.joint_names``) of the movable joints that move
    it, mimic followers included."""
    index = {n: i for i, n in enumerate(hand.joint_names)}
    by_child = {j.child: j for j in hand.model.joints}
    followers: dict[str, list[str]] = {}
    for j in hand.model.joints:
        if j.mimic_joint:
            followers.setdefault(j.mimic_joint, []).append(j.name)
    out: dict[str, list[int]] = {}
    for link in hand.link_names:
        idx, lk = [], link
        while lk in by_child:
            j = by_child[lk]
            for name in (j.name, *followers.get(j.name, ())):
                if name in index:
                    idx.append(index[name])
            lk = j.parent
        out[link] = idx
    return out


def adaptive_close(hand: Any, wrist: np.ndarray, points: np.ndarray, normals: np.ndarray,
                   a_open: np.ndarray, a_closed: np.ndarray, tolerance: float = 5e-4,
                   steps: int = 101, table_height: float | None = None) -> np.ndarray:
    """Joints ``(n_joints,)`` of an adaptive closure from ``a_open`` towards ``a_closed``.

    The kinematic analogue of an adaptive synergy (Catalano et al., IJRR 2014, the
    SoftHand's single tendon; thesis section 5.4): every joint follows the synergy path, but
    when a link would penetrate the cloud by more than ``tolerance`` (m) the joints that move
    that link stop where they are, while the others (the rest of the finger beyond the
    contact, the other fingers) go on closing. :func:`close_hand` instead stops a whole DoA
    at its first contact, which leaves a one-DoA hand touching with a single link.
    """

    measure = HandPenetration(n_per_link=96, table_height=table_height)
    cloud = PointCloud(np.asarray(points, float), np.asarray(normals, float))

    links = link_surface(hand, None, n_per_link=96).links
    moves = _ancestor_joints(hand)
    A = np.asarray(a_open, float) + np.linspace(0.0, 1.0, steps)[:, None] * (
        np.asarray(a_closed, float) - np.asarray(a_open, float))
    path = hand.actuation_to_joints(A)  # (steps, n_joints)
    q = path[0].copy()
    frozen = np.zeros(len(q), dtype=bool)
    W = np.asarray(wrist, float)[None]
    for k in range(1, steps):
        cand = np.where(frozen, q, path[k])
        for _ in range(len(links)):  # revert the joints of penetrating links until none is
            poses = GraspBatch(W, cand[None]).world_link_poses(hand)
            pen = measure.depth(hand, cloud, poses)[0]
            bad = [i for ln, p in zip(links, pen, strict=True) if p > tolerance
                   for i in moves[ln] if not frozen[i]]
            if not bad:
                break
            frozen[bad] = True
            cand = np.where(frozen, q, path[k])
        q = cand
        if frozen.all():
            break
    return q


def top_down_demonstration(hand: Any, points: np.ndarray, normals: np.ndarray,
                           yaw: float = 0.0, height: float | None = None,
                           clearance: float = 0.005, retreat: float = 0.1,
                           centre_xy: Any = (0.0, 0.0), closed_actuation: Any = None,
                           open_actuation: Any = None) -> Demonstration:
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
    open_actuation : array of shape (n_doa,), optional
        Pre-shape of the approach (default ``hand.pregrasp_actuation``): the fingers start
        closing from here. A pre-shape close to the object keeps the closing motion short,
        as a human demonstrator pre-shapes the hand before touching.
    """

    measure = HandPenetration(n_per_link=96)
    cloud = PointCloud(np.asarray(points, float), np.asarray(normals, float))
    q_rot = (Rotation.from_euler("z", yaw) * Rotation.from_euler("x", np.pi)).as_quat()
    a_open = np.asarray(open_actuation if open_actuation is not None else
                        (hand.pregrasp_actuation or (0.0,) * hand.n_actuated), dtype=float)
    a_closed = np.asarray(closed_actuation if closed_actuation is not None else
                          (hand.grasp_actuation or (1.0,) * hand.n_actuated), dtype=float)
    q_open = hand.actuation_to_joints(a_open)[0]
    cx, cy = (float(c) for c in centre_xy)
    if height is None:
        top = float(np.max(points[:, 2]))
        hs = np.linspace(top + 0.4, 0.0, 801)
        W = np.array([[cx, cy, h, *q_rot] for h in hs])
        pen = _penetration(hand, cloud, W, np.repeat(q_open[None], len(hs), axis=0), measure)
        bad = np.nonzero(pen > 0)[0]
        first = len(hs) - 1 if len(bad) == 0 else max(int(bad[0]) - 1, 0)
        height = float(hs[first]) + clearance
    wrist = np.array([cx, cy, height, *q_rot])
    return approach_demonstration(hand, points, normals, wrist, retreat=retreat,
                                  open_actuation=a_open, closed_actuation=a_closed)


def approach_demonstration(hand: Any, points: np.ndarray, normals: np.ndarray, wrist: Any,
                           retreat: float = 0.1, open_actuation: Any = None,
                           closed_actuation: Any = None, adaptive: bool = False,
                           preshape_margin: float | None = None,
                           table_height: float | None = None) -> Demonstration:
    """A grasp at a given wrist pose, approached along the hand's approach axis.

    The hand, pre-shaped to ``open_actuation``, moves from ``retreat`` m back along its
    approach axis (the wrist frame's +z, the palm normal) to ``wrist``, then closes every
    DoA towards ``closed_actuation`` until contact (:func:`close_hand`).

    Parameters
    ----------
    hand : URDFHand
    points, normals : arrays of shape (N, 3)
        Object cloud in the world frame.
    wrist : array of shape (7,)
        World pose of the wrist at the grasp.
    retreat : float
        Distance (m) of the pre-grasp waypoint behind the grasp along the approach axis.
    open_actuation, closed_actuation : arrays of shape (n_doa,), optional
        Pre-shape and the actuation the fingers close towards (default
        ``hand.pregrasp_actuation`` and ``hand.grasp_actuation``).
    adaptive : bool
        Close with :func:`adaptive_close` (links stop on contact, the rest goes on) instead
        of :func:`close_hand` (each DoA stops at its first contact).
    preshape_margin : float, optional
        Pre-shape the hand this much actuation short of contact: the hand is first closed
        from ``open_actuation`` until contact (:func:`close_hand`), and every closing DoA
        is opened back by ``preshape_margin`` (not past ``open_actuation``). The approach
        and the closing start from that pre-shape, so the closing motion is short, as a
        demonstrator pre-shapes the hand before touching.
    table_height : float, optional
        A table at this height: the closing also stops before a link goes below it.

    Returns
    -------
    Demonstration
        Waypoints: pre-grasp (retreated, pre-shaped), approach (pre-shaped, at ``wrist``)
        and the grasp.
    """
    wrist = np.asarray(wrist, dtype=float).reshape(7)
    a_open = np.asarray(open_actuation if open_actuation is not None else
                        (hand.pregrasp_actuation or (0.0,) * hand.n_actuated), dtype=float)
    a_closed = np.asarray(closed_actuation if closed_actuation is not None else
                          (hand.grasp_actuation or (1.0,) * hand.n_actuated), dtype=float)
    if preshape_margin is not None:
        a_touch = close_hand(hand, wrist, points, normals, a_open, a_closed,
                             table_height=table_height)
        closing = a_closed != a_open
        a_open = np.where(closing, a_open + np.sign(a_closed - a_open) * np.maximum(
            0.0, np.abs(a_touch - a_open) - preshape_margin), a_open)
    q_open = hand.actuation_to_joints(a_open)[0]
    if adaptive:
        q_grasp = adaptive_close(hand, wrist, points, normals, a_open, a_closed,
                                 table_height=table_height)
    else:
        q_grasp = hand.actuation_to_joints(close_hand(hand, wrist, points, normals, a_open,
                                                      a_closed, table_height=table_height))[0]
    pre = wrist.copy()
    axis = np.round(Rotation.from_quat(wrist[3:]).apply([0.0, 0.0, 1.0]), 12)  # approach
    pre[:3] -= retreat * axis
    return Demonstration(hand=hand.name, points=np.asarray(points, float),
                         normals=np.asarray(normals, float),
                         wrist_poses=np.stack([pre, wrist, wrist]),
                         joints=np.stack([q_open, q_open, q_grasp]),
                         joint_names=list(hand.joint_names), source=f"<{hand.name} approach>")
