"""``mantra push experiment``: chapter 7's uncertainty-averse pushing experiments.

Runs without a backend, on the analytic planar push world
(:mod:`mantra.control.experiments`); writes the Fig. 7.5/7.6-like pictures and prints the
figures of merit (mean predicted sigma along the paths, pushes, goal reached).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import typer

from mantra.errors import ValidationError

EXPERIMENTS = ("uncertainty-averse", "tracking")
MODELS = ("synthetic", "emdn")


def register(app: typer.Typer) -> None:
    push = typer.Typer(help="Uncertainty-averse pushing (MPPI, Alg. 14; trajectory optimiser, "
                            "Alg. 15).", no_args_is_help=True)
    app.add_typer(push, name="push")

    @push.command("experiment")
    def experiment(
        name: str = typer.Argument(..., help="uncertainty-averse (Experiment 3) or tracking "
                                             "(Experiment 4)"),
        model: str = typer.Option("synthetic", help="controller's forward model: synthetic "
                                                    "(known high-variance disc) or emdn "
                                                    "(trained on lesioned pushes)"),
        out: str = typer.Option("push_results", "-o", "--out", help="folder for the pictures"),
        seed: int = typer.Option(0, help="seed of data, training and controller noise"),
        trials: int = typer.Option(1, help="Experiment 3: trials with seeds seed, seed+1, ..."),
        profile: str = typer.Option("ours", help="Experiment 3's MPPI settings: ours or thesis"),
        as_json: bool = typer.Option(False, "--json", help="print the result as JSON"),
    ) -> None:
        """Run Experiment 3 (gamma = 0 vs gamma > 0) or 4 (Alg. 15, then MPPI tracking)."""
        from mantra.control import experiments as ex

        if name not in EXPERIMENTS:
            raise ValidationError(f"unknown push experiment {name!r}; choose one of "
                                  f"{', '.join(EXPERIMENTS)}")
        if model not in MODELS:
            raise ValidationError(f"unknown experiment model {model!r}; choose one of "
                                  f"{', '.join(MODELS)}")
        if profile not in ("ours", "thesis"):
            raise ValidationError(f"unknown MPPI profile {profile!r}; choose ours or thesis")
        if trials < 1:
            raise ValidationError(f"--trials must be >= 1; got {trials}")
        result: dict[str, Any]
        if name == "uncertainty-averse":
            result = ex.uncertainty_averse_experiment(model, profile=profile,  # type: ignore[arg-type]
                                                      seed=seed, n_trials=trials,
                                                      out_dir=Path(out))
        else:
            result = ex.tracking_experiment(model, seed=seed, out_dir=Path(out))  # type: ignore[arg-type]
        if as_json:
            print(json.dumps(result, indent=2))
            return
        for key, value in result.items():
            if isinstance(value, dict):
                typer.echo(f"{key}: " + ", ".join(f"{k} {v:.4g}" for k, v in value.items()))
            else:
                typer.echo(f"{key}: {value}")
