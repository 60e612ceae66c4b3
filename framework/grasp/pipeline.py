"""The grasp pipeline config (``pipeline: grasp``): learn from demonstrations,
synthesise grasps on a new object (thesis chapter 5).

Registered with :mod:`mantra.config` through the ``mantra.pipelines`` entry-point group,
so the config machinery never imports the grasp package.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

from pydantic import Field, model_validator

from mantra.config import DensitySpec, ExpertSpec, HandSpec, PipelineModel
from mantra.grasp.synthesis import SynthesisConfig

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
