"""``mantra`` CLI entry point.

Errors a user can cause (:class:`~mantra.errors.MantraError`) print as one line per
problem on stderr and exit with status 2, without a traceback unless ``--debug``.
"""

from __future__ import annotations

import importlib
import json
import os
import sys
from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape as rich_escape
from rich.table import Table

from mantra import bench, registry
from mantra.cli import params
from mantra.config import dump_schema, load_pipeline
from mantra.errors import MantraError

app = typer.Typer(
    name="mantra",
    help="mantra: generative grasp synthesis, active vision and uncertainty-averse pushing.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help texts are plain: "[viz]" is an extra, not markup
)
config_app = typer.Typer(help="Validate pipeline configs and print their schema.",
                         no_args_is_help=True, rich_markup_mode=None)
app.add_typer(config_app, name="config")

console = Console()
err_console = Console(stderr=True)
_state = {"debug": False}


@app.callback()
def _root(
    debug: bool = typer.Option(False, "--debug", help="Show full tracebacks on errors."),
) -> None:
    _state["debug"] = debug or _state["debug"]


@app.command("plugins")
def plugins_cmd(as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """List every loaded component: kind, name, distribution, version and whether the
    optional packages it needs are installed (if not: the extra that installs them)."""
    from mantra.component import install_hint, missing_requirements

    rows = []
    for k, n, c, s in registry.items():
        missing = missing_requirements(c)
        rows.append({
            "kind": k, "name": n, "distribution": s.distribution, "version": s.version,
            "plugin": s.plugin, "class": f"{c.__module__}.{c.__qualname__}",
            "missing": missing, "install": install_hint(c, missing) if missing else None,
            "status": (f"missing {', '.join(missing)}: {install_hint(c, missing)}"
                       if missing else "ok"),
        })
    failures = [str(f) for f in registry.failures]
    if as_json:
        print(json.dumps({"components": rows, "failures": failures}, indent=2))
        return
    cols = ("kind", "name", "distribution", "version", "plugin", "status")
    table = Table(title="mantra plugins")
    for col in cols:
        table.add_column(col, no_wrap=True)
    for r in rows:
        cells = [rich_escape(str(r[c])) for c in cols]
        if r["missing"]:
            cells[-1] = f"[yellow]{cells[-1]}[/yellow]"
        table.add_row(*cells)
    # never cut a name at the terminal's (or a pipe's 80-column) width: widen to fit
    need = sum(max([len(c), *(len(str(r[c])) for r in rows)]) + 3 for c in cols) + 1
    Console(width=max(console.width, need)).print(table)
    for f in failures:
        err_console.print(f"[yellow]warning:[/yellow] {rich_escape(f)}", highlight=False)


@config_app.command("schema")
def config_schema() -> None:
    """Print the JSON Schema of pipeline configs."""
    print(dump_schema())


@config_app.command("validate")
def config_validate(path: str = typer.Argument(
        ..., parser=params.in_file("YAML pipeline or campaign file", ".yaml", ".yml", ".json"),
        help="YAML pipeline or campaign file")) -> None:
    """Validate a pipeline config (shape and component resolution), or a campaign file
    (``campaign:`` key: objects, methods, conditions and settings, without running)."""
    if _is_campaign_file(Path(path)):
        from mantra.eval.campaign import enumerate_tasks, load_campaign, validate_tasks

        spec = load_campaign(path)
        tasks = enumerate_tasks(spec)
        validate_tasks(spec, tasks)
        console.print(f"[green]ok[/green]: {path} is a valid campaign ({spec.campaign!r}, "
                      f"{len(tasks)} trials)")
        return
    cfg = load_pipeline(Path(path))
    console.print(f"[green]ok[/green]: {path} is a valid {cfg.pipeline!r} pipeline")


def _is_campaign_file(p: Path) -> bool:
    """A YAML mapping with a top-level ``campaign:`` key (unreadable files: no, and the
    pipeline loader reports why)."""
    import yaml

    try:
        doc = yaml.safe_load(p.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return False
    return isinstance(doc, dict) and "campaign" in doc and "pipeline" not in doc


@app.command("bench")
def bench_cmd(
    name: str | None = typer.Argument(None, help="benchmark name; omit to list them"),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    quick: bool = typer.Option(False, "--quick", help="Small sizes (smoke test)."),
) -> None:
    """Run a benchmark side by side with its peer and report ratios."""
    if name is None:
        for n in bench.available():
            print(n)
        return
    result = bench.run(name, quick=quick)
    if as_json:
        print(json.dumps(result))
        return
    table = Table(title=f"bench {name}")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for k, v in result["metrics"].items():
        table.add_row(k, f"{v:.6g}" if isinstance(v, float) else str(v))
    console.print(table)


def _register_optional_commands() -> None:
    """Command groups of the capabilities (added by their modules)."""
    for mod in ("mantra.cli.demo", "mantra.cli.grasp", "mantra.cli.campaign", "mantra.cli.glove",
                "mantra.cli.report", "mantra.cli.push", "mantra.cli.view", "mantra.cli.hand",
                "mantra.cli.objects", "mantra.cli.vision", "mantra.cli.ros"):
        try:
            m = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name == mod:
                continue
            raise
        m.register(app)


_register_optional_commands()


def library_error_message(exc: BaseException) -> str | None:
    """One message for an exception a library raised on bad input (None: not one of those,
    a bug, which keeps its traceback). mantra's own loaders name their inputs; this is the
    net under them, in one place."""
    from pydantic import ValidationError as PydanticValidationError

    from mantra.component import format_pydantic_errors

    if isinstance(exc, PydanticValidationError):
        return "invalid value: " + "; ".join(format_pydantic_errors(exc, exc.title))
    if isinstance(exc, UnicodeDecodeError):
        return (f"a file given is not UTF-8 text ({exc.reason} at byte {exc.start}); give a "
                "text file (YAML, JSON or CSV), not a binary one")
    if isinstance(exc, OSError) and exc.filename:
        what = {IsADirectoryError: "is a folder where a file is expected",
                NotADirectoryError: "has a file where a folder is expected",
                FileNotFoundError: "does not exist",
                PermissionError: "cannot be accessed (permission denied)"}
        why = next((v for k, v in what.items() if isinstance(exc, k)),
                   exc.strerror or str(exc))
        return f"{str(exc.filename)!r} {why}; check the path"
    if isinstance(exc, MemoryError):
        return ("ran out of memory; give smaller sizes (fewer points, trials or samples) "
                "or use a machine with more memory")
    return None


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point."""
    args = list(sys.argv[1:] if argv is None else argv)
    if "--debug" in args or os.environ.get("MANTRA_DEBUG"):
        _state["debug"] = True
    params.reset()
    ok = False
    try:
        # standalone mode: typer/click handle usage errors themselves (exit status 2)
        app(args=args, prog_name="mantra")
        ok = True
    except SystemExit as exc:
        ok = exc.code in (0, None)
        raise
    except MantraError as exc:
        if _state["debug"]:
            raise
        _print_error(str(exc))
        sys.exit(2)
    except KeyboardInterrupt:
        err_console.print("interrupted", highlight=False)
        sys.exit(130)
    except Exception as exc:
        msg = library_error_message(exc)
        if msg is None or _state["debug"]:
            raise
        _print_error(msg)
        sys.exit(2)
    finally:
        if not ok:
            params.rollback()


def _print_error(text: str) -> None:
    lines = text.splitlines() or ["error"]
    # the message is plain text: brackets in it (arrays, P[mask]) are not rich markup
    err_console.print(f"[red]error:[/red] {rich_escape(lines[0])}", highlight=False,
                      soft_wrap=True)
    for ln in lines[1:]:
        err_console.print(ln, highlight=False, soft_wrap=True, markup=False)


if __name__ == "__main__":
    main()
