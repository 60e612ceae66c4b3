"""Sensors: produce observations (depth camera with noise model eq. 5.26, data glove)."""

from __future__ import annotations

from abc import abstractmethod
from typing import Any, ClassVar

from mantra.component import Component


class BaseSensor(Component):
    """Base of ``sensor`` components."""

    kind: ClassVar[str] = "sensor"

    @abstractmethod
    def observe(self, source: Any, rng: Any = None) -> Any:
        """Take one observation of ``source`` (a scene, a glove stream...)."""
