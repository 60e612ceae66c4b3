"""Densities on SE(3) x R^n (thesis sections 3.1, 5.1).

A data point is ``x = (p, q, r)``: position ``p`` (3), unit quaternion ``q`` as
``[qx, qy, qz, qw]`` (4) and feature vector ``r`` (n), so ``X`` has shape ``(N, 7 + n)``.
A density may also be purely Euclidean (``pose=False``): then ``X`` is ``(N, d)``.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component


class BaseDensity(Component):
    """Base of ``density`` components (sklearn-style estimators).

    ``fit`` returns ``self``; learned attributes end in ``_``; any use before ``fit``
    raises :class:`mantra.errors.NotFittedError`.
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

    @abstractmethod
    def save(self, path: Any) -> None:
        """Save to ``.npz`` (arrays) with JSON metadata and a schema version; no pickle."""

    @classmethod
    @abstractmethod
    def load(cls, path: Any) -> BaseDensity:
        """Load a model written by :meth:`save`; never executes code from the file."""
