"""``mantra hand check NAME``: is an installed hand set up so that it can grasp?

Runs the hand conformance suite (:mod:`mantra.testing.hand_checks`: URDF, FK, limits,
surfaces and the conventions synthesis relies on: palm frame, approach axis, closing
direction, reachable contact links) and, unless ``--no-sim``, the simulation check (a top
grasp recorded for the hand lifts a box). One line per check; problems in plain language.
Exit status 1 when a check fails.
"""

from __future__ import annotations

import typer

from mantra import registry
from mantra.cli import params as opt


def register(app: typer.Typer) -> None:
    hand_app = typer.Typer(rich_markup_mode=None, help="Inspect and check hand plugins.", no_args_is_help=True)
    app.add_typer(hand_app, name="hand")

    @hand_app.command("check")
    def check(
        name: str = typer.Argument(..., help="hand plugin name (see 'mantra plugins')"),
        sim: bool = typer.Option(True, "--sim/--no-sim",
                                 help="also check in simulation that a recorded top grasp "
                                      "lifts a box"),
        object_id: str | None = typer.Option(
            None, "--object", help="manifest object of the simulation check (default: the "
                                   "hand's record_options' object, else box_050_050_050)"),
        objects: str | None = typer.Option(
            None, "--objects", parser=opt.object_set(),
            help="object set of --object: a registered set or a manifest YAML (default: "
                 "the built-in set)"),
    ) -> None:
        """Run the conformance and convention checks (and a lift in simulation) on a hand."""
        from mantra.objects import get_object
        from mantra.testing import hand_checks

        if sim and object_id is not None:
            get_object(object_id, objects)  # an unknown object before any check
        from mantra.testing.checks import all_checks

        cls = registry.get("hand", name)
        problems = 0

        def report(label: str, fn) -> None:
            nonlocal problems
            try:
                note = fn()
            except Exception as exc:  # any failure of a check is a finding about the hand
                problems += 1
                msg = " ".join(str(exc).split()) or type(exc).__name__
                typer.echo(f"PROBLEM {label}: {msg}")
            else:
                typer.echo(f"ok      {label}" + (f": {note}" if isinstance(note, str) else ""))

        try:
            cls().model  # noqa: B018 - every hand check needs the URDF: say it once
        except Exception as exc:
            problems += 1
            typer.echo(f"PROBLEM urdf: the hand's URDF cannot be loaded: "
                       f"{' '.join(str(exc).split())}; if the hand comes from a package, "
                       f"declare the URDF and its meshes as package data "
                       f"([tool.setuptools.package-data]) and reinstall it")
            checks = [c for c in all_checks(cls) if not c.__name__.startswith("check_hand_")]
            sim = False
        else:
            checks = all_checks(cls)
        for chk in checks:
            report(chk.__name__.removeprefix("check_"), lambda chk=chk: chk(cls))
        if sim:
            report("lifts_box (simulation)",
                   lambda: hand_checks.check_hand_lifts_box(cls, object_id, objects=objects))
        typer.echo(f"{name}: " + ("all checks passed" if not problems else
                                  f"{problems} problem(s)"))
        if problems:
            raise typer.Exit(1)
