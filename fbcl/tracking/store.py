"""Where runs live: the tracking URI, the experiment, and finding earlier runs by their tags.

MLflow is imported inside the functions: it takes seconds to import and most commands' startup
(``--help``, config errors) should not pay for it.
"""

from __future__ import annotations

import logging
import os
import shlex
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any
from urllib.parse import urlparse

from omegaconf import DictConfig, OmegaConf

from fbcl.config.tracking import LoggerConfig
from fbcl.errors import ConfigError

if TYPE_CHECKING:
    from mlflow import MlflowClient
    from mlflow.entities import Run

log = logging.getLogger(__name__)

ENV_TRACKING_URI = "MLFLOW_TRACKING_URI"
DEFAULT_STORE = Path("outputs") / "mlflow.db"  # relative to the current working directory
DEFAULT_ARTIFACTS = "mlartifacts"  # beside a SQLite store

# Tags fbcl sets on every run (docs/tracking.md)
TAG_COMMAND = "fbcl.command"
TAG_CURRICULUM = "fbcl.curriculum"
TAG_GIT_COMMIT = "fbcl.git_commit"
TAG_CODE_VERSION = "fbcl.code_version"  # sha256 of the fbcl package's .py and conf/'s .yaml (code_version())
TAG_STAGE = "fbcl.stage"  # logger.stage: the pipeline stage
TAG_JOB = "fbcl.job"  # logger.job: the job's sweep values within its stage
TAG_OUTPUT_DIR = "fbcl.hydra_output_dir"
TAG_CONFIG_HASH = "fbcl.config_hash"
TAG_SWEEP_DIR = "fbcl.sweep_dir"
TAG_ROLE = "fbcl.role"  # "sweep" on a multirun's parent run
TAG_RESUMES = "fbcl.resumes"  # how many times the run was reopened
TAG_ERROR = "fbcl.error"  # the exception that ended a FAILED run
TAG_PARENT = "mlflow.parentRunId"
TAG_RUN_NAME = "mlflow.runName"
TAG_DESCRIPTION = "mlflow.note.content"  # what the MLflow UI shows as the run's description
MAX_TAG = 5000  # characters of a tag value fbcl writes (MLflow's limit is 8000)

# On the experiment: MLflow 3's UI opens an experiment of this kind on its runs, not on GenAI onboarding
TAG_EXPERIMENT_KIND = "mlflow.experimentKind"
EXPERIMENT_KIND = "custom_model_development"

TERMINAL = ("FINISHED", "FAILED", "KILLED")


