"""MLflow tracking for every fbcl command: one run per job, sweep parents, resume (docs/tracking.md).

One module per role: ``store`` (where runs live, the tags, finding runs), ``params`` (params and
the config hash), ``provenance`` (the code version), ``naming`` (run names, descriptions),
``hydra_job`` (the Hydra job a run belongs to), ``exits`` (how a run ended, SIGTERM), ``parents``
(a sweep's or pipeline's parent run and its lock), ``tracker`` (a run's lifecycle), ``records``
(params, metrics and artifacts), ``models`` (logged models), ``artifact_uris`` (URIs as local
files), ``server`` (one local MLflow server in front of a SQLite store). The names below are the
package's public ones. Importing this package does not import MLflow; that happens when a run starts.
"""

from fbcl.tracking.artifact_uris import resolve_artifact_uri
from fbcl.tracking.naming import default_run_name, rates_summary, run_description
from fbcl.tracking.params import HASH_EXCLUDE, config_hash, config_params, flatten, resolved_container
from fbcl.tracking.provenance import code_version, git_commit
from fbcl.tracking.records import CONFIG_ARTIFACT
from fbcl.tracking.store import (
    EXPERIMENT_KIND,
    TAG_CODE_VERSION,
    TAG_COMMAND,
    TAG_CONFIG_HASH,
    TAG_CURRICULUM,
    TAG_DESCRIPTION,
    TAG_ERROR,
    TAG_EXPERIMENT_KIND,
    TAG_GIT_COMMIT,
    TAG_JOB,
    TAG_OUTPUT_DIR,
    TAG_PARENT,
    TAG_RESUMES,
    TAG_ROLE,
    TAG_STAGE,
    TAG_SWEEP_DIR,
    artifact_location,
    find_finished_run,
    find_resumable_run,
    find_runs,
    logger_config,
    resolve_tracking_uri,
    ui_command,
)
from fbcl.tracking.tracker import Tracker

__all__ = [
    "CONFIG_ARTIFACT",
    "EXPERIMENT_KIND",
    "HASH_EXCLUDE",
    "TAG_CODE_VERSION",
    "TAG_COMMAND",
    "TAG_CONFIG_HASH",
    "TAG_CURRICULUM",
    "TAG_DESCRIPTION",
    "TAG_ERROR",
    "TAG_EXPERIMENT_KIND",
    "TAG_GIT_COMMIT",
    "TAG_JOB",
    "TAG_OUTPUT_DIR",
    "TAG_PARENT",
    "TAG_RESUMES",
    "TAG_ROLE",
    "TAG_STAGE",
    "TAG_SWEEP_DIR",
    "Tracker",
    "artifact_location",
    "code_version",
    "config_hash",
    "config_params",
    "default_run_name",
    "find_finished_run",
    "find_resumable_run",
    "find_runs",
    "flatten",
    "git_commit",
    "logger_config",
    "rates_summary",
    "resolve_artifact_uri",
    "resolve_tracking_uri",
    "resolved_container",
    "run_description",
    "ui_command",
]
