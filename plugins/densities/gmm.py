"""Gaussian mixture density on SE(3) x R^n fitted by EM (thesis Alg. 1, eq. 5.4-5.9).

Rotations are handled in tangent coordinates (eq. 5.2-5.3): a quaternion is expressed
relative to a chart rotation ``c`` and mapped by the half-angle log map,
``w = log(c^-1 q)`` with the ``qw >= 0`` representative, so ``q`` and ``-q`` give the
same ``w`` and one rotation never becomes two modes. The log map is discontinuous only
at rotations 180 degrees from ``c``, so where the chart sits matters:

* global chart (one ``c`` = the data's sign-invariant mean rotation): scoring is a single
  matmul for all components; exact while the data stay well inside 180 degrees of the
  mean (contact models: rotations relative to the feature frame are concentrated);
* per-component charts (``c_k`` = the component's mean rotation, re-centred at every EM
  step, the tangent space where a Gaussian on SO(3) is best approximated): needed for
  rotations spread over all of SO(3), e.g. the query densities of eq. 5.15; scoring then
  does one log map per (query, component).

``rotation_chart="auto"`` picks the global chart when all training rotations lie within
90 degrees of the mean, else per-component charts.

Log-densities are with respect to Lebesgue measure on positions/features and the Haar
measure on rotations (see :mod:`mantra.interfaces.density`): the Gaussian density in
``w`` is divided by the Jacobian ``(sin|w|/|w|)^2`` of the exp map. The Gaussian mass
beyond ``|w| = pi/2`` (negligible unless a component spans ~180 degrees) is not
renormalised.
"""

from __future__ import annotations

import math
import warnings
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.errors import ConvergenceWarning, ModelFileError, ValidationError
from mantra.geometry.so3 import (
    chart_exp,
    chart_log,
    left_multiplication_matrix,
    mean_rotation,
    quat_multiply,
)
from mantra.interfaces.density import (
    BaseDensity,
    as_rng,
    check_data,
    check_fit_data,
    load_npz,
    param_error,
    save_npz,
)

_LOG_2PI = math.log(2.0 * math.pi)
_SMALL_BATCH = 4  # rows scored by the per-row path (fixed numpy overhead dominates)


def _charts_matrix(charts: np.ndarray) -> np.ndarray:
    """``(4, 4K)``: ``q @ M`` gives ``chart_k^-1 q`` for every chart ``(K, 4)`` at once (the
    batched form of ``concatenate([left_multiplication_matrix(c).T ...], axis=1)``)."""
    conj = charts * np.array([-1.0, -1.0, -1.0, 1.0])
    blocks = quat_multiply(conj[:, None, :], np.eye(4)[None, :, :])  # (K, 4, 4)
    return np.ascontiguousarray(blocks.transpose(1, 0, 2).reshape(4, -1))


#: scoring structures built on first use (a conditional only sampled never needs them)
_LAZY = frozenset({"_prec_chol", "_log_const", "_chart_M", "_charts_M", "_shift", "_A",
                   "_iu", "_ju", "_centre", "_width", "_chart_MT", "_A_full_T",
                   "_centre_list", "_chart_rows"})


def _rotation_matrices(q: np.ndarray) -> np.ndarray:
    """Flattened rotation matrices ``(n, 9)`` of quaternions ``(n, 4)`` (sign-invariant)."""
    x, y, z, w = q.T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                     2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                     2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1)


