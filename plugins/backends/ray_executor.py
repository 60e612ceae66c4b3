"""Ray executor: runs campaign trials on a Ray cluster (``pip install 'mantra[ray]'``)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any, ClassVar

from pydantic import Field

from mantra import Params, hookimpl
from mantra.errors import BackendError
from mantra.interfaces.executor import BaseExecutor


def _ray() -> Any:
    try:
        import ray
    except ModuleNotFoundError:
        raise BackendError(
            "the 'ray' executor needs the ray package; install it with "
            "pip install 'mantra[ray]' or use executor 'local'"
        ) from None
    return ray


class RayExecutor(BaseExecutor):
    """Runs tasks as Ray remote functions.

    Parameters
    ----------
    address : str or None, default None
        Address of a running cluster (``"auto"`` to join one); ``None`` starts a local Ray.
    num_cpus : int or None, default None
        CPUs of a locally started Ray (default: all).
    max_in_flight : int, default 64
        Tasks submitted ahead of completion.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("ray",)

    name: ClassVar[str] = "ray"

    class Params(Params):
        address: str | None = None
        num_cpus: int | None = Field(None, ge=1)
        max_in_flight: int = Field(64, ge=1)

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._started = False

    def imap_unordered(self, fn: Callable[[Any], Any],
                       tasks: Iterable[Any]) -> Iterator[tuple[Any, Any]]:
        ray = _ray()
        if not ray.is_initialized():
            ray.init(address=self.params.address, num_cpus=self.params.num_cpus,
                     include_dashboard=False, log_to_driver=False, logging_level="ERROR")
            self._started = True
        remote = ray.remote(fn)
        pending: dict[Any, Any] = {}
        it = iter(tasks)
        for t in it:
            pending[remote.remote(t)] = t
            if len(pending) >= self.params.max_in_flight:
                break
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                t = pending.pop(ref)
                yield t, ray.get(ref)
                nxt = next(it, None)
                if nxt is not None:
                    pending[remote.remote(nxt)] = nxt

    def close(self) -> None:
        if self._started:
            _ray().shutdown()
            self._started = False


@hookimpl
def mantra_register(registry):
    registry.add("executor", RayExecutor)
