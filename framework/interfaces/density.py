"""Densities on SE(3) x R^n (thesis sections 3.1, 5.1).

A data point is ``x = (p, q, r)``: position ``p`` (3), unit quaternion ``q`` as
``[qx, qy, qz, qw]`` (4) and feature vector ``r`` (n), so ``X`` has shape ``(N, 7 + n)``.

Two layouts, chosen explicitly by the ``pose`` parameter of every density (never guessed
from the width of ``X``, which is ambiguous):

* ``pose=True`` (default): columns ``0:3`` position, ``3:7`` quaternion, ``7:`` features.
  ``q`` and ``-q`` are the same rotation; every density is invariant to that sign.
* ``pose=False``: all ``d`` columns are Euclidean (e.g. the marginal over features).

Measure convention (so that ``gmm`` and ``kde`` log-densities are comparable): Lebesgue
measure on the Euclidean coordinates times, for the rotation, the surface measure of the
unit-quaternion hemisphere ``S^3 / {q ~ -q}`` (the Haar measure of SO(3), total volume
``pi^2``). A Gaussian in the tangent coordinates ``w = log(q)`` (eq. 5.2) is converted to
that measure by the Jacobian of the half-angle exp map, ``dS = (sin|w| / |w|)^2 dw``.
"""

from __future__ import annotations

from abc import abstractmethod
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component
from mantra.errors import ModelFileError, NotFittedError, ValidationError
from mantra.npz_file import read_npz, write_npz

#: version of the on-disk layout written by :func:`save_npz`
SCHEMA_VERSION = 1

#: volume of SO(3) = unit-quaternion hemisphere under the surface measure (2 pi^2 / 2)
SO3_VOLUME = float(np.pi**2)


class BaseDensity(Component):
    """Base of ``density`` components (sklearn-style estimators).

    ``fit`` returns ``self``; learned attributes end in ``_``; any use before ``fit``
    raises :class:`mantra.errors.NotFittedError`. Fitted densities expose ``n_features_``
    (columns after the pose, or all columns for ``pose=False``) and ``pose_`` (bool).
    """

    kind: ClassVar[str] = "density"

    @abstractmethod
    def fit(self, X: Any, sample_weight: Any = None) -> BaseDensity:
        """Fit on ``X`` of shape ``(n, d)`` with optional ``sample_weight`` ``(n,)``."""

    @abstractmethod
    def score_samples(self, X: Any) -> np.ndarray:
        """Log-density of each row of ``X`` ``(n, d)``; returns ``(n,)``."""

    def score(self, X: Any) -> float:
        """Mean log-likelihood of ``X`` (one number; the mean, not the sum)."""
        return float(np.mean(self.score_samples(X)))

    @abstractmethod
    def sample(self, n: int, rng: Any = None) -> np.ndarray:
        """Draw ``n`` samples; returns an array of shape ``(n, d)`` (quaternions unit)."""

    @abstractmethod
    def condition(self, r: Any) -> BaseDensity:
        """Density of the pose part given feature ``r`` ``(n_features,)`` (eq. 5.6-5.7)."""

    @abstractmethod
    def marginal(self) -> BaseDensity:
        """Density of the feature part, the pose integrated out (eq. 5.8-5.9)."""


    def convolve_features(self, sigma: float) -> BaseDensity:
        """The density of ``(pose, r + e)`` with ``e ~ N(0, sigma^2 I)``.

        Models features observed with measurement noise of standard deviation ``sigma``
        (curvatures of a sensed cloud are noisy; a demonstration on a perfect cloud would
        otherwise give a contact model whose feature density is a spike). Densities that
        cannot represent the convolution exactly raise :class:`ValidationError`.
        """
        raise ValidationError(
            f"density {self.name!r} does not support convolve_features(); use a density "
            "that does (gmm, kde) or set the contact model's feature_noise to 0"
        )

    def _check_sigma(self, sigma: float) -> float:
        s = float(sigma)
        if not np.isfinite(s) or s < 0:
            raise ValidationError(f"feature noise sigma must be finite and >= 0; got {sigma!r}")
        self._check_fitted()
        self._require_features("convolve_features()")
        return s

    @abstractmethod
    def save(self, path: Any) -> None:
        """Save to ``.npz`` (arrays) with JSON metadata and a schema version; no pickle."""

    @classmethod
    @abstractmethod
    def load(cls, path: Any) -> BaseDensity:
        """Load a model written by :meth:`save`; never executes code from the file."""

    # -- shared helpers ---------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not getattr(self, "fitted_", False):
            raise NotFittedError(
                f"this {self.kind} {self.name!r} is not fitted yet; call fit(X) first"
            )

    def _require_features(self, what: str) -> None:
        """Raise unless this fitted density is over poses with features (for
        ``condition``/``marginal``, eq. 5.6-5.9)."""
        if not self.pose_ or self.n_features_ == 0:  # type: ignore[attr-defined]
            raise ValidationError(
                f"{what} needs a pose density with features (pose=True, n_features > 0); "
                f"this one has pose={self.pose_}, "  # type: ignore[attr-defined]
                f"n_features={self.n_features_}"  # type: ignore[attr-defined]
            )

    def _feature_vector(self, r: Any) -> np.ndarray:
        """``r`` as a finite ``(n_features,)`` vector to condition on, else ValidationError."""
        n = self.n_features_  # type: ignore[attr-defined]
        a = np.asarray(r, dtype=float).reshape(-1)
        if a.shape != (n,) or not np.all(np.isfinite(a)):
            raise ValidationError(f"r must be a finite vector of {n} features; got {np.shape(a)}")
        return a

    @property
    def n_columns_(self) -> int:
        """Width ``d`` of the data rows the fitted density accepts."""
        self._check_fitted()
        return (7 if self.pose_ else 0) + self.n_features_  # type: ignore[attr-defined]


