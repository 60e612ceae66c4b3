"""Agreement statistics (Table 5.1), ICC, error by range, and the bench evaluation."""

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.glove.bench import run_bench
from mantra.glove.evaluation import (
    bench_data_from_recording,
    evaluate_bench,
    flexions_from_angle,
    report_markdown,
)
from mantra.glove.stats import bland_altman, error_by_range, repeatability_icc


def test_bland_altman_on_known_differences():
    truth = np.arange(10.0)
    d = np.array([1, -1, 2, -2, 3, -3, 1, 1, 2, 2], float)
    a = bland_altman(truth + d, truth)
    assert a.bias == pytest.approx(d.mean())
    assert a.sd == pytest.approx(d.std(ddof=1))
    assert a.loa_low == pytest.approx(d.mean() - 1.96 * d.std(ddof=1))
    assert a.loa_high == pytest.approx(d.mean() + 1.96 * d.std(ddof=1))
    assert a.max_abs_loa == pytest.approx(max(abs(a.loa_low), abs(a.loa_high)))
    with pytest.raises(ValidationError):
        bland_altman([1.0, 2.0], [1.0])


def test_error_by_range_bins():
    truth = np.linspace(0, 90, 901)
    est = truth + np.where(truth > 80, 3.0, 0.5)
    rows = error_by_range(est, truth)
    assert len(rows) == 9 and rows[-1]["low"] == 80 and rows[-1]["high"] == 90
    assert rows[-1]["bias"] > 2.5 and rows[0]["bias"] == pytest.approx(0.5)
    assert sum(r["n"] for r in rows) == truth.size


def repeated(bias=0.0, noise=0.3, seed=0):
    g = np.random.default_rng(seed)
    one = np.concatenate([np.linspace(0, 90, 200), np.linspace(90, 0, 200)])
    truth = np.tile(one, 5)
    flex = np.repeat(np.arange(5), one.size)
    return truth + bias + g.normal(0, noise, truth.size), truth, flex


def test_icc_is_high_for_repeatable_flexions_even_when_biased():
    est, truth, flex = repeated()
    r = repeatability_icc(est, truth, flex)
    assert r["icc"] > 0.99 and r["n_repetitions"] == 5 and r["type"] == "ICC(A,1)"
    # a constant 8-degree bias leaves the ICC untouched but not the limits of agreement:
    # the reason the report puts the two side by side
    est_b, _, _ = repeated(bias=8.0)
    assert repeatability_icc(est_b, truth, flex)["icc"] > 0.99
    assert bland_altman(est_b, truth).loa_low > 7.0


def test_icc_needs_repetitions():
    est, truth, _ = repeated()
    with pytest.raises(ValidationError, match="2 flexions"):
        repeatability_icc(est, truth, np.zeros(truth.size))


def test_flexion_labels_recovered_from_the_angle():
    rec = run_bench(1)
    assert np.array_equal(flexions_from_angle(rec.angle), rec.flexion)


def test_calibrated_beats_raw_on_the_seeded_bench():
    res = evaluate_bench(bench_data_from_recording(run_bench(0)))
    raw = res["raw"]["agreement"]
    assert res["data"]["n"] == 6864
    for key in ("calibrated", "calibrated_held_out"):
        cal = res[key]["agreement"]
        assert abs(cal["bias"]) < abs(raw["bias"])
        assert cal["max_abs_loa"] < raw["max_abs_loa"]
        assert cal["loa_high"] - cal["loa_low"] <= raw["loa_high"] - raw["loa_low"]
    assert res["raw"]["icc"]["icc"] > 0.9
    assert len(res["raw"]["by_range"]) == 9
    md = report_markdown(res)
    assert "95% limits of agreement" in md and "ICC" in md and "80-90" in md
