"""Statistics of campaign results: success rates, intervals, paired t-tests (Fig. 5.9)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion ``k / n``."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass
class RateSummary:
    """Success rate of one method in one condition.

    ``mean`` is the thesis' measure: the success rate of each object over its trials,
    averaged over objects; ``ci`` its 95% t-interval over objects. ``pooled_ci`` is the
    Wilson interval of all trials pooled.
    """

    mean: float
    ci: tuple[float, float]
    n_objects: int
    n_trials: int
    successes: int
    pooled_ci: tuple[float, float]


def summarise_rates(per_object: dict[str, list[bool]]) -> RateSummary:
    rates = np.array([np.mean(v) for v in per_object.values() if v], dtype=float)
    k = int(sum(sum(v) for v in per_object.values()))
    n = int(sum(len(v) for v in per_object.values()))
    m = float(rates.mean()) if rates.size else float("nan")
    if rates.size > 1:
        sem = float(rates.std(ddof=1) / np.sqrt(rates.size))
        h = float(stats.t.ppf(0.975, rates.size - 1) * sem)
        ci = (max(0.0, m - h), min(1.0, m + h))
    else:
        ci = wilson_interval(k, n)
    return RateSummary(m, ci, int(rates.size), n, k, wilson_interval(k, n))


@dataclass
class PairedTest:
    statistic: float
    p_value: float
    n_pairs: int
    mean_difference: float


def paired_ttest(a: dict[Any, float], b: dict[Any, float]) -> PairedTest:
    """Two-tailed paired t-test over the units (objects or trials) both methods share.

    When every difference is identical the t statistic is undefined: a zero mean
    difference gives ``p = 1`` (no evidence of a difference), otherwise ``p = 0``.
    """
    common = sorted(set(a) & set(b))
    x = np.array([a[o] for o in common], float)
    y = np.array([b[o] for o in common], float)
    d = x - y
    if len(common) < 2:
        return PairedTest(float("nan"), float("nan"), len(common), float(d.mean()) if d.size else float("nan"))
    if np.allclose(d, d[0]):
        return PairedTest(float("nan"), 1.0 if np.isclose(d[0], 0) else 0.0, len(common),
                          float(d.mean()))
    res = stats.ttest_rel(x, y)
    return PairedTest(float(res.statistic), float(res.pvalue), len(common), float(d.mean()))


def rates_by(outcomes: dict[tuple[str, int], bool], unit: str) -> dict[Any, float]:
    """Success rates of ``{(object, trial): success}`` grouped by ``unit``.

    ``unit="object"``: each object's rate over its trials (the pairing over objects);
    ``unit="trial"``: each repetition's rate over all objects (the thesis' pairing, section
    5.6.1: "a two-tailed paired t-test ... over the 10 repeated trials").
    """
    if unit not in ("object", "trial"):
        raise ValueError(f"unit must be 'object' or 'trial'; got {unit!r}")
    idx = 0 if unit == "object" else 1
    groups: dict[Any, list[bool]] = {}
    for k, v in outcomes.items():
        groups.setdefault(k[idx], []).append(bool(v))
    return {k: float(np.mean(v)) for k, v in groups.items()}


def paired_tests(a: dict[tuple[str, int], bool], b: dict[tuple[str, int], bool]
                 ) -> dict[str, PairedTest]:
    """Both paired t-tests of two methods run on the same (object, trial) pairs:
    ``"trials"`` pairs the per-trial success rates over the objects (the thesis'
    test), ``"objects"`` the per-object success rates over the trials. Only the pairs
    both methods ran enter either test."""
    common = set(a) & set(b)
    a_, b_ = {k: a[k] for k in common}, {k: b[k] for k in common}
    return {u: paired_ttest(rates_by(a_, u[:-1]), rates_by(b_, u[:-1]))
            for u in ("trials", "objects")}
