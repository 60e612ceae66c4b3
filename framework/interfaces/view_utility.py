"""View utilities: score candidate camera views (thesis chapter 6, Alg. 9-13)."""

from __future__ import annotations

from abc import abstractmethod
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component


class BaseViewUtility(Component):
    """Base of ``view_utility`` components."""

    kind: ClassVar[str] = "view_utility"

    @abstractmethod
    def score(self, views: np.ndarray, context: Any) -> np.ndarray:
        """Utility of each candidate view pose ``(V, 7)``; returns ``(V,)``."""
