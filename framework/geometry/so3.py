"""Batched SO(3) on unit quaternions ``[qx, qy, qz, qw]``: the numpy kernels.

The one home of hand-written rotation maths in mantra (densities, FK, IK and the hand
surfaces all call these). Everything here is plain vectorised numpy, no
:class:`scipy.spatial.transform.Rotation`: these functions sit on hot paths (density
scoring, batched FK over ``B x n_links`` frames) where scipy's per-call overhead
dominated. The pose-level API over them (compose, inverse, transform points...) is
:mod:`mantra.geometry.se3`.

Two layouts:

* component-last ``(..., 4)`` (the default everywhere, batch-first);
* component-first ``(4, ...)`` (``*_soa`` functions): structure-of-arrays with the batch
  contiguous, used by the FK recursion, optionally writing into ``out``.

Log/exp use the *half-angle* convention of eq. 5.2-5.3: for a rotation of angle
``theta`` about unit axis ``n``, ``log(q) = (theta / 2) n``. Eq. 5.3 as printed,
``[sin(|w|) w, cos(|w|)]``, omits the division by ``|w|``; the correct map
``[sin(|w|) w / |w|, cos(|w|)]`` is implemented here. ``q`` and ``-q`` are the same
rotation: the log map picks the representative with ``qw >= 0`` so ``|log(q)| <= pi/2``.
"""

from __future__ import annotations

import numpy as np

# -- products and rotation of vectors ----------------------------------------------------


def quat_multiply_soa(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None
                      ) -> np.ndarray:
    """Hamilton product ``a b`` of component-first quaternions ``(4, ...)``, broadcasting.

    Parameters
    ----------
    a, b : arrays of shape (4, ...)
    out : array of shape (4, ...), optional
        Written in place and returned (the FK recursion writes link slices directly).
    """
    x1, y1, z1, w1 = a[0], a[1], a[2], a[3]
    x2, y2, z2, w2 = b[0], b[1], b[2], b[3]
    if out is None:
        out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[0] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
    out[1] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
    out[2] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    out[3] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    return out


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of ``[x, y, z, w]`` quaternions, broadcasting ``(..., 4)``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    # component-last storage written through a component-first view: no copy
    quat_multiply_soa(np.moveaxis(a, -1, 0), np.moveaxis(b, -1, 0), out=np.moveaxis(out, -1, 0))
    return out


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """Inverse of unit quaternions ``(..., 4)``."""
    out = np.array(q, dtype=float, copy=True)
    out[..., :3] *= -1.0
    return out


def quat_rotate_soa(q: np.ndarray, v: np.ndarray, out: np.ndarray | None = None
                    ) -> np.ndarray:
    """Rotate vectors ``v (3, ...)`` by unit quaternions ``q (4, ...)``: ``v + w t + q_v x t``
    with ``t = 2 q_v x v`` (component-first, broadcasting, optionally into ``out``)."""
    x, y, z, w = q[0], q[1], q[2], q[3]
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    if out is None:
        out = np.empty((3,) + np.broadcast_shapes(q.shape[1:], v.shape[1:]))
    out[0] = v[0] + w * tx + y * tz - z * ty
    out[1] = v[1] + w * ty + z * tx - x * tz
    out[2] = v[2] + w * tz + x * ty - y * tx
    return out


def left_multiplication_matrix(q0: np.ndarray) -> np.ndarray:
    """``M`` with ``M @ q == q0^-1 * q`` for every quaternion ``q`` (a 4x4 matrix)."""
    eye = np.eye(4)
    return quat_multiply(quat_conjugate(q0)[None, :], eye).T


# -- matrices ------------------------------------------------------------------------------


