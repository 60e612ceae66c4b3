"""A hand's link meshes posed by forward kinematics, for drawing.

The meshes come from the hand URDF's visual (or collision) geometry through the
engine-independent URDF geometry reader; the link poses from ``hand.forward_kinematics``
composed with the wrist pose (``fk(h)`` of eq. 5.16).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.geometry import se3

_CACHE: dict[tuple[str, bool], dict[str, tuple[np.ndarray, np.ndarray]]] = {}


def link_meshes(hand: Any, collision: bool = False) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{link: (V (n, 3), F (m, 3))}`` in each link's frame (links without geometry are
    left out), cached per URDF."""
    from mantra.kinematics.urdf_geometry import link_meshes as urdf_link_meshes
    from mantra.kinematics.urdf_geometry import read_urdf_geometry

    key = (str(hand.urdf_path), bool(collision))
    if key not in _CACHE:
        _CACHE[key] = urdf_link_meshes(read_urdf_geometry(hand.urdf_path), collision=collision)
    return _CACHE[key]


def posed_link_meshes(hand: Any, wrist_pose: Any, joints: Any, collision: bool = False
                      ) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Every link mesh with its world pose at one hand posture.

    Parameters
    ----------
    hand : BaseHand
    wrist_pose : array of shape (7,)
    joints : array of shape (n_joints,)

    Returns
    -------
    dict link -> (V (n, 3) in the link frame, F (m, 3), pose (7,) in the world)
    """
    W = se3.validate_poses(np.asarray(wrist_pose, dtype=float).reshape(7), "wrist pose")
    q = np.asarray(joints, dtype=float).reshape(1, -1)
    fk = np.asarray(hand.forward_kinematics(q))[0]  # (n_links, 7), wrist frame
    world = se3.compose(np.repeat(W[None], len(fk), axis=0), fk)
    names = list(hand.link_names)
    return {ln: (V, F, world[names.index(ln)])
            for ln, (V, F) in link_meshes(hand, collision).items() if ln in names}
