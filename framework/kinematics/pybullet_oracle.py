"""pybullet forward kinematics of a URDF, used as the independent oracle (checks, benchmark).

pybullet is imported inside the functions; the kernel never needs it. A URDF loaded with
``useFixedBase=1`` at the identity has its root link frame at the world origin, and
``getLinkState(..., computeForwardKinematics=1)`` entries 4 and 5
(``worldLinkFramePosition/Orientation``) are the URDF link frames.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from mantra.errors import BackendError


def load_fixed_urdf(urdf_path: str, needed_for: str = "this"
                    ) -> tuple[Any, int, int, dict[str, int], dict[str, int]]:
    """Load ``urdf_path`` with a fixed base at the identity in a private DIRECT client.

    Returns
    -------
    pb : module
        pybullet.
    client, body : int
    joints, links : dict of str -> int
        pybullet indices of the joints and of the links by URDF name (the root link: -1).

    Raises
    ------
    BackendError
        pybullet is missing (``needed_for`` names what needed it) or cannot load the file.
    """
    try:
        import pybullet as pb
    except ModuleNotFoundError:
        raise BackendError(f"{needed_for} needs pybullet: pip install 'mantra[sim]'") from None
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(urdf_path, [0, 0, 0], [0, 0, 0, 1], useFixedBase=1,
                           physicsClientId=client)
    except pb.error as exc:
        pb.disconnect(client)
        raise BackendError(f"pybullet could not load {urdf_path}: {exc}") from None
    joints: dict[str, int] = {}
    links = {pb.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    for i in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, i, physicsClientId=client)
        joints[info[1].decode()] = i
        links[info[12].decode()] = i
    return pb, client, body, joints, links


class PybulletFK:
    """A URDF loaded in a private DIRECT pybullet client, mapped onto our joint/link names.

    Parameters
    ----------
    urdf_path : str
    joint_names, link_names : sequences of str
        Our ordering; ``q`` columns follow ``joint_names`` and poses follow ``link_names``.
    """

    def __init__(self, urdf_path: str, joint_names: Sequence[str], link_names: Sequence[str]):
        self._pb, client, self.body, jidx, lidx = load_fixed_urdf(
            urdf_path, "the pybullet kinematics oracle")
        self.client: int | None = client
        missing = [n for n in joint_names if n not in jidx] + [n for n in link_names if n not in lidx]
        if missing:
            self.close()
            raise BackendError(f"pybullet's model of {urdf_path} lacks {missing}")
        self.joint_ids = [jidx[n] for n in joint_names]
        self.link_ids = [lidx[n] for n in link_names]

    def link_poses(self, q: np.ndarray) -> np.ndarray:
        """Poses ``(B, n_links, 7)`` of the links for joint vectors ``q (B, n_joints)``."""
        pb, c, body = self._pb, self.client, self.body
        q = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.empty((q.shape[0], len(self.link_ids), 7))
        for b in range(q.shape[0]):
            for jid, v in zip(self.joint_ids, q[b], strict=False):
                pb.resetJointState(body, jid, float(v), physicsClientId=c)
            for k, lid in enumerate(self.link_ids):
                if lid < 0:
                    out[b, k] = (0, 0, 0, 0, 0, 0, 1)
                else:
                    st = pb.getLinkState(body, lid, computeForwardKinematics=1,
                                         physicsClientId=c)
                    out[b, k, :3], out[b, k, 3:] = st[4], st[5]
        return out

    def close(self) -> None:
        if self.client is not None:
            self._pb.disconnect(self.client)
            self.client = None

    def __enter__(self) -> PybulletFK:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
