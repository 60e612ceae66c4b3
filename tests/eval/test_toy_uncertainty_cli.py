"""``mantra report toy-uncertainty`` as a user runs it (default budget: marked slow)."""

import json

import pytest

from helpers import run_cli


@pytest.mark.slow
def test_report_toy_uncertainty_json(tmp_path):
    r = run_cli("report", "toy-uncertainty", "--out", str(tmp_path), "--json", "--seed", "1")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res["config"]["seed"] == 1 and res["config"]["gap"] == [2.5, 5.0]
    lesioned = res["metrics"]["lesioned"]
    for model in ("gp", "mdn", "emdn"):
        assert lesioned[model]["rmse"] < 2.0 and lesioned[model]["sd_ratio_gap"] > 0
    # MDN and E-MDN model the heteroscedastic noise: better NLL than the homoscedastic GP
    full = res["metrics"]["full"]
    assert full["mdn"]["nll"] < full["gp"]["nll"] and full["emdn"]["nll"] < full["gp"]["nll"]
    assert (tmp_path / "toy_lesioned_mean_2sd.png").stat().st_size > 10_000


def test_report_without_subcommand_shows_help():
    r = run_cli("report")
    assert "toy-uncertainty" in r.stdout + r.stderr
