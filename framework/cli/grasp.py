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

import typer

from mantra import registry
from mantra.cli import params as opt
from mantra.config import load_pipeline
from mantra.errors import ValidationError

#: what the grasp commands read and write
CONFIG = opt.in_file("pipeline YAML", ".yaml", ".yml")
PICTURE = opt.out_file(".png", ".pdf", ".svg", ".jpg")


def _config(path: str | None) -> Any:
    """The ``pipeline: grasp`` config at ``path`` (None: none)."""
    if path is None:
        return None
    cfg = load_pipeline(Path(path))
    if cfg.pipeline != "grasp":
        raise ValidationError(f"{path} is a {cfg.pipeline!r} pipeline; mantra grasp needs "
                              "'pipeline: grasp' (see configs/grasp_*.yaml)")
    return cfg


def _demo(ref: str, base: Path | None = None) -> str:
    """A demonstration file, relative to ``base`` (the config's folder) or a bundled name."""
    from mantra.grasp.demonstration import demonstration_path

    p = Path(ref)
    if not p.is_absolute() and base is not None and (base / p).is_file():
        return str(base / p)
    return demonstration_path(ref)


def register(app: typer.Typer) -> None:
    grasp = typer.Typer(rich_markup_mode=None, help="Learn grasps from demonstrations and synthesise new ones.",
                        no_args_is_help=True)
    app.add_typer(grasp, name="grasp")
    from mantra.cli import online, record

    record.register(grasp)
    online.register(grasp)

    @grasp.command("demos")
    def demos() -> None:
        """List the demonstrations shipped with mantra and with installed plugins."""
        from mantra.errors import MantraError
        from mantra.grasp import bundled_demo, bundled_demos
        from mantra.grasp.demonstration import plugin_demos, read_demonstration_hand

        shipped = plugin_demos()
        for name in sorted(bundled_demos()):
            origin = f"  (plugin: {shipped[name]})" if name in shipped else ""
            try:
                hand = read_demonstration_hand(bundled_demo(name))
            except MantraError as exc:  # one broken plugin file must not hide the rest
                typer.echo(f"{name:<24} BROKEN: {' '.join(str(exc).split())}")
                continue
            typer.echo(f"{name:<24} hand {hand}{origin}")

    @grasp.command("learn")
    def learn(
        demo: str | None = typer.Argument(
            None, help="demonstration YAML/JSON, or a bundled/plugin name (default: the "
                       "config's 'demonstrations')"),
        out: str = typer.Option("model.npz", "-o", "--out", parser=opt.out_file(".npz"),
                                help="model file to write (several demonstrations: "
                                     "OUT_STEM_<demo>.npz each)"),
        density: str | None = typer.Option(
            None, parser=opt.plugin("density"),
            help=opt.plugin_help("density", "density of the contact models (default: the "
                                 "config's, gmm)")),
        config: str | None = typer.Option(None, parser=CONFIG, help="grasp pipeline YAML"),
    ) -> None:
        """Learn contact models and the hand-configuration model (eq. 5.10-5.14)."""
        from mantra.grasp import learn as learn_model

        cfg = _config(config)
        base = Path(config).parent if config else None
        if demo is not None:
            demos = [demo]
        elif cfg is not None and cfg.demonstrations:
            demos = list(cfg.demonstrations)
        else:
            raise ValidationError(
                "no demonstration: give one (a YAML file or a name from 'mantra grasp demos')"
                + (f", or list them under 'demonstrations:' in {config}" if config else
                   ", or --config with a 'demonstrations:' list"))
        name = density or (cfg.density.name if cfg else "gmm")
        registry.get("density", name)  # an unknown density before any work
        params = cfg.density.params if cfg and cfg.density.name == name else None
        targets = [Path(out)] if len(demos) == 1 else [
            Path(out).with_name(f"{Path(out).stem}_{Path(ref).stem}{Path(out).suffix}")
            for ref in demos]
        paths = [_demo(ref, base) for ref in demos]  # every demonstration before any work
        for t in targets:
            opt.check_output_file(str(t), (".npz",))
        for src, target in zip(paths, targets, strict=True):
            t0 = time.perf_counter()
            model = learn_model(src, density=name, density_params=params or None)
            path = model.save(target)
            links = ", ".join(f"{k} ({v.n_points} pts)" for k, v in model.contact_models.items())
            typer.echo(f"learnt {name} contact models for {links} in "
                       f"{time.perf_counter() - t0:.2f} s -> {path} ({path.stat().st_size} bytes)")

    @grasp.command("synthesize")
    def synthesize(
        models: list[str] = typer.Option(..., "--model", "-m",
                                         parser=opt.in_file("model file", ".npz"),
                                         help="model file (repeat for several demonstrations)"),
        cloud: str | None = typer.Option(None, parser=opt.in_file("point cloud", ".ply", ".pcd",
                                                                 ".npz"),
                                         help="object cloud (.ply/.pcd/.npz)"),
        sense: str | None = typer.Option(
            None, help="instead of --cloud: sense this object (of --objects) with the "
                       "simulated cameras"),
        bag: str | None = typer.Option(
            None, parser=opt.in_bag(),
            help="instead of --cloud: read a sensor_msgs/PointCloud2 from a ROS 1 (.bag) or "
                 "ROS 2 bag (folder, .mcap, .db3); needs mantra[rosbag], no ROS install"),
        topic: str | None = typer.Option(
            None, help="with --bag: the PointCloud2 topic, e.g. /camera/depth/points "
                       "(default: the bag's only one)"),
        bag_index: int | None = typer.Option(
            None, "--bag-index", parser=opt.count(0, 10**9, "bags hold fewer messages"),
            help="with --bag: which message of the topic (0: the first, the default)"),
        bag_time: float | None = typer.Option(
            None, "--bag-time", parser=opt.real(0.0, 1e9, unit="s"),
            help="with --bag, instead of --bag-index: the first message recorded at or "
                 "after this many seconds into the bag"),
        camera_pose: str | None = typer.Option(
            None, "--camera-pose", parser=opt.pose(),
            help="tx,ty,tz,qx,qy,qz,qw: pose of the cloud's frame (the camera's) in the "
                 "world frame; the cloud is moved into the world frame and the grasps and "
                 "--table-height are in it (default: the cloud's own frame)"),
        crop: str | None = typer.Option(
            None, "--crop-box", parser=opt.box(),
            help="xmin,ymin,zmin,xmax,ymax,zmax (m): keep the points of a --cloud or --bag "
                 "cloud in this box (of the world frame with --camera-pose): the object, not "
                 "the rest of the camera's scene"),
        objects: str | None = typer.Option(None, "--objects", parser=opt.object_set(),
                                           help=opt.OBJECT_SET_HELP),
        config: str | None = typer.Option(None, parser=CONFIG, help="grasp pipeline YAML"),
        out: str = typer.Option("grasps.json", "-o", "--out", parser=opt.out_file(".json"),
                                help="ranked grasps (JSON)"),
        picture: str | None = typer.Option(None, parser=PICTURE,
                                           help="picture of contact models and grasps "
                                                "(.png, .pdf, .svg, .jpg)"),
        seed: int | None = typer.Option(None, parser=opt.seed(),
                                        help="random seed (default: config, 0)"),
        no_noise: bool = typer.Option(False, "--no-noise", help="with --sense: no noise"),
        table_height: float | None = typer.Option(
            None, "--table-height", parser=opt.real(-10.0, 10.0, unit="m"),
            help="height (m) of the table plane the collision expert keeps the hand above "
                 "(default: 0.0 with --sense, the simulated table; none with --cloud)"),
    ) -> None:
        """Synthesise ranked grasps on a new object (Alg. 6-7, eq. 5.21)."""
        from mantra.grasp import GraspModel, save_grasps
        from mantra.grasp.pipeline import GraspRunner

        if sum(x is not None for x in (cloud, sense, bag)) != 1:
            raise ValidationError("give exactly one of --cloud FILE, --sense OBJECT_ID or "
                                  "--bag FILE")
        if bag is None and (topic, bag_index, bag_time) != (None, None, None):
            raise ValidationError("--topic, --bag-index and --bag-time choose the message of "
                                  "a --bag; give --bag FILE, or leave them out")
        if bag_index is not None and bag_time is not None:
            raise ValidationError("give --bag-index or --bag-time, not both")
        if sense is not None and (camera_pose, crop) != (None, None):
            raise ValidationError("--camera-pose and --crop-box prepare a camera's --cloud or "
                                  "--bag cloud; a --sense cloud is sensed in the world frame, "
                                  "of the object alone")
        cfg = _config(config)
        gms = [GraspModel.load(m) for m in models]
        rng_seed = seed if seed is not None else (cfg.settings.seed if cfg else 0)
        # a cloud that is not the file given (sensed, read from a bag, moved or cropped)
        # is kept beside the grasps: mantra view shows them on it
        cloud_out = Path(out).with_name(Path(out).stem + "_cloud.npz")
        moved = camera_pose is not None or crop is not None
        if cloud is None or moved:
            opt.check_output_file(str(cloud_out), (".npz",))
        cloud_file = None
        frame = "world" if sense is not None else None
        source: dict[str, Any] = {}
        if cloud is not None:
            from mantra.geometry.pointcloud import load_point_cloud

            P, N = load_point_cloud(cloud)
            cloud_file = str(Path(cloud).resolve())
        elif bag is not None:
            from mantra.ros.bag import read_bag_cloud

            bc = read_bag_cloud(bag, topic, index=bag_index, time_s=bag_time)
            P, N, frame = bc.points, None, bc.frame_id
            source = {"bag": str(Path(bag).resolve()), "topic": bc.topic, "index": bc.index,
                      "bag_time_s": bc.bag_time_s, "stamp_ns": bc.stamp_ns,
                      "frame_id": bc.frame_id}
            typer.echo(f"cloud: {len(P)} points, message {bc.index} of {bc.n_messages} on "
                       f"{bc.topic} ({bc.bag_time_s:.3f} s into the bag), frame "
                       f"{bc.frame_id!r}")
        else:
            from mantra.objects import get_object
            from mantra.vision.sensing import sense_object

            spec = get_object(sense, objects)  # an unknown object before the engine starts
            backend = registry.create("backend", "pybullet", {})
            try:
                backend.reset()
                oid = backend.load_object(spec)
                P, N = sense_object(backend, oid, noise=not no_noise, rng=rng_seed,
                                    distance=0.5, height=0.35, n_views=4), None
            finally:
                backend.close()
        if moved:  # the one path of a camera's cloud, as the ROS 2 grasp node's
            from mantra.geometry.pointcloud import camera_cloud

            n_in = len(P)
            P, N = camera_cloud(P, N, pose=opt.pose_values(camera_pose) if camera_pose else None,
                                box=opt.box_values(crop) if crop else None)
            if crop:
                typer.echo(f"crop box: {len(P)} of {n_in} points kept")
            frame = "world" if camera_pose is not None else frame
        if cloud is None or moved:
            import numpy as np

            np.savez(cloud_out, points=np.asarray(getattr(P, "points", P), dtype=np.float64))
            cloud_file = cloud_out.name
        table = table_height if table_height is not None else (0.0 if sense else None)
        runner = GraspRunner.for_synthesis(cfg, table, override_table=table_height is not None)
        if table is None:
            typer.echo("note: no table plane in the collision expert; if the object stands "
                       "on a table, pass --table-height Z")
        if bag is not None and camera_pose is None:
            typer.echo(f"note: the grasps are in the cloud's frame {frame!r}; give "
                       "--camera-pose to have them (and --table-height) in the world frame")
        hand = runner.hand
        om = runner.object_model(P, N)
        timings: dict[str, float] = {}
        t0 = time.perf_counter()
        grasps = runner.synthesize(gms, om, rng_seed, timings=timings)
        took = time.perf_counter() - t0
        what = cloud or (f"sensed:{sense}" if sense else f"bag:{bag}")
        save_grasps(out, grasps, {"models": models, "cloud": what,
                                  **({"objects": objects} if objects else {}),
                                  **source, "frame": frame,
                                  **({"camera_pose": opt.pose_values(camera_pose)}
                                     if camera_pose else {}),
                                  **({"crop_box": opt.box_values(crop)} if crop else {}),
                                  "cloud_file": cloud_file, "seed": rng_seed,
                                  "timings": timings})
        typer.echo(f"{len(grasps)} grasps in {took:.2f} s -> {out}")
        if not grasps:
            typer.echo(_all_rejected_note(runner))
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
        grasps_file: str = typer.Argument(..., parser=opt.in_file("grasps JSON", ".json"),
                                          help="grasps JSON from 'grasp synthesize'"),
        object_id: str = typer.Option(..., "--object", help="object id (of --objects)"),
        objects: str | None = typer.Option(None, "--objects", parser=opt.object_set(),
                                           help=opt.OBJECT_SET_HELP),
        rank: int = typer.Option(0, parser=opt.count(0, 10**6, "rankings are far shorter"),
                                 help="which grasp of the ranking (0: best)"),
        backend: str = typer.Option("pybullet", parser=opt.plugin("backend"),
                                    help=opt.plugin_help("backend", "physics backend")),
        lift_height: float = typer.Option(0.2, parser=opt.real(0.0, 1.0, lo_open=True, unit="m"),
                                          help="lift (m) after closing"),
        closing: str = typer.Option("linear", parser=opt.choice("linear", "guarded"),
                                    help="how the hand closes: linear (every joint linearly "
                                         "in time, the thesis') or guarded (each finger that "
                                         "touches waits for the grasp's other fingers; hands "
                                         "whose fingers move independently)"),
    ) -> None:
        """Execute a synthesised grasp in simulation: reach its pre-grasp, move the joints
        to its grasp configuration, squeeze, lift, hold 2 s."""
        from mantra import registry
        from mantra.grasp import load_grasps
        from mantra.grasp.execution import execute_synthesised_grasp, synthesised_plan
        from mantra.grasp.guarded_close import check_closing
        from mantra.objects import get_object

        grasps, _meta = load_grasps(grasps_file)
        if not 0 <= rank < len(grasps):
            raise ValidationError(f"{grasps_file} has {len(grasps)} grasps; --rank must be in "
                                  f"0..{len(grasps) - 1}, got {rank}")
        g = grasps[rank]
        hand_name = g.hand
        hand = registry.create("hand", hand_name, {})
        synthesised_plan(hand, g)  # validate the grasp before starting the engine
        check_closing(closing, hand)
        spec = get_object(object_id, objects)
        sim = registry.create("backend", backend, {})
        try:
            out = execute_synthesised_grasp(sim, spec, hand, g, lift_height=lift_height,
                                            closing=closing)
        finally:
            sim.close()
        verdict = "SUCCESS" if out.success else f"FAILED ({out.reason})"
        typer.echo(f"{verdict}: lifted {out.lift_height_achieved:.3f} m, slip {out.slip:.4f} m,"
                   f" {out.n_contacts_end} contacts at the end")


def _all_rejected_note(runner: Any) -> str:
    """What to tell a user whose every candidate grasp a hard expert rejected."""
    from mantra.grasp.pipeline import expert_specs

    # the synthesis built every expert already, so each name is a registered one
    hard = [s["name"] for s in expert_specs(runner.expert_set(), None)
            if getattr(registry.get("expert", s["name"]), "hard", False)]
    rounds = runner.synthesis.sampling_rounds
    return (f"note: every candidate grasp was rejected by a hard expert "
            f"({', '.join(hard) or 'none named'}) in {rounds} sampling round"
            f"{'s' if rounds != 1 else ''}; loosen that expert's params in the config's "
            "experts (e.g. contact_presence's max_angle or max_distance), or raise "
            "synthesis.sampling_rounds")
