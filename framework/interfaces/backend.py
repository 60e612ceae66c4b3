"""Backends: physics simulation (and compute executors) that run what mantra plans."""

from __future__ import annotations

from abc import abstractmethod
from typing import Any, ClassVar

from mantra.component import Component


class BaseBackend(Component):
    """Base of ``backend`` components."""

    kind: ClassVar[str] = "backend"

    @abstractmethod
    def reset(self) -> None:
        """Empty the scene."""

    @abstractmethod
    def step(self, n: int = 1) -> None:
        """Advance the simulation by ``n`` fixed time steps (deterministic)."""

    @abstractmethod
    def get_state(self) -> Any:
        """A snapshot that :meth:`set_state` restores exactly."""

    @abstractmethod
    def set_state(self, state: Any) -> None:
        """Restore a snapshot taken by :meth:`get_state`."""

    def close(self) -> None:
        """Release the engine."""
