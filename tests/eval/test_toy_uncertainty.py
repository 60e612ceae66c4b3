"""The toy study of thesis section 3.3 on a tiny budget (metrics, figures, bad input)."""

import json

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.eval.toy_uncertainty import ToyConfig, heteroscedastic_data, run_toy_study

TINY = {
    "gp": {"max_iter": 10},
    "mdn": {"hidden": [16], "epochs": 15, "learning_rate": 1e-2},
    "emdn": {"hidden": [16], "epochs": 15, "learning_rate": 1e-2, "n_members": 3},
}


def test_data_follow_eq_3_47():
    h, y = heteroscedastic_data(20000, np.random.default_rng(0))
    assert h.min() > -7.5 and h.max() < 7.5
    r = y - h
    for lo, hi in ((0.5, 1.0), (6.0, 7.0)):
        sel = (np.abs(h) > lo) & (np.abs(h) < hi)
        # noise sd is |h|: the residual sd over the band matches the rms of |h| there
        assert np.std(r[sel]) == pytest.approx(np.sqrt(np.mean(h[sel] ** 2)), rel=0.05)


def test_metrics_on_a_tiny_budget():
    cfg = ToyConfig(n=80, n_test=300, n_grid=81, model_params=TINY)
    res = run_toy_study(cfg)
    assert res["n_train"]["full"] == 80
    assert res["n_train"]["lesioned"] < 80 - 5  # the gap (2.5, 5) holds ~1/6 of the data
    for set_name in ("full", "lesioned"):
        for model in ("gp", "mdn", "emdn"):
            m = res["metrics"][set_name][model]
            for k in ("rmse", "nll", "sd_gap", "sd_flanks", "sd_ratio_gap"):
                assert np.isfinite(m[k]), (set_name, model, k)
            assert m["sd_gap"] > 0 and m["rmse"] < 5
    # the GP's noise is homoscedastic: its sd is ~the same inside the gap and around it
    assert res["metrics"]["full"]["gp"]["sd_ratio_gap"] == pytest.approx(1.0, abs=0.1)
    assert "epistemic_sd_ratio_beyond" in res["metrics"]["lesioned"]["emdn"]
    assert "sd_gap_lesion_inflation" in res["metrics"]["lesioned"]["mdn"]
    assert res["files"] == []


@pytest.mark.slow
def test_figures_and_json_are_written(tmp_path):
    cfg = ToyConfig(n=60, n_test=100, n_grid=41, model_params=TINY)
    res = run_toy_study(cfg, tmp_path)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["toy_full_data_mean_2sd.png", "toy_lesioned_mean_2sd.png",
                     "toy_uncertainty.json"]
    stored = json.loads((tmp_path / "toy_uncertainty.json").read_text())
    assert stored["metrics"] == res["metrics"] and "commit" in stored["provenance"]


def test_seeded_study_is_reproducible():
    cfg = ToyConfig(n=40, n_test=100, n_grid=41, model_params=TINY, seed=3)
    a = run_toy_study(cfg)["metrics"]
    b = run_toy_study(cfg)["metrics"]
    strip = {s: {m: {k: v for k, v in r.items() if k != "fit_s"} for m, r in d.items()}
             for s, d in a.items()}
    assert strip == {s: {m: {k: v for k, v in r.items() if k != "fit_s"}
                         for m, r in d.items()} for s, d in b.items()}


@pytest.mark.parametrize("gap", [(5.0, 2.5), (-8.0, 0.0), (1.0, 7.5)])
def test_bad_gap_is_rejected(gap):
    with pytest.raises(ValidationError, match="gap"):
        ToyConfig(gap=gap)


def test_emdn_uncertainty_rises_in_the_lesioned_gap():
    """Fig. 3.11: trained on the lesioned set, the E-MDN of the toy study (its default
    settings, seed 0) predicts a larger sd inside the gap than in the flanks, and its
    members disagree more there (meta-uncertainty), not only its variance head."""
    import mantra
    from mantra.eval.toy_uncertainty import _intervals, as_transitions, predict_curve

    cfg = ToyConfig()
    h, y = heteroscedastic_data(cfg.n, np.random.default_rng(0), cfg.h_max)
    keep = ~((h > cfg.gap[0]) & (h < cfg.gap[1]))
    model = mantra.registry.get("forward_model", "emdn")(
        **cfg.model_params["emdn"], random_state=0).fit(as_transitions(h[keep], y[keep]))
    grid = np.linspace(-cfg.h_max, cfg.h_max, 151)
    inside, flanks = _intervals(cfg, grid)
    _, sd = predict_curve(model, grid)
    assert sd[inside].mean() / sd[flanks].mean() > 1.1  # Alg. 3 alone: 0.83
    mu_m, _ = model.member_moments(grid[:, None], np.zeros((grid.size, 1)))
    spread = mu_m[:, :, 0].std(0)
    assert spread[inside].mean() / spread[flanks].mean() > 2.0  # Alg. 3 alone: ~0.85