class GMMDensity(BaseDensity):
    """Gaussian mixture on SE(3) x R^n (or R^d with ``pose=False``), fitted by EM.

    Parameters
    ----------
    n_components : int, default 1
        Number ``K`` of Gaussians (eq. 5.4).
    pose : bool, default True
        ``X`` columns are ``[p (3), q (4), r (n)]``; ``False``: all columns Euclidean.
    reg_covar : float, default 1e-6
        Added to the diagonal of every covariance (keeps them positive definite).
    max_iter : int, default 100
        EM iterations per initialisation (Alg. 1, step 10).
    tol : float, default 1e-4
        Stop when the mean log-likelihood improves by less than this.
    n_init : int, default 1
        Number of k-means++ initialisations; the best final likelihood is kept.
    rotation_chart : {"auto", "global", "component"}, default "auto"
        Where rotations are mapped to tangent coordinates. ``"global"``: one chart at the
        data's mean rotation (scoring is one matmul; exact while the data stay well away
        from 180 degrees from that mean). ``"component"``: each component has its own
        chart at its mean rotation, re-centred at every EM step (correct for rotations
        spread over all of SO(3), e.g. query densities over an object's surface; scoring
        does one log map per query and component). ``"auto"``: ``"global"`` if every
        training rotation is within 90 degrees of the mean rotation, else ``"component"``.
    random_state : int or None, default None
        Seed of the initialisation.

    Attributes
    ----------
    weights_ : array of shape (K,)
    means_ : array of shape (K, D)
        In tangent coordinates ``(p, w, r)``, ``D = 6 + n`` (``d`` if ``pose=False``).
    covariances_ : array of shape (K, D, D)
    charts_ : array of shape (K, 4)
        Rotation at which each component's tangent coordinates are taken (all equal to
        ``chart_`` for a global chart; identity if ``pose=False``).
    chart_ : array of shape (4,)
        The global chart (the data's mean rotation).
    converged_, n_iter_, lower_bound_ : EM diagnostics of the kept run.
    """

    name: ClassVar[str] = "gmm"

    class Params(Params):
        n_components: int = Field(1, ge=1)
        pose: bool = True
        reg_covar: float = Field(1e-6, ge=0)
        max_iter: int = Field(100, ge=1)
        tol: float = Field(1e-4, ge=0)
        n_init: int = Field(1, ge=1)
        init: Literal["kmeans++", "random"] = "kmeans++"
        rotation_chart: Literal["auto", "global", "component"] = "auto"
        random_state: int | None = None

    # -- construction from parameters -------------------------------------------------

    @classmethod
    def from_parameters(cls, weights: Any, means: Any, covariances: Any, *, pose: bool,
                        n_features: int, chart: Any = None, charts: Any = None,
                        **params: Any) -> GMMDensity:
        """A fitted mixture with given parameters (tangent coordinates; see class doc).

        Parameters
        ----------
        weights : array of shape (K,)
        means : array of shape (K, D)
        covariances : array of shape (K, D, D)
        pose : bool
        n_features : int
        chart : array of shape (4,), optional
            One tangent-chart rotation for all components (default identity).
        charts : array of shape (K, 4), optional
            One chart per component (overrides ``chart``).
        """
        K = len(np.atleast_1d(weights))
        obj = cls(n_components=K, pose=pose, **params)
        if charts is None:
            c = np.array([0.0, 0, 0, 1]) if chart is None else np.asarray(chart, float)
            charts = np.tile(c.reshape(1, 4), (K, 1))
        obj._set_state(np.asarray(weights, float), np.asarray(means, float),
                       np.asarray(covariances, float), pose, n_features,
                       np.asarray(charts, float))
        return obj

    def _set_state(self, weights, means, covs, pose, n_features, charts) -> None:
        K = weights.shape[0]
        D = (6 if pose else 0) + n_features
        if means.shape != (K, D) or covs.shape != (K, D, D):
            raise ValidationError(
                f"GMM parameters need means (K, D)=({K}, {D}) and covariances (K, D, D); got "
                f"{means.shape} and {covs.shape}"
            )
        if not (np.all(np.isfinite(weights)) and np.all(np.isfinite(means))
                and np.all(np.isfinite(covs))) or np.any(weights < 0) or weights.sum() <= 0:
            raise ValidationError("GMM weights/means/covariances must be finite, weights >= 0")
        self.weights_ = weights / weights.sum()
        self.means_ = means
        self.covariances_ = 0.5 * (covs + np.swapaxes(covs, 1, 2))
        self.pose_ = bool(pose)
        self.n_features_ = int(n_features)
        if charts.shape != (K, 4) or not np.all(np.isfinite(charts)):
            raise ValidationError(f"GMM charts must be a finite (K, 4)=({K}, 4) array; got "
                                  f"{charts.shape}")
        self.charts_ = charts / np.linalg.norm(charts, axis=1, keepdims=True)
        self.chart_ = self.charts_[0]
        self._global = bool(np.all(self.charts_ == self.charts_[0]))
        self._dim = D
        for name in _LAZY:  # built again from the new state on first use
            self.__dict__.pop(name, None)
        self.fitted_ = True

    def __getattr__(self, name: str) -> Any:
        # only reached when normal lookup fails: the scoring structures of a fitted
        # mixture are computed on first use (conditionals that are only sampled from,
        # hundreds per query density in Alg. 6, never pay for them)
        if name in _LAZY and self.__dict__.get("fitted_"):
            self._precompute()
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _precompute(self) -> None:
        """Cholesky factors of the precisions stacked for one-matmul scoring."""
        K, D = self.means_.shape
        try:
            chol = np.linalg.cholesky(self.covariances_)  # Sigma = L L^T
        except np.linalg.LinAlgError:
            raise ValidationError(
                "a GMM covariance is not positive definite; increase reg_covar"
            ) from None
        # y = (x - mu) @ U with U = L^-T gives |y|^2 = mahalanobis^2
        eye = np.broadcast_to(np.eye(D), (K, D, D))
        U = np.swapaxes(np.linalg.solve(chol, eye), 1, 2)  # (K, D, D) = L^-T
        self._prec_chol = U
        log_det_U = -np.sum(np.log(np.diagonal(chol, axis1=1, axis2=2)), axis=1)
        with np.errstate(divide="ignore"):
            self._log_const = np.log(self.weights_) + log_det_U - 0.5 * D * _LOG_2PI
        self._chart_M = left_multiplication_matrix(self.chart_).T  # q @ M = chart^-1 q
        # (4, 4K): q @ M gives chart_k^-1 q for every component at once
        self._charts_M = _charts_matrix(self.charts_)
        self._dim = D
        self._precompute_fast()

    # -- tangent coordinates ----------------------------------------------------------

    def _tangent(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """``(n, d)`` data -> ``(n, D)`` tangent coordinates and log-Jacobian ``(n,)``."""
        if not self.pose_:
            return X, None
        w, log_jac = chart_log(X[:, 3:7] @ self._chart_M)
        T = np.empty((X.shape[0], self._dim))
        T[:, :3] = X[:, :3]
        T[:, 3:6] = w
        T[:, 6:] = X[:, 7:]
        return T, log_jac

    def _tangent_components(self, X: np.ndarray, charts_M: np.ndarray
                            ) -> tuple[np.ndarray, np.ndarray]:
        """Tangent coordinates in every component's chart: ``(K, n, D)`` and ``(K, n)``."""
        n = X.shape[0]
        K = charts_M.shape[1] // 4
        qr = (X[:, 3:7] @ charts_M).reshape(n, K, 4).transpose(1, 0, 2).reshape(K * n, 4)
        w, log_jac = chart_log(qr)
        T = np.empty((K, n, self._dim))
        T[:, :, :3] = X[:, :3]
        T[:, :, 3:6] = w.reshape(K, n, 3)
        T[:, :, 6:] = X[:, 7:]
        return T, log_jac.reshape(K, n)

    def _from_tangent(self, T: np.ndarray, comp: np.ndarray) -> np.ndarray:
        if not self.pose_:
            return T
        q = quat_multiply(self.charts_[comp], chart_exp(T[:, 3:6]))
        return np.concatenate([T[:, :3], q, T[:, 6:]], axis=1)

    # -- scoring (hot path) -----------------------------------------------------------

    def _precompute_fast(self) -> None:
        """Coefficients of the quadratic-feature form used by :meth:`score_samples`.

        With ``t1 = [t - c, 1]`` (``c`` the centre of the means, for precision) and
        ``phi = t1_i t1_j`` for ``i <= j``, every ``log w_k + log N(t | mu_k, Sigma_k)`` is
        linear in ``phi``: ``L = A @ phi`` with ``A`` of shape ``(K, (D+1)(D+2)/2)``. One
        matmul scores all components, and the ``(K, n)`` layout makes the logsumexp
        reductions run over contiguous rows.
        """
        K, D = self.means_.shape
        c = self.means_.mean(axis=0)
        Lam = np.linalg.inv(self.covariances_)
        Lam = 0.5 * (Lam + np.swapaxes(Lam, 1, 2))
        mu = self.means_ - c
        iu, ju = np.triu_indices(D + 1)
        A = np.empty((K, iu.size))
        Lmu = np.einsum("kij,kj->ki", Lam, mu)
        sign, logdet = np.linalg.slogdet(self.covariances_)
        with np.errstate(divide="ignore"):
            const = (np.log(self.weights_) - 0.5 * D * _LOG_2PI - 0.5 * logdet
                     - 0.5 * np.einsum("ki,ki->k", mu, Lmu))
        for col, (i, j) in enumerate(zip(iu, ju, strict=True)):
            if j == D and i == D:
                A[:, col] = const
            elif j == D:
                A[:, col] = Lmu[:, i]
            elif i == j:
                A[:, col] = -0.5 * Lam[:, i, i]
            else:
                A[:, col] = -Lam[:, i, j]
        # every L_k <= log w_k - D/2 log 2pi - 1/2 log det Sigma_k (its value at t = mu_k;
        # the expanded form's const_k is lower by 1/2 mu_k' Lam_k mu_k, which is huge for
        # a narrow component far from the centre c, e.g. on a flat patch): shifting all
        # by the largest of these peaks makes exp() overflow-free without a per-query max
        with np.errstate(divide="ignore"):
            peak = np.log(self.weights_) - 0.5 * D * _LOG_2PI - 0.5 * logdet
        finite = peak[np.isfinite(peak)]
        self._shift = float(finite.max()) if finite.size else 0.0
        self._A = np.ascontiguousarray(A)
        self._A[:, -1] -= self._shift
        self._iu, self._ju = iu, ju
        self._centre = c[:, None]
        self._width = (7 if self.pose_ else 0) + self.n_features_
        self._chart_MT = np.ascontiguousarray(left_multiplication_matrix(self.chart_))
        # small-batch path: full (D+1)^2 coefficient matrix on the outer product t1 t1^T
        Af = np.zeros((K, D + 1, D + 1))
        Af[:, iu, ju] = self._A
        Af[:, D, D] += self._shift
        self._A_full_T = np.ascontiguousarray(Af.reshape(K, -1).T)
        self._centre_list = [float(x) for x in c]
        self._chart_rows = [[float(x) for x in row] for row in self._chart_MT]

    def score_samples(self, X: Any) -> np.ndarray:
        """Log-density of each row of ``X``.

        Parameters
        ----------
        X : array-like of shape (n, 7 + n_features) (or (n, d) for ``pose=False``)

        Returns
        -------
        log_density : array of shape (n,)
        """
        if not getattr(self, "fitted_", False):
            self._check_fitted()
        a = X if type(X) is np.ndarray and X.dtype == np.float64 else np.asarray(X, np.float64)
        if a.ndim != 2 or a.shape[1] != self._width:
            a = check_data(a, pose=self.pose_, n_features=self.n_features_)  # raises or fixes
        if self.pose_ and not self._global:
            return self._score_components(check_data(a, pose=True, n_features=self.n_features_))
        out = self._score_rows(a) if a.shape[0] <= _SMALL_BATCH else self._score_fast(a)
        if not np.isfinite(out.sum()):  # NaN/inf/zero-quaternion input: say what is wrong
            check_data(a, pose=self.pose_, n_features=self.n_features_)
        return out

    def _score_components(self, a: np.ndarray) -> np.ndarray:
        """Per-component charts: one log map per (component, query), batched matmuls."""
        T, log_jac = self._tangent_components(a, self._charts_M)  # (K, n, D), (K, n)
        T -= self.means_[:, None, :]
        Y = np.matmul(T, self._prec_chol)
        L = self._log_const[:, None] - 0.5 * np.einsum("knd,knd->kn", Y, Y) - log_jac
        m = L.max(axis=0)
        return m + np.log(np.exp(L - m).sum(axis=0))

    def _score_rows(self, a: np.ndarray) -> np.ndarray:
        """Few rows: tangent map in Python floats, one (D+1)^2 x K matvec per row.

        Same formulas as :meth:`_score_fast` (kept equal by the B=1 == B=N check); it
        avoids ~30 numpy calls whose fixed cost dominates for one or two queries.
        """
        out = np.empty(a.shape[0])
        c = self._centre_list
        D = self._dim
        for i, row in enumerate(a.tolist()):
            if self.pose_:
                q = row[3:7]
                m0, m1, m2, m3 = self._chart_rows
                x = m0[0] * q[0] + m0[1] * q[1] + m0[2] * q[2] + m0[3] * q[3]
                y = m1[0] * q[0] + m1[1] * q[1] + m1[2] * q[2] + m1[3] * q[3]
                z = m2[0] * q[0] + m2[1] * q[1] + m2[2] * q[2] + m2[3] * q[3]
                w = m3[0] * q[0] + m3[1] * q[1] + m3[2] * q[2] + m3[3] * q[3]
                nv = math.sqrt(x * x + y * y + z * z)
                half = math.atan2(nv, abs(w))
                f = math.copysign(half / (nv + 1e-300), w)
                t = row[0:3] + [x * f, y * f, z * f] + row[7:]
                r = math.hypot(nv, w) * (half + 1e-300) / (nv + 1e-300)
            else:
                t = row
                r = 1.0
            t1 = np.array([t[j] - c[j] for j in range(D)] + [1.0])
            L = np.outer(t1, t1).ravel() @ self._A_full_T
            m = L.max()
            if not math.isfinite(m) or r == 0.0:
                out[i] = np.nan
                continue
            out[i] = math.log(float(np.exp(L - m).sum()) * r * r) + m
        return out

    def _score_fast(self, a: np.ndarray) -> np.ndarray:
        n = a.shape[0]
        D = self._dim
        T1 = np.empty((D + 1, n))
        T1[D] = 1.0
        if self.pose_:
            qr = self._chart_MT @ a[:, 3:7].T  # (4, n): chart^-1 q
            x, y, z, w = qr
            nv = np.sqrt(x * x + y * y + z * z)
            half = np.arctan2(nv, np.abs(w))  # |log q| in [0, pi/2], sign-invariant
            f = np.copysign(half / (nv + 1e-300), w)
            T1[0:3] = a[:, 0:3].T
            T1[3:6] = qr[0:3] * f
            T1[6:D] = a[:, 7:].T
        else:
            T1[:D] = a.T
        T1[:D] -= self._centre
        phi = np.take(T1, self._iu, axis=0)
        phi *= np.take(T1, self._ju, axis=0)
        L = self._A @ phi  # (K, n), shifted by -self._shift
        np.exp(L, out=L)
        s = L.sum(axis=0)
        m = None
        if s.min() < 1e-300:  # far queries underflowed: redo those with a per-query max
            far = np.flatnonzero(s < 1e-300)
            Lf = self._A @ phi[:, far]
            mf = Lf.max(axis=0)
            mf[~np.isfinite(mf)] = 0.0
            s[far] = np.exp(Lf - mf).sum(axis=0)
            m = np.zeros(a.shape[0])
            m[far] = mf
        if self.pose_:
            # Jacobian of the exp map: density per unit Haar measure = N(w) / sinc^2(|w|),
            # sinc(|w|) = sin|w| / |w| = (nv / |q|) / half; a zero quaternion gives NaN.
            # a zero quaternion gives r = 0 -> -inf -> caught by the finiteness check
            r = np.hypot(nv, w) * (half + 1e-300) / (nv + 1e-300)
            s *= r * r
        out = np.log(s)
        out += self._shift
        if m is not None:
            out += m
        return out

    # -- EM (Alg. 1) ------------------------------------------------------------------

    def fit(self, X: Any, sample_weight: Any = None) -> GMMDensity:
        """Fit by EM in tangent coordinates (Alg. 1), best of ``n_init`` runs.

        Parameters
        ----------
        X : array-like of shape (n, 7 + n_features) or (n, d) for ``pose=False``
        sample_weight : array-like of shape (n,), optional
        """
        P = self.params
        X, w, n_features = check_fit_data(X, sample_weight, pose=P.pose)
        n = X.shape[0]
        K = P.n_components
        if n < K:
            raise param_error("gmm", "n_components", f"<= the number of samples ({n})", K)
        chart = mean_rotation(X[:, 3:7], w) if P.pose else np.array([0.0, 0, 0, 1])
        self.chart_ = chart
        self.pose_ = P.pose
        self._dim = (6 if P.pose else 0) + n_features
        self._chart_M = left_multiplication_matrix(chart).T
        T, log_jac0 = self._tangent(X)
        self._log_jac0 = log_jac0
        component = False
        if P.pose and P.rotation_chart != "global":
            spread = float(np.max(np.linalg.norm(T[:, 3:6], axis=1)))  # half-angles
            component = P.rotation_chart == "component" or spread > np.pi / 4
        rng = np.random.default_rng(P.random_state)
        best = None
        for _ in range(P.n_init):
            run = self._em(X, T, w, rng, component)
            if best is None or run[4] > best[4]:
                best = run
        assert best is not None
        weights, means, covs, charts, lb, converged, n_iter = best
        if not converged:
            warnings.warn(
                f"density 'gmm': EM did not converge in max_iter={P.max_iter} iterations "
                f"(tol={P.tol}); increase max_iter, tol, or check for degenerate data",
                ConvergenceWarning, stacklevel=2,
            )
        self._set_state(weights, means, covs, P.pose, n_features, charts)
        self.converged_, self.n_iter_, self.lower_bound_ = converged, n_iter, lb
        return self

    def _init_resp(self, T: np.ndarray, w: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Hard responsibilities ``(n, K)`` from k-means++ seeding + Lloyd steps."""
        n, K = T.shape[0], self.params.n_components
        scale = np.sqrt(np.maximum(np.average((T - np.average(T, 0, w)) ** 2, 0, w), 1e-300))
        Z = T / scale
        if self.params.init == "random":
            centres = Z[rng.choice(n, K, replace=False, p=w)]
        else:  # k-means++ (Arthur & Vassilvitskii 2007), weighted by sample_weight
            centres = np.empty((K, Z.shape[1]))
            centres[0] = Z[rng.choice(n, p=w)]
            d2 = np.sum((Z - centres[0]) ** 2, axis=1)
            for k in range(1, K):
                p = w * d2
                s = p.sum()
                idx = rng.choice(n, p=p / s) if s > 0 else rng.choice(n, p=w)
                centres[k] = Z[idx]
                d2 = np.minimum(d2, np.sum((Z - centres[k]) ** 2, axis=1))
        for _ in range(10):
            D2 = (Z**2).sum(1)[:, None] - 2 * Z @ centres.T + (centres**2).sum(1)[None, :]
            lab = np.argmin(D2, axis=1)
            for k in range(K):
                m = lab == k
                if np.any(m) and w[m].sum() > 0:
                    centres[k] = np.average(Z[m], axis=0, weights=w[m])
        resp = np.zeros((n, K))
        resp[np.arange(n), lab] = 1.0
        return resp

    def _m_step(self, T, w, resp):
        """Alg. 1 steps 5-8 (eq. 3.17, 3.18, 3.25); ``T`` is ``(n, D)`` or ``(K, n, D)``.
        All components at once (batched products)."""
        D = T.shape[-1]
        R = resp * w[:, None]
        Nk = R.sum(axis=0) + 10 * np.finfo(float).eps
        if T.ndim == 2:
            means = (R.T @ T) / Nk[:, None]
            diff = T[None, :, :] - means[:, None, :]  # (K, n, D)
        else:
            means = np.einsum("nk,knd->kd", R, T) / Nk[:, None]
            diff = T - means[:, None, :]
        covs = np.matmul(np.swapaxes(diff * R.T[:, :, None], 1, 2), diff) / Nk[:, None, None]
        covs[:, np.arange(D), np.arange(D)] += self.params.reg_covar
        return Nk / Nk.sum(), means, covs

    @staticmethod
    def _recentre(charts: np.ndarray, means: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Move each chart to its component's mean rotation; that mean becomes 0."""
        charts = quat_multiply(charts, chart_exp(means[:, 3:6]))
        charts[charts[:, 3] < 0] *= -1.0
        means = means.copy()
        means[:, 3:6] = 0.0
        return charts, means

    @staticmethod
    def _log_gauss(T: np.ndarray, means: np.ndarray, covs: np.ndarray) -> np.ndarray:
        """``log N(t | mu_k, Sigma_k)`` ``(K, n)`` of every component; ``T`` is ``(n, D)``
        (one chart) or ``(K, n, D)`` (per-component charts)."""
        try:
            L = np.linalg.cholesky(covs)
        except np.linalg.LinAlgError:
            raise ValidationError(
                "a GMM covariance became singular during EM; increase reg_covar or reduce "
                "n_components"
            ) from None
        D = means.shape[1]
        Linv = np.linalg.inv(L)  # lower triangular, (K, D, D)
        diff = (T[None, :, :] if T.ndim == 2 else T) - means[:, None, :]
        z = np.matmul(diff, np.swapaxes(Linv, 1, 2))  # rows: L^-1 (t - mu)
        return (-0.5 * np.einsum("knd,knd->kn", z, z)
                - np.log(np.diagonal(L, axis1=1, axis2=2)).sum(axis=1)[:, None]
                - 0.5 * D * _LOG_2PI)

    def _em(self, X, T0, w, rng, component: bool):
        """EM (Alg. 1) in the global chart, or with per-component charts re-centred at
        each M-step (the E-step then includes each chart's exp-map Jacobian, so all
        components are densities w.r.t. the same measure)."""
        P = self.params
        if not component:
            weights, means, covs = self._m_step(T0, w, self._init_resp(T0, w, rng))
            charts = np.tile(self.chart_, (len(weights), 1))
        else:
            # seed on a sign-invariant, cut-free embedding of the rotation (its matrix),
            # then start each chart at its cluster's mean rotation
            F = np.concatenate([T0[:, :3], _rotation_matrices(X[:, 3:7]), T0[:, 6:]], axis=1)
            resp = self._init_resp(F, w, rng)
            charts = np.stack([mean_rotation(X[:, 3:7], (resp[:, k] * w) / max(
                float(resp[:, k] @ w), 1e-300)) for k in range(resp.shape[1])])
            M = _charts_matrix(charts)
            weights, means, covs = self._m_step(self._tangent_components(X, M)[0], w, resp)
            charts, means = self._recentre(charts, means)
        K = len(weights)
        prev, lb, converged, n_iter = -np.inf, -np.inf, False, 0
        T = T0
        lj0 = getattr(self, "_log_jac0", None)  # global chart: the same Jacobian for all k
        log_jac = np.zeros((K, X.shape[0])) if lj0 is None else np.broadcast_to(
            lj0, (K, len(lj0)))
        resp = None
        for n_iter in range(1, P.max_iter + 1):  # noqa: B007 (n_iter is reported)
            if component:
                M = _charts_matrix(charts)
                T, log_jac = self._tangent_components(X, M)
            # E-step (Alg. 1, step 4): responsibilities gamma_jk
            with np.errstate(divide="ignore"):
                L = (np.log(weights)[:, None] + self._log_gauss(T, means, covs)
                     - log_jac).T  # (n, K)
            m = L.max(axis=1, keepdims=True)
            lse = m[:, 0] + np.log(np.exp(L - m).sum(axis=1))
            resp = np.exp(L - lse[:, None])
            lb = float(np.dot(w, lse))  # step 9: (weighted mean) log-likelihood
            # M-step (steps 5-8)
            weights, means, covs = self._m_step(T, w, resp)
            if component:
                charts, means = self._recentre(charts, means)
            if abs(lb - prev) < P.tol:
                converged = True
                break
            prev = lb
        if component and resp is not None:  # covariances in the final charts
            M = _charts_matrix(charts)
            T, _ = self._tangent_components(X, M)
            weights, means, covs = self._m_step(T, w, resp)
            charts, means = self._recentre(charts, means)
        self.fitted_ = False
        return weights, means, covs, charts, lb, converged, n_iter

    # -- sampling ---------------------------------------------------------------------

    def sample(self, n: int, rng: Any = None) -> np.ndarray:
        """Draw ``n`` samples ``(n, d)``; quaternions are unit (``qw >= 0`` not enforced)."""
        self._check_fitted()
        if int(n) < 1:
            raise param_error("gmm", "n", ">= 1", n)
        g = as_rng(rng)
        K, D = self.means_.shape
        comp = g.choice(K, size=int(n), p=self.weights_)
        eps = g.standard_normal((int(n), D))
        chol = np.linalg.cholesky(self.covariances_)
        T = self.means_[comp] + np.einsum("nij,nj->ni", chol[comp], eps)
        return self._from_tangent(T, comp)

    # -- conditioning and marginalisation ---------------------------------------------

    def condition(self, r: Any) -> GMMDensity:
        """Density of poses given feature ``r``: eq. 5.6-5.7 (corrected).

        The conditional of each component is the textbook one (Bishop 2006, eq. 2.81-2.82):
        ``mu_u|r = mu_u + S_ur S_rr^-1 (r - mu_r)`` and
        ``S_u|r = S_uu - S_ur S_rr^-1 S_ru``. Eq. 5.6a as printed uses ``Sigma_uu Lambda_ur``
        where the precision form needs ``Lambda_uu^-1 Lambda_ur`` (= ``-S_ur S_rr^-1``), and
        eq. 5.6b keeps ``Sigma_uu``, which ignores what ``r`` tells about ``u``. The mixing
        weights are Bayes' rule ``pi_j = w_j N(r|mu_r^j, S_rr^j) / sum_k w_k N(r|...)``;
        eq. 5.6d drops ``w_k`` from the denominator so its ``pi_j`` do not sum to one.

        Parameters
        ----------
        r : array-like of shape (n_features,)

        Returns
        -------
        GMMDensity over poses (``pose=True``, ``n_features=0``), same chart.
        """
        self._check_fitted()
        self._require_features("condition(r)")
        r = self._feature_vector(r)
        u, f = slice(0, 6), slice(6, self._dim)
        S = self.covariances_
        Suu, Sur, Srr = S[:, u, u], S[:, u, f], S[:, f, f]
        diff = r[None, :] - self.means_[:, f]  # (K, n)
        gain = np.swapaxes(np.linalg.solve(Srr, np.swapaxes(Sur, 1, 2)), 1, 2)  # S_ur S_rr^-1
        means = self.means_[:, u] + np.einsum("kij,kj->ki", gain, diff)
        covs = Suu - gain @ np.swapaxes(Sur, 1, 2)
        # pi_j, computed in logs (eq. 5.6d corrected)
        chol = np.linalg.cholesky(Srr)
        z = np.linalg.solve(chol, diff[:, :, None])[:, :, 0]
        logn = (-0.5 * np.sum(z**2, axis=1) - np.sum(np.log(np.diagonal(chol, 0, 1, 2)), axis=1)
                - 0.5 * self.n_features_ * _LOG_2PI)
        with np.errstate(divide="ignore"):
            lp = np.log(self.weights_) + logn
        pi = np.exp(lp - lp.max())
        return GMMDensity.from_parameters(pi, means, covs, pose=True, n_features=0,
                                          charts=self.charts_, **self._child_params())

    def sample_conditional(self, R: Any, counts: Any, rng: Any = None) -> np.ndarray:
        """``counts[g]`` draws of ``condition(R[g])`` for every feature vector at once.

        The same distributions as ``condition(R[g]).sample(counts[g])`` (eq. 5.6-5.7 as
        corrected in :meth:`condition`): the conditional gains and covariances do not
        depend on ``r``, so they are computed once and only the means and mixing weights
        per ``r``; the random stream differs from the one-by-one calls. Used by Alg. 6,
        which conditions on hundreds of features per query density.

        Parameters
        ----------
        R : array-like of shape (G, n_features)
        counts : array-like of int, shape (G,)
        rng : Generator or int, optional

        Returns
        -------
        array of shape (sum(counts), 7): the draws of group 0, then group 1, ...
        """
        self._check_fitted()
        self._require_features("sample_conditional(R, counts)")
        nf = self.n_features_
        R = np.asarray(R, dtype=float)
        c = np.asarray(counts)
        if R.ndim != 2 or R.shape[1] != nf or not np.all(np.isfinite(R)):
            raise ValidationError(f"R must be a finite array of shape (G, {nf}); got "
                                  f"shape {R.shape}")
        if c.shape != (R.shape[0],) or not np.issubdtype(c.dtype, np.integer) or np.any(c < 0):
            raise ValidationError(f"counts must be {R.shape[0]} non-negative integers; got "
                                  f"shape {c.shape}")
        g = as_rng(rng)
        u, f = slice(0, 6), slice(6, self._dim)
        S = self.covariances_
        Suu, Sur, Srr = S[:, u, u], S[:, u, f], S[:, f, f]
        gain = np.swapaxes(np.linalg.solve(Srr, np.swapaxes(Sur, 1, 2)), 1, 2)  # (K, 6, nf)
        covs = Suu - gain @ np.swapaxes(Sur, 1, 2)
        chol_u = np.linalg.cholesky(0.5 * (covs + np.swapaxes(covs, 1, 2)))  # (K, 6, 6)
        diff = R[:, None, :] - self.means_[None, :, f]  # (G, K, nf)
        means = self.means_[None, :, u] + np.einsum("kij,gkj->gki", gain, diff)  # (G, K, 6)
        chol_r = np.linalg.cholesky(Srr)
        z = np.einsum("kij,gkj->gki", np.linalg.inv(chol_r), diff)
        logn = (-0.5 * np.sum(z**2, axis=2)
                - np.sum(np.log(np.diagonal(chol_r, 0, 1, 2)), axis=1)[None, :]
                - 0.5 * nf * _LOG_2PI)
        with np.errstate(divide="ignore"):
            lp = np.log(self.weights_)[None, :] + logn  # pi_j of eq. 5.6d (corrected)
        pi = np.exp(lp - lp.max(axis=1, keepdims=True))
        cdf = np.cumsum(pi / pi.sum(axis=1, keepdims=True), axis=1)
        cdf[:, -1] = 1.0
        grp = np.repeat(np.arange(R.shape[0]), c)
        comp = np.minimum((g.random(len(grp))[:, None] > cdf[grp]).sum(axis=1), len(pi[0]) - 1)
        eps = g.standard_normal((len(grp), 6))
        T = means[grp, comp] + np.einsum("nij,nj->ni", chol_u[comp], eps)
        return self._from_tangent(T, comp)

    def marginal(self) -> GMMDensity:
        """Density of the features, the pose integrated out (eq. 5.8-5.9): ``pose=False``."""
        self._check_fitted()
        self._require_features("marginal()")
        f = slice(6, self._dim)
        return GMMDensity.from_parameters(self.weights_, self.means_[:, f],
                                          self.covariances_[:, f, f], pose=False,
                                          n_features=self.n_features_,
                                          **self._child_params())

    def convolve_features(self, sigma: float) -> GMMDensity:
        """Features observed with N(0, sigma^2 I) noise: each component's feature block of
        the covariance grows by ``sigma^2 I`` (a Gaussian convolved with a Gaussian)."""
        s = self._check_sigma(sigma)
        covs = self.covariances_.copy()
        f = np.arange(self._dim - self.n_features_, self._dim)
        covs[:, f, f] += s * s
        return GMMDensity.from_parameters(self.weights_, self.means_, covs, pose=self.pose_,
                                          n_features=self.n_features_, charts=self.charts_,
                                          **self._child_params())

    def _child_params(self) -> dict[str, Any]:
        p = self.get_params()
        p.pop("n_components")
        p.pop("pose")
        return p

    # -- persistence ------------------------------------------------------------------

    def save(self, path: Any) -> None:
        """Write parameters to ``path`` (.npz + JSON metadata, schema-versioned, no pickle)."""
        self._check_fitted()
        save_npz(path, {"weights": self.weights_, "means": self.means_,
                        "covariances": self.covariances_, "charts": self.charts_},
                 {"density": self.name, "params": self.params.model_dump(mode="json"),
                  "pose": self.pose_, "n_features": self.n_features_})

    @classmethod
    def load(cls, path: Any) -> GMMDensity:
        """Read a model written by :meth:`save` (``ModelFileError`` if corrupt)."""
        arrays, meta = load_npz(path, cls.name)
        try:
            params = dict(meta["params"])
            params.pop("n_components", None)
            params.pop("pose", None)
            return cls.from_parameters(arrays["weights"], arrays["means"],
                                       arrays["covariances"], pose=bool(meta["pose"]),
                                       n_features=int(meta["n_features"]),
                                       charts=arrays["charts"], **params)
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"model file {str(path)!r} is inconsistent: {exc}") from None


@hookimpl
def mantra_register(registry):
    registry.add("density", GMMDensity)
