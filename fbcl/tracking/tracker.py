"""``Tracker``: one MLflow run per job, with fbcl's params, tags, sweep parents and resume.

    with Tracker(cfg, command="train") as tracker:
        tracker.log_metrics({"train/loss": 0.3}, step=frames)
        tracker.append_jsonl(decision, "curriculum/decisions.jsonl")

The contract (URIs, tags, metric keys, artifacts) is in docs/tracking.md.
"""

from __future__ import annotations

import contextlib
import contextvars
import copy
import functools
import hashlib
import json
import logging
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal
from urllib.parse import urlparse
from urllib.request import url2pathname

from omegaconf import OmegaConf

from fbcl.config.obstacles import is_layout_file
from fbcl.errors import ConfigError
from fbcl.tracking.params import MAX_PARAM_VALUE, _plain, hash_of, params_of, resolved_container
from fbcl.tracking.store import (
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

CONFIG_ARTIFACT = "config/resolved.yaml"
HYDRA_ARTIFACTS = "hydra"  # the job's .hydra/ folder (config, hydra config, overrides)
_SIGTERM_EXIT = 128 + int(signal.SIGTERM)  # the shell's exit code for a process ended by SIGTERM
_MAX_TAG = 5000
_MAX_RUN_NAME = 200
_REPO = Path(__file__).resolve().parents[2]  # the fbcl checkout, when run from one

# set by ``run_description``; a Tracker started inside that block takes it
_PENDING_DESCRIPTION: contextvars.ContextVar[str | None] = contextvars.ContextVar("fbcl_description", default=None)


@functools.lru_cache(maxsize=1)
def git_commit() -> str:
    """HEAD of the fbcl checkout this code runs from, or "unknown" (an installed wheel, no git)."""
    try:
        top = subprocess.run(
            ["git", "-C", str(_REPO), "rev-parse", "--show-toplevel", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    lines = top.stdout.split()
    # only fbcl's own checkout counts, not some repository that happens to contain site-packages
    if top.returncode != 0 or len(lines) != 2 or Path(lines[0]).resolve() != _REPO:
        return "unknown"
    return lines[1]


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """The code this process runs: the commit of the fbcl checkout, plus ``+dirty.<12 hex>`` when
    the working tree differs from it, else "unknown" (no checkout, or git fails).

    The hex digits are the SHA-256 of ``git diff HEAD --binary`` and of each untracked, not
    ignored file's name and contents, so two dirty trees share a version only if their code is
    the same. Taken once per process (the code a process imported does not change under it).
    """
    commit = git_commit()
    if commit == "unknown":
        return commit

    def git(*args: str) -> bytes:
        # no optional locks: reading the tree must never rewrite the index under other users
        done = subprocess.run(
            ["git", "--no-optional-locks", "-C", str(_REPO), *args], capture_output=True, timeout=60, check=True
        )
        return done.stdout

    try:
        diff = git("diff", "HEAD", "--binary", "--no-color", "--no-ext-diff")
        listed = git("ls-files", "--others", "--exclude-standard", "-z")
        untracked = sorted(name for name in listed.split(b"\0") if name)
    except (OSError, subprocess.SubprocessError) as exc:
        log.warning("code version unknown: git failed in %s (%s)", _REPO, exc)
        return "unknown"
    if not diff and not untracked:
        return commit
    digest = hashlib.sha256(diff)
    for name in untracked:
        digest.update(b"\0" + name + b"\0")
        path = _REPO / os.fsdecode(name)
        try:
            if path.is_symlink():
                digest.update(os.fsencode(os.readlink(path)))
            elif path.is_file():
                with open(path, "rb") as fh:
                    for chunk in iter(lambda: fh.read(1 << 20), b""):
                        digest.update(chunk)
        except OSError:  # removed or unreadable since git listed it: its name still counts
            pass
    return f"{commit}+dirty.{digest.hexdigest()[:12]}"


def rates_summary(rates: Mapping[str, float], mean: float | None = None) -> str:
    """``V1 1.000 V2 0.998 mean 0.999``: success rate per layout, then their mean (for descriptions)."""
    text = " ".join(f"{name} {float(rate):.3f}" for name, rate in rates.items())
    return text if mean is None else f"{text} mean {float(mean):.3f}"


@contextlib.contextmanager
def run_description(text: str) -> Iterator[None]:
    """A Tracker started inside this block that ends FINISHED gets ``text`` as its description,
    unless it sets its own (``Tracker.set_description``): for a caller that can sum a run up but
    does not hold its Tracker."""
    token = _PENDING_DESCRIPTION.set(str(text))
    try:
        yield
    finally:
        _PENDING_DESCRIPTION.reset(token)


@dataclass
class HydraJob:
    """What fbcl needs from HydraConfig, when a Hydra app is running."""

    multirun: bool
    output_dir: str | None
    sweep_dir: str | None
    overrides: list[str] = field(default_factory=list)
    hydra_subdir: str | None = None


def hydra_job() -> HydraJob | None:
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        if not HydraConfig.initialized():
            return None
        hc = HydraConfig.get()
        multirun = hc.mode == RunMode.MULTIRUN
        cwd = Path(hc.runtime.cwd) if hc.runtime.cwd else Path.cwd()
        # the sweep dir is relative to where the sweep was launched (not a job's cwd if chdir=true)
        sweep_dir = str((cwd / str(hc.sweep.dir)).resolve()) if multirun else None
        return HydraJob(
            multirun=multirun,
            output_dir=hc.runtime.output_dir,
            sweep_dir=sweep_dir,
            overrides=list(hc.overrides.task or []),
            hydra_subdir=hc.output_subdir,
        )
    except Exception as exc:  # a half-set HydraConfig (compose API): run as outside Hydra
        log.debug("HydraConfig unusable for tracking: %s", exc)
        return None


# Override keys the default run name leaves out: they do not change what a run computes
_NAME_SKIP = ("resume", "out", "logger", "hydra")


def _dig(container: Mapping[str, Any], dotted: str) -> Any:
    node: Any = container
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _layout_label(ref: Any) -> str:
    """A layout reference as its canonical name: ``t2`` -> ``T2``, a file by its stem."""
    text = str(ref)
    return Path(text).stem if is_layout_file(text) else text.upper()


def _obstacles_label(container: Mapping[str, Any]) -> str | None:
    if _dig(container, "obstacles.file"):
        return Path(str(_dig(container, "obstacles.file"))).stem
    name = _dig(container, "obstacles.name")
    return None if name in (None, "", "???") else str(name)


def _number(value: Any) -> str:
    return format(value, "g") if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)


def default_run_name(
    command: str, container: Mapping[str, Any], overrides: Sequence[str] = (), verb: str | None = None
) -> str:
    """What ran, from the resolved config, then the job's other command-line overrides.

    ``train feedback seed=0 p=0.99``, ``train single T2 seed=1 p=0.99``, ``validate apf paper``,
    ``validate checkpoint paper``, ``rollout apf V3``, ``report table4`` (the verb), each followed
    by the overrides the name does not already say (``experiment=smoke``; ``resume``, ``out``,
    ``logger.*`` and ``hydra.*`` left out). At most 200 characters.
    """
    parts = [command] + ([verb] if verb else [])
    said: set[str] = set()  # override keys the parts already say
    if command == "train":
        kind = _dig(container, "curriculum.kind")
        if kind is not None:
            parts.append(str(kind))
            said |= {"curriculum", "curriculum.kind"}
        if kind == "single":
            layouts = _dig(container, "curriculum.layouts") or []
            label = _layout_label(layouts[0]) if layouts else _obstacles_label(container)
            if label:
                parts.append(label)
                said |= {"curriculum.layouts", "obstacles", "obstacles.name", "obstacles.file"}
        if _dig(container, "seed") is not None:
            parts.append(f"seed={_number(_dig(container, 'seed'))}")
            said.add("seed")
        p = _dig(container, "curriculum.p_success")
        if p is not None:
            parts.append(f"p={_number(p)}")
            said.add("curriculum.p_success")
            if _dig(container, "validation.p_success") == p:  # the curriculum's p interpolates it
                said.add("validation.p_success")
    elif command in ("validate", "rollout"):
        scripted = command == "rollout" and _dig(container, "rollout.actions") is not None
        kind = "scripted" if scripted else _dig(container, "policy.kind")
        if kind is not None:
            parts.append(str(kind))
            said |= {"policy", "policy.kind"}
        if command == "validate":
            suite = _dig(container, "validation.name")
            if suite:
                parts.append(str(suite))
                said |= {"validation", "validation.name"}
        elif (label := _obstacles_label(container)) is not None:
            parts.append(label)
            said |= {"obstacles", "obstacles.name", "obstacles.file"}
    for override in overrides:
        key = override.lstrip("+~").split("=", 1)[0].split("@", 1)[0]
        if key in said or any(key == skip or key.startswith((skip + ".", skip + "/")) for skip in _NAME_SKIP):
            continue
        parts.append(override)
    return " ".join(parts)[:_MAX_RUN_NAME]


def exit_status(exc: BaseException | None) -> tuple[str, str | None]:
    if exc is None:
        return "FINISHED", None
    if isinstance(exc, KeyboardInterrupt):
        return "KILLED", "KeyboardInterrupt"
    if isinstance(exc, SystemExit):
        if exc.code in (0, None):
            return "FINISHED", None
        if exc.code == _SIGTERM_EXIT:
            return "KILLED", "SIGTERM"
        return "FAILED", f"SystemExit({exc.code!r})"
    return "FAILED", f"{type(exc).__name__}: {exc}"


def raise_on_sigterm(signum: int, frame: Any) -> None:
    # unwinds through the `with` block so the run ends KILLED and nothing logged is lost
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def _sweep_lock(sweep_dir: Path) -> Iterator[None]:
    """An exclusive lock shared by the jobs of one sweep (``fcntl.flock`` on a file in its folder);
    a no-op where the platform has no ``fcntl``."""
    try:
        import fcntl
    except ImportError:  # not POSIX: the oldest-parent rule alone settles a race
        yield
        return
    sweep_dir.mkdir(parents=True, exist_ok=True)
    with open(sweep_dir / ".fbcl_sweep_parent.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


class Tracker:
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
        self._prev_sigterm: Any = None
        self._sigterm_installed = False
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
        self._pending_description = _PENDING_DESCRIPTION.get()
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
                parent = self._sweep_parent_id(client, exp_id, job.sweep_dir)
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
                if client.get_run(parent).data.tags.get(TAG_ROLE) == "sweep":
                    self._sweep_parent = parent
                    client.update_run(parent, status="RUNNING")
            self.local_dir = self._local_dir(job, self.run_id)
            self.log_params(self.params)
            self.log_config()
            if job is not None and job.output_dir and job.hydra_subdir:
                hydra_dir = Path(job.output_dir) / job.hydra_subdir
                if hydra_dir.is_dir():
                    client.log_artifacts(self.run_id, str(hydra_dir), HYDRA_ARTIFACTS)
            self._install_sigterm()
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
        self._restore_sigterm()
        if not self.enabled:
            self.ui_command = "MLflow tracking was off (logger.enabled=false): nothing was recorded"
            log.info("%s", self.ui_command)
            return self.ui_command
        import mlflow

        from fbcl.tracking.server import served_store

        client = self._client
        assert client is not None and self.run_id is not None
        try:
            if error:
                client.set_tag(self.run_id, TAG_ERROR, error[:_MAX_TAG])
            if status != "FINISHED":
                # the runs table says how it ended without opening the run
                ended = f"{status}: {error or 'interrupted'}" + (f"; {self._description}" if self._description else "")
                client.set_tag(self.run_id, TAG_DESCRIPTION, ended[:_MAX_TAG])
            elif self._description is None and self._pending_description:
                client.set_tag(self.run_id, TAG_DESCRIPTION, self._pending_description[:_MAX_TAG])
            if self._on_fluent_stack(mlflow):
                # runs a caller started inside ours and left open end with it
                while (active := mlflow.active_run()) is not None and active.info.run_id != self.run_id:
                    mlflow.end_run(status)
                mlflow.end_run(status)
            else:  # someone ended or replaced our fluent run: end it without touching theirs
                client.set_terminated(self.run_id, status)
            if self._sweep_parent is not None:
                self._update_sweep_parent(client)
        finally:
            self.ui_command = (
                f"MLflow run {self.run_id} {status} (experiment {self.settings.experiment!r}): "
                # a sweep's local server stops with the sweep: name the store behind it instead
                + ui_command(
                    served_store(self.tracking_uri) or self.tracking_uri or "", self.experiment_id, self.run_id
                )
            )
            log.info("%s", self.ui_command)
        return self.ui_command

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

    def _sweep_parent_id(self, client: MlflowClient, exp_id: str, sweep_dir: str) -> str:
        """The sweep's parent run, found by its tags or created once.

        Jobs may run one after another in this process (basic launcher) or in parallel processes
        (joblib, submitit), so nothing is kept in memory and the parent is never left active. The
        look-up and the creation run under a file lock in the sweep folder: without it, two jobs
        that both find no parent each create one, and neither can tell which came first (a run's
        start time is the creating process's clock, not the store's commit order).
        """
        tags = {TAG_ROLE: "sweep", TAG_SWEEP_DIR: sweep_dir, TAG_COMMAND: self.command}
        with _sweep_lock(Path(sweep_dir)):
            found = search(client, exp_id, tags, max_results=10, oldest_first=True)
            if found:
                return found[0].info.run_id
            name = f"{self.command} sweep {Path(sweep_dir).parent.name}/{Path(sweep_dir).name}"
            mine = client.create_run(
                exp_id,
                run_name=name,
                tags={
                    **tags,
                    TAG_GIT_COMMIT: git_commit(),
                    TAG_CODE_VERSION: code_version(),
                    TAG_OUTPUT_DIR: sweep_dir,
                    TAG_RUN_NAME: name,
                },
            ).info.run_id
            # a job on a file system without working locks may still have made one: keep the oldest
            found = search(client, exp_id, tags, max_results=10, oldest_first=True)
            keep = found[0].info.run_id if found else mine
            if keep != mine:
                client.delete_run(mine)
            else:
                log.info("MLflow sweep parent run %s for %s", mine, sweep_dir)
            return keep

    def _update_sweep_parent(self, client: MlflowClient) -> None:
        """The parent's status sums its children up: RUNNING while any runs, then FAILED if any
        failed, KILLED if any was killed, else FINISHED."""
        parent = self._sweep_parent
        assert parent is not None  # called only for a run of a sweep
        statuses = {
            r.info.status for r in search(client, self.experiment_id or "0", {TAG_PARENT: parent}, max_results=5000)
        }
        if statuses & {"RUNNING", "SCHEDULED"}:
            return
        status = next((s for s in ("FAILED", "KILLED") if s in statuses), "FINISHED")
        client.set_terminated(parent, status)

    def _install_sigterm(self) -> None:
        if not self.settings.handle_sigterm or threading.current_thread() is not threading.main_thread():
            return
        previous = signal.getsignal(signal.SIGTERM)
        if previous not in (signal.SIG_DFL, None):
            return  # someone (a launcher, an outer Tracker) already handles it
        signal.signal(signal.SIGTERM, raise_on_sigterm)
        self._prev_sigterm, self._sigterm_installed = previous, True

    def _restore_sigterm(self) -> None:
        if self._sigterm_installed:
            signal.signal(signal.SIGTERM, self._prev_sigterm or signal.SIG_DFL)
            self._sigterm_installed = False

    def _require(self, read_only: bool = False) -> tuple[MlflowClient, str]:
        """The client and the run id, once the run started."""
        # reading a run back (artifacts, metric steps) is fine after it ended; logging is not
        ok_state = self._state in (("running", "ended") if read_only else ("running",))
        if not ok_state or self._client is None or self.run_id is None:
            raise RuntimeError(f"Tracker: no active run ({self._state}); use `with Tracker(cfg, command) as tracker:`")
        return self._client, self.run_id

    def _artifact_exists(self, client: MlflowClient, run_id: str, artifact_file: str) -> bool:
        parent = str(Path(artifact_file).parent)
        listing = client.list_artifacts(run_id, None if parent == "." else parent)
        return any(f.path == artifact_file and not f.is_dir for f in listing)

    # -- logging ----------------------------------------------------------------------------------

    def log_params(self, params: Mapping[str, Any]) -> None:
        """Log params not logged yet. MLflow refuses to change a param, so on resume a key that
        already has a value keeps it (the config hash guarantees they agree where it matters)."""
        if not self.enabled:
            return
        client, run_id = self._require()
        from mlflow.entities import Param

        new: list[Any] = []
        for key, value in params.items():
            text = str(value)[:MAX_PARAM_VALUE]
            if key in self._logged_params:
                if self._logged_params[key] != text:
                    log.debug(
                        "param %s stays %r (now %r): params cannot change in a run", key, self._logged_params[key], text
                    )
                continue
            new.append(Param(key, text))
            self._logged_params[key] = text
        if new:
            client.log_batch(run_id, params=new)  # chunked by MLflow into batches of 100

    def set_tags(self, tags: Mapping[str, Any]) -> None:
        if not self.enabled:
            return
        from mlflow.entities import RunTag

        client, run_id = self._require()
        client.log_batch(run_id, tags=[RunTag(k, str(v)[:_MAX_TAG]) for k, v in tags.items()])

    def set_description(self, text: str) -> None:
        """The run's description (MLflow's ``mlflow.note.content``, shown in the UI's runs table and
        on the run's page): what it did and found, so the table reads without opening a run.
        A later call replaces it; a run that ends FAILED or KILLED gets the status in front."""
        self._description = str(text)
        if not self.enabled:
            return
        client, run_id = self._require()
        client.set_tag(run_id, TAG_DESCRIPTION, self._description[:_MAX_TAG])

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
        t0 = time.perf_counter()
        import mlflow
        import mlflow.pytorch
        import numpy as np
        import torch
        from mlflow.models import infer_signature

        example = np.ascontiguousarray(input_example, dtype=np.float32)
        module = copy.deepcopy(module).cpu().eval()  # the caller's network stays where and as it is
        with torch.no_grad():
            output = module(torch.from_numpy(example)).numpy()
        assert self.tracking_uri is not None  # set when the run started
        mlflow.set_tracking_uri(self.tracking_uri)  # MLflow logs models through its fluent store
        info = mlflow.pytorch.log_model(
            module,
            name=name,
            input_example=example,
            signature=infer_signature(example, output),
            # given, so MLflow does not spend seconds inferring them from the imported modules
            pip_requirements=[f"torch=={torch.__version__}"],
            serialization_format="pt2",
            step=int(step),
            run_id=run_id,  # this run, whatever run is active in the fluent API
        )
        if info.run_id != run_id:
            raise RuntimeError(f"log_model: MLflow logged the model to run {info.run_id}, not {run_id}")
        log.info("logged model %s (%s) of run %s in %.1f s", name, info.model_uri, run_id, time.perf_counter() - t0)
        return str(info.model_uri)

    def log_metrics(self, metrics: Mapping[str, Any], step: int) -> None:
        """One batched call; None values are skipped. Use ``last_step`` to never log a step twice."""
        if not self.enabled:
            return
        client, run_id = self._require()
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        batch = []
        for key, value in metrics.items():
            if value is None:
                continue
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise TypeError(f"metric {key!r}: {value!r} is not a number") from None
            batch.append(Metric(key, number, now, int(step)))
        if batch:
            client.log_batch(run_id, metrics=batch)

    def last_step(self, metric_key: str) -> int | None:
        """The highest step logged for ``metric_key`` in this run (None: never, or tracking off)."""
        if not self.enabled:
            return None
        client, run_id = self._require(read_only=True)
        history = client.get_metric_history(run_id, metric_key)
        return max((m.step for m in history), default=None)

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        """Upload a file (or a folder's contents) under ``artifact_path``; same name overwrites."""
        if not self.enabled:
            return
        client, run_id = self._require()
        local = Path(path)
        if not local.exists():
            raise FileNotFoundError(f"log_artifact: no such file or folder {str(local)!r}")
        if local.is_dir():
            client.log_artifacts(run_id, str(local), artifact_path)
        else:
            client.log_artifact(run_id, str(local), artifact_path)

    def log_dict(self, obj: Any, artifact_file: str) -> None:
        """A mapping or list as JSON (``.json``) or YAML (``.yaml``/``.yml``); numpy values are fine."""
        if not self.enabled:
            return
        client, run_id = self._require()
        client.log_dict(run_id, _plain(obj), artifact_file)

    def log_text(self, text: str, artifact_file: str) -> None:
        if not self.enabled:
            return
        client, run_id = self._require()
        client.log_text(run_id, text, artifact_file)

    def log_figure(self, fig: Any, artifact_file: str, **save_kwargs: Any) -> None:
        """A matplotlib (or plotly) figure, e.g. ``"plots/success_per_round.png"``.

        MLflow writes it with ``fig.savefig(tmp, **save_kwargs)``, which needs no pyplot: a plain
        ``Figure`` (:func:`fbcl.figures.new_figure`) is logged as is, and nothing needs closing.
        """
        if not self.enabled:
            return
        client, run_id = self._require()
        client.log_figure(run_id, fig, artifact_file, save_kwargs=save_kwargs or None)

    def log_config(self, cfg: Any = None) -> None:
        """The resolved config (without ``hydra``) as ``config/resolved.yaml``."""
        if not self.enabled:
            return
        container = self._container if cfg is None else resolved_container(cfg)
        self.log_text(OmegaConf.to_yaml(OmegaConf.create(container)), CONFIG_ARTIFACT)

    def append_jsonl(self, record: Mapping[str, Any], artifact_file: str) -> Path:
        """Append one JSON line to ``artifact_file`` and re-upload the whole file.

        The local copy lives at ``local_dir/artifact_file``. Its first use in a Tracker starts it
        from the run's artifact (a resumed run keeps its earlier lines) or empty, so a stale file
        of another run is never appended to. The upload after every line means an interruption
        loses nothing that was appended.
        """
        if self._state != "running" or self.local_dir is None:
            raise RuntimeError("Tracker.append_jsonl: no active run")
        local = self.local_dir / artifact_file
        if artifact_file not in self._jsonl_ready:
            local.parent.mkdir(parents=True, exist_ok=True)
            if not (self.enabled and self.resumed and self._fetch(artifact_file, local)):
                local.write_text("")
            self._jsonl_ready.add(artifact_file)
        line = json.dumps(_plain(dict(record)), ensure_ascii=False)
        with open(local, "a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        if self.enabled:
            parent = str(Path(artifact_file).parent)
            client, run_id = self._require()
            client.log_artifact(run_id, str(local), None if parent == "." else parent)
        return local

    def read_jsonl(self, artifact_file: str) -> list[dict[str, Any]]:
        """The records of a JSON-lines artifact of this run ([] when there is none yet)."""
        if artifact_file in self._jsonl_ready and self.local_dir is not None:
            text = (self.local_dir / artifact_file).read_text(encoding="utf-8")
        elif self.enabled:
            with tempfile.TemporaryDirectory() as tmp:
                target = Path(tmp) / Path(artifact_file).name
                if not self._fetch(artifact_file, target):
                    return []
                text = target.read_text(encoding="utf-8")
        else:
            return []
        return [json.loads(line) for line in text.splitlines() if line.strip()]

    def _fetch(self, artifact_file: str, target: Path) -> bool:
        client, run_id = self._require(read_only=True)
        if not self._artifact_exists(client, run_id, artifact_file):
            return False
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copyfile(self.download_artifact(artifact_file, tmp), target)
        return True

    def download_artifact(self, path: str, dst_path: str | Path | None = None) -> Path:
        """A local copy of this run's artifact ``path`` (file or folder)."""
        if not self.enabled:
            raise ConfigError(f"download_artifact({path!r}): MLflow tracking is off (logger.enabled=false)")
        _, run_id = self._require(read_only=True)
        import mlflow.artifacts

        try:
            local = mlflow.artifacts.download_artifacts(
                run_id=run_id,
                artifact_path=path,
                dst_path=None if dst_path is None else str(dst_path),
                tracking_uri=self.tracking_uri,
            )
        except Exception as exc:
            raise FileNotFoundError(f"artifact {path!r} of run {self.run_id}: {exc}") from exc
        return Path(local)


def resolve_artifact_uri(
    uri: str | Path, *, cfg: Any = None, key: str = "path", dst_path: str | Path | None = None
) -> Path:
    """A local file for ``uri``: ``runs:/RUN_ID/PATH`` (or any MLflow artifact URI) is downloaded
    from the tracking store ``cfg`` names; a plain path or ``file:`` URI must exist.

    ``key`` names the config key in error messages (e.g. ``policy.path``).
    """
    text = str(uri)
    parsed = urlparse(text)
    if parsed.scheme == "file":
        path = Path(url2pathname(parsed.path))
    elif len(parsed.scheme) > 1:  # one letter would be a Windows drive
        tracking = resolve_tracking_uri(cfg)
        import mlflow.artifacts

        try:
            local = mlflow.artifacts.download_artifacts(
                artifact_uri=text, tracking_uri=tracking, dst_path=None if dst_path is None else str(dst_path)
            )
        except Exception as exc:
            raise ConfigError(f"{key}: cannot fetch {text!r} from the MLflow store {tracking}: {exc}") from None
        return Path(local)
    else:
        path = Path(text).expanduser()
    if not path.exists():
        raise ConfigError(
            f"{key}: no such file {text!r} (looked for {path.resolve()}); give an existing "
            f"file or an MLflow artifact URI such as runs:/RUN_ID/checkpoints/final.pt"
        )
    return path
