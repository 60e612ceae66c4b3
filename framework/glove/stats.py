"""Agreement statistics of the glove sensorisation (thesis section 5.4.1.1, Table 5.1).

- :func:`bland_altman`: bias (mean difference estimate - truth), SD of the differences and
  the 95 % limits of agreement ``bias +- 1.96 SD`` (Bland & Altman 1986), as in Table 5.1;
- :func:`error_by_range`: the same per ground-truth angle range (the thesis saw larger
  errors above 80 deg);
- :func:`repeatability_icc`: the intraclass correlation over the repeated flexions, from
  pingouin (imported lazily).

An ICC measures how well repeated flexions rank the same angles, relative to the spread
of the angles: over a 0-90 deg sweep it is close to 1 even when the estimate is biased by
several degrees, so the report always gives the limits of agreement beside it.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from mantra.errors import ValidationError


@dataclass(frozen=True)
class Agreement:
    """Bland-Altman agreement of an estimate with the ground truth (degrees)."""

    n: int
    bias: float
    sd: float
    loa_low: float
    loa_high: float
    mae: float
    rmse: float

    @property
    def max_abs_loa(self) -> float:
        """The wider side of the limits of agreement, ``max(|low|, |high|)``."""
        return max(abs(self.loa_low), abs(self.loa_high))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["max_abs_loa"] = self.max_abs_loa
        return d


def _pair(estimate: Any, truth: Any) -> tuple[np.ndarray, np.ndarray]:
    e = np.asarray(estimate, dtype=float).reshape(-1)
    t = np.asarray(truth, dtype=float).reshape(-1)
    if e.shape != t.shape:
        raise ValidationError(f"estimate ({e.size}) and truth ({t.size}) must have the same "
                              f"number of samples")
    if e.size < 2:
        raise ValidationError("agreement statistics need at least 2 samples")
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(t))):
        raise ValidationError("estimate and truth must be finite")
    return e, t


def bland_altman(estimate: Any, truth: Any) -> Agreement:
    """Bias, SD of differences and 95 % limits of agreement (Table 5.1).

    Parameters
    ----------
    estimate, truth : array of shape (n,)

    Returns
    -------
    Agreement
        Differences are ``estimate - truth``; ``sd`` uses ``ddof=1``.
    """
    e, t = _pair(estimate, truth)
    d = e - t
    bias, sd = float(d.mean()), float(d.std(ddof=1))
    return Agreement(n=int(d.size), bias=bias, sd=sd, loa_low=bias - 1.96 * sd,
                     loa_high=bias + 1.96 * sd, mae=float(np.abs(d).mean()),
                     rmse=float(np.sqrt((d ** 2).mean())))


def error_by_range(estimate: Any, truth: Any,
                   edges: tuple[float, ...] = (0, 10, 20, 30, 40, 50, 60, 70, 80, 90),
                   ) -> list[dict[str, Any]]:
    """Agreement per ground-truth angle range ``[edges[i], edges[i+1])`` (last one closed).

    Returns
    -------
    list of dict
        ``{"low", "high", "n", "bias", "sd", "mae", "loa_low", "loa_high"}`` per range with
        at least 2 samples.
    """
    e, t = _pair(estimate, truth)
    out = []
    for i, (lo, hi) in enumerate(zip(edges[:-1], edges[1:], strict=False)):
        last = i == len(edges) - 2
        m = (t >= lo) & ((t <= hi) if last else (t < hi))
        if m.sum() < 2:
            continue
        a = bland_altman(e[m], t[m])
        out.append({"low": float(lo), "high": float(hi), "n": a.n, "bias": a.bias, "sd": a.sd,
                    "mae": a.mae, "loa_low": a.loa_low, "loa_high": a.loa_high})
    return out


def motion_direction(truth: Any, flexion: Any) -> np.ndarray:
    """``+1`` on the way up (until a flexion's first maximum), ``-1`` on the way down."""
    t = np.asarray(truth, dtype=float).reshape(-1)
    f = np.asarray(flexion).reshape(-1)
    out = np.empty(t.size, dtype=int)
    for k in np.unique(f):
        idx = np.flatnonzero(f == k)
        top = idx[int(np.argmax(t[idx]))]
        out[idx] = np.where(idx <= top, 1, -1)
    return out


def repeatability_icc(estimate: Any, truth: Any, flexion: Any, bin_deg: float = 1.0,
                      icc_type: str = "ICC(A,1)") -> dict[str, Any]:
    """Intraclass correlation over the repeated flexions (pingouin).

    Targets are ground-truth angle bins of ``bin_deg`` on the way up and on the way down
    (the sensor's hysteresis makes them different targets); raters are the flexions; a
    rating is the mean estimate of a flexion in a bin. Bins that not every flexion visits
    are dropped so the design is balanced.

    Parameters
    ----------
    estimate, truth : array of shape (n,)
    flexion : array of shape (n,)
        Repetition index of each sample.
    icc_type : str, default "ICC(A,1)"
        Two-way, absolute agreement, single measurement (pingouin's ``ICC2`` before 0.7).

    Returns
    -------
    dict
        ``{"icc", "ci95", "type", "n_targets", "n_repetitions"}``.
    """
    e, t = _pair(estimate, truth)
    f = np.asarray(flexion).reshape(-1)
    if f.size != e.size:
        raise ValidationError("flexion must label every sample")
    reps = np.unique(f)
    if reps.size < 2:
        raise ValidationError(f"the ICC over repetitions needs >= 2 flexions; got {reps.size}")
    try:
        import pandas as pd
        import pingouin as pg
    except ModuleNotFoundError as exc:
        raise ValidationError(f"the ICC needs {exc.name}: pip install 'mantra[glove]'") from None
    direction = motion_direction(t, f)
    target = direction * (np.floor(t / bin_deg).astype(int) + 1)
    df = pd.DataFrame({"target": target, "rep": f, "est": e})
    means = df.groupby(["target", "rep"], as_index=False)["est"].mean()
    counts = means.groupby("target")["rep"].nunique()
    keep = counts.index[counts == reps.size]
    means = means[means["target"].isin(keep)]
    if len(keep) < 3:
        raise ValidationError("too few angle bins visited by every flexion for an ICC")
    with warnings.catch_warnings():  # pingouin's own pandas deprecations are not ours
        warnings.filterwarnings("ignore", module="pingouin")
        tab = pg.intraclass_corr(data=means, targets="target", raters="rep", ratings="est")
    legacy = {"ICC(1,1)": "ICC1", "ICC(A,1)": "ICC2", "ICC(C,1)": "ICC3",
              "ICC(1,k)": "ICC1k", "ICC(A,k)": "ICC2k", "ICC(C,k)": "ICC3k"}
    row = tab[tab["Type"].isin([icc_type, legacy.get(icc_type, icc_type)])]
    if row.empty:
        raise ValidationError(f"unknown ICC type {icc_type!r}; pingouin gives "
                              f"{list(tab['Type'])}")
    r = row.iloc[0]
    ci = [float(x) for x in np.asarray(r["CI95"] if "CI95" in r else r["CI95%"]).ravel()]
    if icc_type in ("ICC(A,1)", "ICC2"):
        # pingouin rounds its interval to 2 decimals, so that an ICC of 0.9998 came with
        # "(1.00-1.00)", an interval without its own estimate: the same interval unrounded
        Y = means.pivot(index="target", columns="rep", values="est").to_numpy(float)
        ci = icc_a1_interval(Y)
    return {"icc": float(r["ICC"]), "ci95": ci, "type": icc_type,
            "n_targets": int(len(keep)), "n_repetitions": int(reps.size)}


def icc_a1_interval(Y: np.ndarray, alpha: float = 0.05) -> list[float]:
    """The ``1 - alpha`` confidence interval of ICC(A,1), two-way random effects, absolute
    agreement, single rater (McGraw and Wong 1996, case 2A; the F-based interval pingouin
    computes before rounding it).

    Parameters
    ----------
    Y : array of shape (n, k)
        ``n`` targets rated by ``k`` raters (a balanced design).
    """
    from scipy import stats

    n, k = Y.shape
    grand = Y.mean()
    msr = k * ((Y.mean(1) - grand) ** 2).sum() / (n - 1)
    msc = n * ((Y.mean(0) - grand) ** 2).sum() / (k - 1)
    sse = ((Y - grand) ** 2).sum() - (n - 1) * msr - (k - 1) * msc
    mse = sse / ((n - 1) * (k - 1))
    icc = (msr - mse) / (msr + (k - 1) * mse + k * (msc - mse) / n)
    fj = msc / mse
    vn = (k - 1) * (n - 1) * (k * icc * fj + n * (1 + (k - 1) * icc) - k * icc) ** 2
    vd = (n - 1) * k**2 * icc**2 * fj**2 + (n * (1 + (k - 1) * icc) - k * icc) ** 2
    v = vn / vd
    fu = stats.f.ppf(1 - alpha / 2, n - 1, v)
    fl = stats.f.ppf(1 - alpha / 2, v, n - 1)
    lo = n * (msr - fu * mse) / (fu * (k * msc + (k * n - k - n) * mse) + n * msr)
    hi = n * (fl * msr - mse) / (k * msc + (k * n - k - n) * mse + n * fl * msr)
    return [float(lo), float(hi)]
