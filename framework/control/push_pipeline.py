"""The push pipeline (``pipeline: push``): collect random pushes in the backend push world,
train a forward model on them, push a box to a goal with MPPI (thesis Experiments 1-2).

A config (``configs/push_*.yaml``) has the world (:class:`~mantra.control.push_world.PushWorldParams`),
the data collection, the forward model to train (a ``forward_model`` component spec) or
the model file to run with, MPPI's parameters (:class:`~mantra.control.mppi.MPPIParams`,
defaults: Experiment 2) and the task (start, goal, tolerance, push budget).
Registered by the built-in plugin ``plugins/pipelines.py`` (``registry.add_pipeline``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from mantra.config import ForwardModelSpec, PipelineModel, StrictModel
from mantra.control.closed_loop import ClosedLoopResult, run_closed_loop
from mantra.control.dynamics import Dynamics, forward_model_dynamics
from mantra.control.mppi import MPPI, MPPIParams
from mantra.control.push_collection import WORKSPACE, collect_pushes, model_heat_map
from mantra.control.push_world import PushWorld, PushWorldParams, unit_direction
from mantra.errors import ModelFileError
from mantra.interfaces.forward_model import BaseForwardModel, TransitionDataset, read_model_type
from mantra.objects import get_object
from mantra.registry import registry


def _vec3(v: list[float], what: str) -> list[float]:
    if len(v) != 3 or not all(np.isfinite(v)):
        raise ValueError(f"{what} must be 3 finite numbers [x, y, theta]; got {v}")
    return [float(x) for x in v]


class CollectSettings(StrictModel):
    """Random-push data collection (Experiment 1 used 326 pushes)."""

    n_pushes: int = Field(300, ge=2)
    reset_every: int = Field(10, ge=1)
    workspace: list[float] = Field(default_factory=lambda: list(WORKSPACE))
    reset_pose: list[float] | None = None

    @field_validator("workspace")
    @classmethod
    def _ws(cls, v: list[float]) -> list[float]:
        if len(v) != 4 or not (v[0] < v[1] and v[2] < v[3]):
            raise ValueError(f"workspace must be [x_min, x_max, y_min, y_max] with min < max; "
                             f"got {v}")
        return v

    @field_validator("reset_pose")
    @classmethod
    def _pose(cls, v: list[float] | None) -> list[float] | None:
        return None if v is None else _vec3(v, "reset_pose")


class PushTask(StrictModel):
    """Where the box starts, where it should go, when to stop."""

    start: list[float] = Field(default_factory=lambda: [-0.15, 0.0, 0.0])
    goal: list[float] = Field(default_factory=lambda: [0.15, 0.05, 0.0])
    max_pushes: int = Field(30, ge=1)
    tol: float = Field(0.02, gt=0, description="reached: error norm over tol_dims <= tol")
    tol_dims: list[int] = Field(default_factory=lambda: [0, 1])
    tol_angle: float | None = Field(
        None, ge=0, description="if set, reached also needs the orientation error (rad, "
                                "wrapped to [-pi, pi)) within it; None: position only")

    @field_validator("start", "goal")
    @classmethod
    def _pose(cls, v: list[float]) -> list[float]:
        return _vec3(v, "start/goal")

    @field_validator("tol_dims")
    @classmethod
    def _dims(cls, v: list[int]) -> list[int]:
        if not v or any(d not in (0, 1, 2) for d in v):
            raise ValueError(f"tol_dims must list state dimensions 0, 1, 2; got {v}")
        return v


class PushOutput(StrictModel):
    dir: str = "runs/push"
    heat_map_resolution: int = Field(15, ge=0, description="0: no heat map in the picture")
    viewer: bool = Field(False, description="also write a viewer page of the trajectory")


def _experiment2_mppi() -> MPPIParams:
    """Experiment 2's MPPI (Q = diag(1.5, 1.5, 0.01), gamma = 0, R = 0, T = 2, N = 150,
    L = 20, h = 1, rho = 1, dt = 0.05), control bounds of the push actions."""
    return MPPIParams(n_samples=150, horizon=2, decay_steps=20, Q=[1.5, 1.5, 0.01], gamma=0.0,
                      h=1.0, rho=1.0, dt=0.05, u_min=[-1.0, -1.0, 0.0], u_max=[1.0, 1.0, 1.0],
                      u_init=[0.0, 0.0, 0.5], wrap_dims=[2], dtype="float64")


class PushPipeline(PipelineModel):
    """Collect, train, push to a goal with MPPI (chapter 7)."""

    pipeline: Literal["push"]
    world: PushWorldParams = Field(default_factory=lambda: PushWorldParams())
    collect: CollectSettings = Field(default_factory=lambda: CollectSettings())
    model: ForwardModelSpec = Field(default_factory=lambda: ForwardModelSpec(name="emdn"))
    model_file: str | None = Field(None, description="trained model `mantra push run` uses")
    #: fields holding input files, relative to the config file (mantra.config.load_pipeline)
    input_paths: ClassVar[tuple[str, ...]] = ("model_file",)
    mppi: MPPIParams = Field(default_factory=_experiment2_mppi)
    task: PushTask = Field(default_factory=lambda: PushTask())
    output: PushOutput = Field(default_factory=lambda: PushOutput())

    @model_validator(mode="before")
    @classmethod
    def _mppi_over_experiment2(cls, data: Any) -> Any:
        """A partial ``mppi:`` section overrides Experiment 2's values, not MPPIParams'
        generic defaults (which have no control bounds)."""
        if isinstance(data, dict) and isinstance(data.get("mppi"), dict):
            base = _experiment2_mppi().model_dump()
            data = {**data, "mppi": {**base, **data["mppi"]}}
        return data


# ---------------------------------------------------------------------------- steps
def collect(world_params: PushWorldParams, settings: CollectSettings, seed: int = 0
            ) -> TransitionDataset:
    """Experiment 1's random pushes in a fresh push world."""
    world = PushWorld(**world_params.model_dump())
    try:
        return collect_pushes(world, settings.n_pushes, reset_every=settings.reset_every,
                              workspace=settings.workspace, reset_pose=settings.reset_pose,
                              seed=seed)
    finally:
        world.close()