def param_error(density: str, name: str, constraint: str, got: Any) -> ValidationError:
    """The sklearn-style parameter message, as a :class:`ValidationError`."""
    return ValidationError(
        f"The {name!r} parameter of density {density!r} must be {constraint}. Got {got!r} instead."
    )


def as_rng(rng: Any) -> np.random.Generator:
    """``None``, an int seed or a Generator -> a Generator."""
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(rng)


def check_data(X: Any, *, pose: bool, n_features: int | None = None,
               what: str = "X", min_rows: int = 1) -> np.ndarray:
    """Validate density data; returns a float64 C-contiguous ``(n, d)`` copy-or-view.

    Quaternions (``pose=True``) are normalised; zero quaternions, NaN/inf and wrong widths
    raise :class:`ValidationError` saying what came in.
    """
    a = np.asarray(X, dtype=np.float64)
    if a.ndim == 1 and n_features is not None:
        a = a[None, :]
    if a.ndim != 2:
        raise ValidationError(f"{what} must be a 2-D array of shape (n, d); got shape {a.shape}")
    n, d = a.shape
    if n < min_rows:
        raise ValidationError(f"{what} needs at least {min_rows} rows; got {n}")
    if pose and d < 7:
        raise ValidationError(
            f"{what} has {d} columns but a pose density (pose=True) needs 7 + n_features "
            "columns [tx, ty, tz, qx, qy, qz, qw, r...]; pass pose=False for Euclidean data"
        )
    if n_features is not None:
        want = (7 if pose else 0) + n_features
        if d != want:
            raise ValidationError(
                f"{what} has {d} columns; this density was fitted on {want} "
                f"({'7 pose + ' if pose else ''}{n_features} feature columns)"
            )
    if not np.all(np.isfinite(a)):
        raise ValidationError(f"{what} contains NaN or infinite values")
    if pose:
        qn = np.sqrt(np.einsum("ij,ij->i", a[:, 3:7], a[:, 3:7]))
        if np.any(qn < 1e-9):
            raise ValidationError(f"{what} contains a zero quaternion (columns 3:7)")
        if not np.allclose(qn, 1.0, atol=1e-12):
            a = a.copy()
            a[:, 3:7] /= qn[:, None]
    return np.ascontiguousarray(a)


def check_fit_data(X: Any, sample_weight: Any, *, pose: bool
                   ) -> tuple[np.ndarray, np.ndarray, int]:
    """``(X (n, d), weights (n,), n_features)`` of the data given to ``fit``, validated
    by :func:`check_data` and :func:`check_weights`."""
    X = check_data(X, pose=pose)
    w = check_weights(sample_weight, X.shape[0])
    return X, w, X.shape[1] - (7 if pose else 0)


def check_weights(sample_weight: Any, n: int) -> np.ndarray:
    """Normalised non-negative weights ``(n,)`` summing to one (uniform for ``None``)."""
    if sample_weight is None:
        return np.full(n, 1.0 / n)
    w = np.asarray(sample_weight, dtype=np.float64)
    if w.shape != (n,):
        raise ValidationError(f"sample_weight must have shape ({n},); got {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
        raise ValidationError("sample_weight must be finite, >= 0 and not all zero")
    return w / w.sum()


# -- model files ------------------------------------------------------------------------


def save_npz(path: Any, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> Path:
    """Write ``arrays`` and JSON ``meta`` (with ``schema_version``) to ``path`` (.npz)."""
    p = Path(path)
    if p.suffix != ".npz":
        p = p.with_suffix(p.suffix + ".npz") if p.suffix else p.with_suffix(".npz")
    full = dict(meta, schema_version=SCHEMA_VERSION)
    return write_npz(p, {k: np.asarray(v, dtype=np.float64) for k, v in arrays.items()}, full)


def load_npz(path: Any, density: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a file written by :func:`save_npz`; :class:`ModelFileError` if unusable."""
    p = Path(path)
    if not p.exists() and p.with_suffix(".npz").exists():
        p = p.with_suffix(".npz")
    arrays, meta = read_npz(p, "density model", "re-save the model with density.save(path)")
    if meta.get("schema_version") != SCHEMA_VERSION:
        got = meta.get("schema_version")
        raise ModelFileError(
            f"model file {str(p)!r} has schema version {got!r}; this mantra reads version "
            f"{SCHEMA_VERSION}"
        )
    if meta.get("density") != density:
        raise ModelFileError(
            f"model file {str(p)!r} holds a {meta.get('density')!r} density, not {density!r}"
        )
    return arrays, meta
