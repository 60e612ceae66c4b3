"""``mantra report ...``: studies that produce figures and a metrics file."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from mantra.cli import params as opt


def register(app: typer.Typer) -> None:
    rep = typer.Typer(rich_markup_mode=None, help="Reproduce the thesis' studies: metrics and figures.",
                      no_args_is_help=True)
    app.add_typer(rep, name="report")

    @rep.command("toy-uncertainty")
    def toy_uncertainty(
        out: str = typer.Option("runs/toy_uncertainty", "-o", "--out",
                                parser=opt.out_folder(), help="output directory"),
        as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
        seed: int = typer.Option(0, "--seed", parser=opt.seed(), help="seed of data and models"),
    ) -> None:
        """GP vs MDN vs E-MDN on eq. 3.47 and its lesioned set (thesis section 3.3)."""
        from mantra.eval.toy_uncertainty import ToyConfig, run_toy_study

        with opt.progress_bar("fitting GP, MDN and E-MDN (full and lesioned data)",
                              "") as advance:
            result = run_toy_study(ToyConfig(seed=seed), Path(out), progress=advance)
        if as_json:
            print(json.dumps(result))
            return
        from rich.console import Console
        from rich.table import Table

        cols = {"rmse": "RMSE", "nll": "NLL", "sd_gap": "sd gap", "sd_flanks": "sd flanks",
                "sd_ratio_gap": "gap/flanks", "sd_gap_lesion_inflation": "lesion x",
                "epistemic_sd_ratio_gap": "epi gap/fl", "aleatoric_sd_ratio_gap": "ale gap/fl",
                "epistemic_sd_ratio_beyond": "epi out/fl"}
        table = Table(title=f"toy uncertainty (eq. 3.47, gap h in {result['config']['gap']})")
        table.add_column("data")
        table.add_column("model")
        for label in cols.values():
            table.add_column(label, justify="right")
        for set_name, rows in result["metrics"].items():
            for model, m in rows.items():
                table.add_row(set_name, model, *(f"{m[c]:.3f}" if c in m else "-" for c in cols))
        console = Console()
        if console.width < 112:  # pipes and narrow terminals: keep the columns readable
            console = Console(width=112)
        console.print(table)
        for f in result["files"]:
            console.print(f"wrote {f}", highlight=False)
