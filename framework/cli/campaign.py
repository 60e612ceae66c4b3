"""``mantra campaign run|resume|report``.

The eval stack is imported inside the commands (scipy.stats etc., ~1-2 s): every
``mantra`` invocation, ``--help`` included, imports this module.
"""

from __future__ import annotations

import json
from pathlib import Path

import typer

from mantra.cli import params as opt

SPEC = opt.in_file("campaign YAML", ".yaml", ".yml")
STORE_HELP = "SQLite result store path (default: runs/<campaign file stem>.sqlite)"
#: the options campaign run and campaign resume share (declared once)
SPEC_ARG = typer.Argument(..., parser=SPEC, help="campaign YAML")
STORE_OPT = typer.Option(None, parser=opt.out_store(), help=STORE_HELP)
MAX_TRIALS_OPT = typer.Option(None, parser=opt.count(1, 10**9, "a campaign has fewer trials"),
                              help="stop after N new trials")
WORKERS_OPT = typer.Option(
    None, parser=opt.count(0, 256, "more worker processes than cores only add memory"),
    help="override the executor's workers (0: run trials in this process)")
NO_PROGRESS_OPT = typer.Option(False, "--no-progress", help="no progress bar (one line per "
                               "trial is still logged to the store)")


def _summary(s) -> str:  # type: ignore[no-untyped-def]
    rate = f"{100.0 * s.successes / s.ran:.1f}%" if s.ran else "-"
    return (f"ran {s.ran} trials ({s.done_before} already done, {s.total} in all), "
            f"{s.failed} failed to run, success {rate}, {s.wall_s:.1f} s -> {s.store}")


def register(app: typer.Typer) -> None:
    camp = typer.Typer(rich_markup_mode=None, help="Run, resume and report benchmark campaigns.", no_args_is_help=True)
    app.add_typer(camp, name="campaign")

    def _store(spec_path: str, store: str | None) -> Path:
        if store:
            return Path(store)
        default = Path("runs") / (Path(spec_path).stem + ".sqlite")
        opt.check_output_file(str(default), (".sqlite",), track=False)
        return default

    def _command(resume: bool, doc: str) -> None:
        def cmd(spec: str = SPEC_ARG, store: str | None = STORE_OPT,
                max_trials: int | None = MAX_TRIALS_OPT, workers: int | None = WORKERS_OPT,
                no_progress: bool = NO_PROGRESS_OPT) -> None:
            _go(spec, store, resume, max_trials, workers, no_progress, False, False)

        def cmd_resume(spec: str = SPEC_ARG, store: str | None = STORE_OPT,
                       max_trials: int | None = MAX_TRIALS_OPT,
                       workers: int | None = WORKERS_OPT,
                       no_progress: bool = NO_PROGRESS_OPT,
                       allow_code_change: bool = typer.Option(
                           False, "--allow-code-change",
                           help="resume a store written by other code (other git commit)"),
                       retry_errors: bool = typer.Option(
                           False, "--retry-errors",
                           help="run again the trials that ended in an error (not failed "
                                "grasps)")) -> None:
            _go(spec, store, True, max_trials, workers, no_progress, allow_code_change,
                retry_errors)

        chosen = cmd_resume if resume else cmd
        chosen.__doc__ = doc
        camp.command("resume" if resume else "run")(chosen)

    _command(False, "Start a campaign (fails if the store already has results: use resume).")
    _command(True, "Continue an interrupted campaign: no trial lost or repeated.")

    def _go(spec_path: str, store: str | None, resume: bool, max_trials: int | None,
            workers: int | None, no_progress: bool, allow_code_change: bool,
            retry_errors: bool) -> None:
        from mantra.eval.campaign import load_campaign, run_campaign

        spec = load_campaign(spec_path)
        if workers is not None:
            spec.executor.params["workers"] = workers
        s = run_campaign(spec, _store(spec_path, store), resume=resume,
                         progress=not no_progress, max_trials=max_trials,
                         allow_code_change=allow_code_change, retry_errors=retry_errors)
        typer.echo(_summary(s))

    @camp.command("compare")
    def compare(store_a: str = typer.Argument(..., parser=opt.in_store(),
                                              help="first result store"),
                store_b: str = typer.Argument(..., parser=opt.in_store(),
                                              help="second result store"),
                as_json: bool = typer.Option(False, "--json")) -> None:
        """Trial-by-trial agreement of two stores (e.g. the same campaign in two engines)."""
        from mantra.eval.report import compare_stores

        c = compare_stores(store_a, store_b)
        if as_json:
            typer.echo(json.dumps(c))
            return
        typer.echo(f"{c['trials']} shared trials; the two agree on {100 * c['agreement']:.1f}% "
                   f"(both succeed {c['both_success']}, both fail {c['both_failed']}, only A "
                   f"{c['only_a_success']}, only B {c['only_b_success']}); success A "
                   f"{100 * c['success_rate_a']:.1f}%, B {100 * c['success_rate_b']:.1f}%; "
                   f"the same grasp executed in {c['same_grasp']} trials, agreeing on "
                   f"{100 * c['agreement_same_grasp']:.1f}% of them")

    @camp.command("report")
    def report(store: str = typer.Argument(..., parser=opt.in_store(),
                                           help="SQLite result store"),
               out: str | None = typer.Option(None, "-o", "--out", parser=opt.out_folder(),
                                              help="output folder (default: STORE_report "
                                                   "beside the store)"),
               trial_pages: bool = typer.Option(
                   False, "--trial-pages", help="also export a 3-D page of each object's "
                   "first trial and link it from the per-object table (senses each object "
                   "again: 1-2 s per object; needs mantra[viz])")) -> None:
        """Write report.md / report.html with plots from a result store."""
        from mantra.eval.report import build_report

        target = out or opt.check_output_folder(str(Path(store).with_suffix("")) + "_report")
        paths = build_report(store, target, trial_pages=trial_pages)
        for k, p in paths.items():
            typer.echo(f"{k}: {p}")
