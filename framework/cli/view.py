"""``mantra view FILE...``: look at clouds, grasp models, grasps and trials in 3-D.

Serves an interactive scene (viser) and prints its URL, or with ``--export`` writes a
page that opens offline with no server. Every file becomes one or more layers toggled in
the GUI (or in the page's scene tree).
"""

from __future__ import annotations

import time
from pathlib import Path

import typer

from mantra.cli import params as opt
from mantra.errors import ValidationError


def register(app: typer.Typer) -> None:
    @app.command("view")
    def view(
        files: list[str] = typer.Argument(..., parser=opt.in_file("file to view"), help="clouds (.ply/.pcd/.npz), meshes, grasp "
                                          "models (.npz), grasps (.json), demonstrations, "
                                          "campaign stores (.sqlite)"),
        trial: str | None = typer.Option(None, "--trial", help="trial id of a store "
                                         "(method/condition/object/trial); default: the "
                                         "first"),
        export: str | None = typer.Option(None, "--export", parser=opt.out_file(".html"),
                                          help="write a self-contained page (e.g. "
                                               "scene.html) instead of serving"),
        host: str = typer.Option("127.0.0.1", help="address to serve on"),
        port: int = typer.Option(8080, parser=opt.port(),
                                 help="port to serve on (0: any free port)"),
        top_k: int = typer.Option(5, "--top-k", parser=opt.count(1, 1000, "each grasp "
                                                                  "draws a whole hand"),
                                  help="grasps of a ranking to draw"),
        collision: bool = typer.Option(False, "--collision", help="draw hands with their "
                                       "URDF collision geometry (default: visual)"),
        playback: float = typer.Option(
            1.5, parser=opt.real(0.0, 3600.0, unit="s"), help="with --export: the page shows the grasps of a ranking in turn, this "
                      "many seconds each; its playback bar scrubs through them (0: a static "
                      "page showing the best grasp)"),
    ) -> None:
        """Show files as toggleable 3-D layers in the browser."""
        from mantra.viz import Scene
        from mantra.viz.files import detect_kind, show_file

        kinds = [(f, detect_kind(f)) for f in files]  # all bad inputs before serving
        if trial is not None and not any(k == "store" for _f, k in kinds):
            raise ValidationError("--trial picks a trial of a campaign store; give a .sqlite "
                                  "store among the files")
        # clouds first, so a grasps file does not load its own cloud as well
        kinds.sort(key=lambda fk: fk[1] != "cloud")
        scene = Scene(host=host, port=0 if export else port,
                      title=" + ".join(Path(f).name for f in files))
        try:
            for f, kind in kinds:
                if kind == "store":
                    from mantra.eval.trial_scene import add_store_trial, pick_record

                    rec, spec = pick_record(f, trial)
                    add_store_trial(scene, rec, spec)
                    typer.echo(f"{f}: trial {rec.key}")
                else:
                    show_file(scene, f, kind, top_k=top_k, collision=collision)
                    typer.echo(f"{f}: {kind}")
            scene.fit_camera()
            if export:
                p = scene.export_html(export, step_s=playback or None)
                typer.echo(f"page: {p} ({p.stat().st_size / 1e6:.1f} MB; opens offline)")
                return
            try:  # (the URL inside: a Ctrl-C right after it is still a clean stop)
                typer.echo(f"viewer: {scene.url}  (Ctrl-C to stop)")
                while True:
                    time.sleep(1.0)
            except KeyboardInterrupt:
                pass
        finally:
            scene.close()
