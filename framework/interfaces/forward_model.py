"""Forward models p(x_{t+1} | x_t, u_t) with predictive uncertainty (chapters 3 and 7)."""

from __future__ import annotations

from abc import abstractmethod
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component


class BaseForwardModel(Component):
    """Base of ``forward_model`` components."""

    kind: ClassVar[str] = "forward_model"

    @abstractmethod
    def fit(self, X: Any, U: Any, X_next: Any) -> BaseForwardModel:
        """Fit on states ``(n, dx)``, actions ``(n, du)`` and next states ``(n, dx)``."""

    @abstractmethod
    def predict(self, X: Any, U: Any) -> tuple[np.ndarray, np.ndarray]:
        """Predictive mean and variance of the next state, each ``(B, dx)``."""
