"""The grasp pipeline (thesis chapter 5): its config (``pipeline: grasp``,
:class:`GraspPipeline`) and the object that runs it (:class:`GraspRunner`).

:class:`GraspRunner` owns the learn -> synthesise -> execute steps, the synthesis
settings and the expert set (eq. 5.19, with the table plane); ``mantra grasp``, the
campaign's grasp and online trials, the active-vision episode and ``mantra bench grasp``
all call it, so a step is written once.

The config model is registered by the built-in plugin ``plugins/pipelines.py``
(``registry.add_pipeline``), so the config machinery never imports the grasp package.
"""

from __future__ import annotations

import functools
import json
import time
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from mantra.config import DensitySpec, ExpertSpec, HandSpec, PipelineModel
from mantra.grasp.contact_model import GraspModel, as_object_model, learn
from mantra.grasp.demonstration import default_demonstration, demonstration_path
from mantra.grasp.execution import GraspOutcome, execute_synthesised_grasp, synthesised_plan
from mantra.grasp.guarded_close import check_closing
from mantra.grasp.moving_execution import execute_on_moving_object
from mantra.grasp.synthesis import (
    DEFAULT_EXPERTS,
    Grasp,
    SynthesisConfig,
    default_experts,
    is_support_plane,
    synthesize,
    takes_table_plane,
)

#: fields of the former pipeline-only synthesis settings and what replaced them
RENAMED_SYNTHESIS_FIELDS = {
    "query_samples": "n_query_samples",
    "annealing_iterations": "n_iterations",
    "n_optimised": "keep_fraction (= n_optimised / n_candidates) and n_results",
}


class GraspPipeline(PipelineModel):
    """Learn from a demonstration, synthesise grasps on a new object (chapter 5).

    ``synthesis`` is :class:`mantra.grasp.synthesis.SynthesisConfig` (the one set of
    synthesis parameters, with its defaults); the query densities' plugin is the
    top-level ``query_density`` spec (resolved against the registry like every
    component), so ``synthesis`` must not name one itself.
    """

    pipeline: Literal["grasp"]
    hand: HandSpec
    density: DensitySpec = Field(default_factory=lambda: DensitySpec(name="gmm"))
    query_density: DensitySpec | None = Field(
        None, description="density of the query densities Q_i; default: same as density"
    )
    experts: list[ExpertSpec] = Field(default_factory=list)
    synthesis: SynthesisConfig = Field(default_factory=lambda: SynthesisConfig())
    demonstrations: list[str] = Field(default_factory=list)
    #: fields holding input files, relative to the config file (mantra.config.load_pipeline)
    input_paths: ClassVar[tuple[str, ...]] = ("demonstrations",)

    @model_validator(mode="before")
    @classmethod
    def _renamed_fields(cls, data: Any) -> Any:
        syn = data.get("synthesis") if isinstance(data, dict) else None
        old = [k for k in syn if k in RENAMED_SYNTHESIS_FIELDS] if isinstance(syn, dict) else []
        if old:
            raise ValueError(
                "synthesis: " + "; ".join(f"{k!r} is now {RENAMED_SYNTHESIS_FIELDS[k]}"
                                          for k in old)
                + " (the fields of mantra.grasp.synthesis.SynthesisConfig)"
            )
        return data

    @model_validator(mode="after")
    def _one_query_density(self) -> GraspPipeline:
        s = self.synthesis
        if s.query_density is not None or s.query_density_params is not None:
            raise ValueError(
                "give the query density as the top-level 'query_density: {name, params}', "
                "not as synthesis.query_density / synthesis.query_density_params"
            )
        return self

    def synthesis_config(self) -> SynthesisConfig:
        """``synthesis`` with the pipeline's ``query_density`` spec filled in: what
        :func:`mantra.grasp.synthesize` takes."""
        q = self.query_density
        if q is None:
            return self.synthesis
        return self.synthesis.model_copy(
            update={"query_density": q.name, "query_density_params": dict(q.params) or None})


# ----------------------------------------------------------------------------- runner
@functools.lru_cache(maxsize=8)
def _learnt(path: str, density: str, params_json: str) -> GraspModel:
    return learn(path, density=density, density_params=json.loads(params_json) or None)


