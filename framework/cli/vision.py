"""``mantra vision run``: one active-vision grasping episode (thesis chapter 6, Alg. 13).

Moves the simulated depth camera through the views the strategy chooses, prints the views
per phase, the grasp, its collision probability, the outcome and the wall time per
phase, and writes the pictures (view sphere, occupancy cross-section, contact regions per
link) and a viewer page with the occupancy map, the views in order and the executed
grasp. The capability stack is imported inside the command.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import typer

from mantra.cli import params as opt

STRATEGIES = ("nbv", "random", "full")


def register(app: typer.Typer) -> None:
    vision = typer.Typer(rich_markup_mode=None, help="Active vision for grasping (chapter 6: next best views, "
                              "safety exploration, the active grasp loop).",
                         no_args_is_help=True)
    app.add_typer(vision, name="vision")

    @vision.command("run")
    def run(
        object_id: str = typer.Option("mug", "--object", help="object id (of --objects)"),
        objects: str | None = typer.Option(None, "--objects", parser=opt.object_set(),
                                           help=opt.OBJECT_SET_HELP),
        hand: str = typer.Option("wsg50", parser=opt.plugin("hand"),
                                 help=opt.plugin_help("hand", "hand (learns from its default "
                                                      "demonstration)")),
        strategy: str = typer.Option("nbv", parser=opt.choice(*STRATEGIES),
                                     help="view selection: nbv, random (as many views "
                                                 "per phase as nbv) or full (all 34 views)"),
        seed: int = typer.Option(0, parser=opt.seed(),
                                 help="drives sensor noise, synthesis and random views"),
        out: str = typer.Option("vision_run", "-o", "--out", parser=opt.out_folder(),
                                help="folder for the pictures"),
        alpha: float = typer.Option(0.5, parser=opt.real(0.0, 1.0),
                                    help="collision-probability threshold (Alg. 13)"),
        beta: float = typer.Option(0.0, parser=opt.real(0.0),
                                   help="safety information-gain threshold (Alg. 11)"),
        min_link_contacts: int = typer.Option(
            20, parser=opt.count(0, 1_000_000, "a cloud holds far fewer points"), help="cloud points each demonstrated contact link must touch for a grasp "
                     "to count as found in phase 1 (0: any grasp)"),
        width: int = typer.Option(
            640, parser=opt.count(16, 4096, "every view renders width x 3/4 width rays"),
            help="depth image width (px); height is 3/4 of it"),
        candidates: int = typer.Option(
            200, parser=opt.count(1, 100_000, "each candidate is scored by every expert"),
            help="grasp candidates per synthesis"),
        iterations: int = typer.Option(
            100, parser=opt.count(0, 100_000, "each iteration re-scores the refined grasps"),
            help="simulated-annealing iterations"),
        noise: bool = typer.Option(True, help="depth-camera noise model (eq. 5.26)"),
        arm: str = typer.Option("none", parser=opt.choice("none", "kuka_iiwa", "panda"),
                                help="none: the floating hand; kuka_iiwa or panda: the hand "
                                     "on that arm's flange, reaching from its home pose "
                                     "(Lambda_c: the swept arm and hand)"),
        as_json: bool = typer.Option(False, "--json", help="print the metrics as JSON"),
    ) -> None:
        """Run one episode of the active grasp loop and write its pictures."""
        from rich.console import Console
        from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        from mantra import registry
        from mantra.eval.active_grasp_trial import (
            episode_config,
            nbv_view_counts,
            write_figures,
            write_page,
        )
        from mantra.objects import get_object
        from mantra.vision.episode import run_episode

        get_object(object_id, objects)  # an unknown object or hand before any work
        registry.get("hand", hand)
        cfg = episode_config({"hand": hand, "strategy": strategy, "alpha": alpha,
                              "beta": beta, "min_link_contacts": min_link_contacts,
                              "width": width, "height": width * 3 // 4,
                              "noise": noise, "arm": None if arm == "none" else arm,
                              "synthesis": {"n_candidates": candidates,
                                            "n_iterations": iterations}})
        console = Console(stderr=as_json)
        with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                      console=console, transient=False) as prog:
            task = prog.add_task(f"{strategy}: setting up {object_id!r} with {hand}", total=None)
            n = [0]

            def on_event(e: dict[str, Any]) -> None:
                n[0] += 1
                prog.update(task, description=(
                    f"{strategy}: view {n[0]} = #{e['index']} ({e['phase']}), "
                    f"{e['n_points']} object points, cloud {e['n_cloud']}"))
                prog.console.print(f"  view {n[0]:2d}: #{e['index']:2d} {e['phase']} "
                                   f"+{e['n_points']} points")

            if strategy == "random":
                prog.update(task, description="random: planning the nbv episode for its "
                                              "view counts")
                counts = nbv_view_counts(object_id, cfg, seed, objects)
                cfg = cfg.model_copy(update={"views_per_phase": counts})
                prog.console.print(f"  random takes nbv's views per phase and cycle: {counts}")
            ep = run_episode(object_id, cfg, seed=seed, on_event=on_event, manifest=objects)
            prog.update(task, description=f"{strategy}: done")
        m = ep.metrics()
        d = Path(out)
        figs = write_figures(ep, d)
        page = write_page(ep, d / "episode.html")
        (d / "episode.json").write_text(json.dumps(
            {"object": object_id, "objects": objects, "strategy": strategy, "hand": hand,
             "arm": None if arm == "none" else arm, "seed": seed,
             "success": ep.success, "reason": ep.reason, "metrics": m,
             "utilities": ep.plan.utilities, "execution": ep.execution}, indent=1,
            default=float))
        if as_json:
            print(json.dumps({"success": ep.success, "reason": ep.reason, **m}, default=float))
            return
        verdict = "[green]SUCCESS[/green]" if ep.success else f"[red]FAILED[/red] ({ep.reason})"
        console.print(f"{strategy} episode on {object_id!r} with {hand}: {verdict}")
        console.print(f"  views: {m['views_phase1']} grasp planning (phase 1), "
                      f"{m['views_phase2']} safety (phase 2), {m['cycles']} cycle(s); "
                      f"order {ep.plan.views}")
        console.print(f"  selected by: {', '.join(ep.plan.utilities)}")
        for i, c in enumerate(ep.plan.cycles, 1):
            fmt = lambda x: "-" if x is None else f"{x:.4g}"  # noqa: E731
            console.print(f"  cycle {i}: {len(c.phase1_views)} grasp-planning + "
                          f"{len(c.phase2_views)} safety views, collision probability "
                          f"{fmt(c.prior_collision_probability)} -> "
                          f"{fmt(c.collision_probability)}"
                          + (" (accepted)" if c.accepted else
                             " (rejected)" if c.candidate is not None else " (no grasp)"))
        if ep.plan.chosen is not None:
            g = ep.plan.chosen.grasp
            console.print(f"  grasp: planned on {ep.plan.chosen.n_views} views, log L = "
                          f"{g.log_value:.2f}, wrist at "
                          f"[{', '.join(f'{x:.3f}' for x in g.wrist_pose[:3])}]")
            console.print(f"  collision probability: {ep.plan.collision_probability:.4g} "
                          f"({'safe' if ep.plan.safe else 'unsafe'}, alpha {alpha:g})")
        for k in ("wall_phase1_s", "wall_phase2_s", "wall_execution_s", "wall_total_s"):
            if k in m:
                console.print(f"  {k[5:-2].replace('_', ' '):<10} {m[k]:7.2f} s")
        console.print(f"  pictures: {', '.join(str(p) for p in figs.values())}")
        console.print(f"  viewer page: {page}")
