"""The built-in pipelines: ``pipeline: grasp`` (:class:`mantra.grasp.pipeline.GraspPipeline`,
chapter 5) and ``pipeline: push`` (:class:`mantra.control.push_pipeline.PushPipeline`,
chapter 7), registered like every other plugin contribution, so the config machinery
imports neither capability."""

from mantra import hookimpl


@hookimpl
def mantra_register(registry):
    from mantra.control.push_pipeline import PushPipeline
    from mantra.grasp.pipeline import GraspPipeline

    registry.add_pipeline("grasp", GraspPipeline)
    registry.add_pipeline("push", PushPipeline)
