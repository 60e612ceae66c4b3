"""``mantra grasp online``: one online grasping episode on a moving object (Alg. 8).

Registered into the ``grasp`` command group by :func:`mantra.cli.grasp.register`.
"""

from __future__ import annotations

import typer

from mantra.cli import params as opt


def register(grasp: typer.Typer) -> None:
    @grasp.command("online")
    def online(
        object_id: str = typer.Option("mug", "--object", help="object id (of --objects)"),
        objects: str | None = typer.Option(None, "--objects", parser=opt.object_set(),
                                           help=opt.OBJECT_SET_HELP),
        hand: str = typer.Option("wsg50", parser=opt.plugin("hand"),
                                 help=opt.plugin_help("hand", "hand (learns from its default "
                                                      "demonstration)")),
        seed: int = typer.Option(0, parser=opt.seed(),
                                 help="path direction, sensor noise and synthesis seed"),
        motion: str = typer.Option("carry", parser=opt.choice("carry", "push"),
                                   help="carry (pose set per frame) or push (pusher)"),
        speed: float = typer.Option(0.05, parser=opt.real(0.0, 1.0, lo_open=True, unit="m/s"),
                                    help="object speed (m/s)"),
        max_updates: int = typer.Option(
            150, parser=opt.count(1, 10_000, "each update senses and synthesises (about a "
                                  "second); the object leaves the table long before"),
            help="give up after this many camera frames"),
        picture: str = typer.Option("online.png", parser=opt.out_file(".png", ".pdf", ".svg"),
                                    help="figure: object path, rank history"),
        page: str | None = typer.Option(None, parser=opt.out_file(".html"),
                                        help="also write a 3-D viewer page (.html)"),
        backend: str = typer.Option("pybullet", parser=opt.plugin("backend"),
                                    help=opt.plugin_help("backend", "physics backend")),
        shift_refresh: str | None = typer.Option(
            None, parser=opt.choice("rebuild", "move"), help="a centroid-shift refresh rebuilds the object model (rebuild) or "
                       "moves it with the object (move); default: the hand's (softhand "
                       "move, wsg50 rebuild)"),
        refine_top: int = typer.Option(
            0, parser=opt.count(0, 100, "each refined grasp is annealed between updates"),
            help="anneal this many top queued grasps between updates (0: off)"),
        execution: str = typer.Option(
            "static", parser=opt.choice("static", "moving", "moving_untracked"),
            help="static: release the object, then grasp it at rest; moving: grasp it "
                 "while it moves, the hand following it in the depth stream; "
                 "moving_untracked: grasp it while it moves, the hand not following it"),
        path_end: str = typer.Option(
            "stop", parser=opt.choice("stop", "continue"),
            help="stop at the path's end, or carry on along the same line until released"),
    ) -> None:
        """Move an object across the table, synthesise grasps online from a 30 Hz depth
        camera (the queue of Alg. 8) and execute the grasp that stays on top for 10 updates."""
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        from mantra import registry
        from mantra.eval.online_trial import run_online_episode
        from mantra.objects import get_object

        get_object(object_id, objects)  # an unknown object, hand or backend before any work
        registry.get("hand", hand)
        registry.get("backend", backend)

        cols = (TextColumn("[bold]updates"), BarColumn(), MofNCompleteColumn(),
                TextColumn("{task.description}"))
        with Progress(*cols, transient=False) as bar:
            task = bar.add_task("", total=max_updates)

            def on_update(syn, rec) -> None:
                bar.update(task, advance=1, description=(
                    f"refreshes {syn.n_refreshes}, top #{rec.top_id} "
                    f"{rec.top_count}/{syn.config.stable_rounds}"))

            res = run_online_episode(object_id, seed=seed, hand=hand, motion=motion,
                                     speed=speed, max_updates=max_updates, backend=backend,
                                     picture=picture, page=page, on_update=on_update,
                                     shift_refresh=shift_refresh, refine_top=refine_top,
                                     manifest=objects, execution=execution,
                                     path_end=path_end)
        per = res.n_updates / max(sum(v for k, v in res.timings.items()
                                      if k not in ("time_sensing_s", "time_execution_s")), 1e-9)
        typer.echo(f"{res.n_updates} updates, {res.n_refreshes} object-model refreshes, "
                   f"{per:.1f} updates/s processed (sensing excluded)")
        if res.grasp is None:
            typer.echo(f"NO GRASP: {res.reason}")
        else:
            g = res.grasp
            w = ", ".join(f"{x:.3f}" for x in g.wrist_pose)
            typer.echo(f"executed grasp #{res.grasp_id} "
                       f"(log L {g.log_value:.2f}) wrist [{w}]")
            ex = res.execution
            verdict = "SUCCESS" if res.success else f"FAILED ({res.reason})"
            typer.echo(f"{verdict}: lifted {ex.get('lift_height_achieved', 0.0):.3f} m, "
                       f"slip {ex.get('slip', 0.0):.4f} m")
            if res.moving:
                typer.echo(f"moving execution: tracking error at contact "
                           f"{100 * res.moving['tracking_error']:.2f} cm, tracked speed "
                           f"{100 * res.moving['tracked_speed']:.1f} cm/s, "
                           f"{res.moving['frames_used']}/{res.moving['frames']} frames used")
        typer.echo(f"picture: {res.picture}")
        if res.page:
            typer.echo(f"page: {res.page}")