def learnt_model(demo: str, density: str = "gmm",
                 density_params: dict[str, Any] | None = None) -> GraspModel:
    """The grasp model of ``demo`` (a file or a bundled name) with ``density``, learnt once
    per process: learning is offline and not part of a trial's timings."""
    return _learnt(demonstration_path(demo), density,
                   json.dumps(density_params or {}, sort_keys=True))


def expert_specs(experts: list[Any], table_height: float | None,
                 override: bool = False, support_plane: bool = True) -> list[dict[str, Any]]:
    """Expert specs ``[{"name", "params"}]`` of ``experts`` (names, specs or
    :class:`~mantra.config.ExpertSpec`; empty: those of eq. 5.19,
    :func:`~mantra.grasp.synthesis.default_experts`) whose experts that take a table
    plane (the collision expert, the support plane) keep the hand above
    ``z = table_height``; with a table and ``support_plane``, a list without a hard
    support plane gets the default one (:data:`~mantra.grasp.synthesis.DEFAULT_EXPERTS`).

    An expert's own ``table_height`` is kept unless ``override``; ``table_height=None``
    leaves the specs as they are.
    """
    specs: list[dict[str, Any]] = []
    for e in experts or default_experts():
        if isinstance(e, str):
            specs.append({"name": e, "params": {}})
        elif isinstance(e, dict):
            specs.append({"name": e["name"], "params": dict(e.get("params") or {})})
        else:
            specs.append({"name": e.name, "params": dict(e.params or {})})
    if table_height is not None:
        # a known table is a hard constraint (issue 23): the default set's hard support
        # plane joins an expert list that has none
        if support_plane and not any(is_support_plane(sp["name"]) for sp in specs):
            specs += [{"name": n, "params": {}} for n in DEFAULT_EXPERTS
                      if is_support_plane(n)]
        for sp in specs:
            if takes_table_plane(sp["name"]) and (
                    override or sp["params"].get("table_height") is None):
                sp["params"]["table_height"] = float(table_height)
    return specs


