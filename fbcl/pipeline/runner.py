"""Runs a pipeline: each stage a Hydra multirun of its command through the configured launcher,
MLflow the record of what is done (docs/pipelines.md).

    result = run_pipeline(load_pipeline("pipelines/smoke.yaml"))

The pipeline is one parent run (tag ``fbcl.role=pipeline``); every job is a child run tagged with
its stage, its job label, its resolved-config hash and the code version. Before a stage runs, each
of its jobs is composed exactly as the command would compose it; a job whose hash (and code version,
unless ``reuse: config``) already has a FINISHED run is skipped and its outputs read from that run,
an unfinished ``train`` job resumes (``resume=true``). There is no cache beside MLflow.
"""

from __future__ import annotations

import copy
import functools
import importlib
import logging
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf, open_dict, read_write

from fbcl.commands import hydra_internals
from fbcl.commands.registry import STAGE_COMMANDS
from fbcl.console import format_table, show
from fbcl.errors import ConfigError
from fbcl.pipeline.spec import (
    OUTPUTS,
    TRACKED,
    PipelineError,
    PipelineSpec,
    StageFailed,
    StageSpec,
    job_label,
    override_value,
    placeholder_outputs,
    resolve_stage,
)

log = logging.getLogger(__name__)

TAG_PIPELINE = "fbcl.pipeline"  # the pipeline's name, on its parent run
PIPELINE_ROLE = "pipeline"
PIPELINES_DIR = Path("outputs") / "pipelines"  # under the working directory: job dirs and report files
PARENT_LOCK_SUFFIX = ".parent.lock"  # outputs/pipelines/.<name>.parent.lock, beside the pipeline's folder


@dataclass
class Job:
    """One job of a stage: a point of its sweep, composed and checked."""

    stage: str
    index: int
    label: str  # "obstacles=t1 seed=0" ("" for a stage of one job)
    overrides: list[str]  # what the pipeline file declares for it (common + stage + sweep point)
    config_hash: str | None = None  # None while it waits for an earlier stage's outputs
    status: str = "new"  # new | resume | cached | ran | failed | after <stages>
    run_id: str | None = None
    wall_s: float | None = None
    result: str = ""  # the key result, for the progress line and the summary
    error: str | None = None
    outputs: dict[str, str] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.stage} {self.label}".strip()


@dataclass
class PipelineResult:
    name: str
    run_id: str | None  # the parent run (None for a dry run)
    jobs: dict[str, list[Job]]  # stage -> its jobs, in run order
    wall_s: float
    out_dir: str
    dry_run: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "run_id": self.run_id,
            "wall_s": self.wall_s,
            "out_dir": self.out_dir,
            "dry_run": self.dry_run,
            "stages": {
                stage: [
                    {
                        "job": j.label,
                        "status": j.status,
                        "run_id": j.run_id,
                        "wall_s": j.wall_s,
                        "result": j.result,
                        "overrides": j.overrides,
                        "outputs": j.outputs,
                    }
                    for j in jobs
                ]
                for stage, jobs in self.jobs.items()
            },
        }


# -- composing jobs as their command will --------------------------------------------------------


def _is_hydra(override: str) -> bool:
    key = override.lstrip("+~")
    return key.startswith(("hydra.", "hydra/")) or key.split("=", 1)[0] == "hydra"


def _launcher_of(overrides: Sequence[str], default: str | None) -> str:
    for text in reversed(overrides):
        if text.startswith("hydra/launcher="):
            return text.split("=", 1)[1]
    return default or "basic"


class Composer:
    """Hydra's config loader over conf/, for one command: composes jobs and launches them."""

    def __init__(self, command: str, verb: str | None) -> None:
        self.command, self.verb = command, verb
        self.module = importlib.import_module(STAGE_COMMANDS[command])
        self.task_name = f"fbcl-{command}-{verb}" if verb else f"fbcl-{command}"

    def compose(self, overrides: Sequence[str]) -> DictConfig:
        """The job's config (without ``hydra``), as the command's app receives it."""
        job = copy.deepcopy(hydra_internals.compose_job(overrides))
        with read_write(job), open_dict(job):
            del job["hydra"]
        return job

    def launch(
        self, hydra_overrides: Sequence[str], jobs: Sequence[Sequence[str]], planned: Mapping[str, str] | None = None
    ) -> list[Any]:
        """One Hydra multirun of these jobs through the launcher ``hydra_overrides`` chooses;
        ``planned``: job name -> the config hash it had when the pipeline was planned."""
        return hydra_internals.launch_jobs(
            [*hydra_overrides, f"hydra.job.name={self.task_name}"],
            functools.partial(run_job, self.command, self.verb, dict(planned or {})),
            jobs,
        )


