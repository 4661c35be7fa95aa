"""Declarative pipelines: stages of fbcl commands, fanned out, ordered by needs, recorded in MLflow
(docs/pipelines.md)."""

from fbcl.pipeline.spec import OUTPUTS, PipelineError, PipelineSpec, StageFailed, StageSpec, load_pipeline

__all__ = ["OUTPUTS", "PipelineError", "PipelineSpec", "StageFailed", "StageSpec", "load_pipeline"]
