"""``mantra push``: chapter 7's pushing.

* ``collect``: random pushes in the backend push world -> a dataset file (Experiment 1);
* ``train``: a forward model (emdn, mdn, gp, physics) on a dataset -> a model file;
* ``run``: closed-loop MPPI on the backend world with a trained model (Experiment 2),
  from a ``pipeline: push`` config -> trajectory JSON, picture, optional viewer page;
* ``experiment``: Experiments 3-4 without a backend, on the analytic planar push world
  (:mod:`mantra.control.experiments`), where a push does not depend on where the box is;
* ``patch-collect``, ``lesion-check``, ``experiments-table``: Experiments 3-4 as the
  thesis ran them, on the friction-patch world (:mod:`mantra.control.friction_patch`,
  :mod:`mantra.control.patch_experiments`; the runs are a ``trial: push_experiment``
  campaign, :mod:`mantra.eval.push_experiments`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import typer

from mantra.cli import params as opt
from mantra.errors import ValidationError

CONFIG = opt.in_file("push pipeline YAML", ".yaml", ".yml")
DATASET = opt.in_file("push dataset (.npz from 'mantra push collect')", ".npz")
MODEL = opt.in_file("forward model (.npz from 'mantra push train')", ".npz")
#: pushes are simulated one by one (about 10-50 ms each): 10^5 take up to an hour and more
MAX_PUSHES = 100_000

EXPERIMENTS = ("uncertainty-averse", "tracking")


def register(app: typer.Typer) -> None:
    push = typer.Typer(rich_markup_mode=None, help="Uncertainty-averse pushing (MPPI, Alg. 14; trajectory optimiser, "
                            "Alg. 15).", no_args_is_help=True)
    app.add_typer(push, name="push")

    @push.command("collect")
    def collect_cmd(
        out: str = typer.Option(..., "-o", "--out", parser=opt.out_file(".npz"),
                                help="dataset file to write (.npz)"),
        n: int = typer.Option(300, "-n", "--n-pushes",
                              parser=opt.count(1, MAX_PUSHES, "each push is simulated; "
                                               "10^5 pushes take an hour or more"),
                              help="pushes to record"),
        config: str | None = typer.Option(None, "--config", parser=CONFIG,
                                          help="pipeline: push config (its world and collect "
                                               "sections)"),
        backend: str | None = typer.Option(None, help="backend plugin (default: the config's, "
                                           "else pybullet)"),
        reset_every: int | None = typer.Option(
            None, parser=opt.count(1, MAX_PUSHES, "a reset every push at most"),
            help="reset the box every N pushes"),
        lesion: str | None = typer.Option(None, help="remove transitions starting within a "
                                          "disc: 'x,y,radius'"),
        seed: int = typer.Option(0, parser=opt.seed(), help="seed of actions and resets"),
    ) -> None:
        """Random pushes with periodic resets (Experiment 1) into a dataset file."""
        import time

        from mantra.control import push_pipeline as pp
        from mantra.control.push_data import lesion as lesion_fn

        disc = _disc(lesion) if lesion is not None else None  # bad input before any push
        cfg = _config(config)
        world = cfg.world.model_copy(update={"backend": backend}) if backend else cfg.world
        upd: dict[str, Any] = {"n_pushes": n}
        if reset_every is not None:
            upd["reset_every"] = reset_every
        settings = pp.CollectSettings(**{**cfg.collect.model_dump(), **upd})
        t0 = time.perf_counter()
        ds = pp.collect(world, settings, seed=seed)
        wall = time.perf_counter() - t0
        if disc is not None:
            ds = lesion_fn(ds, *disc)
        path = ds.save(out)
        typer.echo(f"wrote {path}: {ds.n} pushes on {world.backend} "
                   f"({wall / max(settings.n_pushes, 1) * 1e3:.0f} ms per push)")

    @push.command("train")
    def train_cmd(
        data: str = typer.Argument(..., parser=DATASET,
                                   help="dataset file from `mantra push collect`"),
        model: str = typer.Option("emdn", parser=opt.plugin("forward_model"),
                                  help=opt.plugin_help("forward_model", "forward model")),
        out: str = typer.Option(..., "-o", "--out", parser=opt.out_file(".npz"),
                                help="model file to write (.npz)"),
        params: str | None = typer.Option(None, help="model parameters as JSON, over the "
                                          "defaults"),
        config: str | None = typer.Option(None, "--config", parser=CONFIG,
                                          help="pipeline: push config (its world sets "
                                               "physics' box size)"),
        seed: int = typer.Option(0, parser=opt.seed(), help="training seed"),
    ) -> None:
        """Fit a forward model on a push dataset and save it."""
        from mantra.control import push_pipeline as pp
        from mantra.interfaces.forward_model import TransitionDataset

        extra = _json_params(params)
        cfg = _config(config)
        ds = TransitionDataset.load(data)
        with opt.progress_bar(f"training {model} on {ds.n} pushes", "epochs") as advance:
            m = pp.train(ds, model, extra, world_params=cfg.world, seed=seed,
                         progress=advance)
        path = m.save(out)
        typer.echo(f"wrote {path}: {model} trained on {ds.n} pushes")

    @push.command("run")
    def run_cmd(
        config: str = typer.Option(..., "--config", parser=CONFIG,
                                   help="pipeline: push config"),
        model_file: str | None = typer.Option(None, parser=MODEL,
                                              help="trained model (default: the config's "
                                                   "model_file)"),
        out: str | None = typer.Option(None, "-o", "--out", parser=opt.out_folder(),
                                       help="output folder (default: the config's "
                                            "output.dir)"),
        max_pushes: int | None = typer.Option(
            None, parser=opt.count(1, 10_000, "a push takes a controller decision and a "
                                   "simulation; Table 7.1 needs about 15"),
            help="override task.max_pushes"),
        backend: str | None = typer.Option(None, help="override world.backend (e.g. sapien "
                                           "for a cross-check)"),
        viewer: bool | None = typer.Option(None, "--viewer/--no-viewer",
                                           help="write viewer.html (default: the config's)"),
        as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
    ) -> None:
        """Closed-loop MPPI on the backend push world with a trained model (Experiment 2)."""
        from mantra.control import push_pipeline as pp

        cfg = _config(config)
        if max_pushes is not None:
            cfg = cfg.model_copy(update={"task": cfg.task.model_copy(
                update={"max_pushes": max_pushes})})
        if backend is not None:
            cfg = cfg.model_copy(update={"world": cfg.world.model_copy(
                update={"backend": backend})})
        res = pp.run_pipeline(cfg, model_file=model_file, out_dir=out)
        r, model = res.pop("result"), res.pop("model")
        if cfg.output.viewer if viewer is None else viewer:
            page = Path(res["files"]["trajectory"]).with_name("viewer.html")
            res["files"]["viewer"] = str(_write_viewer(page, model.name, r))
        if as_json:
            print(json.dumps(res, indent=2))
            return
        for key, value in res.items():
            typer.echo(f"{key}: {value}")

    @push.command("heatmap")
    def heatmap_cmd(
        model_file: str = typer.Argument(..., parser=MODEL, help="trained forward model"),
        out: str = typer.Option(..., "-o", "--out", parser=opt.out_file(".png", ".pdf", ".svg"),
                                help="picture to write (.png, .pdf, .svg)"),
        data: str | None = typer.Option(None, parser=DATASET,
                                        help="dataset whose pushes to draw"),
        lesion: str | None = typer.Option(None, help="lesioned disc to draw: 'x,y,radius'"),
        extent: str = typer.Option("-0.35,0.35,-0.35,0.35", help="x_min,x_max,y_min,y_max"),
        resolution: int = typer.Option(
            25, parser=opt.count(2, 500, "the map predicts resolution^2 x actions pushes"),
            help="grid points per axis"),
        actions: int = typer.Option(
            32, parser=opt.count(1, 4096, "the map predicts resolution^2 x actions pushes"),
            help="Monte Carlo actions per grid point"),
        theta: float = typer.Option(0.0, parser=opt.real(unit="rad"),
                                    help="box orientation of the grid states (rad)"),
        seed: int = typer.Option(0, parser=opt.seed(), help="seed of the action samples"),
        quantity: str = typer.Option("pose", help="pose: sqrt of the summed variances of x, "
                                     "y (m^2) and theta (rad^2), the sigma of MPPI's cost; "
                                     "position: of x and y only (m)"),
    ) -> None:
        """Fig. 7.4: a model's predicted uncertainty over box positions (Monte Carlo over
        actions), with the pushes of a (lesioned) dataset."""
        from mantra.control import push_pipeline as pp
        from mantra.control.plots import plot_heat_map
        from mantra.control.push_collection import model_heat_map
        from mantra.interfaces.forward_model import TransitionDataset

        try:
            x0, x1, y0, y1 = (float(v) for v in extent.split(","))
        except ValueError:
            raise ValidationError(f"--extent must be 'x_min,x_max,y_min,y_max'; got {extent!r}"
                                  ) from None
        if not (x0 < x1 and y0 < y1) or resolution < 2 or actions < 1:
            raise ValidationError("need x_min < x_max, y_min < y_max, --resolution >= 2 and "
                                  f"--actions >= 1; got {extent!r}, {resolution}, {actions}")
        if quantity not in ("pose", "position"):
            raise ValidationError(f"--quantity must be 'pose' or 'position'; got {quantity!r}")
        model = pp.load_model(model_file)
        dims = [0, 1] if quantity == "position" else None
        what = ("position sd (m)" if quantity == "position"
                else "pose sd (sqrt of var x + var y + var theta)")
        heat = model_heat_map(model, (x0, x1), (y0, y1), resolution=resolution,
                              n_actions=actions, theta=theta, seed=seed, dims=dims)
        ds = TransitionDataset.load(data) if data else None
        disc = None
        if lesion is not None:
            (cx, cy), r = _disc(lesion)
            disc = (cx, cy, r)
        path = plot_heat_map(out, heat, starts=None if ds is None else ds.X[:, :2],
                             ends=None if ds is None else ds.X_next[:, :2], lesion=disc,
                             title=f"{model.name}: mean over {actions} actions of the "
                                   f"predicted {what}",
                             label=f"predicted {what}")
        H = heat[2]
        typer.echo(f"wrote {path}: {what} min {H.min():.4g}, mean {H.mean():.4g}, "
                   f"max {H.max():.4g}")

    @push.command("table")
    def table_cmd(
        store: str = typer.Argument(..., parser=opt.in_store(),
                                    help="result store of a `trial: push` campaign"),
        out: str = typer.Option(..., "-o", "--out", parser=opt.out_folder(),
                                help="folder for table7_1.json/.md and the pictures"),
    ) -> None:
        """Table 7.1 from a push campaign: mean and 95 % interval of initial cost, final
        cost and pushes per model and start pose, next to the thesis' numbers."""
        from mantra.eval.push_campaign import push_table

        push_table(store, out)
        typer.echo((Path(out) / "table7_1.md").read_text())

    @push.command("experiment")
    def experiment(
        name: str = typer.Argument(..., help="uncertainty-averse (Experiment 3) or tracking "
                                             "(Experiment 4)"),
        model: str = typer.Option(
            "synthetic", parser=opt.plugin("forward_model", extra=("synthetic",)),
            help=opt.plugin_help("forward_model", "controller's forward model: synthetic "
                                 "(known high-variance disc) or a forward model trained on "
                                 "lesioned pushes", extra=("synthetic",))),
        params: str | None = typer.Option(None, help="training parameters of a learned "
                                          "model as JSON, over the experiment's budget"),
        out: str = typer.Option("push_results", "-o", "--out", parser=opt.out_folder(),
                                help="folder for the pictures"),
        seed: int = typer.Option(0, parser=opt.seed(),
                                 help="seed of data, training and controller noise"),
        trials: int = typer.Option(1, parser=opt.count(1, 100, "a trial is a closed-loop "
                                                       "run of about a minute"),
                                   help="Experiment 3: trials with seeds seed, seed+1, ..."),
        profile: str = typer.Option("ours", help="Experiment 3's MPPI settings: ours or thesis"),
        as_json: bool = typer.Option(False, "--json", help="print the result as JSON"),
    ) -> None:
        """Run Experiment 3 (gamma = 0 vs gamma > 0) or 4 (Alg. 15, then MPPI tracking)."""
        from mantra.control import experiments as ex

        if name not in EXPERIMENTS:
            raise ValidationError(f"unknown push experiment {name!r}; choose one of "
                                  f"{', '.join(EXPERIMENTS)}")
        extra = _json_params(params)
        if profile not in ("ours", "thesis"):
            raise ValidationError(f"unknown MPPI profile {profile!r}; choose ours or thesis")
        result: dict[str, Any]
        if name == "uncertainty-averse":
            result = ex.uncertainty_averse_experiment(model, profile=profile,  # type: ignore[arg-type]
                                                      seed=seed, n_trials=trials,
                                                      out_dir=Path(out), model_params=extra)
        else:
            result = ex.tracking_experiment(model, seed=seed, out_dir=Path(out),
                                            model_params=extra)
        if as_json:
            print(json.dumps(result, indent=2))
            return
        for key, value in result.items():
            if isinstance(value, dict):
                typer.echo(f"{key}: " + ", ".join(f"{k} {v:.4g}" for k, v in value.items()))
            else:
                typer.echo(f"{key}: {value}")


    @push.command("patch-collect")
    def patch_collect_cmd(
        out: str = typer.Option(..., "-o", "--out", parser=opt.out_file(".npz"),
                                help="dataset file to write (.npz)"),
        n: int = typer.Option(261, "-n", "--n-pushes",
                              parser=opt.count(2, MAX_PUSHES, "pushes are simulated one by one"),
                              help="pushes to keep (after the lesion, with --lesion)"),
        obj: str = typer.Option("box_070_040_030", "--object",
                                help="object whose footprint is the box (its x, y extents)"),
        world: str | None = typer.Option(None, help="friction-patch world fields as JSON"),
        lesion: bool = typer.Option(False, "--lesion/--no-lesion",
                                    help="drop the pushes that start with the box centre on "
                                         "the patch (Fig. 7.4)"),
        reset_every: int = typer.Option(10, parser=opt.count(1, MAX_PUSHES, "a reset every "
                                        "push at most"), help="reset the box every N pushes"),
        seed: int = typer.Option(0, parser=opt.seed(), help="seed of actions, resets, noise"),
    ) -> None:
        """Random pushes with periodic resets in the friction-patch world (Experiments 3-4)."""
        import numpy as np

        from mantra.control.friction_patch import FrictionPatchWorld, patch_random_pushes
        from mantra.control.patch_experiments import DATA_WORKSPACE
        from mantra.objects import get_object

        ext = get_object(obj, None).extents
        kw = {"half_extents": (ext[0] / 2, ext[1] / 2)} if ext else {}
        w = FrictionPatchWorld(**{**kw, **_json_params(world), "seed": seed})
        # with the lesion, collect more and keep the first n that start off the patch
        total = n if not lesion else int(n * 1.5) + 50
        ds = patch_random_pushes(total, w, workspace=DATA_WORKSPACE, reset_every=reset_every,
                                 seed=seed)
        if lesion:
            keep = np.flatnonzero(~w.on_patch(ds.X))[:n]
            if len(keep) < n:
                raise ValidationError(f"only {len(keep)} of {total} pushes start off the "
                                      f"patch; fewer than {n}")
            dropped = int((w.on_patch(ds.X[: keep[-1] + 1])).sum())
            ds = ds.subset(keep)
            typer.echo(f"lesion: dropped {dropped} pushes that started on the patch")
        path = ds.save(out)
        typer.echo(f"wrote {path}: {ds.n} pushes in the friction-patch world")

    @push.command("lesion-check")
    def lesion_check_cmd(
        model_file: str = typer.Argument(..., parser=MODEL, help="model on the lesioned data"),
        full: str | None = typer.Option(None, parser=MODEL,
                                        help="the same model on data without the lesion"),
        obj: str = typer.Option("box_070_040_030", "--object", help="the campaign's box"),
        world: str | None = typer.Option(None, help="friction-patch world fields as JSON"),
        out: str | None = typer.Option(None, "-o", "--out", parser=opt.out_file(".json"),
                                       help="also write the numbers here"),
        seed: int = typer.Option(0, parser=opt.seed(), help="seed of the action samples"),
    ) -> None:
        """Fig. 7.4 in numbers: the heat map's mean predicted std over the lesioned disc
        against farther than 5 cm from it (and the members' spread, for an ensemble)."""
        from mantra.control import push_pipeline as pp
        from mantra.control.friction_patch import FrictionPatchWorld
        from mantra.control.patch_experiments import lesion_measures, member_spread_measures
        from mantra.objects import get_object

        ext = get_object(obj, None).extents
        kw = {"half_extents": (ext[0] / 2, ext[1] / 2)} if ext else {}
        w = FrictionPatchWorld(**{**kw, **_json_params(world)})
        result: dict[str, Any] = {}
        for name, path in (("lesioned", model_file), ("full", full)):
            if path is None:
                continue
            m = pp.load_model(path)
            result[name] = {"model_file": path, **lesion_measures(pp.push_dynamics(m), w,
                                                                    seed=seed)}
            if hasattr(m, "member_moments"):
                result[name].update(member_spread_measures(m, w, seed=seed))
        text = json.dumps(result, indent=1)
        if out:
            Path(out).write_text(text + "\n")
        print(text)

    @push.command("experiments-table")
    def experiments_table_cmd(
        store: str = typer.Argument(..., parser=opt.in_store(),
                                    help="result store of a `trial: push_experiment` campaign"),
        out: str = typer.Option(..., "-o", "--out", parser=opt.out_folder(),
                                help="folder for experiments3_4.json/.md and the pictures"),
        compare: list[str] = typer.Option([], help="A:B, method A against method B (paired "
                                          "by trial; a Fig. 7.5 of the two); repeatable"),
    ) -> None:
        """Experiments 3 and 4 from a campaign store: per method the goal reached, pushes,
        errors, pushes in the lesioned region, path length; paired sign tests."""
        from mantra.eval.push_experiments import experiments_table

        pairs = []
        for c in compare:
            a, sep, b = c.partition(":")
            if not sep or not a or not b:
                raise ValidationError(f"--compare takes A:B (two method names); got {c!r}")
            pairs.append((a, b))
        experiments_table(store, out, pairs)
        typer.echo((Path(out) / "experiments3_4.md").read_text())