def quat_to_matrix(quat: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` ``[qx, qy, qz, qw]`` to rotation matrices ``(..., 3, 3)``.

    ``out`` (shape ``(..., 3, 3)``, e.g. the rotation block of homogeneous matrices) is
    written in place and returned.
    """
    q = np.asarray(quat, dtype=float)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    if out is None:
        out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - z * w)
    out[..., 0, 2] = 2 * (x * z + y * w)
    out[..., 1, 0] = 2 * (x * y + z * w)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - x * w)
    out[..., 2, 0] = 2 * (x * z - y * w)
    out[..., 2, 1] = 2 * (y * z + x * w)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def matrix_to_quaternion(R: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` to quaternions ``(..., 4)`` ``[qx, qy, qz, qw]``, qw >= 0.

    Vectorised Shepperd method: pick, per matrix, the largest of ``(qw, qx, qy, qz)`` to
    divide by, so no branch is ill-conditioned. Written out here (not through scipy)
    because FK converts ``B x n_links`` matrices per call and scipy's per-object overhead
    dominated the batch time.
    """
    m00, m01, m02 = R[..., 0, 0], R[..., 0, 1], R[..., 0, 2]
    m10, m11, m12 = R[..., 1, 0], R[..., 1, 1], R[..., 1, 2]
    m20, m21, m22 = R[..., 2, 0], R[..., 2, 1], R[..., 2, 2]
    tr = m00 + m11 + m22
    cand = np.stack([tr, m00, m11, m22], axis=-1)
    k = np.argmax(cand, axis=-1)
    # case qw largest
    s = np.sqrt(np.maximum(1.0 + tr, 1e-300)) * 2.0
    qw = np.stack([(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s], -1)
    s = np.sqrt(np.maximum(1.0 + m00 - m11 - m22, 1e-300)) * 2.0
    qx = np.stack([0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s], -1)
    s = np.sqrt(np.maximum(1.0 + m11 - m00 - m22, 1e-300)) * 2.0
    qy = np.stack([(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s], -1)
    s = np.sqrt(np.maximum(1.0 + m22 - m00 - m11, 1e-300)) * 2.0
    qz = np.stack([(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s], -1)
    q = np.where((k == 0)[..., None], qw, np.where((k == 1)[..., None], qx,
                 np.where((k == 2)[..., None], qy, qz)))
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)


def rotation_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Rotation vector ``(B, 3)`` of ``R_d R^T`` (world-frame angular error, full angle).

    Parameters
    ----------
    R_d, R : arrays of shape (B, 3, 3)
        Desired and actual rotation matrices.
    """
    E = R_d @ np.swapaxes(R, -1, -2)
    cos = np.clip((np.trace(E, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    ang = np.arccos(cos)
    v = np.stack([E[..., 2, 1] - E[..., 1, 2], E[..., 0, 2] - E[..., 2, 0],
                  E[..., 1, 0] - E[..., 0, 1]], -1)
    s = np.sin(ang)
    small = s < 1e-6
    scale = np.where(small, 0.5, ang / (2.0 * np.where(small, 1.0, s)))
    w = v * scale[..., None]
    # near pi: axis from the symmetric part
    near_pi = (ang > np.pi - 1e-3)
    if np.any(near_pi):
        Ep = E[near_pi]
        Bm = (Ep + np.swapaxes(Ep, -1, -2)) / 2.0 - np.eye(3) * (
            (np.trace(Ep, axis1=-2, axis2=-1)[:, None, None] - 1) / 2)
        k = np.argmax(np.diagonal(Bm, axis1=-2, axis2=-1), axis=-1)
        axis = Bm[np.arange(len(Bm)), k]
        axis = axis / np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-12)
        sign = np.sign(np.sum(axis * v[near_pi], -1, keepdims=True))
        sign[sign == 0] = 1.0
        w[near_pi] = axis * sign * ang[near_pi][:, None]
    return w


# -- tangent charts (eq. 5.2-5.3) and means -------------------------------------------------


def chart_log(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half-angle log map (eq. 5.2) of ``(n, 4)`` quaternions and ``log sinc^2`` Jacobian.

    ``q`` and ``-q`` map to the same ``w`` (the representative with ``qw >= 0``), so
    ``|w| <= pi/2``. Returns ``w`` ``(n, 3)`` and ``2 log(sin|w| / |w|)`` ``(n,)``, the log
    of ``dS/dw`` used to turn a tangent-space density into one on the hemisphere.
    """
    s = np.where(q[:, 3] < 0, -1.0, 1.0)
    v = q[:, :3] * s[:, None]
    qw = np.abs(q[:, 3])
    nv = np.sqrt(np.einsum("ij,ij->i", v, v))
    half = np.arctan2(nv, qw)  # |w| in [0, pi/2]
    # |w| / |v| -> 1 as |v| -> 0 (avoid 0/0); sin|w| = |v| on the unit sphere
    scale = np.where(nv > 1e-12, half / np.maximum(nv, 1e-300), 1.0)
    w = v * scale[:, None]
    log_jac = np.where(nv > 1e-12, 2.0 * np.log(np.maximum(nv, 1e-300) / np.maximum(half, 1e-300)),
                       0.0)
    return w, log_jac


def chart_exp(w: np.ndarray) -> np.ndarray:
    """Half-angle exp map (eq. 5.3 corrected, ``[sin|w| w/|w|, cos|w|]``): ``(n,3)->(n,4)``."""
    th = np.sqrt(np.einsum("ij,ij->i", w, w))
    k = np.where(th > 1e-12, np.sin(th) / np.maximum(th, 1e-300), 1.0)
    q = np.concatenate([w * k[:, None], np.cos(th)[:, None]], axis=1)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q


def mean_rotation(q: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Sign-invariant (chordal L2) mean of quaternions ``(n, 4)``: top eigenvector of
    ``sum w q q^T``; returned with ``qw >= 0``."""
    w = np.full(len(q), 1.0 / len(q)) if weights is None else weights
    M = (q * w[:, None]).T @ q
    _, vecs = np.linalg.eigh(M)
    m = vecs[:, -1]
    return m if m[3] >= 0 else -m
