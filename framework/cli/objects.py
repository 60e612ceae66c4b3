"""``mantra objects list|sets|import``: object sets (ids for ``--object``/``--sense``).

``list`` shows the objects of a set (the built-in one, a registered one or a manifest
file), ``sets`` the sets the plugins registered, ``import`` turns a folder of meshes into
a new set (:mod:`mantra.object_import`). The capability stacks are imported inside the
commands.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import typer

from mantra.cli import params as opt


def register(app: typer.Typer) -> None:
    objects_app = typer.Typer(rich_markup_mode=None,
                              help="Object sets: the built-in test objects (thesis 5.6.1), "
                                   "plugins' sets and your own folders of meshes.",
                              no_args_is_help=True)
    app.add_typer(objects_app, name="objects")

    @objects_app.command("list")
    def list_objects(
        shape: str | None = typer.Option(None, help="only objects of this shape tag "
                                                    "(box, cylinder, sphere, ...)"),
        objects: str | None = typer.Option(None, "--set", "--manifest", parser=opt.object_set(),
                                           help=opt.OBJECT_SET_HELP),
        as_json: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """List a set's objects: id, shape, size (mm), mass, rest poses and source."""
        from mantra.objects import load_manifest

        specs = [s for s in load_manifest(objects) if shape is None or s.shape == shape]
        if as_json:
            print(json.dumps([s.model_dump() for s in specs], indent=2))
            return
        typer.echo(f"{'id':<28} {'shape':<10} {'size (mm)':<18} {'mass (kg)':>9}  "
                   f"{'poses':>5}  source")
        for s in specs:
            size = " x ".join(f"{1000 * e:.0f}" for e in s.extents) if s.extents else "-"
            poses = len(s.rest_poses) if s.rest_poses else 1
            typer.echo(f"{s.id:<28} {s.shape:<10} {size:<18} {s.mass:>9.3f}  {poses:>5}  "
                       f"{s.source}")
        typer.echo(f"{len(specs)} objects")

    @objects_app.command("sets")
    def sets(as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """List the object sets mantra and the installed plugins register (names for
        --objects / --set)."""
        from mantra.errors import MantraError
        from mantra.objects import load_manifest
        from mantra.registry import registry

        rows = []
        for name, path in registry.object_sets().items():
            src = registry.object_set_source(name)
            try:
                n: int | str = len(load_manifest(name))
            except MantraError as exc:  # one broken plugin file must not hide the rest
                n = f"BROKEN: {' '.join(str(exc).split())}"
            rows.append({"name": name, "objects": n, "plugin": src.plugin,
                         "distribution": src.distribution, "version": src.version,
                         "manifest": str(path)})
        if as_json:
            print(json.dumps(rows, indent=2))
            return
        for r in rows:
            typer.echo(f"{r['name']:<20} {str(r['objects']):>4} objects  "
                       f"({r['distribution']} {r['version']}, plugin {r['plugin']})  "
                       f"{r['manifest']}")
        typer.echo("any manifest file is a set too: --objects set.yaml ('mantra objects "
                   "import FOLDER -o set.yaml' writes one)")

    @objects_app.command("import")
    def import_objects(
        folder: str = typer.Argument(..., parser=opt.in_folder("folder of meshes"),
                                     help="folder of meshes (.obj .stl .ply .glb; with "
                                          "*_collision.* meshes, a URDF or MJCF, sidecar "
                                          "YAMLs, LICENSE/README: see docs/objects.md)"),
        out: str = typer.Option(..., "-o", "--out", parser=opt.out_file(".yaml", ".yml"),
                                help="manifest to write; the meshes and URDFs go to "
                                     "<stem>_objects/ beside it"),
        units: str = typer.Option("auto", parser=opt.choice("auto", "m", "cm", "mm"),
                                  help="unit of the mesh coordinates: m, cm, mm, or auto "
                                       "(detected per object: the unit making it 1-40 cm)"),
        density: float = typer.Option(500.0, parser=opt.real(0.0, 25_000.0, lo_open=True,
                                                            unit="kg/m^3"),
                                      help="density (kg/m^3) of the enclosed volume: mass = "
                                           "volume x density (500: light household objects)"),
        friction: float = typer.Option(0.8, parser=opt.real(0.0, 10.0),
                                       help="friction coefficient (the built-in set's 0.8)"),
        collision: str = typer.Option(
            "auto", parser=opt.choice("auto", "hull", "coacd", "vhacd"),
            help="collision geometry when none is given: auto (convex hull of a convex "
                 "mesh, else a CoACD decomposition), hull, coacd or vhacd"),
        replace_collision: bool = typer.Option(
            False, "--replace-collision",
            help="make the collision geometry from the visual mesh (as --collision says) "
                 "even where one is given: for a given collision that fills a cavity the "
                 "visual mesh shows open, which the import warns of"),
        concavity: float = typer.Option(0.05, parser=opt.real(0.0, 1.0, lo_open=True),
                                        help="deepest concavity a convex part may bridge, as "
                                             "a fraction of the object's diagonal"),
        max_parts: int = typer.Option(16, parser=opt.count(1, 256, "each part is a body "
                                                            "the engine collides"),
                                      help="most convex parts per object"),
        licence: str | None = typer.Option(None, help="licence of every object (overrides "
                                                      "LICENSE files and sidecars)"),
        backend: str = typer.Option("pybullet", parser=opt.plugin("backend"),
                                    help=opt.plugin_help("backend", "physics backend the rest "
                                                         "poses are settled in")),
        drops: int = typer.Option(24, parser=opt.count(1, 1000, "each drop is simulated"),
                                  help="drops onto the table per object (from the faces it "
                                       "most likely rests on)"),
        skip_bad: bool = typer.Option(False, "--skip-bad",
                                      help="leave out objects whose files cannot be used "
                                           "(each reported) instead of stopping"),
        force: bool = typer.Option(False, "--force",
                                   help="replace an existing set at --out"),
        as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
    ) -> None:
        """Turn a folder of meshes into an object set: real-world scale, collision parts,
        mass, settled rest poses, licence and provenance per object."""
        from mantra.eval.store import current_code_provenance
        from mantra.object_import import ImportOptions, import_folder
        from mantra.object_import.importer import check_output

        opts = ImportOptions(units=units, density=density, friction=friction,
                             collision=collision, replace_collision=replace_collision,
                             concavity=concavity, max_parts=max_parts,
                             licence=licence, backend=backend, max_drops=drops,
                             skip_bad=skip_bad)
        check_output(Path(folder), Path(out), force)  # before anything is read
        code = current_code_provenance()
        say = typer.echo if not as_json else (lambda m: typer.echo(m, err=True))
        started = [0.0]

        def on_event(kind: str, i: int, n: int, payload: Any) -> None:
            if kind == "start":
                started[0] = time.perf_counter()
                say(f"[{i + 1}/{n}] {payload.id} ({payload.main_file.name}) ...")
            elif kind == "note":
                say(f"  {payload}")
            elif kind == "skipped":
                say(f"  SKIPPED: {payload[1]}")
            else:
                for line in _describe(payload):
                    say(f"  {line}")
                say(f"  ({time.perf_counter() - started[0]:.1f} s)")

        res = import_folder(folder, out, opts, force=force, on_event=on_event,
                            header={"mantra": code.version, "commit": code.commit,
                                    "dirty": code.dirty})
        if as_json:
            print(json.dumps({"manifest": str(res.manifest),
                              "objects": [o.entry for o in res.objects],
                              "skipped": [{"id": k, "reason": v} for k, v in res.skipped],
                              "notes": res.notes}, indent=1))
            return
        for note in res.notes:
            say(f"note: {note}")
        say(f"wrote {res.manifest} ({len(res.objects)} objects) and {res.objects_folder}/"
            + (f"; {len(res.skipped)} left out: {', '.join(k for k, _ in res.skipped)}"
               if res.skipped else ""))
        say(f"check them: mantra objects list --set {res.manifest}; use them: "
            f"--objects {res.manifest}")


def _percent(x: float) -> str:
    return "<1%" if 0 < x < 0.005 else f"{100 * x:.0f}%"


def _describe(obj: Any) -> list[str]:
    """What the import found for one object, one line per finding."""
    rest = obj.rest
    poses = ", ".join(f"{_percent(r.frequency)} at {100 * r.com_height:.1f} cm"
                      for r in rest.rest_poses)
    e = obj.entry["extents"]
    lines = [
        f"units {obj.units.unit} ({obj.units.how}: {obj.units.reason}); size "
        + " x ".join(f"{1000 * x:.0f}" for x in e) + " mm",
        f"collision: {obj.collision}, {obj.n_parts} convex part{'s' * (obj.n_parts != 1)}; "
        f"visual within {obj.gap_mm[0]:.1f} mm of it (95%), {obj.gap_mm[1]:.1f} mm at most",
        f"mass {1000 * obj.mass:.0f} g (volume {1e6 * obj.volume:.1f} cm^3 from the "
        f"{obj.volume_from}); friction {obj.entry['friction']:g}",
        f"rest poses: {len(rest.rest_poses)} ({poses}; centre-of-mass heights) from "
        f"{rest.n_drops} drops" + (f", {_percent(rest.rolling)} kept rolling"
                                   if rest.rolling > 0 else ""),
        f"licence: {obj.entry['licence'] or '(none found)'}",
    ]
    lines += [f"note: {n}" for n in obj.notes]
    lines += [f"WARNING: {w}" for w in obj.warnings]
    return lines
