"""Grasp sampling from query densities (thesis section 5.2.4.2, Alg. 7 lines 8-13).

Each candidate: choose a link ``i`` with a query density, sample its world pose
``s ~ Q_i`` (in the link's query frame, taken back to the link,
:meth:`~mantra.grasp.query_density.QueryModel.sample_link_poses`), sample the hand configuration ``h_c ~ C``, and solve the wrist through the
link's forward kinematics, ``h_w = s o fk_i(h_c)^-1``, so the chosen link lands exactly
on the sampled pose.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.grasp.query_density import QueryModel
from mantra.interfaces.expert import GraspBatch


def sample_grasps(query: QueryModel, hand: Any, n: int, rng: Any = None,
                  link: str | None = None, per_link: bool = False) -> GraspBatch:
    """``n`` grasp candidates ``h = (h_w, h_c)`` (vectorised).

    Parameters
    ----------
    query : QueryModel
    hand : BaseHand
    n : int
    rng : Generator or int, optional
    link : str, optional
        Anchor every candidate on this link (Alg. 8 loops over links); default: a link
        chosen uniformly per candidate (Alg. 7 line 9).
    per_link : bool, default False
        ``n`` candidates anchored on *each* link, ``n * len(query.links)`` in all, in
        blocks in the order of ``query.links`` (Alg. 8 lines 10-17 in one batch).

    Returns
    -------
    GraspBatch with ``link_poses`` filled (world frame).
    """
    g = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    links = query.links
    if not links:
        raise ValidationError("the query model has no query density (no link of the "
                              "demonstration touched the object)")
    n = int(n)
    if per_link:
        if link is not None:
            raise ValidationError("give either link (one anchor link) or per_link=True "
                                  "(every link), not both")
        choice = np.repeat(np.arange(len(links)), n)
        n = len(choice)
    elif link is not None:
        if link not in query.densities:
            raise ValidationError(f"link {link!r} has no query density; links with one: {links}")
        choice = np.full(n, links.index(link))
    else:
        choice = g.integers(len(links), size=n)
    S = np.empty((n, 7))
    for k, ln in enumerate(links):
        rows = np.nonzero(choice == k)[0]
        if len(rows):
            S[rows] = query.sample_link_poses(ln, len(rows), g)
    # joints from C (eq. 5.14), projected onto the hand's coupling (mimic joints,
    # synergies): C is a density over independent joints, the hand is not
    H = hand.project_to_coupling(query.grasp_model.hand_configuration.sample(n, g))
    fk = np.asarray(hand.forward_kinematics(H))  # (n, L, 7), wrist frame
    names = list(hand.link_names)
    idx = np.array([names.index(ln) for ln in links])[choice]
    fk_i = fk[np.arange(n), idx]
    W = se3.compose(S, se3.inverse(fk_i))  # h_w = s o fk_i(h_c)^-1
    L = fk.shape[1]
    link_poses = se3.compose(np.repeat(W, L, axis=0), fk.reshape(-1, 7)).reshape(n, L, 7)
    return GraspBatch(W, H, link_poses)