def logger_config(cfg: Any = None) -> LoggerConfig:
    """The ``logger`` settings of a full config (or a logger node, or None), checked and defaulted.

    A config without a ``logger`` node gets LoggerConfig's defaults, so tests and notebooks can
    track runs before conf/config.yaml names a logger.
    """
    if isinstance(cfg, LoggerConfig):
        return cfg
    node: Any = None
    if cfg is not None:
        node = cfg.get("logger") if isinstance(cfg, (DictConfig, Mapping)) else None
    if node is None:
        return LoggerConfig()
    if isinstance(node, LoggerConfig):
        return node
    try:
        merged = OmegaConf.merge(OmegaConf.structured(LoggerConfig), node)
        typed = OmegaConf.to_object(merged)
    except Exception as exc:  # unknown key or wrong type: OmegaConf's first line names it
        raise ConfigError(f"logger: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    assert isinstance(typed, LoggerConfig)  # merged onto the LoggerConfig schema
    return typed


def _sqlite_path(uri: str) -> Path | None:
    if not uri.startswith("sqlite:///"):
        return None
    return Path(uri[len("sqlite:///") :])


def _sqlite_uri(path: Path) -> str:
    return "sqlite:///" + str(path.expanduser().resolve())


def resolve_tracking_uri(cfg: Any = None) -> str:
    """``logger.tracking_uri``, else ``$MLFLOW_TRACKING_URI``, else ``sqlite:///<cwd>/outputs/mlflow.db``.

    SQLite paths come back absolute, so the run, its `mlflow ui` line and any subprocess agree on
    one file whatever their working directory.
    """
    lc = logger_config(cfg)
    if lc.tracking_uri not in (None, ""):
        uri, key = str(lc.tracking_uri), "logger.tracking_uri"
    elif os.environ.get(ENV_TRACKING_URI):
        uri, key = os.environ[ENV_TRACKING_URI], ENV_TRACKING_URI
    else:
        return _sqlite_uri(Path.cwd() / DEFAULT_STORE)
    sqlite = _sqlite_path(uri)
    if sqlite is not None:
        return _sqlite_uri(sqlite)
    scheme = urlparse(uri).scheme
    if scheme in ("", "file"):
        if uri.endswith(".db") and scheme == "":
            return _sqlite_uri(Path(uri))  # a bare path to a SQLite file
        raise ConfigError(
            f"{key}: {uri!r} is a file store directory, which current MLflow refuses; "
            f"use a SQLite file (sqlite:///path/to/mlflow.db) or a server (http://host:5000)"
        )
    return uri


def artifact_location(uri: str, cfg: Any = None) -> str | None:
    """Artifact root for a new experiment: ``logger.artifact_location``, else mlartifacts/ beside
    a SQLite file (never MLflow's relative ./mlruns), else None (a server decides)."""
    lc = logger_config(cfg)
    if lc.artifact_location not in (None, ""):
        loc = str(lc.artifact_location)
        return str(Path(loc).expanduser().resolve()) if urlparse(loc).scheme in ("",) else loc
    sqlite = _sqlite_path(uri)
    if sqlite is not None:
        return str(sqlite.parent / DEFAULT_ARTIFACTS)
    return None


def client_for(uri: str) -> MlflowClient:
    from mlflow import MlflowClient

    sqlite = _sqlite_path(uri)
    if sqlite is not None:
        sqlite.parent.mkdir(parents=True, exist_ok=True)
    return MlflowClient(tracking_uri=uri)


def ensure_experiment(client: MlflowClient, name: str, location: str | None) -> str:
    """The id of experiment ``name``, created with ``location`` as its artifact root if missing.

    The experiment is tagged ``mlflow.experimentKind=custom_model_development`` (training runs, so
    the UI opens on its runs table): when created, and when an existing one has no kind yet.
    """
    from mlflow.exceptions import MlflowException

    exp = client.get_experiment_by_name(name)
    if exp is None:
        try:
            return client.create_experiment(
                name, artifact_location=location, tags={TAG_EXPERIMENT_KIND: EXPERIMENT_KIND}
            )
        except MlflowException:  # another process created it first
            exp = client.get_experiment_by_name(name)
            if exp is None:
                raise
    if exp.lifecycle_stage == "deleted":
        raise ConfigError(
            f"logger.experiment: experiment {name!r} is deleted in the MLflow store; "
            f"restore it (mlflow experiments restore --experiment-id {exp.experiment_id}) "
            f"or choose another name"
        )
    if TAG_EXPERIMENT_KIND not in exp.tags:  # made before fbcl tagged its experiments, or by someone else
        client.set_experiment_tag(exp.experiment_id, TAG_EXPERIMENT_KIND, EXPERIMENT_KIND)
    return exp.experiment_id


def _quote(value: str) -> str:
    return "'" + value.replace("\\", "\\\\").replace("'", "\\'") + "'"


def tag_filter(tags: Mapping[str, str]) -> str:
    return " and ".join(f"tags.`{k}` = {_quote(str(v))}" for k, v in tags.items())


@dataclass
class _Store:
    uri: str
    client: MlflowClient
    experiment_id: str


def _existing_store(cfg: Any) -> _Store | None:
    """The store and experiment if they already exist (searching must not create a database)."""
    lc = logger_config(cfg)
    if not lc.enabled:
        return None
    uri = resolve_tracking_uri(lc)
    sqlite = _sqlite_path(uri)
    if sqlite is not None and not sqlite.is_file():
        return None
    client = client_for(uri)
    exp = client.get_experiment_by_name(lc.experiment)
    if exp is None or exp.lifecycle_stage == "deleted":
        return None
    return _Store(uri, client, exp.experiment_id)


def search(
    client: MlflowClient,
    experiment_id: str,
    tags: Mapping[str, str],
    statuses: Iterable[str] | None = None,
    exclude_statuses: Iterable[str] = (),
    max_results: int = 100,
    oldest_first: bool = False,
) -> list[Run]:
    parts = [tag_filter(tags)] if tags else []
    parts += [f"attributes.status != '{s}'" for s in exclude_statuses]
    runs: list[Run] = client.search_runs(  # a PagedList (a list); filtered to a plain one below
        [experiment_id],
        filter_string=" and ".join(parts),
        order_by=[f"attributes.start_time {'ASC' if oldest_first else 'DESC'}"],
        max_results=max_results,
    )
    if statuses is not None:
        wanted = set(statuses)
        runs = [r for r in runs if r.info.status in wanted]
    return list(runs)


def find_runs(
    config_hash: str | None = None,
    command: str | None = None,
    *,
    cfg: Any = None,
    statuses: Iterable[str] | None = None,
    max_results: int = 100,
) -> list[Run]:
    """Runs of the configured experiment with that config hash and command, newest first."""
    store = _existing_store(cfg)
    if store is None:
        return []
    tags = {}
    if config_hash is not None:
        tags[TAG_CONFIG_HASH] = config_hash
    if command is not None:
        tags[TAG_COMMAND] = command
    return search(store.client, store.experiment_id, tags, statuses=statuses, max_results=max_results)


def find_resumable_run(config_hash: str, command: str, cfg: Any = None) -> str | None:
    """The newest run with this config hash and command that did not finish (FAILED, KILLED, or
    RUNNING after a hard kill), or None. Deleted runs never count."""
    store = _existing_store(cfg)
    if store is None:
        return None
    runs = search(
        store.client,
        store.experiment_id,
        {TAG_CONFIG_HASH: config_hash, TAG_COMMAND: command},
        exclude_statuses=("FINISHED",),
        max_results=1,
    )
    return runs[0].info.run_id if runs else None


def find_finished_run(config_hash: str, command: str, cfg: Any = None, code_version: str | None = None) -> str | None:
    """The newest FINISHED run with this config hash and command (a pipeline stage already done),
    or None. With ``code_version``, only runs tagged with that ``fbcl.code_version`` count: a
    result of other code is not "done" for this code. Deleted runs never count."""
    store = _existing_store(cfg)
    if store is None:
        return None
    tags = {TAG_CONFIG_HASH: config_hash, TAG_COMMAND: command}
    if code_version is not None:
        tags[TAG_CODE_VERSION] = code_version
    # the status in the filter (not after it), so one result is enough however many others exist
    unfinished = ("RUNNING", "SCHEDULED", "FAILED", "KILLED")
    runs = search(store.client, store.experiment_id, tags, exclude_statuses=unfinished, max_results=1)
    return runs[0].info.run_id if runs else None


def ui_command(uri: str, experiment_id: str | None = None, run_id: str | None = None) -> str:
    """How to look at a run, or with no ``run_id`` the experiment's runs table (a sweep's, a
    pipeline's jobs): the `mlflow ui` command for a database store, the URL for a server."""
    where = ""
    if experiment_id is not None:
        where = f"#/experiments/{experiment_id}/runs" + (f"/{run_id}" if run_id else "")
    if urlparse(uri).scheme in ("http", "https"):
        return f"open {uri.rstrip('/')}/{where}"
    url = f"http://127.0.0.1:5000/{where}"
    return f"mlflow ui --backend-store-uri {shlex.quote(uri)}  (then open {url})"
