"""Kernel density on SE(3) x R^n after Kopicki et al. (2015) (thesis eq. 3.26-3.30).

A kernel sits on every (weighted) data point: isotropic Gaussians in position (bandwidth
``sigma_p``) and in the features (``sigma_r``), and an antipodal von Mises-Fisher kernel
in orientation (eq. 3.30) with concentration ``kappa``:

    K_q(q | mu) = C_4(kappa) (exp(kappa mu.q) + exp(-kappa mu.q)),
    C_4(kappa) = kappa / (4 pi^2 I_1(kappa)).

Eq. 3.30 divides by 2, which normalises the kernel over the whole sphere S^3; here the
density lives on the hemisphere ``S^3 / {q ~ -q}`` = SO(3) (the convention of
:mod:`mantra.interfaces.density`), over which the antipodal pair integrates to one
without that factor. Sampling is exact: pick a kernel, then a Gaussian and a vMF draw
(Wood 1994); the antipodal sign is immaterial since ``q`` and ``-q`` are one rotation.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field
from scipy.special import ive

from mantra import Params, hookimpl
from mantra.errors import ModelFileError
from mantra.geometry.so3 import mean_rotation, quat_multiply
from mantra.interfaces.density import (
    BaseDensity,
    as_rng,
    check_data,
    check_fit_data,
    check_weights,
    load_npz,
    param_error,
    save_npz,
)

_LOG_2PI = math.log(2.0 * math.pi)
_CHUNK = 256  # queries per block: bounds the (queries x kernels) temporaries


def log_vmf_antipodal(dots: np.ndarray, kappa: float) -> np.ndarray:
    """Log of the antipodal vMF kernel on SO(3) (eq. 3.30, hemisphere-normalised).

    ``dots`` are quaternion dot products ``mu . q``; stable for large ``kappa`` (uses
    ``I_1(k) = ive(1, k) e^k``).
    """
    a = np.abs(dots)
    if kappa <= 0:
        return np.full(a.shape, -math.log(math.pi**2))
    log_c = math.log(kappa) - math.log(4 * math.pi**2) - math.log(ive(1, kappa))
    return log_c + kappa * (a - 1.0) + np.log1p(np.exp(-2.0 * kappa * a))


def sample_vmf_s3(mu: np.ndarray, kappa: float, rng: np.random.Generator) -> np.ndarray:
    """Exact vMF samples on S^3 around unit quaternions ``mu`` ``(n, 4)`` (Wood 1994)."""
    n = mu.shape[0]
    p = 4
    if kappa <= 0:
        x = rng.standard_normal((n, 4))
        return x / np.linalg.norm(x, axis=1, keepdims=True)
    b = (p - 1) / (2.0 * kappa + math.sqrt(4.0 * kappa**2 + (p - 1) ** 2))  # stable form
    x0 = (1.0 - b) / (1.0 + b)
    c = kappa * x0 + (p - 1) * math.log(1.0 - x0**2)
    t = np.empty(n)
    todo = np.arange(n)
    while todo.size:
        z = rng.beta((p - 1) / 2.0, (p - 1) / 2.0, size=todo.size)
        ww = (1.0 - (1.0 + b) * z) / (1.0 - (1.0 - b) * z)
        u = rng.uniform(size=todo.size)
        ok = kappa * ww + (p - 1) * np.log(1.0 - x0 * ww) - c >= np.log(u)
        t[todo[ok]] = ww[ok]
        todo = todo[~ok]
    v = rng.standard_normal((n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    # sample around the identity [0,0,0,1], then left-multiply by mu (an isometry of S^3)
    x = np.concatenate([np.sqrt(np.clip(1 - t**2, 0, None))[:, None] * v, t[:, None]], axis=1)
    return quat_multiply(mu, x)


class KDEDensity(BaseDensity):
    """Kopicki-style kernel density: a kernel on every data point (eq. 3.26, 3.30).

    Parameters
    ----------
    pose : bool, default True
        ``X`` columns ``[p (3), q (4), r (n)]``; ``False``: all columns Euclidean (all use
        ``feature_bandwidth``).
    position_bandwidth : float or None, default None
        ``sigma_p`` (metres); ``None``: rule of thumb.
    feature_bandwidth : float or None, default None
        ``sigma_r`` of the feature (or Euclidean) kernel; ``None``: rule of thumb.
    rotation_concentration : float or None, default None
        ``kappa`` of the vMF kernel; ``None``: rule of thumb ``1 / (h s_w)^2`` with
        ``s_w`` the RMS per-axis half-angle spread around the mean rotation.
    bandwidth_rule : {"scott", "silverman"}, default "scott"
        Factor ``h``: Scott ``n_eff^(-1/(D+4))``, Silverman ``(n_eff (D+2)/4)^(-1/(D+4))``
        with ``D`` the tangent dimension and ``n_eff`` the effective sample size; each
        group's bandwidth is ``h`` times its RMS per-dimension standard deviation.
    """

    name: ClassVar[str] = "kde"

    class Params(Params):
        pose: bool = True
        position_bandwidth: float | None = Field(None, gt=0)
        feature_bandwidth: float | None = Field(None, gt=0)
        rotation_concentration: float | None = Field(None, ge=0)
        bandwidth_rule: Literal["scott", "silverman"] = "scott"

    def fit(self, X: Any, sample_weight: Any = None) -> KDEDensity:
        """Store the kernels; bandwidths from the parameters or the rule of thumb.

        Parameters
        ----------
        X : array-like of shape (n, 7 + n_features) or (n, d) for ``pose=False``
        sample_weight : array-like of shape (n,), optional
        """
        P = self.params
        X, w, n_features = check_fit_data(X, sample_weight, pose=P.pose)
        D = (6 if P.pose else 0) + n_features
        n_eff = 1.0 / float(np.sum(w**2))
        if P.bandwidth_rule == "scott":
            h = n_eff ** (-1.0 / (D + 4))
        else:
            h = (n_eff * (D + 2) / 4.0) ** (-1.0 / (D + 4))

        def rule(cols: np.ndarray) -> float:
            mu = w @ cols
            s = math.sqrt(float(w @ np.sum((cols - mu) ** 2, axis=1)) / cols.shape[1])
            return max(h * s, 1e-12)

        feats = X[:, 7:] if P.pose else X
        sig_r = P.feature_bandwidth if P.feature_bandwidth is not None else (
            rule(feats) if n_features else 1.0)
        sig_p, kappa = 1.0, 0.0
        if P.pose:
            sig_p = P.position_bandwidth if P.position_bandwidth is not None else rule(X[:, :3])
            if P.rotation_concentration is not None:
                kappa = P.rotation_concentration
            else:
                m = mean_rotation(X[:, 3:7], w)
                half = np.arccos(np.clip(np.abs(X[:, 3:7] @ m), 0, 1))  # geodesic on S^3
                s_w = math.sqrt(float(w @ half**2) / 3.0)
                kappa = 1.0 / max(h * s_w, 1e-3) ** 2
        self._set_state(X, w, P.pose, n_features, float(sig_p), float(sig_r), float(kappa))
        return self

    def _set_state(self, X, w, pose, n_features, sig_p, sig_r, kappa) -> None:
        self.data_ = np.ascontiguousarray(X, dtype=float)
        self.weights_ = w / w.sum()
        self.pose_ = bool(pose)
        self.n_features_ = int(n_features)
        self.position_bandwidth_ = sig_p
        self.feature_bandwidth_ = sig_r
        self.rotation_concentration_ = kappa
        self._log_w = np.log(np.maximum(self.weights_, 1e-300))
        self._log_w[self.weights_ <= 0] = -np.inf
        self.fitted_ = True
        self._prepare()

    @classmethod
    def from_kernels(cls, data: Any, weights: Any, *, pose: bool, n_features: int,
                     position_bandwidth: float, feature_bandwidth: float,
                     rotation_concentration: float, **params: Any) -> KDEDensity:
        """A fitted KDE with the given kernel centres ``(N, d)`` and weights ``(N,)``."""
        obj = cls(pose=pose, position_bandwidth=float(position_bandwidth),
                  feature_bandwidth=float(feature_bandwidth),
                  rotation_concentration=float(rotation_concentration), **params)
        X = check_data(data, pose=pose, n_features=n_features)
        obj._set_state(X, check_weights(weights, X.shape[0]), pose, n_features,
                       float(position_bandwidth), float(feature_bandwidth),
                       float(rotation_concentration))
        return obj

    # -- scoring ----------------------------------------------------------------------

    @staticmethod
    def _gauss_block(A: np.ndarray, B: np.ndarray, sigma: float) -> np.ndarray:
        """``log N(a | b, sigma^2 I)`` for all pairs, ``(len(A), len(B))``."""
        d = A.shape[1]
        if d == 0:
            return np.zeros((A.shape[0], B.shape[0]))
        D2 = (np.einsum("ij,ij->i", A, A)[:, None] + np.einsum("ij,ij->i", B, B)[None, :]
              - 2.0 * A @ B.T)
        np.maximum(D2, 0.0, out=D2)
        return -0.5 * D2 / sigma**2 - d * math.log(sigma) - 0.5 * d * _LOG_2PI

    def _prepare(self) -> None:
        """Scaled kernel centres for the fused scoring of :meth:`score_samples`."""
        C = self.data_
        if self.pose_:
            E = np.concatenate([C[:, :3] / self.position_bandwidth_,
                                C[:, 7:] / self.feature_bandwidth_], axis=1)
            const = (-3 * math.log(self.position_bandwidth_)
                     - self.n_features_ * math.log(self.feature_bandwidth_)
                     - 0.5 * (3 + self.n_features_) * _LOG_2PI)
            kappa = self.rotation_concentration_
            if kappa > 0:
                const += math.log(kappa) - math.log(4 * math.pi**2) - math.log(ive(1, kappa))
                const -= kappa
            else:
                const -= math.log(math.pi**2)
            self._Cq_T = np.ascontiguousarray(C[:, 3:7].T)
        else:
            E = C / self.feature_bandwidth_
            const = (-C.shape[1] * math.log(self.feature_bandwidth_)
                     - 0.5 * C.shape[1] * _LOG_2PI)
        self._E_T = np.ascontiguousarray(E.T)
        self._bias = self._log_w - 0.5 * np.einsum("ij,ij->i", E, E) + const

    def score_samples(self, X: Any) -> np.ndarray:
        """Log-density of each row of ``X`` ``(n, d)``; returns ``(n,)``.

        Fused form: ``log sum_j exp(log w_j - |e - e_j|^2 / 2 + kappa |q.q_j|)
        (1 + exp(-2 kappa |q.q_j|))`` + constants, with ``e`` the bandwidth-scaled
        Euclidean coordinates (one matmul for positions and features together).
        """
        self._check_fitted()
        X = check_data(X, pose=self.pose_, n_features=self.n_features_)
        if not hasattr(self, "_E_T"):
            self._prepare()
        if self.pose_:
            Eq = np.concatenate([X[:, :3] / self.position_bandwidth_,
                                 X[:, 7:] / self.feature_bandwidth_], axis=1)
        else:
            Eq = X / self.feature_bandwidth_
        kappa = self.rotation_concentration_
        out = np.empty(X.shape[0])
        for s in range(0, X.shape[0], _CHUNK):
            e = Eq[s:s + _CHUNK]
            L = e @ self._E_T
            L += self._bias
            if self.pose_ and kappa > 0:
                A = X[s:s + _CHUNK, 3:7] @ self._Cq_T
                np.abs(A, out=A)
                L += kappa * A
            m = L.max(axis=1)
            m[~np.isfinite(m)] = 0.0
            L -= m[:, None]
            np.exp(L, out=L)
            if self.pose_ and kappa > 0:
                A *= -2.0 * kappa
                np.exp(A, out=A)
                A += 1.0
                L *= A
            out[s:s + _CHUNK] = m + np.log(L.sum(axis=1)) - 0.5 * np.einsum("ij,ij->i", e, e)
        return out

    # -- sampling ---------------------------------------------------------------------

    def sample(self, n: int, rng: Any = None) -> np.ndarray:
        """Exact samples ``(n, d)``: choose kernels by weight, then draw from each kernel."""
        self._check_fitted()
        if int(n) < 1:
            raise param_error("kde", "n", ">= 1", n)
        g = as_rng(rng)
        n = int(n)
        idx = g.choice(self.data_.shape[0], size=n, p=self.weights_)
        C = self.data_[idx]
        out = np.empty_like(C)
        if self.pose_:
            out[:, :3] = C[:, :3] + self.position_bandwidth_ * g.standard_normal((n, 3))
            out[:, 3:7] = sample_vmf_s3(C[:, 3:7], self.rotation_concentration_, g)
            out[:, 7:] = C[:, 7:] + self.feature_bandwidth_ * g.standard_normal(
                (n, self.n_features_))
        else:
            out[:] = C + self.feature_bandwidth_ * g.standard_normal(C.shape)
        return out

    # -- conditioning and marginalisation ---------------------------------------------

    def condition(self, r: Any) -> KDEDensity:
        """Poses given feature ``r``: kernels re-weighted by ``w_j N(r | r_j, sigma_r^2)``.

        Parameters
        ----------
        r : array-like of shape (n_features,)
        """
        self._check_fitted()
        self._require_features("condition(r)")
        r = self._feature_vector(r)
        lw = self._log_w + self._gauss_block(r[None, :], self.data_[:, 7:],
                                             self.feature_bandwidth_)[0]
        w = np.exp(lw - lw.max())
        return self.from_kernels(self.data_[:, :7], w, pose=True, n_features=0,
                                 position_bandwidth=self.position_bandwidth_,
                                 feature_bandwidth=self.feature_bandwidth_,
                                 rotation_concentration=self.rotation_concentration_,
                                 **self._child_params())

    def marginal(self) -> KDEDensity:
        """Density of the features: same weights, feature kernels only (``pose=False``)."""
        self._check_fitted()
        self._require_features("marginal()")
        return self.from_kernels(self.data_[:, 7:], self.weights_, pose=False,
                                 n_features=self.n_features_,
                                 position_bandwidth=self.position_bandwidth_,
                                 feature_bandwidth=self.feature_bandwidth_,
                                 rotation_concentration=self.rotation_concentration_,
                                 **self._child_params())

    def convolve_features(self, sigma: float) -> KDEDensity:
        """Features observed with N(0, sigma^2 I) noise: the Gaussian feature kernels widen
        to ``sqrt(h^2 + sigma^2)``."""
        s = self._check_sigma(sigma)
        return KDEDensity.from_kernels(
            self.data_, self.weights_, pose=self.pose_, n_features=self.n_features_,
            position_bandwidth=self.position_bandwidth_,
            feature_bandwidth=float(np.hypot(self.feature_bandwidth_, s)),
            rotation_concentration=self.rotation_concentration_, **self._child_params())

    def _child_params(self) -> dict[str, Any]:
        return {"bandwidth_rule": self.params.bandwidth_rule}

    # -- persistence ------------------------------------------------------------------

    def save(self, path: Any) -> None:
        """Write kernels and bandwidths (.npz + JSON metadata, schema-versioned, no pickle)."""
        self._check_fitted()
        save_npz(path, {"data": self.data_, "weights": self.weights_},
                 {"density": self.name, "params": self.params.model_dump(mode="json"),
                  "pose": self.pose_, "n_features": self.n_features_,
                  "position_bandwidth": self.position_bandwidth_,
                  "feature_bandwidth": self.feature_bandwidth_,
                  "rotation_concentration": self.rotation_concentration_})

    @classmethod
    def load(cls, path: Any) -> KDEDensity:
        """Read a model written by :meth:`save` (``ModelFileError`` if corrupt)."""
        arrays, meta = load_npz(path, cls.name)
        try:
            params = {"bandwidth_rule": meta["params"]["bandwidth_rule"]}
            return cls.from_kernels(arrays["data"], arrays["weights"], pose=bool(meta["pose"]),
                                    n_features=int(meta["n_features"]),
                                    position_bandwidth=meta["position_bandwidth"],
                                    feature_bandwidth=meta["feature_bandwidth"],
                                    rotation_concentration=meta["rotation_concentration"],
                                    **params)
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"model file {str(path)!r} is inconsistent: {exc}") from None


@hookimpl
def mantra_register(registry):
    registry.add("density", KDEDensity)
