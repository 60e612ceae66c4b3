"""``mantra objects list``: the objects of the manifest (ids for ``--object``/``--sense``)."""

from __future__ import annotations

import json

import typer

from mantra.cli import params as opt


def register(app: typer.Typer) -> None:
    objects_app = typer.Typer(rich_markup_mode=None, help="The test-object set (thesis 5.6.1).", no_args_is_help=True)
    app.add_typer(objects_app, name="objects")

    @objects_app.command("list")
    def list_objects(
        shape: str | None = typer.Option(None, help="only objects of this shape tag "
                                                    "(box, cylinder, sphere, ...)"),
        manifest: str | None = typer.Option(None, parser=opt.in_file("manifest YAML", ".yaml",
                                                                     ".yml"),
                                            help="manifest YAML (default: built-in)"),
        as_json: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """List the manifest's objects: id, shape, size (mm), mass and source."""
        from mantra.objects import load_manifest

        specs = [s for s in load_manifest(manifest) if shape is None or s.shape == shape]
        if as_json:
            print(json.dumps([s.model_dump() for s in specs], indent=2))
            return
        typer.echo(f"{'id':<28} {'shape':<10} {'size (mm)':<18} {'mass (kg)':>9}  source")
        for s in specs:
            size = " x ".join(f"{1000 * e:.0f}" for e in s.extents) if s.extents else "-"
            typer.echo(f"{s.id:<28} {s.shape:<10} {size:<18} {s.mass:>9.3f}  {s.source}")
        typer.echo(f"{len(specs)} objects")
