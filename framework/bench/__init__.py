"""Benchmarks: ``mantra bench NAME [--json]``.

Each benchmark is a module ``mantra.bench.<name>`` with a function
``run(quick: bool = False) -> dict[str, float]`` returning its metrics. It runs the peer
implementation side by side in the same process and reports ratios, so a loaded machine
slows both sides alike. ``quick=True`` shrinks sizes (used by the tests to prove the
benchmark runs; tests never assert on timings).
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import platform
import sys
import time
from collections.abc import Callable
from typing import Any

from mantra.errors import UnknownComponentError


def available() -> list[str]:
    """Names of the benchmarks shipped in ``mantra.bench``."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def environment() -> dict[str, Any]:
    env: dict[str, Any] = {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
    }
    for mod in ("numpy", "scipy", "sklearn", "torch", "pybullet", "open3d"):
        m = sys.modules.get(mod)
        if m is not None:
            env[mod] = getattr(m, "__version__", "?")
    return env


def run(name: str, quick: bool = False) -> dict[str, Any]:
    """Run benchmark ``name``; returns ``{"bench", "metrics", "environment"}``.

    ``-`` and ``_`` are the same in names (``forward-models`` runs ``forward_models``).
    """
    names = available()
    module = name.replace("-", "_")
    if module not in names:
        raise UnknownComponentError("benchmark", name, names)
    mod = importlib.import_module(f"mantra.bench.{module}")
    metrics = mod.run(quick=quick)
    return {"bench": name, "metrics": metrics, "environment": environment()}


def best_time(fn: Callable[[], Any], repeat: int = 5, number: int = 1) -> float:
    """Best-of-``repeat`` wall time of ``number`` calls of ``fn``, per call (seconds)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best