def _json_params(text: str | None) -> dict[str, Any]:
    """``--params``: a JSON object of model parameters ({} when not given)."""
    try:
        value = json.loads(text) if text else {}
    except json.JSONDecodeError as exc:
        raise ValidationError(f"--params must be a JSON object; got {text!r} ({exc})") from None
    if not isinstance(value, dict):
        raise ValidationError(f"--params must be a JSON object; got {text!r}")
    return value


def _config(path: str | None) -> Any:
    """The ``pipeline: push`` config at ``path``, or the defaults."""
    from mantra.config import load_pipeline
    from mantra.control.push_pipeline import PushPipeline

    if path is None:
        return PushPipeline(pipeline="push")
    cfg = load_pipeline(Path(path))
    if not isinstance(cfg, PushPipeline):
        raise ValidationError(f"{path} is a {cfg.pipeline!r} pipeline; mantra push needs "
                              "'pipeline: push'")
    return cfg


def _disc(text: str) -> tuple[tuple[float, float], float]:
    import math

    try:
        x, y, r = (float(v) for v in text.split(","))
    except ValueError:
        raise ValidationError(f"--lesion must be 'x,y,radius' (metres); got {text!r}") from None
    if not all(math.isfinite(v) for v in (x, y, r)) or r <= 0:
        raise ValidationError(f"--lesion needs finite x, y and a radius > 0 (metres); got "
                              f"{text!r}")
    return (x, y), r


def _write_viewer(path: Path, model: str, r: Any) -> Path:
    """An offline viewer page: the executed box positions and a tube of +-2 predicted std."""
    import numpy as np

    from mantra.viz import Scene, scenes

    scene = Scene(port=0, title=f"push with {model}")
    try:
        std = np.r_[0.0, r.predicted_sigma]  # state k follows push k - 1
        scenes.add_push(scene, r.states[:, :2], std, target=r.goal[:2])
        scene.fit_camera()
        return scene.export_html(path)
    finally:
        scene.close()
