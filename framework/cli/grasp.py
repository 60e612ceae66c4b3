"""``mantra grasp learn|synthesize|execute|demos``: grasp synthesis from the command line.

Pipelines come from a YAML config (``configs/grasp_*.yaml``, validated by
``mantra.load_pipeline``); every option has a default so the commands also run without.

The capability stacks (grasp, eval, objects, sensing) are imported inside the commands:
they pull in scipy.spatial and scipy.stats (~1-2 s), and every ``mantra`` invocation,
``--help`` included, imports this module.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import typer

from mantra import registry
from mantra.config import load_pipeline
from mantra.errors import ValidationError


def _config(path: str | None) -> Any:
    if path is None:
        return None
    return load_pipeline(Path(path))


def _demo(ref: str, base: Path | None = None) -> str:
    """A demonstration file, relative to ``base`` (the config's folder) or a bundled name."""
    from mantra.eval.grasp_trial import demo_path

    p = Path(ref)
    if not p.is_absolute() and base is not None and (base / p).is_file():
        return str(base / p)
    return demo_path(ref)


def register(app: typer.Typer) -> None:
    grasp = typer.Typer(help="Learn grasps from demonstrations and synthesise new ones.",
                        no_args_is_help=True)
    app.add_typer(grasp, name="grasp")
    from mantra.cli import online

    online.register(grasp)

    @grasp.command("demos")
    def demos() -> None:
        """List the bundled demonstrations."""
        from mantra.grasp import bundled_demo, bundled_demos
        from mantra.grasp.demonstration import read_demonstration_hand

        for name in sorted(bundled_demos()):
            typer.echo(f"{name:<20} hand {read_demonstration_hand(bundled_demo(name))}")

    @grasp.command("learn")
    def learn(
        demo: str = typer.Argument(..., help="demonstration YAML/JSON, or a bundled name"),
        out: str = typer.Option("model.npz", "-o", "--out", help="model file to write"),
        density: str | None = typer.Option(None, help="gmm or kde (default: config, gmm)"),
        config: str | None = typer.Option(None, help="grasp pipeline YAML"),
    ) -> None:
        """Learn contact models and the hand-configuration model (eq. 5.10-5.14)."""
        from mantra.grasp import learn as learn_model

        cfg = _config(config)
        name = density or (cfg.density.name if cfg else "gmm")
        params = cfg.density.params if cfg and cfg.density.name == name else None
        t0 = time.perf_counter()
        model = learn_model(_demo(demo, Path(config).parent if config else None),
                            density=name, density_params=params or None)
        path = model.save(out)
        links = ", ".join(f"{k} ({v.n_points} pts)" for k, v in model.contact_models.items())
        typer.echo(f"learnt {name} contact models for {links} in "
                   f"{time.perf_counter() - t0:.2f} s -> {path} ({path.stat().st_size} bytes)")

    @grasp.command("synthesize")
    def synthesize(
        models: list[str] = typer.Option(..., "--model", "-m",
                                         help="model file (repeat for several demonstrations)"),
        cloud: str | None = typer.Option(None, help="object cloud (.ply/.pcd/.npz)"),
        sense: str | None = typer.Option(
            None, help="instead of --cloud: sense this manifest object with the simulated "
                       "cameras"),
        config: str | None = typer.Option(None, help="grasp pipeline YAML"),
        out: str = typer.Option("grasps.json", "-o", "--out", help="ranked grasps (JSON)"),
        picture: str | None = typer.Option(None, help="PNG of contact models and grasps"),
        seed: int | None = typer.Option(None, help="random seed (default: config, 0)"),
        no_noise: bool = typer.Option(False, "--no-noise", help="with --sense: no noise"),
    ) -> None:
        """Synthesise ranked grasps on a new object (Alg. 6-7, eq. 5.21)."""
        from mantra.grasp import GraspModel, as_object_model, save_grasps
        from mantra.grasp import synthesize as run_synthesis

        if (cloud is None) == (sense is None):
            raise ValidationError("give exactly one of --cloud FILE or --sense OBJECT_ID")
        cfg = _config(config)
        gms = [GraspModel.load(m) for m in models]
        rng_seed = seed if seed is not None else (cfg.settings.seed if cfg else 0)
        if cloud is not None:
            from mantra.geometry.pointcloud import load_point_cloud

            P, N = load_point_cloud(cloud)
        else:
            from mantra.objects import get_object
            from mantra.vision.sensing import sense_object

            backend = registry.create("backend", "pybullet", {})
            try:
                backend.reset()
                oid = backend.load_object(get_object(sense))
                P, N = sense_object(backend, oid, noise=not no_noise, rng=rng_seed,
                                    distance=0.5, height=0.35, n_views=4), None
            finally:
                backend.close()
        om = as_object_model(P, normals=N)
        syn = cfg.synthesis_config() if cfg else None
        experts = list(cfg.experts) if cfg else None
        hand = registry.create("hand", cfg.hand.name, cfg.hand.params) if cfg else None
        timings: dict[str, float] = {}
        t0 = time.perf_counter()
        grasps = run_synthesis(gms, om, hand, experts, config=syn, rng=rng_seed,
                               timings=timings)
        took = time.perf_counter() - t0
        save_grasps(out, grasps, {"models": models, "cloud": cloud or f"sensed:{sense}",
                                  "seed": rng_seed, "timings": timings})
        typer.echo(f"{len(grasps)} grasps in {took:.2f} s -> {out}")
        for i, g in enumerate(grasps[:5]):
            typer.echo(f"  #{i} log L = {g.log_value:8.2f}  wrist "
                       f"[{', '.join(f'{x:.3f}' for x in g.wrist_pose[:3])}]  "
                       f"(demonstration {g.model_index})")
        if picture and grasps:
            from mantra.grasp import plot_grasps

            hand_obj = hand or registry.create("hand", gms[0].hand, {})
            typer.echo(f"picture: {plot_grasps(picture, om, gms[0], grasps, hand_obj)}")

    @grasp.command("execute")
    def execute(
        grasps_file: str = typer.Argument(..., help="grasps JSON from 'grasp synthesize'"),
        object_id: str = typer.Option(..., "--object", help="object id of the manifest"),
        rank: int = typer.Option(0, help="which grasp of the ranking"),
        backend: str = typer.Option("pybullet", help="physics backend: pybullet or sapien"),
        lift_height: float = typer.Option(0.2, help="lift (m) after closing"),
    ) -> None:
        """Execute a synthesised grasp in simulation: reach, close, lift, hold 2 s."""
        from mantra import registry
        from mantra.grasp import load_grasps
        from mantra.grasp.execution import grasp_trial
        from mantra.objects import get_object

        grasps, _meta = load_grasps(grasps_file)
        if not 0 <= rank < len(grasps):
            raise ValidationError(f"{grasps_file} has {len(grasps)} grasps; --rank must be in "
                                  f"0..{len(grasps) - 1}, got {rank}")
        g = grasps[rank]
        traj, pre, hand_name = g.trajectory[:2], g.pregrasp_joints, g.hand
        hand = registry.create("hand", hand_name, {})
        sim = registry.create("backend", backend, {})
        try:
            out = grasp_trial(sim, get_object(object_id), hand, (traj, np.stack([pre, pre])),
                              hand.grasp_configuration(), lift_height=lift_height)
        finally:
            sim.close()
        verdict = "SUCCESS" if out.success else f"FAILED ({out.reason})"
        typer.echo(f"{verdict}: lifted {out.lift_height_achieved:.3f} m, slip {out.slip:.4f} m,"
                   f" {out.n_contacts_end} contacts at the end")
