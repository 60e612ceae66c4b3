"""Closing synthesised grasps onto the object (beyond the thesis).

The contact query densities of a few Gaussians are broad across the surface normal, so
an optimised grasp can leave a finger millimetres short of the object, which execution
fixes by closing the hand. :func:`close_to_contact` does that kinematically before the
grasp is reported: each degree of actuation (DoA: the hand's synergy map, so mimic and
synergy-coupled joints move together) moves, one at a time, in the demonstrated closing direction
(from the pre-grasp ``h^t`` to the grasp ``h^f``) up to the hand-configuration model's
extrapolation ``h(-beta) = (1 + beta) h^f - beta h^t`` (in actuation), and stops just before
a link it moves penetrates the object by more than ``tolerance``. The closed grasps are scored
again by the product of experts, so the reported log-values are those of the output.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.geometry.hand_penetration import HandPenetration
from mantra.geometry.hand_surface import surface_links
from mantra.interfaces.expert import ExpertContext, GraspBatch, MeasuresPenetration


def _actuation_maps(hand: Any) -> tuple[Any, Any, np.ndarray]:
    """``(to_a, from_a, range)``: joints ``(B, n_joints)`` to actuation ``(B, n_doa)``,
    back, and the actuation range ``(n_doa, 2)``.

    Hands with a synergy map (:class:`~mantra.interfaces.hand.URDFHand` with DoA) close
    in actuation space, so coupled joints (mimic jaws, synergies) move together; a hand
    without one closes joint by joint (its joints are its DoA)."""
    if getattr(hand, "n_actuated", 0) and hasattr(hand, "joints_to_actuation"):
        unit = np.tile([0.0, 1.0], (int(hand.n_actuated), 1))
        return hand.joints_to_actuation, hand.actuation_to_joints, unit
    lim = np.asarray(hand.joint_limits, dtype=float)
    return (lambda q: np.atleast_2d(np.asarray(q, dtype=float)).copy(),
            lambda a: np.clip(np.atleast_2d(a), lim[:, 0], lim[:, 1]), lim)


def _moved_links(hand: Any, from_a: Any, a: np.ndarray, k: int, lo: float, hi: float
                 ) -> np.ndarray:
    """Bool ``(n_links,)``: links whose pose depends on actuation ``k`` (around ``a``)."""
    x, y = a.copy(), a.copy()
    x[k], y[k] = lo, hi
    fa, fb = hand.forward_kinematics(from_a(np.stack([x, y])))
    return np.any(np.abs(fa - fb) > 1e-9, axis=1)


def close_to_contact(grasps: GraspBatch, context: ExpertContext, tolerance: float = 5e-4,
                     steps: int = 25,
                     collision: MeasuresPenetration | None = None) -> GraspBatch:
    """Close each grasp's DoA, one at a time, towards ``h(-beta)`` until contact.

    Each degree of actuation (the hand's synergy map, :meth:`URDFHand.actuation_to_joints`;
    the joints themselves for a hand without one) moves in the demonstrated closing
    direction, so coupled joints stay coupled. Vectorised over the grasps.

    Parameters
    ----------
    grasps : GraspBatch of B grasps
    context : ExpertContext with ``hand``, ``object_model`` and ``query``
    tolerance : float, default 5e-4
        Penetration (m) that counts as contact.
    steps : int, default 25
        Resolution of each DoA's closing motion.
    collision : MeasuresPenetration, optional
        The expert that measures penetration (synthesis passes the one in its expert set,
        so closing sees the ranking's object and table); default
        :class:`~mantra.geometry.hand_penetration.HandPenetration` with its defaults.

    Returns
    -------
    GraspBatch with the same wrist poses and closed joints (on the hand's coupling).
    """

    hand = context.hand
    hc = context.query.grasp_model.hand_configuration
    if collision is not None:
        def measure(batch: GraspBatch) -> np.ndarray:
            return collision.penetration(batch, context)
    else:
        default = HandPenetration()

        def measure(batch: GraspBatch) -> np.ndarray:
            return default.depth(hand, context.object_model, batch.world_link_poses(hand))
    lim = np.asarray(hand.joint_limits, dtype=float)
    to_a, from_a, a_range = _actuation_maps(hand)
    target_q = np.clip((1 + hc.beta) * hc.grasp - hc.beta * hc.pregrasp, lim[:, 0], lim[:, 1])
    a_pre, a_grasp, target = (to_a(x)[0] for x in (hc.pregrasp, hc.grasp, target_q))
    closing = np.where(np.abs(a_grasp - a_pre) > 1e-9, np.sign(a_grasp - a_pre), 0.0)
    W = np.asarray(grasps.wrist_poses, dtype=float)
    A = to_a(np.asarray(grasps.joints, dtype=float))
    geo_links = surface_links(hand)
    names = list(hand.link_names)
    geo_index = np.array([names.index(ln) for ln in geo_links])
    ts = np.linspace(0.0, 1.0, steps)[1:]
    for k in np.nonzero(closing)[0]:
        moved = _moved_links(hand, from_a, a_grasp, int(k), *a_range[k])[geo_index]
        if not np.any(moved):
            continue
        # only DoA short of the target in the closing direction move
        room = (target[k] - A[:, k]) * closing[k] > 1e-12
        if not np.any(room):
            continue
        rows = np.nonzero(room)[0]
        cand = np.repeat(A[rows][:, None], len(ts), axis=1)  # (R, S, n_doa)
        cand[:, :, k] = A[rows, k][:, None] + ts[None] * (target[k] - A[rows, k])[:, None]
        qc = from_a(cand.reshape(-1, A.shape[1]))
        batch = GraspBatch(np.repeat(W[rows], len(ts), axis=0), qc)
        pen = measure(batch)[:, moved].max(axis=1).reshape(len(rows), len(ts))
        start = measure(GraspBatch(W[rows], from_a(A[rows])))[:, moved].max(axis=1)
        # stop before the first step that penetrates more than the start (and tolerance)
        bad = pen > np.maximum(start, tolerance)[:, None]
        first_bad = np.where(bad.any(axis=1), bad.argmax(axis=1), len(ts))
        ok = first_bad > 0
        A[rows[ok], k] = cand[ok, first_bad[ok] - 1, k]
    return GraspBatch(W, from_a(A))
