"""Dynamic movement primitives (thesis section 4.5.2, Alg. 5), multi-dimensional.

Transformation system (eq. 4.60) per dimension with a shared canonical system::

    alpha theta_dot = v
    alpha v_dot     = Kp (g - theta) - Kd v + f(x)
    alpha x_dot     = -beta x
    f(x) = sum_i w_i psi_i(x) / sum_i psi_i(x) * x * Delta_s        (eq. 4.61)

``alpha`` is the temporal scale (the demonstration's duration), ``Delta_s = g - theta_0``
the spatial scale. Corrections to Alg. 5 as printed: (i) substituting ``v = alpha
theta_dot`` gives ``theta_ddot = (Kp (g - theta) - Kd alpha theta_dot + f) / alpha^2``
(Alg. 5 divides by ``alpha`` only, which contradicts eq. 4.60); (ii) the targets ``y_t`` of
Alg. 5/eq. 4.62 are the targets of the normalised basis combination (``f`` divided by
``x Delta_s``), so eq. 4.63 is fitted against that combination, not ``f``; (iii) when a
dimension has ``g = theta_0`` the spatial scale is 0 and Alg. 5's division is undefined:
we use ``Delta_s = 1`` there (the forcing term is then not rescaled for that dimension).
Integration uses semi-implicit Euler (velocity first) with sub-steps, for accuracy.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.errors import NotFittedError, ValidationError


class DMP:
    """A DMP learnt from one demonstration and re-targeted to new starts/goals.

    Parameters
    ----------
    n_basis : int, default 30
        Number of radial basis functions ``psi_i`` (eq. 4.58).
    kp : float, default 150.0
        Spring coefficient ``K_p``; ``K_d = 2 sqrt(K_p)`` (critical damping) unless given.
    kd : float, optional
    beta : float, default 4.0
        Canonical decay: the phase is ``exp(-beta)`` at the end of the demonstration.
    ridge : float, default 1e-8
        Tikhonov regularisation of the least-squares fit (eq. 4.63).
    """

    def __init__(self, n_basis: int = 30, kp: float = 150.0, kd: float | None = None,
                 beta: float = 4.0, ridge: float = 1e-8) -> None:
        for nm, v in (("n_basis", n_basis), ("kp", kp), ("beta", beta)):
            if not v > 0:
                raise ValidationError(f"The '{nm}' parameter of DMP must be > 0. Got {v!r} instead.")
        self.n_basis, self.kp, self.beta, self.ridge = int(n_basis), float(kp), float(beta), float(ridge)
        self.kd = 2.0 * np.sqrt(self.kp) if kd is None else float(kd)
        self.centers = np.exp(-self.beta * np.linspace(0.0, 1.0, self.n_basis))
        d = np.diff(self.centers)
        self.widths = 1.0 / np.append(d, d[-1]) ** 2

    def _basis(self, x: np.ndarray) -> np.ndarray:
        """Normalised basis ``psi_i(x) / sum psi`` times ``x``: ``(T, n_basis)``."""
        psi = np.exp(-self.widths * (x[:, None] - self.centers) ** 2)  # eq. 4.58
        return psi / np.maximum(psi.sum(1, keepdims=True), 1e-300) * x[:, None]

    def fit(self, demo: Any, dt: float) -> DMP:
        """Learn the forcing term from a demonstration (Alg. 5, first half).

        Parameters
        ----------
        demo : array-like of shape (T, d)
            Demonstrated positions at a fixed time step.
        dt : float
            Time step of the demonstration (s).
        """
        Y = np.asarray(demo, dtype=float)
        if Y.ndim == 1:
            Y = Y[:, None]
        if Y.ndim != 2 or len(Y) < 3 or not np.all(np.isfinite(Y)):
            raise ValidationError(f"demo must be a finite array of shape (T >= 3, d); got {np.shape(demo)}")
        if not dt > 0:
            raise ValidationError(f"The 'dt' parameter of DMP.fit must be > 0. Got {dt!r} instead.")
        T = len(Y)
        self.dt_ = float(dt)
        self.alpha_ = (T - 1) * dt  # temporal scale = demonstration duration
        t = np.arange(T) * dt
        x = np.exp(-self.beta * t / self.alpha_)  # closed-form canonical system
        yd = np.gradient(Y, dt, axis=0)
        ydd = np.gradient(yd, dt, axis=0)
        self.y0_, self.goal_ = Y[0].copy(), Y[-1].copy()
        ds = self._scale(self.y0_, self.goal_)
        a = self.alpha_
        # eq. 4.62: target of the forcing term, divided by x * Delta_s (correction ii)
        f_target = a * a * ydd - self.kp * (self.goal_ - Y) + self.kd * a * yd
        Phi = self._basis(x)  # (T, n_basis), includes the factor x
        A = Phi.T @ Phi + self.ridge * np.eye(self.n_basis)
        self.weights_ = np.linalg.solve(A, Phi.T @ (f_target / ds))  # eq. 4.63-4.64, (n_basis, d)
        self.demo_ = Y
        self.v0_ = a * yd[0]
        return self

    @staticmethod
    def _scale(y0: np.ndarray, g: np.ndarray) -> np.ndarray:
        ds = g - y0
        return np.where(np.abs(ds) < 1e-9, 1.0, ds)  # correction (iii)

    def rollout(self, start: Any | None = None, goal: Any | None = None, *,
                duration: float | None = None, dt: float | None = None) -> np.ndarray:
        """Generate a trajectory (Alg. 5, second half), re-targeted to ``start``/``goal``.

        Parameters
        ----------
        start, goal : array-like of shape (d,), optional
            Default: the demonstration's start and goal.
        duration : float, optional
            Temporal scale ``alpha`` of the generated motion (default: the demo's).
        dt : float, optional
            Integration step (default: the demo's).

        Returns
        -------
        positions : array of shape (n_steps + 1, d), ``n_steps = round(duration / dt)``
        """
        if not hasattr(self, "weights_"):
            raise NotFittedError("this DMP is not fitted yet; call fit(demo, dt) first")
        d = self.weights_.shape[1]
        y0 = self.y0_ if start is None else np.asarray(start, dtype=float).reshape(-1)
        g = self.goal_ if goal is None else np.asarray(goal, dtype=float).reshape(-1)
        if y0.shape != (d,) or g.shape != (d,) or not (np.all(np.isfinite(y0)) and np.all(np.isfinite(g))):
            raise ValidationError(f"start and goal must be finite vectors of length {d}")
        a = self.alpha_ if duration is None else float(duration)
        h = self.dt_ if dt is None else float(dt)
        if not (a > 0 and h > 0):
            raise ValidationError("duration and dt must be > 0")
        ds = self._scale(y0, g)
        n = int(round(a / h))
        out = np.empty((n + 1, d))
        # Alg. 5: theta_dot_0 = the demonstration's initial velocity (v = alpha theta_dot)
        y, v, x = y0.copy(), self.v0_.copy(), 1.0
        out[0] = y
        # Euler sub-steps of at most alpha / 1000: the explicit scheme of Alg. 5 at the
        # demonstration's own step is visibly inaccurate for stiff K_p
        sub = max(1, int(np.ceil(h / (a / 1000.0))))
        hs = h / sub
        for k in range(n):
            for _ in range(sub):
                f = (self._basis(np.array([x])) @ self.weights_)[0] * ds  # eq. 4.61
                v = v + (self.kp * (g - y) - self.kd * v + f) / a * hs  # alpha v_dot, eq. 4.60
                y = y + v / a * hs
                x = x - self.beta * x / a * hs
            out[k + 1] = y
        return out
