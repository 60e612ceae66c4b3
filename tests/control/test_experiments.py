"""Experiments 3 and 4 on the analytic push world, and the ``mantra push`` CLI."""


import numpy as np
import pytest

from mantra.control.experiments import tracking_experiment, uncertainty_averse_experiment


@pytest.mark.slow
def test_experiment3_synthetic(tmp_path):
    r = uncertainty_averse_experiment("synthetic", out_dir=tmp_path)
    straight, averse = r["gamma_0"], r["gamma_pos"]
    assert straight["reached"] and averse["reached"]
    assert straight["max_abs_y"] < 0.04
    assert averse["min_distance_to_region"] > 0.08
    assert averse["mean_sigma"] < 0.5 * straight["mean_sigma"]
    assert (tmp_path / "experiment3_synthetic_ours.png").stat().st_size > 10_000


@pytest.mark.slow
def test_experiment4_synthetic(tmp_path):
    r = tracking_experiment("synthetic", out_dir=tmp_path)
    assert r["constraints_satisfied"]
    assert r["waypoint_sigma_mean"] < 0.5 * r["straight_sigma_mean"]
    assert r["tracking"]["reached"] and r["max_tracking_error"] < 0.05
    assert r["tracking"]["mean_sigma"] < 0.5 * r["straight"]["mean_sigma"]
    assert np.isfinite(r["tracking"]["final_cost"])
    assert (tmp_path / "experiment4_synthetic_alg15.png").is_file()


def test_push_cli_rejects_unknown_names(capsys):
    from mantra.cli.main import main

    for argv in (["push", "experiment", "nope"], ["push", "experiment", "tracking", "--model", "x"]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
    assert "choose one of" in capsys.readouterr().err
