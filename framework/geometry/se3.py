"""Batched SE(3) in the pose convention ``[tx, ty, tz, qx, qy, qz, qw]`` (eq. A.16).

Every function takes batch-first arrays ``(N, 7)`` and also accepts a single pose
``(7,)``, returning the same rank it was given (the forgiving API over the batched one).
Rotations go through :class:`scipy.spatial.transform.Rotation`; the vectorised quaternion
kernels of the hot paths (products, matrices, tangent charts) are in
:mod:`mantra.geometry.so3`, and the log/exp maps here are its forgiving front end.

The quaternion log/exp maps of eq. 5.2-5.3 use the *half-angle* convention: for a
rotation of angle ``theta`` about unit axis ``n``, ``log(q) = (theta / 2) n``. Eq. 5.3 as
printed, ``[sin(|w|) w, cos(|w|)]``, omits the division by ``|w|``; the correct map is
``[sin(|w|) w / |w|, cos(|w|)]``, implemented here. ``q`` and ``-q`` are the same
rotation: the log map picks the representative with ``qw >= 0`` so ``|log(q)| <= pi/2``
and a density in the tangent space never splits one rotation into two modes.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from mantra.errors import ValidationError
from mantra.geometry.so3 import chart_exp, chart_log, matrix_to_quaternion


def _promote(x: np.ndarray, width: int, what: str) -> tuple[np.ndarray, bool]:
    a = np.asarray(x, dtype=float)
    single = a.ndim == 1
    if single:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != width:
        raise ValidationError(
            f"{what} must have shape (N, {width}) or ({width},); got shape {np.shape(x)}"
        )
    if not np.all(np.isfinite(a)):
        i = int(np.flatnonzero(~np.all(np.isfinite(a), axis=1))[0])
        raise ValidationError(f"{what} contain NaN or infinite values (row {i}: "
                              f"{a[i].tolist()}); pass finite {width}-vectors")
    if width in (4, 7):  # a pose [p, q] or a quaternion [x, y, z, w]
        n = np.linalg.norm(a[:, width - 4:], axis=1)
        if np.any(n < 1e-9):
            i = int(np.flatnonzero(n < 1e-9)[0])
            raise ValidationError(
                f"{what} contain a zero quaternion (row {i}: {a[i].tolist()}); a rotation "
                "needs a unit quaternion [x, y, z, w], e.g. [0, 0, 0, 1] for none")
    return a, single


def validate_poses(poses: np.ndarray, what: str = "poses") -> np.ndarray:
    """Check shape ``(N, 7)``, finiteness and non-zero quaternions; return normalised copy."""
    a, single = _promote(poses, 7, what)
    if not np.all(np.isfinite(a)):
        raise ValidationError(f"{what} contain NaN or infinite values")
    n = np.linalg.norm(a[:, 3:], axis=1)
    if np.any(n < 1e-9):
        raise ValidationError(f"{what} contain a zero quaternion (columns 3:7)")
    out = a.copy()
    out[:, 3:] /= n[:, None]
    return out[0] if single else out


def _rot(a: np.ndarray) -> Rotation:
    return Rotation.from_quat(a[:, 3:])


def _finish(p: np.ndarray, r: Rotation, single: bool) -> np.ndarray:
    out = np.concatenate([p, r.as_quat()], axis=1)
    return out[0] if single else out


def identity(n: int | None = None) -> np.ndarray:
    """The identity pose ``(7,)``, or ``n`` of them ``(n, 7)``."""
    e = np.array([0.0, 0, 0, 0, 0, 0, 1])
    return e if n is None else np.tile(e, (n, 1))


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a o b``: the pose ``b`` expressed in the frame of ``a`` brought to the world.

    ``a`` and ``b`` are ``(N, 7)`` or ``(7,)``; a single pose broadcasts over the batch.
    """
    A, sa = _promote(a, 7, "a")
    B, sb = _promote(b, 7, "b")
    if A.shape[0] != B.shape[0] and 1 not in (A.shape[0], B.shape[0]):
        raise ValidationError(f"cannot compose batches of {A.shape[0]} and {B.shape[0]} poses")
    n = max(A.shape[0], B.shape[0])
    if A.shape[0] != n:
        A = np.repeat(A, n, axis=0)
    if B.shape[0] != n:
        B = np.repeat(B, n, axis=0)
    ra = _rot(A)
    p = A[:, :3] + ra.apply(B[:, :3])
    return _finish(p, ra * _rot(B), sa and sb)


def inverse(a: np.ndarray) -> np.ndarray:
    """Inverse pose: ``compose(inverse(a), a) == identity``."""
    A, s = _promote(a, 7, "a")
    ri = _rot(A).inv()
    return _finish(-ri.apply(A[:, :3]), ri, s)


