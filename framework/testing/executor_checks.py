"""Conformance checks for compute executors."""

from __future__ import annotations

from typing import Any

from mantra.testing.checks import register_check


def _square(x: int) -> int:
    return x * x


@register_check("executor")
def check_executor_runs_every_task_once(cls: Any) -> None:
    """Every task is run exactly once and paired with its own result."""
    ex = cls(**_small_params(cls))
    try:
        out = list(ex.imap_unordered(_square, list(range(7))))
    finally:
        ex.close()
    assert sorted(t for t, _ in out) == list(range(7)), out
    assert all(r == t * t for t, r in out), out


def _small_params(cls: Any) -> dict[str, Any]:
    fields = cls.Params.model_fields
    if "workers" in fields:
        return {"workers": 0}
    if "num_cpus" in fields:
        return {"num_cpus": 1}
    return {}
