"""Batched forward kinematics and geometric Jacobians of a URDF kinematic tree (section 4.2.1).

The tree is built once from a :class:`~mantra.kinematics.urdf.URDFModel`: every joint's
fixed origin transform is precomputed, links are stored breadth-first so each tree level is
a contiguous block, and FK of a batch ``q (B, n_joints)`` composes one vectorised product
per tree level (the product of joint transforms along the chain, section 4.2.1), with
rotations as unit quaternions. Joint motion is a rotation about the joint axis or a
translation along it. No coupling (mimic
joints) is applied: every movable joint is an independent coordinate.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.geometry.so3 import (
    matrix_to_quaternion,
    quat_multiply_soa,
    quat_rotate_soa,
    quat_to_matrix,
)
from mantra.kinematics.urdf import MOVABLE_TYPES, URDFModel, parse_urdf

#: configurations per FK chunk (keeps the working set of a level within the caches)
_CHUNK = 512


class KinematicTree:
    """Kinematic tree of a URDF model with batched FK and Jacobians.

    Parameters
    ----------
    model : URDFModel
        Parsed URDF (see :func:`mantra.kinematics.urdf.parse_urdf`).
    end_link : str, optional
        Keep only the chain from the root to this link (used for arms).

    Attributes
    ----------
    link_names : list of str
        Links in topological order (root first).
    joint_names : list of str
        Movable joints in FK order (the order of ``q``'s columns).
    joint_limits : array of shape (n_joints, 2)
        ``[lower, upper]``; continuous joints have ``[-inf, inf]``.
    """

    def __init__(self, model: URDFModel, end_link: str | None = None) -> None:
        self.model = model
        self.source = model.path or model.name
        by_child = {j.child: j for j in model.joints}
        children: dict[str, list] = {}
        for j in model.joints:
            children.setdefault(j.parent, []).append(j)
        root = next(lk.name for lk in model.links if lk.name not in by_child)
        keep: set[str] | None = None
        if end_link is not None:
            model.link(end_link)  # raises for unknown names
            keep = {end_link}
            cur = end_link
            while cur in by_child:
                cur = by_child[cur].parent
                keep.add(cur)
        # breadth-first (children in URDF declaration order): each tree level is then a
        # contiguous block of links, so FK writes slices instead of scattering
        order: list[str] = []
        frontier = [root]
        while frontier:
            frontier = [ln for ln in frontier if keep is None or ln in keep]
            order.extend(frontier)
            frontier = [j.child for ln in frontier for j in children.get(ln, [])]
        self.root = root
        self.link_names: list[str] = order
        self._link_index = {n: i for i, n in enumerate(order)}
        joints = [by_child[ln] for ln in order[1:]]
        self.joints = joints
        self.joint_names: list[str] = [j.name for j in joints if j.type in MOVABLE_TYPES]
        self._joint_index = {n: i for i, n in enumerate(self.joint_names)}
        nl, nj = len(order), len(self.joint_names)
        self.joint_limits = np.array([[j.lower, j.upper] for j in joints
                                      if j.type in MOVABLE_TYPES], dtype=float).reshape(nj, 2)
        # per link (index >= 1): parent link index, fixed origin, axis, motion kind, q column
        self._parent = np.full(nl, -1)
        self._origin = np.tile(np.eye(4), (nl, 1, 1))
        self._axis = np.zeros((nl, 3))
        self._qcol = np.full(nl, -1)
        self._kind = np.zeros(nl, dtype=int)  # 0 fixed, 1 revolute, 2 prismatic
        depth = np.zeros(nl, dtype=int)
        for k, j in enumerate(joints, start=1):
            p = self._link_index[j.parent]
            self._parent[k] = p
            depth[k] = depth[p] + 1
            self._origin[k] = j.origin
            self._axis[k] = j.axis
            if j.type in MOVABLE_TYPES:
                self._qcol[k] = self._joint_index[j.name]
                self._kind[k] = 2 if j.type == "prismatic" else 1
        self._levels = [np.flatnonzero(depth == d) for d in range(1, int(depth.max()) + 1)]
        self._slices = [slice(int(lv[0]), int(lv[-1]) + 1) for lv in self._levels]
        assert all(lv[-1] - lv[0] + 1 == len(lv) for lv in self._levels)
        self._rev = np.flatnonzero(self._kind == 1)
        self._pri = np.flatnonzero(self._kind == 2)
        R0 = self._origin[:, :3, :3]
        # structure-of-arrays constants (components first, links next; see _fk_quat_soa)
        self._p0 = np.ascontiguousarray(self._origin[:, :3, 3].T)  # (3, nl)
        self._u = np.einsum("kij,kj->ik", R0[self._pri], self._axis[self._pri])  # (3, n_pri)
        # quaternion constants: q0 per link and q0 * [axis, 0] per revolute joint, so that
        # q_local(th) = cos(th/2) q0 + sin(th/2) q0 [axis, 0]
        q0 = matrix_to_quaternion(R0)  # (nl, 4)
        self._q0 = np.ascontiguousarray(q0.T)  # (4, nl)
        ax = np.concatenate([self._axis[self._rev], np.zeros((len(self._rev), 1))], 1)
        self._q0a = quat_multiply_soa(q0[self._rev].T, ax.T)  # (4, n_rev)
        # ancestors: joint column c moves link l
        anc = np.zeros((nl, nj), dtype=bool)
        for k in range(1, nl):
            anc[k] = anc[self._parent[k]]
            if self._qcol[k] >= 0:
                anc[k, self._qcol[k]] = True
        self._ancestors = anc
        # constant-pose links (no movable joint between them and the root): FK plan per level
        static = np.zeros(nl, dtype=bool)
        static[0] = True
        for k in range(1, nl):
            static[k] = static[self._parent[k]] and self._kind[k] == 0
        self._static = static
        self._Qs, self._ps = np.zeros((4, nl)), np.zeros((3, nl))
        self._Qs[3] = 1.0  # identity everywhere, in particular at the root
        # first a plain plan (no cached links) to compute the constant poses themselves
        self._plan: list[tuple[Any, slice, bool, bool]] = [
            (self._parent[lv], sl, False, False)
            for lv, sl in zip(self._levels, self._slices, strict=True)]
        Qs, ps = self._fk_quat_soa(np.zeros((1, nj)))
        self._Qs, self._ps = Qs[..., 0], ps[..., 0]
        plan: list[tuple[Any, slice, bool, bool]] = []
        for lv, sl in zip(self._levels, self._slices, strict=True):
            par = self._parent[lv]
            # parents forming a contiguous run (finger chains) are read as a view, not a copy
            contiguous = bool(np.all(np.diff(par) == 1))
            par_ix = slice(int(par[0]), int(par[-1]) + 1) if contiguous else par
            plan.append((par_ix, sl, bool(static[lv].all()), bool(static[par].all())))
        self._plan = plan
        self._joint_link = np.array([int(np.flatnonzero(self._qcol == c)[0]) for c in range(nj)],
                                    dtype=int).reshape(nj)

    @classmethod
    def from_urdf(cls, path: str, end_link: str | None = None, **parse_kwargs: Any,
                  ) -> KinematicTree:
        """Parse ``path`` (see :func:`~mantra.kinematics.urdf.parse_urdf`) and build the tree."""

        return cls(parse_urdf(path, **parse_kwargs), end_link=end_link)

    # -- names ---------------------------------------------------------------------

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def n_links(self) -> int:
        return len(self.link_names)

    def link_index(self, name: str) -> int:
        """Index of link ``name`` in :attr:`link_names`; KinematicsError if unknown."""
        try:
            return self._link_index[name]
        except KeyError:
            raise KinematicsError(
                f"unknown link {name!r} in {self.source}; known links: "
                f"{', '.join(self.link_names)}") from None

    def joint_index(self, name: str) -> int:
        """Column of joint ``name`` in ``q``; KinematicsError if unknown or not movable."""
        try:
            return self._joint_index[name]
        except KeyError:
            raise KinematicsError(
                f"unknown movable joint {name!r} in {self.source}; movable joints: "
                f"{', '.join(self.joint_names)}") from None

    # -- validation ----------------------------------------------------------------

    def validate_q(self, q: Any) -> tuple[np.ndarray, bool]:
        """``q`` as a float array ``(B, n_joints)`` and whether a single vector came in."""
        arr = np.asarray(q, dtype=float)
        single = arr.ndim == 1
        if single:
            arr = arr[None, :]
        n = self.n_joints
        if arr.ndim != 2 or arr.shape[1] != n:
            raise KinematicsError(
                f"joint vector for {self.source} must have shape (B, {n}) or ({n},) -- one "
                f"value per movable joint {self.joint_names}; got shape {np.shape(q)}")
        bad = ~np.isfinite(arr)
        if bad.any():
            b, c = np.argwhere(bad)[0]
            raise KinematicsError(
                f"joint vector for {self.source} contains NaN/inf: q[{b}, {c}] (joint "
                f"{self.joint_names[c]!r}) = {arr[b, c]}; pass finite joint values")
        return arr, single

    # -- kinematics ----------------------------------------------------------------

    def _fk_quat_soa(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """FK composing unit quaternions: ``Q (4, n_links, B)``, ``p (3, n_links, B)``.

        Structure-of-arrays layout with the batch last (contiguous): each quaternion
        product is sixteen multiply-adds over long vectors instead of many tiny matmuls,
        and quaternions are cheaper than matrices for pose output. Child link ``c`` of
        parent ``p`` through joint origin ``(t0, q0)`` and motion ``th``:
        ``Q_c = Q_p q0 q_axis(th)``, ``p_c = p_p + Q_p (t0 + R0 axis d)``.
        """
        B = q.shape[0]
        nl = self.n_links
        Ql = np.empty((4, nl, B))
        Ql[...] = self._q0[:, :, None]
        pl = np.empty((3, nl, B))
        pl[...] = self._p0[:, :, None]
        if len(self._rev):
            half = 0.5 * q[:, self._qcol[self._rev]].T  # (n_rev, B)
            Ql[:, self._rev] = (np.cos(half) * self._q0[:, self._rev, None]
                                + np.sin(half) * self._q0a[:, :, None])
        if len(self._pri):
            pl[:, self._pri] += self._u[:, :, None] * q[:, self._qcol[self._pri]].T
        Q = np.empty((4, nl, B))
        p = np.empty((3, nl, B))
        # links rigidly attached to the root have constant poses, computed once
        Q[:, self._static] = self._Qs[:, self._static, None]
        p[:, self._static] = self._ps[:, self._static, None]
        for par, sl, skip, const_parent in self._plan:
            if skip:
                continue
            if const_parent:
                Qp, pp = self._Qs[:, par, None], self._ps[:, par, None]
            else:
                Qp, pp = Q[:, par], p[:, par]
            quat_multiply_soa(Qp, Ql[:, sl], out=Q[:, sl])
            quat_rotate_soa(Qp, pl[:, sl], out=p[:, sl])
            p[:, sl] += pp
        return Q, p

    def link_matrices(self, q: np.ndarray) -> np.ndarray:
        """Link frames in the root frame as 4x4 matrices.

        Parameters
        ----------
        q : array of shape (B, n_joints)
            Validated joint values (see :meth:`validate_q`); this is the fast path.

        Returns
        -------
        T : array of shape (B, n_links, 4, 4)
        """
        Q, p = self._fk_quat_soa(q)
        T = np.zeros((q.shape[0], self.n_links, 4, 4))
        quat_to_matrix(Q.transpose(2, 1, 0), out=T[..., :3, :3])
        T[..., :3, 3] = p.transpose(2, 1, 0)
        T[..., 3, 3] = 1.0
        return T

    def forward_kinematics(self, q: Any) -> np.ndarray:
        """Poses of every link in the root frame.

        Parameters
        ----------
        q : array-like of shape (B, n_joints) or (n_joints,)

        Returns
        -------
        poses : array of shape (B, n_links, 7) (B = 1 for a single ``q``: it is promoted to a batch)
            ``[tx, ty, tz, qx, qy, qz, qw]`` of each URDF link frame, in :attr:`link_names` order.
        """
        arr, _ = self.validate_q(q)
        out = np.empty((arr.shape[0], self.n_links, 7))
        # chunks keep the working set in cache (the computation is memory-bound)
        for s in range(0, arr.shape[0], _CHUNK):
            Q, p = self._fk_quat_soa(arr[s:s + _CHUNK])
            # products of unit quaternions stay unit to rounding; only fix the sign
            Q *= np.where(Q[3] < 0, -1.0, 1.0)  # canonical qw >= 0
            out[s:s + _CHUNK, :, :3] = p.transpose(2, 1, 0)
            out[s:s + _CHUNK, :, 3:] = Q.transpose(2, 1, 0)
        return out

    def jacobian(self, q: Any, link: str, point: Sequence[float] | None = None) -> np.ndarray:
        """Geometric Jacobian of ``link`` (eq. 4.8): ``[v; w] = J q_dot`` in the root frame.

        Parameters
        ----------
        q : array-like of shape (B, n_joints) or (n_joints,)
        link : str
        point : 3 floats, optional
            Point in the link frame whose linear velocity is wanted (default: link origin).

        Returns
        -------
        J : array of shape (B, 6, n_joints) (B = 1 for a single ``q``)
        """
        arr, _ = self.validate_q(q)
        return self.jacobian_from_matrices(self.link_matrices(arr), self.link_index(link), point)

    def jacobian_from_matrices(self, T: np.ndarray, li: int,
                               point: Sequence[float] | None = None) -> np.ndarray:
        """Jacobian ``(B, 6, n_joints)`` of link index ``li`` from link frames ``T`` (B, n_links, 4, 4)."""
        B = T.shape[0]
        p = T[:, li, :3, 3]
        if point is not None:
            p = p + T[:, li, :3, :3] @ np.asarray(point, dtype=float)
        jl = self._joint_link  # link moved by each joint column
        # revolute and prismatic joint axes are invariant under their own motion, so the
        # child link frame gives the joint axis and origin in the root frame
        Tj = T[:, jl]
        z = np.einsum("bcij,cj->bci", Tj[..., :3, :3], self._axis[jl])  # (B, nj, 3)
        o = Tj[..., :3, 3]
        J = np.zeros((B, 6, self.n_joints))
        rev = self._kind[jl] == 1
        lin = np.where(rev[None, :, None], np.cross(z, p[:, None, :] - o), z)
        ang = np.where(rev[None, :, None], z, 0.0)
        mask = self._ancestors[li][None, :, None]
        J[:, :3, :] = np.swapaxes(np.where(mask, lin, 0.0), 1, 2)
        J[:, 3:, :] = np.swapaxes(np.where(mask, ang, 0.0), 1, 2)
        return J

    def clip_to_limits(self, q: np.ndarray) -> np.ndarray:
        return np.clip(q, self.joint_limits[:, 0], self.joint_limits[:, 1])

    def sample_configurations(self, n: int, rng: np.random.Generator | int | None = None,
                              ) -> np.ndarray:
        """``n`` uniform joint vectors ``(n, n_joints)`` inside the limits (continuous: [-pi, pi])."""
        g = np.random.default_rng(rng)
        lo = np.where(np.isfinite(self.joint_limits[:, 0]), self.joint_limits[:, 0], -np.pi)
        hi = np.where(np.isfinite(self.joint_limits[:, 1]), self.joint_limits[:, 1], np.pi)
        return g.uniform(lo, hi, size=(n, self.n_joints))