@dataclass
class GraspRunner:
    """The grasp pipeline's steps for one hand: learn, synthesise, execute (chapter 5).

    Parameters
    ----------
    hand : hand component
        The hand grasps are synthesised and executed for.
    density, density_params
        Density plugin (and its params) of the contact models learnt from demonstrations.
    synthesis : SynthesisConfig
        The synthesis settings (Alg. 6-7, or Alg. 8 for the online trial).
    experts : list, optional
        Expert specs of eq. 5.19; None: :func:`~mantra.grasp.synthesis.default_experts`.
    table_height : float or None, default 0.0
        The table plane the collision expert keeps the hand above (None: no table).
    closing : {"linear", "guarded"}, default "linear"
        How :meth:`execute` closes the hand: every joint linearly in time (the thesis'
        close, section 5.6), or mantra's guarded close
        (:mod:`mantra.grasp.guarded_close`), for hands whose fingers move independently.
    """

    hand: Any
    density: str = "gmm"
    density_params: dict[str, Any] | None = None
    synthesis: SynthesisConfig = field(default_factory=SynthesisConfig)
    experts: list[Any] | None = None
    table_height: float | None = 0.0
    closing: str = "linear"

    def __post_init__(self) -> None:
        check_closing(self.closing, self.hand)

    @classmethod
    def from_config(cls, cfg: GraspPipeline, *, table_height: float | None = None,
                    override_table: bool = False, density: str | None = None
                    ) -> GraspRunner:
        """The runner of a ``pipeline: grasp`` config: its hand, density, experts (over
        eq. 5.19's) and synthesis settings (with the query density spec)."""
        from mantra.registry import registry

        hand = registry.create("hand", cfg.hand.name, cfg.hand.params)
        d = cfg.density
        name = density or d.name
        return cls(hand, density=name,
                   density_params=(dict(d.params) or None) if name == d.name else None,
                   synthesis=cfg.synthesis_config(),
                   experts=expert_specs(list(cfg.experts), table_height,
                                        override=override_table),
                   table_height=table_height)

    @classmethod
    def for_synthesis(cls, cfg: GraspPipeline | None, table_height: float | None, *,
                      override_table: bool = False) -> GraspRunner:
        """The runner that synthesises on a given cloud (``mantra grasp synthesize``, the
        ROS 2 grasp node): the config's (:meth:`from_config`), or with no config the
        models' own hand and eq. 5.19's experts with the table plane ``table_height``."""
        if cfg is not None:
            return cls.from_config(cfg, table_height=table_height,
                                   override_table=override_table)
        return cls(None, table_height=table_height)

    # -- the steps -------------------------------------------------------------------
    def expert_set(self) -> list[Any]:
        """The experts of the product (eq. 5.19), with the table plane."""
        if self.experts is None:
            return default_experts(self.table_height)
        return list(self.experts)

    def demonstration(self, demo: str | None = None) -> str:
        """``demo``, or the hand's default demonstration (``BaseHand.default_demonstration``)."""
        return demo or default_demonstration(self.hand.name)

    def learn(self, demo: str | None = None) -> GraspModel:
        """The grasp model of ``demo`` (default: the hand's), learnt once per process."""
        return learnt_model(self.demonstration(demo), self.density, self.density_params)

    def object_model(self, points: Any, normals: Any = None) -> Any:
        """The object model O(v, r) of a cloud, features at the synthesis radius."""
        return as_object_model(points, radius=self.synthesis.feature_radius, normals=normals)

    def synthesize(self, models: Any, object_model: Any, rng: Any = None,
                   timings: dict[str, float] | None = None) -> list[Grasp]:
        """Ranked grasps on ``object_model`` (Alg. 6-7, eq. 5.21) with the runner's experts
        and settings."""
        return synthesize(models, object_model, self.hand, self.expert_set(),
                          config=self.synthesis, rng=rng, timings=timings)

    def execute(self, backend: Any, spec: Any, grasp: Grasp, *, lift_height: float = 0.2,
                hold_s: float = 2.0, timings: dict[str, float] | None = None,
                arm: Any = None) -> tuple[GraspOutcome, dict[str, Any]]:
        """Execute ``grasp`` on object ``spec`` as section 5.6 does (reach the synthesised
        pre-grasp h^t, joints to h^f, squeeze, lift, hold); returns the outcome and what
        was sent to the engine (pre-grasp and grasp wrist poses and joints, and with
        ``arm``, an :class:`mantra.motion.arm_reach.ArmReach` that carries the hand from
        the arm's home, its joint trajectory). ``timings["execution_s"]`` gets the time
        taken."""
        t = time.perf_counter()
        out = execute_synthesised_grasp(backend, spec, self.hand, grasp, arm=arm,
                                        lift_height=lift_height, hold_s=hold_s,
                                        closing=self.closing)
        if timings is not None:
            timings["execution_s"] = time.perf_counter() - t
        executed: dict[str, Any] = dict(self.executed(grasp))
        if arm is not None:
            executed.update(arm.to_dict())
        return out, executed

    def execute_moving(self, backend: Any, grasp: Grasp, tracker: Any, **kwargs: Any
                       ) -> tuple[GraspOutcome, Any]:
        """Execute ``grasp`` on an object that keeps moving, the hand following it as
        ``tracker`` (a :class:`~mantra.grasp.object_tracking.CloudTracker`) sees it in the
        depth stream (section 5.8's moving object); ``kwargs`` go to
        :func:`mantra.grasp.moving_execution.execute_on_moving_object` (the mover's
        ``move``/``release``, the camera's ``sense``, ``t_start``, lift and hold).
        Returns the outcome and the :class:`~mantra.grasp.moving_execution.MovingTrace`."""
        return execute_on_moving_object(backend, self.hand, grasp, tracker, **kwargs)

    def executed(self, grasp: Grasp) -> dict[str, list[float]]:
        """What :meth:`execute` sends to the engine for ``grasp``."""
        (poses, _), q_grasp, _ = synthesised_plan(self.hand, grasp)
        return {"pregrasp_pose": [float(x) for x in poses[0]],
                "wrist_pose": [float(x) for x in poses[1]],
                "pregrasp_joints": [float(x) for x in np.asarray(grasp.pregrasp_joints)],
                "grasp_joints": [float(x) for x in q_grasp]}
