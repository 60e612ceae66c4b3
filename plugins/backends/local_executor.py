"""Local process-pool executor (the default for campaigns)."""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, ClassVar, Literal

from pydantic import Field

from mantra import Params, hookimpl
from mantra.interfaces.executor import BaseExecutor


class LocalExecutor(BaseExecutor):
    """Runs tasks in a pool of local worker processes.

    Parameters
    ----------
    workers : int, default 2
        Worker processes; ``0`` runs every task inline in the calling process.
    start_method : {"spawn", "forkserver", "fork"}, default "spawn"
        How workers start. ``spawn`` is safe with physics engines and threads.
    max_tasks_per_child : int or None, default 50
        Recycle a worker after this many tasks, bounding memory growth.
    """

    name: ClassVar[str] = "local"

    class Params(Params):
        # more worker processes than cores only adds memory (each loads a physics engine)
        workers: int = Field(2, ge=0, le=256)
        start_method: Literal["spawn", "forkserver", "fork"] = "spawn"
        max_tasks_per_child: int | None = Field(50, ge=1)

    def imap_unordered(self, fn: Callable[[Any], Any],
                       tasks: Iterable[Any]) -> Iterator[tuple[Any, Any]]:
        if self.params.workers == 0:
            for t in tasks:
                yield t, fn(t)
            return
        ctx = mp.get_context(self.params.start_method)
        kw: dict[str, Any] = {"max_workers": self.params.workers, "mp_context": ctx}
        if self.params.start_method != "fork":
            kw["max_tasks_per_child"] = self.params.max_tasks_per_child
        pool = ProcessPoolExecutor(**kw)
        pending: dict[Future, Any] = {}
        it = iter(tasks)
        window = 2 * self.params.workers  # bounded in-flight work: quick stops, low memory
        try:
            for t in it:
                pending[pool.submit(fn, t)] = t
                if len(pending) >= window:
                    break
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    t = pending.pop(f)
                    yield t, f.result()
                    nxt = next(it, None)
                    if nxt is not None:
                        pending[pool.submit(fn, nxt)] = nxt
        finally:
            for f in pending:
                f.cancel()
            pool.shutdown(wait=True, cancel_futures=True)


@hookimpl
def mantra_register(registry):
    registry.add("executor", LocalExecutor)
