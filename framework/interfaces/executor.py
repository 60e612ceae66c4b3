"""Compute executors: run independent tasks (campaign trials) locally or on a cluster.

Executors are registered under their own kind, ``executor`` (``registry.add("executor",
cls)``; before, they shared ``backend`` with the simulators).
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable, Iterable, Iterator
from typing import Any, ClassVar

from mantra.component import Component


class BaseExecutor(Component):
    """Base of compute executors.

    :meth:`imap_unordered` calls ``fn(task)`` for every task and yields
    ``(task, result)`` pairs as they finish, in any order. ``fn`` must be a module-level
    function (it is sent to worker processes by reference); exceptions inside ``fn`` are
    the caller's to catch (wrap them into the result).
    """

    kind: ClassVar[str] = "executor"

    @abstractmethod
    def imap_unordered(self, fn: Callable[[Any], Any],
                       tasks: Iterable[Any]) -> Iterator[tuple[Any, Any]]:
        """Run ``fn`` over ``tasks``; yield ``(task, result)`` as each finishes."""

    def close(self) -> None:
        """Release workers."""
