"""Closing synthesised grasps onto the object (beyond the thesis).

The contact query densities of a few Gaussians are broad across the surface normal, so
an optimised grasp can leave a finger millimetres short of the object, which execution
fixes by closing the hand. :func:`close_to_contact` does that kinematically before the
grasp is reported: each joint moves, one at a time, in the demonstrated closing direction
(from the pre-grasp ``h^t`` to the grasp ``h^f``) up to the hand-configuration model's
extrapolation ``h(-beta) = (1 + beta) h^f - beta h^t``, and stops just before a link it
moves penetrates the object by more than ``tolerance``. The closed grasps are scored
again by the product of experts, so the reported log-values are those of the output.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra import registry
from mantra.geometry.hand_surface import surface_links
from mantra.interfaces.expert import ExpertContext, GraspBatch


def _moved_links(hand: Any, q: np.ndarray, j: int) -> np.ndarray:
    """Bool ``(n_links,)``: links whose pose depends on joint ``j`` (around ``q``)."""
    lim = np.asarray(hand.joint_limits, dtype=float)
    a, b = q.copy(), q.copy()
    a[j], b[j] = lim[j, 0], lim[j, 1]
    fa, fb = hand.forward_kinematics(np.stack([a, b]))
    return np.any(np.abs(fa - fb) > 1e-9, axis=1)


def close_to_contact(grasps: GraspBatch, context: ExpertContext, tolerance: float = 5e-4,
                     steps: int = 25, collision: Any = None) -> GraspBatch:
    """Close every joint of each grasp towards ``h(-beta)`` until contact (vectorised).

    Parameters
    ----------
    grasps : GraspBatch of B grasps
    context : ExpertContext with ``hand``, ``object_model`` and ``query``
    tolerance : float, default 5e-4
        Penetration (m) that counts as contact.
    steps : int, default 25
        Resolution of each joint's closing motion.
    collision : CollisionExpert, optional
        Used to measure penetration (default ``collision`` with its defaults).

    Returns
    -------
    GraspBatch with the same wrist poses and closed joints.
    """

    hand = context.hand
    hc = context.query.grasp_model.hand_configuration
    col = collision if collision is not None else registry.create("expert", "collision", {})
    lim = np.asarray(hand.joint_limits, dtype=float)
    target = np.clip((1 + hc.beta) * hc.grasp - hc.beta * hc.pregrasp, lim[:, 0], lim[:, 1])
    closing = np.sign(hc.grasp - hc.pregrasp)
    W = np.asarray(grasps.wrist_poses, dtype=float)
    Q = np.asarray(grasps.joints, dtype=float).copy()
    geo_links = surface_links(hand)
    names = list(hand.link_names)
    geo_index = np.array([names.index(ln) for ln in geo_links])
    ts = np.linspace(0.0, 1.0, steps)[1:]
    for j in np.nonzero(closing)[0]:
        moved = _moved_links(hand, hc.grasp, int(j))[geo_index]
        if not np.any(moved):
            continue
        # only joints short of the target in the closing direction move
        room = (target[j] - Q[:, j]) * closing[j] > 1e-12
        if not np.any(room):
            continue
        rows = np.nonzero(room)[0]
        cand = np.repeat(Q[rows][:, None], len(ts), axis=1)  # (R, S, n_joints)
        cand[:, :, j] = Q[rows, j][:, None] + ts[None] * (target[j] - Q[rows, j])[:, None]
        batch = GraspBatch(np.repeat(W[rows], len(ts), axis=0), cand.reshape(-1, Q.shape[1]))
        pen = col.penetration(batch, context)[:, moved].max(axis=1).reshape(len(rows), len(ts))
        start = col.penetration(GraspBatch(W[rows], Q[rows]), context)[:, moved].max(axis=1)
        # stop before the first step that penetrates more than the start (and tolerance)
        bad = pen > np.maximum(start, tolerance)[:, None]
        first_bad = np.where(bad.any(axis=1), bad.argmax(axis=1), len(ts))
        ok = first_bad > 0
        Q[rows[ok], j] = cand[ok, first_bad[ok] - 1, j]
    return GraspBatch(W, Q)
