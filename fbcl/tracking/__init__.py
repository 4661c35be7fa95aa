"""MLflow tracking for every fbcl command: one run per job, sweep parents, resume (docs/tracking.md).

Importing this package does not import MLflow; that happens when a run starts.
"""

from fbcl.tracking.params import HASH_EXCLUDE, config_hash, config_params, flatten, resolved_container
from fbcl.tracking.store import (
    TAG_COMMAND,
    TAG_CONFIG_HASH,
    TAG_CURRICULUM,
    TAG_ERROR,
    TAG_GIT_COMMIT,
    TAG_OUTPUT_DIR,
    TAG_PARENT,
    TAG_RESUMES,
    TAG_ROLE,
    TAG_SWEEP_DIR,
    artifact_location,
    find_finished_run,
    find_resumable_run,
    find_runs,
    logger_config,
    resolve_tracking_uri,
    ui_command,
)
from fbcl.tracking.tracker import CONFIG_ARTIFACT, Tracker, git_commit, resolve_artifact_uri

__all__ = [
    "CONFIG_ARTIFACT",
    "HASH_EXCLUDE",
    "TAG_COMMAND",
    "TAG_CONFIG_HASH",
    "TAG_CURRICULUM",
    "TAG_ERROR",
    "TAG_GIT_COMMIT",
    "TAG_OUTPUT_DIR",
    "TAG_PARENT",
    "TAG_RESUMES",
    "TAG_ROLE",
    "TAG_SWEEP_DIR",
    "Tracker",
    "artifact_location",
    "config_hash",
    "config_params",
    "find_finished_run",
    "find_resumable_run",
    "find_runs",
    "flatten",
    "git_commit",
    "logger_config",
    "resolve_artifact_uri",
    "resolve_tracking_uri",
    "resolved_container",
    "ui_command",
]
