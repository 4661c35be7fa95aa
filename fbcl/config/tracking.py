"""Schema of conf/logger/*.yaml: where and how runs are recorded in MLflow (see docs/tracking.md)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class LoggerConfig:
    enabled: bool = True  # false: Tracker is a no-op with the same API (quick local runs)
    # Backend store. null: $MLFLOW_TRACKING_URI, else sqlite:///<cwd>/outputs/mlflow.db.
    # The old ./mlruns file store is refused by current MLflow, so plain directories are refused.
    tracking_uri: str | None = None
    experiment: str = "fbcl"  # MLflow experiment name (created on first use)
    # Artifact root for a newly created experiment. null: mlartifacts/ beside a SQLite store
    # (outputs/mlartifacts by default); for a server, the server's own default.
    artifact_location: str | None = None
    run_name: str | None = None  # null: what ran plus the other overrides ("train feedback seed=3 p=0.99")
    parent_run_id: str | None = None  # nest this run under that run (pipeline stages)
    # collector batches (agent.frames_per_batch frames each) per write of the train/... metrics,
    # which are means over those batches; one SQLite write costs ~7 ms, a batch ~130 ms
    train_metrics_every: int = 8
    max_param_list: int = 32  # lists of scalars longer than this are not params (see config/resolved.yaml)
    handle_sigterm: bool = True  # a `kill` ends the run KILLED instead of leaving it RUNNING
    # The pipeline runner's names for a run (tags fbcl.stage, fbcl.job; set only when not null), so
    # it finds a stage's runs by its own names: the stage, and the job's sweep values within it
    stage: str | None = None
    job: str | None = None  # e.g. "obstacles=t1 seed=0"
    # fbcl train logs its final network as an MLflow model (the run's "Logged models", ready to
    # register). false: only model/final.pt; saves ~1-2 s at the run's end and the model's copy
    # in the store, e.g. for many short sweep runs whose networks nobody will serve
    log_model: bool = True