def run_job(command: str, verb: str | None, planned: Mapping[str, str], cfg: DictConfig) -> dict[str, Any]:
    """A pipeline job in its launcher's process: the command's ``run`` (overrides were checked when
    the pipeline was planned), bracketed by the progress lines. A job whose config is no longer the
    one planned (a file under conf/ edited while the pipeline ran) is refused before it records
    anything: the cache was looked up, and its run will be found, by the planned config's hash."""
    from fbcl.tracking.params import hash_of, resolved_container

    name = f"{cfg.logger.stage} {cfg.logger.job or ''}".strip()
    expected = planned.get(name)
    if expected is not None:
        actual = hash_of(resolved_container(cfg))
        if actual != expected:
            raise PipelineError(
                f"{name}: its config changed since the pipeline was planned (config hash {actual}, planned "
                f"{expected}): a config file was edited while the pipeline ran; run the same command again "
                f"to plan with the files as they are now"
            )
    module = importlib.import_module(STAGE_COMMANDS[command])
    show(f"[pipeline] {name}: started (fbcl {command}{' ' + verb if verb else ''})")
    start = time.monotonic()
    payload = module.run(cfg, verb)
    wall = time.monotonic() - start
    result = key_result(command, payload)
    show(f"[pipeline] {name}: finished in {wall:.0f} s{': ' + result if result else ''}")
    return {"wall_s": wall, "result": result}


def key_result(command: str, payload: Any) -> str:
    """The one figure a progress line gives for a job."""
    if not isinstance(payload, Mapping):
        return ""
    mean = payload.get("mean_success_rate")
    if isinstance(mean, (int, float)):
        extra = f", {payload['rounds']} rounds" if command == "train" and "rounds" in payload else ""
        return f"mean success {mean:.3f}{extra}"
    files = payload.get("files")
    if isinstance(files, list):
        return f"{len(files)} files"
    return ""


# -- the runner -----------------------------------------------------------------------------------


