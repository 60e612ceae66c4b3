"""``mantra grasp record``: build a demonstration for any installed hand.

The object is a manifest object (sensed with the four simulated depth cameras, noise off)
or a cloud file; the hand approaches from the top or the side, pre-shaped, and closes
until contact (:mod:`mantra.grasp.recording`); with a manifest object the demonstration is
replayed in simulation and written only if it lifts the object (``--no-check`` skips it).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer

from mantra import registry
from mantra.cli import params as opt
from mantra.errors import ValidationError


def register(grasp: typer.Typer) -> None:
    @grasp.command("record")
    def record(
        hand_name: str = typer.Option(..., "--hand", help="hand plugin (see 'mantra plugins')"),
        object_id: str | None = typer.Option(
            None, "--object", help="manifest object to grasp (see 'mantra objects list')"),
        objects: str | None = typer.Option(None, "--objects", parser=opt.object_set(),
                                           help=opt.OBJECT_SET_HELP),
        cloud: str | None = typer.Option(
            None, parser=opt.in_file("point cloud", ".ply", ".pcd", ".npz"),
            help="instead of --object: the object's cloud (.ply/.pcd/.npz, world frame, "
                       "the object standing on z = 0); no simulation check"),
        out: str = typer.Option("demo.yaml", "-o", "--out", parser=opt.out_file(".yaml", ".yml"),
                                help="demonstration YAML to write (its cloud: <stem>_cloud.npz)"),
        approach: str | None = typer.Option(
            None, parser=opt.choice("top", "side"),
            help="top (down along -z) or side (along +x); default: the hand's "
                 "record_options, else top"),
        yaw: float | None = typer.Option(
            None, parser=opt.real(-360.0, 360.0, unit="deg"),
            help="rotation (deg) of the hand about the approach axis; default: the hand's "
                 "record_options, else 0"),
        depth: float | None = typer.Option(
            None, parser=opt.real(0.0, 0.5, unit="m"),
            help="how far (m) the fingers (their median reach) go past the object's first "
                 "surface; default: the hand's record_options, else 0.03"),
        height: float | None = typer.Option(None, parser=opt.real(-1.0, 3.0, unit="m"), help="side approach: wrist height (m); "
                                                       "default: the object's mid-height"),
        preshape_margin: float | None = typer.Option(
            None, parser=opt.real(0.0, 1.0),
            help="pre-shape the fingers this much actuation short of contact"),
        adaptive: bool | None = typer.Option(
            None, "--adaptive/--no-adaptive",
            help="adaptive closing (links stop on contact); default: the hand's "
                 "record_options, else off"),
        closed: str | None = typer.Option(
            None, help="actuation the fingers close towards, one value in [0, 1] per DoA, "
                       "comma-separated (default: the hand's grasp_actuation)"),
        no_check: bool = typer.Option(False, "--no-check",
                                      help="do not check in simulation that it lifts"),
        backend: str = typer.Option("pybullet", parser=opt.plugin("backend"),
                                    help=opt.plugin_help("backend", "physics backend of the check")),
        n_points: int = typer.Option(3000, parser=opt.count(10, 1_000_000, "the demonstration "
                                                            "file stores every point"), help="keep at most this many cloud points "
                                                "(random subset) in the demonstration"),
    ) -> None:
        """Record a demonstration: approach, pre-shape, close until contact, check the lift."""
        from mantra.grasp.recording import (
            demonstration_lifts,
            hand_record_options,
            record_with_hand_options,
        )

        if (cloud is None) == (object_id is None):
            raise ValidationError("give exactly one of --object OBJECT_ID or --cloud FILE")
        hand = registry.create("hand", hand_name, {})
        spec = None
        cloud_out = Path(out).with_name(Path(out).stem + "_cloud.npz")
        opt.check_output_file(str(cloud_out), (".npz",))
        if object_id is not None:
            from mantra.objects import get_object
            from mantra.vision.sensing import sense_object

            spec = get_object(object_id, objects)
            sim = registry.create("backend", backend, {})
            try:
                sim.reset()
                oid = sim.load_object(spec)
                P = sense_object(sim, oid, noise=False, rng=0, distance=0.5, height=0.35,
                                 n_views=4)
            finally:
                sim.close()
            N = None
        else:
            from mantra.geometry.pointcloud import load_point_cloud

            P, N = load_point_cloud(cloud)
        if N is None:
            from mantra.grasp import as_object_model

            om = as_object_model(P)  # a sensed cloud: normals towards its cameras
            P, N = np.asarray(om.points, dtype=float), om.normals
        if len(P) > n_points:
            keep = np.sort(np.random.default_rng(0).choice(len(P), n_points, replace=False))
            P, N = P[keep], N[keep]
        a_closed = None
        if closed is not None:
            try:
                a_closed = [float(x) for x in closed.split(",")]
            except ValueError:
                raise ValidationError(f"--closed must be comma-separated numbers, one per DoA "
                                      f"{list(hand.doa_names)}; got {closed!r}") from None
        demo = record_with_hand_options(hand, P, N, approach=approach, yaw=yaw, depth=depth,
                                        height=height, closed_actuation=a_closed,
                                        preshape_margin=preshape_margin, adaptive=adaptive)
        import inspect

        from mantra.grasp.recording import record_demonstration

        sig = inspect.signature(record_demonstration).parameters  # its defaults, not copies
        used = {k: sig[k].default for k in ("approach", "yaw", "depth")}
        used = {**used, **hand_record_options(hand),
                **{k: v for k, v in (("approach", approach), ("yaw", yaw), ("depth", depth))
                   if v is not None}}
        w = demo.wrist_poses[-1]
        typer.echo(f"{hand_name}: grasp wrist at [{', '.join(f'{x:.4f}' for x in w[:3])}], "
                   f"{len(P)} cloud points")
        if spec is not None and not no_check:
            sim = registry.create("backend", backend, {})
            try:
                res = demonstration_lifts(sim, spec, hand, demo)
            finally:
                sim.close()
            if not res.success:
                raise ValidationError(
                    f"the recorded grasp of {object_id!r} does not lift it in {backend} "
                    f"({res.reason}); not written. Try another --approach, --yaw or --depth "
                    f"(now {used['approach']}, {float(used['yaw']):g} deg, "
                    f"{float(used['depth']):g} m), or --no-check")
            typer.echo(f"simulation check: lifted {res.lift_height_achieved:.3f} m, "
                       f"{res.n_contacts_end} contacts at the end")
        path = demo.save(out)
        from mantra.grasp.demonstration import load_demonstration

        load_demonstration(path)  # validates what was written
        typer.echo(f"wrote {path} and {path.parent / (path.stem + '_cloud.npz')}")