def relative(v: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Pose of ``s`` relative to ``v``: ``u = v^-1 o s`` (eq. 5.11)."""
    return compose(inverse(v), s)


def transform_points(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply poses to points.

    Parameters
    ----------
    pose : array of shape (7,) or (N, 7)
    points : array of shape (M, 3), or (N, M, 3) with a batch of poses, or (N, 3) to map
        the i-th point by the i-th pose.
    """
    P, single = _promote(pose, 7, "pose")
    pts = np.asarray(points, dtype=float)
    r = _rot(P)
    if single:
        if pts.shape[-1] != 3:
            raise ValidationError(f"points must have a last dimension of 3; got {pts.shape}")
        flat = pts.reshape(-1, 3)
        return (r.apply(flat) + P[0, :3]).reshape(pts.shape)
    if pts.ndim == 2 and pts.shape[0] == P.shape[0] and pts.shape[1] == 3:
        return r.apply(pts) + P[:, :3]
    if pts.ndim == 2 and pts.shape[1] == 3:
        pts = np.broadcast_to(pts, (P.shape[0],) + pts.shape)  # einsum reads only
    if pts.ndim != 3 or pts.shape[0] != P.shape[0] or pts.shape[2] != 3:
        raise ValidationError(
            f"points of shape {pts.shape} do not match {P.shape[0]} poses; "
            "expected (M, 3), (N, 3) or (N, M, 3)"
        )
    R = r.as_matrix()  # (N, 3, 3)
    return np.einsum("nij,nmj->nmi", R, pts) + P[:, None, :3]


def log_map(q: np.ndarray) -> np.ndarray:
    """Quaternion log map, eq. 5.2 (half-angle): ``(N, 4) -> (N, 3)``, ``|w| <= pi/2``.

    The forgiving front end of :func:`mantra.geometry.so3.chart_log` (accepts one
    quaternion, normalises).
    """
    Q, s = _promote(q, 4, "quaternions")
    w, _ = chart_log(Q / np.linalg.norm(Q, axis=1, keepdims=True))
    return w[0] if s else w


def exp_map(w: np.ndarray) -> np.ndarray:
    """Quaternion exp map, eq. 5.3 (corrected): ``(N, 3) -> (N, 4)`` unit, ``qw >= 0``
    for ``|w| <= pi/2``. The forgiving front end of :func:`mantra.geometry.so3.chart_exp`."""
    W, s = _promote(w, 3, "tangent vectors")
    q = chart_exp(W)
    return q[0] if s else q


def quat_angle(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle (radians, in [0, pi]) between quaternions, sign-invariant."""
    a, s1 = _promote(q1, 4, "q1")
    b, s2 = _promote(q2, 4, "q2")
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    d = np.clip(np.abs(np.sum(a * b, axis=1)), 0.0, 1.0)
    ang = 2.0 * np.arccos(d)
    return ang[0] if (s1 and s2) else ang


def to_matrix(pose: np.ndarray) -> np.ndarray:
    """Homogeneous matrices ``(N, 4, 4)`` (or ``(4, 4)``) of poses."""
    P, s = _promote(pose, 7, "pose")
    T = np.zeros((P.shape[0], 4, 4))
    T[:, :3, :3] = _rot(P).as_matrix()
    T[:, :3, 3] = P[:, :3]
    T[:, 3, 3] = 1.0
    return T[0] if s else T


def from_matrix(T: np.ndarray) -> np.ndarray:
    """Poses ``(N, 7)`` from homogeneous matrices ``(N, 4, 4)`` (or one ``(4, 4)``)."""
    M = np.asarray(T, dtype=float)
    single = M.ndim == 2
    if single:
        M = M[None]
    if M.ndim != 3 or M.shape[1:] != (4, 4):
        raise ValidationError(f"matrices must have shape (N, 4, 4) or (4, 4); got {np.shape(T)}")
    out = np.concatenate([M[:, :3, 3], Rotation.from_matrix(M[:, :3, :3]).as_quat()], axis=1)
    return out[0] if single else out


def matrices_to_poses(T: np.ndarray) -> np.ndarray:
    """Homogeneous transforms ``(..., 4, 4)`` to poses ``(..., 7)`` with ``qw >= 0``.

    The numpy fast path (no scipy objects) used on FK batches; any leading shape.
    """
    return np.concatenate([T[..., :3, 3], matrix_to_quaternion(T[..., :3, :3])], axis=-1)


def random_poses(n: int, rng: np.random.Generator | int | None = None,
                 scale: float = 1.0) -> np.ndarray:
    """``n`` poses with uniform random rotations and positions in ``[-scale, scale]^3``."""
    g = np.random.default_rng(rng)
    p = g.uniform(-scale, scale, size=(n, 3))
    q = Rotation.random(n, random_state=g).as_quat()
    return np.concatenate([p, q], axis=1)