def train(dataset: TransitionDataset, model: str, params: dict[str, Any] | None = None, *,
          world_params: PushWorldParams | None = None, seed: int = 0,
          progress: Any = None) -> BaseForwardModel:
    """A ``forward_model`` ``model`` fitted on ``dataset``: ``params`` over what the model
    takes from the world (``BaseForwardModel.params_from_push_world``) over its ``Params``
    defaults, seeded with ``seed``; ``progress(done, total)`` is called as training
    advances (see ``BaseForwardModel.fit``)."""

    cls = registry.get("forward_model", model)
    world = world_params or PushWorldParams()
    ext = get_object(world.object, world.objects).extents
    kw = cls.params_from_push_world(
        box_size=None if ext is None else (float(ext[0]), float(ext[1])),
        pusher_radius=world.pusher_radius, push_length=world.push_length)
    if "random_state" in cls.Params.model_fields:
        kw["random_state"] = seed
    kw.update(params or {})
    # train on the pushes the world executed: unit directions (see unit_direction)
    unit = TransitionDataset(dataset.X, unit_direction(dataset.U), dataset.X_next,
                             angle_dims=dataset.angle_dims)
    return cls(**kw).fit(unit, progress=progress)


def load_model(path: str | Path) -> BaseForwardModel:
    """A forward model from its file, whatever its type."""

    if not Path(path).is_file():
        raise ModelFileError(f"forward model file {str(path)!r} does not exist; write one with "
                             "`mantra push train DATA --model emdn -o FILE`")
    name, _ = read_model_type(path)
    return registry.get("forward_model", name).load(path)


def push_dynamics(model: BaseForwardModel) -> Dynamics:
    """``model``'s dynamics queried with unit push directions (:func:`unit_direction`),
    the pushes the world executes."""
    dyn = forward_model_dynamics(model)

    def dynamics(x: Any, u: Any) -> tuple[Any, Any]:
        return dyn(x, unit_direction(u))

    dynamics.__name__ = getattr(dyn, "__name__", model.name)
    return dynamics


def make_mppi(model: BaseForwardModel, params: MPPIParams) -> MPPI:
    """MPPI (Alg. 14) planning with ``model``'s mean and variance at unit directions."""
    return MPPI(push_dynamics(model), 3, 3, params=params)


def run_task(model: BaseForwardModel, world: PushWorld, mppi_params: MPPIParams,
             task: PushTask) -> ClosedLoopResult:
    """Closed-loop MPPI from ``task.start`` to ``task.goal`` on the backend world."""
    x0 = world.reset(task.start)
    ctrl = make_mppi(model, mppi_params)
    return run_closed_loop(ctrl, world.step, x0, np.asarray(task.goal), task.max_pushes,
                           task.tol, tol_dims=task.tol_dims, tol_angle=task.tol_angle,
                           angle_dims=(2,))


def result_json(r: ClosedLoopResult) -> dict[str, Any]:
    """A closed-loop run as plain JSON data."""
    return {**r.summary(), "states": r.states.tolist(), "controls": r.controls.tolist(),
            "costs": r.costs.tolist(), "predicted_sigma": r.predicted_sigma.tolist(),
            "goal": r.goal.tolist()}


def run_pipeline(cfg: PushPipeline, *, model_file: str | None = None,
                 out_dir: str | None = None) -> dict[str, Any]:
    """``mantra push run``: MPPI with the trained model on the backend world; writes
    ``trajectory.json`` and ``trajectory.png`` (Fig. 7.2/7.5-like) to ``output.dir``.

    Returns the run's summary, ``files`` (written paths), ``result``
    (:class:`~mantra.control.closed_loop.ClosedLoopResult`) and ``model``.
    """
    from mantra.control.plots import plot_push_paths

    path = model_file or cfg.model_file
    if path is None:
        raise ModelFileError("push run needs a trained model: set model_file in the config or "
                             "pass --model-file (train one with `mantra push train`)")
    model = load_model(path)
    out = Path(out_dir or cfg.output.dir)
    out.mkdir(parents=True, exist_ok=True)
    world = PushWorld(**{**cfg.world.model_dump(), "seed": cfg.settings.seed})
    mp = cfg.mppi.model_copy(update={"seed": cfg.settings.seed})
    try:
        r = run_task(model, world, mp, cfg.task)
    finally:
        world.close()
    half = (world.size[0] / 2, world.size[1] / 2)
    ws = cfg.collect.workspace
    heat = None
    if cfg.output.heat_map_resolution:
        heat = model_heat_map(model, (ws[0], ws[1]), (ws[2], ws[3]),
                              resolution=cfg.output.heat_map_resolution, n_actions=16,
                              theta=float(cfg.task.start[2]), seed=cfg.settings.seed)
    data = {"model": model.name, "model_file": str(path), "backend": cfg.world.backend,
            **result_json(r)}
    (out / "trajectory.json").write_text(json.dumps(data, indent=1))
    files = {"trajectory": str(out / "trajectory.json")}
    files["picture"] = str(plot_push_paths(
        out / "trajectory.png", heat, {f"MPPI-{model.name} on {cfg.world.backend}": r},
        goal=r.goal, half_extents=half, box_every=1))
    return {**r.summary(), "files": files, "result": r, "model": model}
