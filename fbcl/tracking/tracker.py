"""``Tracker``: one MLflow run per job, its lifecycle: start (or reopen) it with fbcl's params and
tags, end it FINISHED, FAILED or KILLED, and say how to look at it.

    with Tracker(cfg, command="train") as tracker:
        tracker.log_metrics({"train/loss": 0.3}, step=frames)
        tracker.append_jsonl(decision, "curriculum/decisions.jsonl")

What a run records is fbcl.tracking.records', its name fbcl.tracking.naming's, a sweep's parent
fbcl.tracking.parents'. The contract (URIs, tags, metric keys, artifacts) is in docs/tracking.md.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from fbcl.errors import ConfigError
from fbcl.tracking.exits import exit_status, take_sigterm
from fbcl.tracking.hydra_job import HydraJob, hydra_job
from fbcl.tracking.naming import default_run_name, pending_description
from fbcl.tracking.params import hash_of, params_of, resolved_container
from fbcl.tracking.parents import SWEEP_ROLE, sweep_parent, update_sweep_parent
from fbcl.tracking.provenance import code_version, git_commit
from fbcl.tracking.records import RunRecords
from fbcl.tracking.store import (
    MAX_TAG,
    TAG_CODE_VERSION,
    TAG_COMMAND,
    TAG_CONFIG_HASH,
    TAG_CURRICULUM,
    TAG_DESCRIPTION,
    TAG_ERROR,
    TAG_GIT_COMMIT,
    TAG_JOB,
    TAG_OUTPUT_DIR,
    TAG_PARENT,
    TAG_RESUMES,
    TAG_ROLE,
    TAG_RUN_NAME,
    TAG_STAGE,
    TAG_SWEEP_DIR,
    artifact_location,
    client_for,
    ensure_experiment,
    logger_config,
    resolve_tracking_uri,
    search,
    ui_command,
)

if TYPE_CHECKING:
    from mlflow import MlflowClient

log = logging.getLogger(__name__)

HYDRA_ARTIFACTS = "hydra"  # the job's .hydra/ folder (config, hydra config, overrides)


class Tracker(RunRecords):
    """One MLflow run for one job of ``command`` (train, validate, ...), as a context manager.

    On entry: find or create the experiment, start (or with ``resume`` reopen) the run, log the
    config's params, tags and ``config/resolved.yaml``. On exit: end it FINISHED, FAILED (an
    exception, which propagates) or KILLED (Ctrl-C, SIGTERM), log and return the `mlflow ui` line.
    With ``logger.enabled=false`` every method is a no-op (``append_jsonl`` still writes its
    local file) and ``run_id`` is None.
    """

    def __init__(
        self,
        cfg: Any,
        command: str,
        *,
        resume: bool | None = None,
        parent_run_id: str | None = None,
        run_name: str | None = None,
        output_dir: str | Path | None = None,
        tags: Mapping[str, Any] | None = None,
        verb: str | None = None,
    ) -> None:
        if not command or not isinstance(command, str):
            raise ConfigError(f"Tracker: command must be a non-empty string, got {command!r}")
        self.cfg = cfg
        self.command = command
        self.settings = logger_config(cfg)
        self.enabled = bool(self.settings.enabled)
        cfg_resume = cfg.get("resume", False) if cfg is not None and hasattr(cfg, "get") else False
        self.resume = bool(cfg_resume if resume is None else resume)
        self.parent_run_id = parent_run_id or self.settings.parent_run_id or None
        # resolved now, so a config that cannot be tracked fails before any run exists
        self._container = resolved_container(cfg)
        self.config_hash = hash_of(self._container)
        self.params = params_of(self._container, int(self.settings.max_param_list))
        self._extra_tags = {str(k): str(v) for k, v in (tags or {}).items()}
        self._run_name = run_name or self.settings.run_name or None
        self._verb = verb  # a subcommand (fbcl report table4): said after the command in the default name
        self._output_dir = Path(output_dir) if output_dir is not None else None

        self.run_id: str | None = None
        self.experiment_id: str | None = None
        self.tracking_uri: str | None = None
        self.artifact_uri: str | None = None
        self.run_name: str | None = None
        self.local_dir: Path | None = None
        self.resumed = False  # True when an earlier run was reopened: the caller restores its state
        self.status: str | None = None  # the final status once ended
        self.ui_command: str | None = None  # the "how to look at it" line once ended
        self._client: MlflowClient | None = None
        self._sweep_parent: str | None = None
        self._logged_params: dict[str, str] = {}
        self._jsonl_ready: set[str] = set()
        self._give_back_sigterm: Callable[[], None] | None = None
        self._description: str | None = None  # set_description's text
        self._pending_description: str | None = None  # run_description's, taken at start
        self._state = "new"

    # -- lifecycle ------------------------------------------------------------------------------

    def __enter__(self) -> Tracker:
        return self.start()

    def __exit__(self, exc_type: Any, exc: BaseException | None, tb: Any) -> Literal[False]:
        status, error = exit_status(exc)
        try:
            self.end(status, error=error)
        except Exception:
            if exc is None:
                raise
            # never hide the exception that ended the block behind a tracking error
            log.exception("could not end MLflow run %s", self.run_id)
        return False

    def start(self) -> Tracker:
        if self._state != "new":
            raise RuntimeError("Tracker.start: a Tracker runs once; make a new one for the next job")
        self._state = "running"
        self._pending_description = pending_description()
        job = hydra_job()
        self.run_name = self._run_name or default_run_name(
            self.command, self._container, job.overrides if job else (), self._verb
        )
        if not self.enabled:
            self.local_dir = self._local_dir(job, f"untracked-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}")
            log.info("MLflow tracking is off (logger.enabled=false): nothing is recorded")
            return self

        import mlflow

        try:
            uri = resolve_tracking_uri(self.settings)
            client = client_for(uri)
            exp_id = ensure_experiment(client, self.settings.experiment, artifact_location(uri, self.settings))
            self.tracking_uri, self._client, self.experiment_id = uri, client, exp_id
            mlflow.set_tracking_uri(uri)  # the fluent API (and any third-party logger) sees this store
            run_id = self._run_to_reopen(client, exp_id)
        except BaseException:
            self._state = "ended"  # no run was started: nothing to end
            raise
        tags = self._tags(job)
        parent = self.parent_run_id
        stale = False  # a reopened run's description says how its last launch ended
        nested = mlflow.active_run() is not None  # e.g. a pipeline run active in this process
        if run_id is not None:
            old = client.get_run(run_id)
            tags[TAG_RESUMES] = str(int(old.data.tags.get(TAG_RESUMES, "0") or 0) + 1)
            tags.pop(TAG_RUN_NAME, None)
            if parent is None:  # keep the parent it had (its original sweep or pipeline)
                parent = old.data.tags.get(TAG_PARENT)
            if parent is not None:
                tags[TAG_PARENT] = parent
            active = mlflow.start_run(run_id=run_id, nested=nested, tags=tags)
            self._logged_params = dict(old.data.params)
            self.resumed = True
            stale = old.data.tags.get(TAG_DESCRIPTION, "").startswith(("FAILED: ", "KILLED: "))
        else:
            if parent is None and job is not None and job.multirun and job.sweep_dir:
                parent = sweep_parent(client, exp_id, job.sweep_dir, self.command)
            if parent is not None:
                tags[TAG_PARENT] = parent
            active = mlflow.start_run(experiment_id=exp_id, run_name=self.run_name, tags=tags, nested=nested)
        self.run_id = active.info.run_id
        self.artifact_uri = active.info.artifact_uri
        try:
            if self.resumed and stale:
                client.delete_tag(self.run_id, TAG_DESCRIPTION)  # how the last launch ended: no longer so
            if parent is not None:
                # fluent start_run nests under whatever run is active; the asked-for parent wins
                client.set_tag(self.run_id, TAG_PARENT, parent)
                if client.get_run(parent).data.tags.get(TAG_ROLE) == SWEEP_ROLE:
                    self._sweep_parent = parent
                    client.update_run(parent, status="RUNNING")
            self.local_dir = self._local_dir(job, self.run_id)
            self.log_params(self.params)
            self.log_config()
            if job is not None and job.output_dir and job.hydra_subdir:
                hydra_dir = Path(job.output_dir) / job.hydra_subdir
                if hydra_dir.is_dir():
                    client.log_artifacts(self.run_id, str(hydra_dir), HYDRA_ARTIFACTS)
            if self.settings.handle_sigterm:
                self._give_back_sigterm = take_sigterm()
        except BaseException as exc:
            self.end(*exit_status(exc))
            raise
        log.info(
            "MLflow run %r (%s) %s in experiment %r at %s",
            self.run_name,
            self.run_id,
            "reopened" if self.resumed else "started",
            self.settings.experiment,
            uri,
        )
        return self

    def end(self, status: str = "FINISHED", error: str | None = None) -> str:
        """End the run with ``status`` (FINISHED, FAILED, KILLED); log and return the UI line."""
        if self._state == "ended":
            return self.ui_command or ""
        if self._state == "new":
            raise RuntimeError("Tracker.end: the run was never started")
        self._state = "ended"
        self.status = status
        if self._give_back_sigterm is not None:
            self._give_back_sigterm()
            self._give_back_sigterm = None
        if not self.enabled:
            self.ui_command = "MLflow tracking was off (logger.enabled=false): nothing was recorded"
            log.info("%s", self.ui_command)
            return self.ui_command
        import mlflow

        from fbcl.tracking.server import served_store

        client = self._client
        assert client is not None and self.run_id is not None
        sweep_status: str | None = None  # the sweep parent's, once no job of it runs
        try:
            if error:
                client.set_tag(self.run_id, TAG_ERROR, error[:MAX_TAG])
            if status != "FINISHED":
                # the runs table says how it ended without opening the run
                ended = f"{status}: {error or 'interrupted'}" + (f"; {self._description}" if self._description else "")
                client.set_tag(self.run_id, TAG_DESCRIPTION, ended[:MAX_TAG])
            elif self._description is None and self._pending_description:
                client.set_tag(self.run_id, TAG_DESCRIPTION, self._pending_description[:MAX_TAG])
            if self._on_fluent_stack(mlflow):
                # runs a caller started inside ours and left open end with it
                while (active := mlflow.active_run()) is not None and active.info.run_id != self.run_id:
                    mlflow.end_run(status)
                mlflow.end_run(status)
            else:  # someone ended or replaced our fluent run: end it without touching theirs
                client.set_terminated(self.run_id, status)
            if self._sweep_parent is not None:
                sweep_status = update_sweep_parent(client, self.experiment_id or "0", self._sweep_parent)
        finally:
            # a sweep's local server stops with the sweep: name the store behind it instead
            store = served_store(self.tracking_uri) or self.tracking_uri or ""
            experiment = f"(experiment {self.settings.experiment!r})"
            self.ui_command = f"MLflow run {self.run_id} {status} {experiment}: " + ui_command(
                store, self.experiment_id, self.run_id
            )
            log.info("%s", self.ui_command)
            if sweep_status is not None:  # the sweep's runs table, as the last line of its last job
                runs = ui_command(store, self.experiment_id)
                log.info("MLflow sweep run %s %s %s, its runs: %s", self._sweep_parent, sweep_status, experiment, runs)
        return self.ui_command

    # -- what the run says and holds, beyond its records (fbcl.tracking.records) ------------------

    def set_description(self, text: str) -> None:
        """The run's description (MLflow's ``mlflow.note.content``, shown in the UI's runs table and
        on the run's page): what it did and found, so the table reads without opening a run.
        A later call replaces it; a run that ends FAILED or KILLED gets the status in front."""
        self._description = str(text)
        if not self.enabled:
            return
        client, run_id = self._require()
        client.set_tag(run_id, TAG_DESCRIPTION, self._description[:MAX_TAG])

    def log_model(self, module: Any, input_example: Any, *, name: str = "model", step: int = 0) -> str | None:
        """Log a torch ``module`` as an MLflow PyTorch model of this run: it is listed under the
        run's "Logged models", can be registered, and ``mlflow.pytorch.load_model(uri)`` loads it.

        ``input_example``: a float32 batch the module takes (a real one: it is stored with the
        model); the signature is inferred from it and the module's output. Metrics this run logged
        at ``step`` are linked to the model. Saved as a torch.export graph ("pt2"), which loads
        without fbcl's code and without unpickling. Returns the model's URI (``models:/m-...``),
        or None when tracking is off or ``logger.log_model=false``.
        """
        if not self.enabled or not self.settings.log_model:
            return None
        _, run_id = self._require()
        from fbcl.tracking.models import log_torch_model

        assert self.tracking_uri is not None  # set when the run started
        return log_torch_model(self.tracking_uri, run_id, module, input_example, name=name, step=step)

    # -- internals --------------------------------------------------------------------------------

    def _on_fluent_stack(self, mlflow: Any) -> bool:
        stack = getattr(mlflow.tracking.fluent, "_active_run_stack", None)  # private: checked, with a fallback
        if stack is not None:
            try:
                return any(r.info.run_id == self.run_id for r in stack.get())
            except Exception:
                pass
        active = mlflow.active_run()
        return active is not None and active.info.run_id == self.run_id

    def _local_dir(self, job: HydraJob | None, label: str) -> Path:
        """Where local copies (``append_jsonl``) live: ``output_dir=``, the Hydra job's output dir,
        else ``outputs/tracker/<run_id>`` under the current directory."""
        if self._output_dir is not None:
            return self._output_dir
        if job is not None and job.output_dir:
            return Path(job.output_dir)
        return Path.cwd() / "outputs" / "tracker" / label

    def _run_to_reopen(self, client: MlflowClient, exp_id: str) -> str | None:
        if self.resume:
            runs = search(
                client,
                exp_id,
                {TAG_CONFIG_HASH: self.config_hash, TAG_COMMAND: self.command},
                exclude_statuses=("FINISHED",),
                max_results=1,
            )
            if runs:
                log.info(
                    "resume=true: reopening %s run %s (status %s, config hash %s)",
                    self.command,
                    runs[0].info.run_id,
                    runs[0].info.status,
                    self.config_hash,
                )
                return runs[0].info.run_id
            log.info(
                "resume=true: no unfinished %s run with config hash %s in experiment %r; starting a new run",
                self.command,
                self.config_hash,
                self.settings.experiment,
            )
            return None
        env_run = os.environ.pop("MLFLOW_RUN_ID", None)
        if env_run:  # MLflow's own convention (used once, as MLflow does); start_run would take it anyway
            log.info("MLFLOW_RUN_ID is set: continuing run %s", env_run)
            return env_run
        return None

    def _tags(self, job: HydraJob | None) -> dict[str, str]:
        tags = {
            TAG_COMMAND: self.command,
            TAG_GIT_COMMIT: git_commit(),
            TAG_CODE_VERSION: code_version(),
            TAG_OUTPUT_DIR: str(job.output_dir) if job and job.output_dir else str(Path.cwd()),
            TAG_CONFIG_HASH: self.config_hash,
            TAG_RUN_NAME: self.run_name or self.command,
        }
        curriculum = self._container.get("curriculum")
        if isinstance(curriculum, Mapping) and curriculum.get("kind") is not None:
            tags[TAG_CURRICULUM] = str(curriculum["kind"])
        if job is not None and job.multirun and job.sweep_dir:
            tags[TAG_SWEEP_DIR] = job.sweep_dir
        for tag, value in ((TAG_STAGE, self.settings.stage), (TAG_JOB, self.settings.job)):
            if value is not None:
                tags[tag] = str(value)
        tags.update(self._extra_tags)
        return tags