class PipelineRunner:
    """One run of a pipeline: ``plan`` composes and checks every job, then ``run`` goes stage by
    stage, skipping what MLflow says is done and launching the rest (or, dry, prints the plan)."""

    def __init__(self, spec: PipelineSpec, *, dry_run: bool = False, workdir: str | Path | None = None) -> None:
        self.spec = spec
        self.dry_run = dry_run
        self.workdir = Path(workdir) if workdir is not None else Path.cwd()
        self.out_dir = (self.workdir / PIPELINES_DIR / spec.name).resolve()
        self.composers: dict[str, Composer] = {}
        self.outputs: dict[str, dict[str, str]] = {}
        self.jobs: dict[str, list[Job]] = {}
        self.planned: dict[tuple[str, int], DictConfig] = {}  # (stage, job) -> its config, as planned
        self.tracking_uri = ""
        self.experiment = "fbcl"
        self.client: Any = None
        self.experiment_id: str | None = None
        self.parent_id: str | None = None
        self.code_version: str | None = None

    # planning --------------------------------------------------------------------------------------

    def composer(self, stage: StageSpec) -> Composer:
        if stage.command not in self.composers:
            self.composers[stage.command] = Composer(stage.base, stage.verb)
        return self.composers[stage.command]

    def launcher_of(self, stage: StageSpec) -> str:
        """The stage's ``hydra/launcher``: its own override, the file's common one, else ``launcher:``."""
        return _launcher_of([*self.spec.common_overrides, *stage.overrides], self.spec.launcher)

    def expand(self, stage: StageSpec) -> list[Job]:
        """The stage's jobs with the overrides the pipeline declares for each."""
        jobs = []
        for index, point in enumerate(stage.jobs()):
            sweep = [f"{k}={override_value(v)}" for k, v in point.items()]
            overrides = [*self.spec.common_overrides, *stage.overrides, *sweep]
            jobs.append(Job(stage=stage.name, index=index, label=job_label(point), overrides=overrides))
        return jobs

    def check(self, stage: StageSpec, job: Job, extra: Sequence[str] = ()) -> DictConfig:
        """Compose the job as its command will, and refuse a key it does not have or would not read."""
        from fbcl.commands.overrides import check_overrides

        composer = self.composer(stage)
        task = [o for o in job.overrides if not _is_hydra(o)]
        where = f"{self.spec.path}: stage {stage.name!r}" + (f": job {job.label}" if job.label else "")
        try:
            cfg = composer.compose([*task, *extra])
        except ConfigError as exc:
            raise PipelineError(f"{where}: {exc}") from None
        except Exception as exc:  # Hydra's composition errors name the override and the key
            text = str(exc).strip().splitlines()
            raise PipelineError(f"{where}: fbcl {stage.command}: {text[0] if text else type(exc).__name__}") from None
        # the file's common overrides go to every stage; only a stage's own must be read by its command
        own = task[len(self.spec.common_overrides) :]
        try:
            check_overrides(own, composer.module.reads(cfg, stage.verb), stage.command)
        except ConfigError as exc:
            raise PipelineError(f"{where}: {exc}") from None
        return cfg

    def plan(self) -> None:
        """Every stage's jobs composed and checked before any job runs (later stages' inputs are
        stand-ins until the stages they need have run)."""
        stand_ins = placeholder_outputs(self.spec)
        for stage in self.spec.stages.values():
            resolved = resolve_stage(self.spec, stage, stand_ins)
            for job in self.expand(resolved):
                cfg = self.check(resolved, job, self.runner_overrides(resolved, job, check_only=True))
                self.planned[(stage.name, job.index)] = cfg
            self.jobs[stage.name] = self.expand(stage)  # as written: ${stages.X.outputs.K} until X has run

    # a job's extra overrides and the store ------------------------------------------------------

    def runner_overrides(self, stage: StageSpec, job: Job, check_only: bool = False) -> list[str]:
        """What the runner adds to a job: its parent, tags, name, resume, a report's inputs."""
        extra: list[str] = []
        if stage.command == "report":
            runs = {need: [j.run_id or f"pending-{need}" for j in self.jobs.get(need, [])] for need in stage.needs}
            # ids quoted: a hex id of digits and one "e" would read as a number
            text = ",".join(f"{need}:[{','.join(repr(str(i)) for i in ids)}]" for need, ids in runs.items())
            extra.append("report.runs={" + text + "}")
            extra.append("report.out_dir=" + override_value(str(self.out_dir)))
        if check_only:
            return extra
        extra += [
            "logger.stage=" + override_value(stage.name),
            "logger.run_name=" + override_value(job.name),
        ]
        if job.label:
            extra.append("logger.job=" + override_value(job.label))
        if self.parent_id:
            extra.append("logger.parent_run_id=" + self.parent_id)
        if stage.base == "train":
            extra.append("resume=true")  # an unfinished run of this config continues where it stopped
        return extra

    def open_store(self, base: DictConfig) -> None:
        from fbcl.tracking.store import resolve_tracking_uri

        self.tracking_uri = resolve_tracking_uri(base)
        self.experiment = str(base.logger.experiment)

    def find_done(self, command: str, config_hash: str) -> tuple[str, str | None]:
        """("cached", run) for a FINISHED run of this config (and code version), ("resume", run)
        for an unfinished train, else ("new", None)."""
        from fbcl.tracking import find_finished_run, find_resumable_run

        cfg = self.store_cfg()
        version = self.code_version if self.spec.reuse == "code" else None
        done = find_finished_run(config_hash, command, cfg, code_version=version)
        if done is not None:
            return "cached", done
        if command == "train":
            unfinished = find_resumable_run(config_hash, command, cfg)
            if unfinished is not None:
                return "resume", unfinished
        return "new", None

    def store_cfg(self) -> DictConfig:
        return OmegaConf.create({"logger": {"tracking_uri": self.tracking_uri, "experiment": self.experiment}})

    def job_outputs(self, command: str, run_id: str) -> dict[str, str]:
        outputs = {"run_id": run_id}
        if command == "train":
            outputs["model"] = f"runs:/{run_id}/model/final.pt"
            outputs["results"] = f"runs:/{run_id}/validation/final.json"
        elif command == "validate":
            outputs["results"] = f"runs:/{run_id}/validation/validation.json"
        elif command == "report":
            outputs["dir"] = str(self.out_dir)
        return {k: v for k, v in outputs.items() if k in OUTPUTS[command]}

    # the parent run -------------------------------------------------------------------------------

    def start_parent(self) -> None:
        """The pipeline's parent run: the same pipeline (file and overrides) again finds its run, so
        one parent holds all its jobs (fbcl.tracking.parents, as a sweep finds its parent)."""
        from fbcl.tracking.parents import find_or_create_parent
        from fbcl.tracking.provenance import git_commit
        from fbcl.tracking.store import (
            TAG_CODE_VERSION,
            TAG_COMMAND,
            TAG_CONFIG_HASH,
            TAG_DESCRIPTION,
            TAG_GIT_COMMIT,
            TAG_OUTPUT_DIR,
            TAG_ROLE,
            artifact_location,
            client_for,
            ensure_experiment,
        )

        self.client = client_for(self.tracking_uri)
        self.experiment_id = ensure_experiment(
            self.client, self.experiment, artifact_location(self.tracking_uri, self.store_cfg())
        )
        tags = {TAG_ROLE: PIPELINE_ROLE, TAG_PIPELINE: self.spec.name, TAG_CONFIG_HASH: self.spec.spec_hash}
        self.parent_id, created = find_or_create_parent(
            self.client,
            self.experiment_id,
            tags,
            run_name=f"pipeline {self.spec.name}",
            more_tags={
                TAG_COMMAND: "pipeline",
                TAG_GIT_COMMIT: git_commit(),
                TAG_CODE_VERSION: self.code_version or "unknown",
                TAG_OUTPUT_DIR: str(self.out_dir),
                TAG_DESCRIPTION: self.spec.description or f"fbcl pipeline {self.spec.path}",
            },
            lock_file=self.out_dir.with_name(f".{self.spec.name}{PARENT_LOCK_SUFFIX}"),
        )
        if created:
            show(f"[pipeline] {self.spec.name}: MLflow run {self.parent_id}")
        else:
            self.client.update_run(self.parent_id, status="RUNNING")
            self.client.set_tag(self.parent_id, TAG_DESCRIPTION, f"pipeline {self.spec.name}: running again")
            show(f"[pipeline] {self.spec.name}: continuing in MLflow run {self.parent_id}")
        self.client.log_text(
            self.parent_id, OmegaConf.to_yaml(self.spec.config, resolve=False), f"pipeline/{self.spec.path.name}"
        )

    def end_parent(self, status: str, error: str | None = None) -> None:
        """End the parent run with ``status`` and a description counting each stage's jobs by how
        they went; print how to open the experiment's runs table."""
        if self.client is None or self.parent_id is None:
            return
        from fbcl.tracking.server import served_store
        from fbcl.tracking.store import MAX_TAG, TAG_DESCRIPTION, TAG_ERROR, ui_command

        if error:
            self.client.set_tag(self.parent_id, TAG_ERROR, error[:MAX_TAG])
        lines = []
        for stage, jobs in self.jobs.items():
            counts: dict[str, int] = {}
            for j in jobs:
                counts[j.status] = counts.get(j.status, 0) + 1
            lines.append(f"{stage}: " + ", ".join(f"{n} {s}" for s, n in counts.items()))
        summary = f"pipeline {self.spec.name} {status.lower()}: " + "; ".join(lines)
        self.client.set_tag(self.parent_id, TAG_DESCRIPTION, summary[:MAX_TAG])
        self.client.set_terminated(self.parent_id, status)
        # a parallel stage's local server stops with the pipeline: name the store behind it instead
        runs = ui_command(served_store(self.tracking_uri) or self.tracking_uri, self.experiment_id)
        where = f"{status} (experiment {self.experiment!r}), its runs: {runs}"
        show(f"[pipeline] {self.spec.name}: MLflow run {self.parent_id} {where}")

    # running --------------------------------------------------------------------------------------

    def run(self) -> PipelineResult:
        start = time.monotonic()
        self.plan()
        first = next(iter(self.spec.stages))
        self.open_store(self.planned[(first, 0)])  # every job names the same store: the first one's
        from fbcl.tracking import code_version

        self.code_version = code_version()
        if self.dry_run:
            self.show_plan()
            return PipelineResult(self.spec.name, None, self.jobs, time.monotonic() - start, str(self.out_dir), True)
        launchers = {self.launcher_of(s) for s in self.spec.stages.values()}
        from fbcl.tracking.exits import sigterm_as_exit  # as a tracked job's own `kill` handling

        with self.single_writer(launchers), sigterm_as_exit():
            self.start_parent()
            try:
                for stage in self.spec.stages.values():
                    self.run_stage(stage)
            except BaseException as exc:
                from fbcl.tracking.exits import exit_status

                status, _ = exit_status(exc)  # KILLED for Ctrl-C or `kill`, as for a job's run
                self.end_parent(status, None if status == "KILLED" else f"{type(exc).__name__}: {exc}")
                raise
            self.log_report_files()
            self.end_parent("FINISHED")
        wall = time.monotonic() - start
        show(f"[pipeline] {self.spec.name}: done in {wall:.0f} s; results under {self.out_dir}")
        return PipelineResult(self.spec.name, self.parent_id, self.jobs, wall, str(self.out_dir))

    @contextmanager
    def single_writer(self, launchers: set[str]) -> Iterator[None]:
        """A local `mlflow server` over a SQLite store while parallel jobs of this machine write into
        it (fbcl.tracking.server.serve_store, as for a ``-m`` sweep)."""
        from fbcl.tracking.server import REMOTE_LAUNCHERS, launcher_name, needs_single_writer, serve_store

        names = {launcher_name(name) for name in launchers}
        local = sorted(n for n in names - REMOTE_LAUNCHERS if needs_single_writer(n, self.tracking_uri))
        if names & REMOTE_LAUNCHERS and needs_single_writer(min(names & REMOTE_LAUNCHERS), self.tracking_uri):
            log.warning(
                "a launcher of this pipeline may run jobs on other machines, which cannot reach a local MLflow "
                "server: run a shared server and give its URI (logger.tracking_uri=http://HOST:PORT in overrides)"
            )
        if not local:
            yield
            return
        from fbcl.tracking.store import artifact_location

        sqlite_uri = self.tracking_uri
        artifacts = artifact_location(sqlite_uri, self.store_cfg())
        assert artifacts is not None  # a SQLite store always has one (mlartifacts/ beside it)
        with serve_store(sqlite_uri, artifacts, self.experiment) as server_uri:
            self.tracking_uri = server_uri or sqlite_uri
            try:
                yield
            finally:
                self.tracking_uri = sqlite_uri

    def run_stage(self, stage: StageSpec) -> None:
        resolved = resolve_stage(self.spec, stage, self.outputs)
        jobs = self.expand(resolved)
        todo: list[tuple[Job, list[str]]] = []
        for job in jobs:
            extra = self.runner_overrides(resolved, job)
            if self.tracking_uri.startswith("http"):
                extra.append("logger.tracking_uri=" + override_value(self.tracking_uri))
            cfg = self.check(resolved, job, extra)
            if resolved.base in TRACKED:
                from fbcl.tracking.params import hash_of, resolved_container

                job.config_hash = hash_of(resolved_container(cfg))
                job.status, job.run_id = self.find_done(resolved.base, job.config_hash)
            if job.status == "cached" and job.run_id is not None:
                job.outputs = self.job_outputs(resolved.base, job.run_id)
                same = "same config and code version" if self.spec.reuse == "code" else "same config"
                show(f"[pipeline] {job.name}: skipped, finished run {job.run_id} ({same})")
                continue
            todo.append((job, [*job.overrides, *extra]))
        self.jobs[stage.name] = jobs
        if todo:
            self.launch(resolved, todo)
        if len(jobs) == 1:
            self.outputs[stage.name] = jobs[0].outputs

    def launch(self, stage: StageSpec, todo: Sequence[tuple[Job, list[str]]]) -> None:
        from hydra.core.utils import JobStatus

        stage_dir = self.out_dir / stage.name
        launcher = self.launcher_of(stage)
        hydra_overrides = [o for o in [*self.spec.common_overrides, *stage.overrides] if _is_hydra(o)]
        if not any(o.startswith("hydra/launcher=") for o in hydra_overrides):
            hydra_overrides.append(f"hydra/launcher={launcher}")
        hydra_overrides.append("hydra.sweep.dir=" + override_value(str(stage_dir)))
        job_lists = [
            [*[o for o in overrides if not _is_hydra(o)], f"hydra.sweep.subdir={job.index}"] for job, overrides in todo
        ]
        show(
            f"[pipeline] stage {stage.name}: {len(todo)} job(s) of fbcl {stage.command} through the {launcher} launcher"
        )
        planned = {job.name: job.config_hash for job, _ in todo if job.config_hash is not None}
        returns = self.composer(stage).launch(hydra_overrides, job_lists, planned)
        failed = []
        for (job, _), ret in zip(todo, returns):
            if ret.status == JobStatus.COMPLETED:
                value = ret._return_value or {}  # noqa: SLF001 - return_value re-raises on failure
                job.wall_s, job.result = value.get("wall_s"), value.get("result", "")
                job.status = "ran"
            else:
                job.status, job.error = "failed", f"{type(ret._return_value).__name__}: {ret._return_value}"  # noqa: SLF001
                failed.append(job)
            if stage.base in TRACKED and job.config_hash is not None:
                job.run_id = self.run_of(stage, job)
                if job.run_id is not None and job.status == "ran":
                    job.outputs = self.job_outputs(stage.base, job.run_id)
        if failed:
            first = failed[0]
            raise StageFailed(
                f"{self.spec.path}: stage {stage.name!r}: {len(failed)} of {len(todo)} job(s) failed; "
                f"first: {first.name}: {first.error} (run {first.run_id}); fix it and run the same command: "
                f"finished jobs are not run again"
            )

    def run_of(self, stage: StageSpec, job: Job) -> str | None:
        from fbcl.tracking.store import TAG_COMMAND, TAG_CONFIG_HASH, TAG_PARENT, search

        client, exp = self.client, self.experiment_id
        if client is None or exp is None:
            return None
        tags = {TAG_PARENT: self.parent_id or "", TAG_CONFIG_HASH: job.config_hash or "", TAG_COMMAND: stage.base}
        runs = search(client, exp, tags, max_results=1)
        return runs[0].info.run_id if runs else None

    def log_report_files(self) -> None:
        """The report stages' files on the parent run too, where the pipeline is looked at."""
        if self.client is None or self.parent_id is None or not self.out_dir.is_dir():
            return
        for path in sorted(self.out_dir.iterdir()):
            if path.is_file():
                self.client.log_artifact(self.parent_id, str(path), "report")

    def show_plan(self) -> None:
        total = sum(len(j) for j in self.jobs.values())
        show(f"pipeline {self.spec.name} ({self.spec.path}): {len(self.jobs)} stages, {total} jobs")
        show(f"store: {self.tracking_uri}; files under {self.out_dir}")
        from fbcl.tracking.params import hash_of, resolved_container

        for stage in self.spec.stages.values():
            jobs = self.jobs[stage.name]
            launcher = self.launcher_of(stage)
            needs = f", needs {', '.join(stage.needs)}" if stage.needs else ""
            show(f"\nstage {stage.name}: fbcl {stage.command}, {len(jobs)} job(s), {launcher} launcher{needs}")
            waits = sorted(
                {ref for ref, _ in stage.output_refs} | (set(stage.needs) if stage.command == "report" else set())
            )
            rows = []
            for job in jobs:
                if waits:
                    job.status = "after " + ", ".join(waits)
                elif stage.base in TRACKED:
                    cfg = self.planned[(stage.name, job.index)]
                    job.config_hash = hash_of(resolved_container(cfg))
                    job.status, job.run_id = self.find_done(stage.base, job.config_hash)
                else:
                    job.status = "runs (records no MLflow run)"
                what = job.status + (f" {job.run_id}" if job.run_id else "")
                rows.append((job.label or "-", " ".join(job.overrides) or "-", what))
            show(format_table(rows, ["job", "overrides", "status"]))


def run_pipeline(spec: PipelineSpec, *, dry_run: bool = False) -> PipelineResult:
    """Plan, check and run (or with ``dry_run`` only print the plan of) a loaded pipeline."""
    try:
        return PipelineRunner(spec, dry_run=dry_run).run()
    finally:
        hydra_internals.release_main_hydra()
