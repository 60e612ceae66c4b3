"""``mantra demo``: the main demonstration, end to end, on embedded defaults.

Learn the WSG 50 grasp from the bundled box demonstration, sense a novel object with the
four simulated depth cameras (noise model on), synthesise grasps (200 candidates, the
best refined by simulated annealing), execute the best one in PyBullet, and write a
picture of the contact models and the grasps, and the same scene as a 3-D page that opens
offline in a browser (:mod:`mantra.viz`).

The eval stack is imported inside the commands (scipy.stats etc., ~1-2 s): every
``mantra`` invocation, ``--help`` included, imports this module.
"""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

import typer
from rich.console import Console

from mantra.cli import params as opt

DEFAULT_OBJECT = "cylinder_030_090"
DEFAULT_DEMO = "wsg50_box"


def _hand_and_demo(hand: str | None, demo: str) -> tuple[str, str]:
    """The hand and demonstration of ``mantra demo``: each defaults from the other."""
    from mantra.errors import ValidationError
    from mantra.grasp import bundled_demo, bundled_demos
    from mantra.grasp.demonstration import demonstration_path, read_demonstration_hand

    if not demo:
        from mantra import registry

        if hand is None:
            demo = DEFAULT_DEMO
        elif getattr(registry.get("hand", hand), "default_demonstration", ""):
            from mantra.grasp.demonstration import default_demonstration

            demo = default_demonstration(hand)  # the hand's own
        else:
            mine = [n for n in bundled_demos()
                    if read_demonstration_hand(bundled_demo(n)) == hand]
            if not mine:
                raise ValidationError(
                    f"no demonstration for hand {hand!r} in 'mantra grasp demos'; record one "
                    f"with 'mantra grasp record --hand {hand} --object OBJECT -o demo.yaml' "
                    f"and pass --demo demo.yaml")
            demo = mine[0]
    demo_hand = read_demonstration_hand(demonstration_path(demo))
    if hand is not None and hand != demo_hand:
        raise ValidationError(f"demonstration {demo!r} is of hand {demo_hand!r}, not {hand!r}; "
                              f"give a demonstration of {hand!r} (see 'mantra grasp demos')")
    return demo_hand, demo


def register(app: typer.Typer) -> None:
    @app.command("demo")
    def demo(
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
        object_id: str = typer.Option(DEFAULT_OBJECT, "--object",
                                      help="object id (of --objects)"),
        objects: str | None = typer.Option(None, "--objects", parser=opt.object_set(),
                                           help=opt.OBJECT_SET_HELP),
        density: str = typer.Option("gmm", parser=opt.plugin("density"),
                                    help=opt.plugin_help("density", "density of the contact "
                                                         "models")),
        seed: int = typer.Option(0, parser=opt.seed(), help="random seed (noise and synthesis)"),
        out: str = typer.Option("runs/demo", "-o", "--out", parser=opt.out_folder(),
                                help="folder for the picture and the 3-D page"),
        no_noise: bool = typer.Option(False, "--no-noise", help="noise-free depth cameras"),
        hand: str | None = typer.Option(
            None, help="hand plugin (default: the demonstration's hand)"),
        demo_name: str = typer.Option(
            "", "--demo", help="demonstration: a name from 'mantra grasp demos' (plugins' "
                               "included) or a YAML file (default: wsg50_box, or the "
                               "hand's default_demonstration)"),
        no_page: bool = typer.Option(False, "--no-page",
                                     help="do not write the 3-D scene page (mantra[viz])"),
    ) -> None:
        """Learn a grasp, sense a novel object, synthesise and execute in simulation."""
        from mantra import registry
        from mantra.eval.grasp_trial import run_grasp_trial
        from mantra.objects import get_object

        hand, demo_ref = _hand_and_demo(hand, demo_name)
        get_object(object_id, objects)  # an unknown object or density before any work
        registry.get("density", density)
        console = Console(stderr=as_json)
        t0 = time.perf_counter()
        Path(out).mkdir(parents=True, exist_ok=True)
        # one file per hand, object and density: `mantra demo --hand allegro` after
        # `mantra demo` keeps the WSG 50's picture
        picture = Path(out) / f"demo_{hand}_{object_id}_{density}.png"
        has_viz = importlib.util.find_spec("viser") is not None
        page = None if no_page or not has_viz else picture.with_suffix(".html")
        with console.status(f"learning {hand!r} from demonstration {demo_ref!r}, grasping "
                            f"{object_id!r} ..."):
            res = run_grasp_trial(object_id, density=density, noise=not no_noise,
                                  optimise=True, seed=seed, picture=picture, page=page,
                                  hand=hand, demonstration=demo_ref, manifest=objects)
        total = time.perf_counter() - t0
        syn = sum(res.timings.get(f"time_{k}", 0.0) for k in
                  ("query_density_s", "sampling_ranking_s", "optimisation_s"))
        if as_json:
            print(json.dumps({"success": res.success, "synthesis_s": syn, "total_s": total,
                              "picture": str(res.picture) if res.picture else None,
                              "page": res.page,
                              "object": object_id, "density": density,
                              "reason": res.reason, "timings": res.timings}))
            return
        verdict = "[green]SUCCESS[/green]" if res.success else f"[red]FAILED[/red] ({res.reason})"
        console.print(f"grasp of {object_id!r} with {density}: {verdict}")
        console.print(f"  cloud: {res.n_points} points from 4 cameras; "
                      f"{res.n_grasps} ranked grasps")
        if res.best is not None:
            b = res.best
            console.print(f"  best grasp: log L = {b.log_value:.2f}, wrist at "
                          f"[{', '.join(f'{x:.3f}' for x in b.wrist_pose[:3])}]")
        for k, v in res.timings.items():
            if k.startswith("time_"):
                console.print(f"  {k[5:-2].replace('_', ' '):<18} {v:7.3f} s")
        if "n_evaluated" in res.timings:
            console.print(f"  grasps scored      {int(res.timings['n_evaluated']):7d}")
        console.print(f"  synthesis total    {syn:7.3f} s;  demo total {total:.1f} s")
        if res.picture:
            console.print(f"  picture: {res.picture}")
        if res.page:
            console.print(f"  3-D page (opens offline): {res.page}")
        elif not no_page:
            console.print("  3-D page: not written (needs viser: pip install 'mantra\\[viz]')")
