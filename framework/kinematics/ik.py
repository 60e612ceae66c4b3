"""Damped least-squares differential inverse kinematics (thesis Alg. 4), batched over targets.

Alg. 4 integrates ``theta_{t+1} = theta_t + J^+(theta_t) K e`` until ``||e|| < eps``. Two
corrections to the thesis' pseudo-code: the loop condition must be ``||e|| >= eps and
t <= T`` (the printed ``or t > T`` never terminates), and the pose error of an
orientation is not ``x_d - x_e`` but the rotation vector of ``R_d R_e^T`` (the difference
of quaternions/Euler angles is not a velocity). We use the damped pseudo-inverse
``J^T (J J^T + lambda^2 I)^-1`` (eq. 4.28 with a damping term) so steps stay bounded near
singularities, clip every step to the joint limits, and restart non-converged targets
from random configurations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.geometry.so3 import quat_to_matrix, rotation_error
from mantra.kinematics.tree import KinematicTree

#: random restarts tried per failed target in one batch
_SEEDS_PER_BATCH = 4


@dataclass
class IKResult:
    """Batched IK result.

    Attributes
    ----------
    q : array of shape (B, n_joints)
        Best configuration found per target (within joint limits).
    success : bool array of shape (B,)
        Position error < ``pos_tol`` and orientation error < ``rot_tol``.
    position_error, rotation_error : arrays of shape (B,)
        Metres and radians at ``q``.
    iterations : int
        DLS iterations run in total (first attempt plus the restart batches).
    """

    q: np.ndarray
    success: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    iterations: int


def solve_ik(tree: KinematicTree, link: str, targets: Any, q0: Any | None = None, *,
             tool: np.ndarray | None = None, max_iter: int = 80, damping: float = 0.1,
             gain: Any = 1.0, joint_weights: Any = None, max_step: float = 0.3,
             pos_tol: float = 1e-3,
             rot_tol: float = 1e-2, restarts: int = 16, position_only: bool = False,
             rng: np.random.Generator | int | None = None) -> IKResult:
    """Batched damped least-squares IK (Alg. 4) for the frame ``link @ tool``.

    Parameters
    ----------
    tree : KinematicTree
    link : str
        Link whose frame (times ``tool``) must reach the targets.
    targets : array-like of shape (B, 7) or (7,)
        Desired poses (a single pose is promoted to a batch of one) ``[t, qx, qy, qz, qw]`` in the tree's root frame.
    q0 : array-like of shape (B, n_joints) or (n_joints,), optional
        Initial configurations (warm start); default: middle of the limits.
    tool : array of shape (4, 4), optional
        Fixed transform from ``link`` to the controlled frame (e.g. a hand mount).
    max_iter : int
        Iterations per attempt (``T`` of Alg. 4).
    damping : float
        ``lambda`` of the damped pseudo-inverse (scaled by the error norm, capped at 1).
    gain : float or array of shape (6,)
        ``K`` of Alg. 4: a scalar, or the diagonal of ``K`` (position rows first, then
        rotation rows).
    joint_weights : array of shape (n_joints,), optional
        Diagonal of the weighting matrix ``W`` of eq. 4.22: the weighted pseudo-inverse
        ``W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1`` (eq. 4.28) moves heavily weighted joints
        less. Default: identity (Moore-Penrose, as in Alg. 4).
    max_step : float
        Largest joint step per iteration (rad or m), for stability far from the target.
    pos_tol, rot_tol : float
        Success thresholds (``epsilon`` of Alg. 4), metres and radians.
    restarts : int
        Random initial configurations tried, at most, for each target not reached from
        ``q0`` (in batches of a few seeds per target).
    position_only : bool
        Ignore orientation (3-row Jacobian).

    Returns
    -------
    IKResult
    """
    X = np.atleast_2d(np.asarray(targets, dtype=float))
    if X.ndim != 2 or X.shape[1] != 7 or not np.all(np.isfinite(X)):
        raise KinematicsError(f"IK targets must be finite poses of shape (B, 7); got shape "
                              f"{np.shape(targets)}")
    B, n = X.shape[0], tree.n_joints
    lim = tree.joint_limits
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], -np.pi)
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], np.pi)
    if q0 is None:
        q = np.broadcast_to((lo + hi) / 2.0, (B, n)).copy()
    else:
        q, _ = tree.validate_q(q0)
        q = np.broadcast_to(q, (B, n)).copy() if q.shape[0] == 1 else q.copy()
        if q.shape[0] != B:
            raise KinematicsError(f"q0 has {q.shape[0]} rows for {B} targets")
        q = np.clip(q, lo, hi)
    K = np.broadcast_to(np.asarray(gain, dtype=float), (6,)) if np.ndim(gain) <= 1 else None
    if K is None or not np.all(np.isfinite(K)) or np.any(K <= 0):
        raise KinematicsError(f"The 'gain' parameter of IK must be > 0 (a scalar or 6 values). "
                              f"Got {gain!r} instead.")
    if joint_weights is None:
        w_inv = np.ones(n)
    else:
        wj = np.asarray(joint_weights, dtype=float)
        if wj.shape != (n,) or not np.all(np.isfinite(wj)) or np.any(wj <= 0):
            raise KinematicsError(f"The 'joint_weights' parameter of IK must be {n} values > 0. "
                                  f"Got {joint_weights!r} instead.")
        w_inv = 1.0 / wj
    li = tree.link_index(link)
    tool_p = np.zeros(3) if tool is None else np.asarray(tool, dtype=float)[:3, 3]
    tool_R = np.eye(3) if tool is None else np.asarray(tool, dtype=float)[:3, :3]
    p_d = X[:, :3]
    qn = X[:, 3:] / np.linalg.norm(X[:, 3:], axis=1, keepdims=True)
    R_d = quat_to_matrix(qn)
    g = np.random.default_rng(rng)
    rows = 3 if position_only else 6

    def errors(qb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        T = tree.link_matrices(qb)
        R = T[:, li, :3, :3] @ tool_R
        p = T[:, li, :3, 3] + T[:, li, :3, :3] @ tool_p
        return T, p, R

    best_q = q.copy()
    best_pe = np.full(B, np.inf)
    best_re = np.full(B, np.inf)
    total = 0

    def run_round(tgt: np.ndarray, qa: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Iterate Alg. 4 on rows ``qa`` aiming at targets ``tgt``; converged rows freeze."""
        nonlocal total
        pd, Rd = p_d[tgt], R_d[tgt]
        live = np.arange(len(tgt))
        for _ in range(max_iter):
            total += 1
            T, p, R = errors(qa[live])
            ep = pd[live] - p
            er = rotation_error(Rd[live], R)
            pe, re = np.linalg.norm(ep, axis=1), np.linalg.norm(er, axis=1)
            run = ~((pe < pos_tol) & ((re < rot_tol) | position_only))
            if not run.any():
                break
            live, T, ep, er = live[run], T[run], ep[run], er[run]
            J = tree.jacobian_from_matrices(T, li, tool_p)[:, :rows]
            e = np.concatenate([ep, er], 1)[:, :rows] * K[:rows]
            # damped weighted pseudo-inverse step (Alg. 4 line 5, eq. 4.28):
            # dq = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1 K e
            # damping shrinks with the error (Levenberg-Marquardt style, Sugihara 2011): large
            # far from the target for robustness, small near it so convergence stays fast
            lam2 = damping ** 2 * np.minimum(1.0, np.sum(e * e, axis=1))[:, None, None] + 1e-9
            JW = J * w_inv  # J W^-1
            JJt = JW @ np.swapaxes(J, 1, 2) + lam2 * np.eye(rows)
            dq = np.einsum("bji,bj->bi", JW, np.linalg.solve(JJt, e[..., None])[..., 0])
            step = np.max(np.abs(dq), axis=1, keepdims=True)
            dq = dq * np.minimum(1.0, max_step / np.maximum(step, 1e-12))
            qa[live] = np.clip(qa[live] + dq, lo, hi)
        T, p, R = errors(qa)
        pe = np.linalg.norm(pd - p, axis=1)
        re = np.linalg.norm(rotation_error(Rd, R), axis=1)
        return qa, pe, re

    def keep_best(tgt: np.ndarray, qa: np.ndarray, pe: np.ndarray, re: np.ndarray) -> None:
        ok = (pe < pos_tol) & ((re < rot_tol) | position_only)
        score = np.where(ok, -1.0, pe + 0.1 * re)
        order = np.lexsort((score, tgt))  # by target, best row first
        first = order[np.r_[True, tgt[order][1:] != tgt[order][:-1]]]
        t = tgt[first]
        better = score[first] < np.where(
            (best_pe[t] < pos_tol) & ((best_re[t] < rot_tol) | position_only), -1.0,
            best_pe[t] + 0.1 * best_re[t])
        rows_, t = first[better], t[better]
        best_q[t], best_pe[t], best_re[t] = qa[rows_], pe[rows_], re[rows_]

    # attempt 1 from q0; then random restarts of the still-failed targets, a few seeds per
    # target per batch (most targets need one or two; hard ones get up to ``restarts``)
    tgt = np.arange(B)
    keep_best(tgt, *run_round(tgt, q.copy()))
    seeds_left = restarts
    while seeds_left > 0:
        failed = np.flatnonzero(~((best_pe < pos_tol) & ((best_re < rot_tol) | position_only)))
        if len(failed) == 0:
            break
        k = min(seeds_left, _SEEDS_PER_BATCH)
        seeds_left -= k
        tgt = np.repeat(failed, k)
        keep_best(tgt, *run_round(tgt, g.uniform(lo, hi, size=(len(tgt), n))))
    success = (best_pe < pos_tol) & ((best_re < rot_tol) | position_only)
    return IKResult(best_q, success, best_pe, best_re, total)
