"""Runs a pipeline: each stage a Hydra multirun of its command through the configured launcher,
MLflow the record of what is done (docs/pipelines.md).

    result = run_pipeline(load_pipeline("pipelines/smoke.yaml"))

The plan (fbcl.pipeline.plan) composes and looks up every job first; then the stages run as a DAG:
a stage starts once every stage it needs has ended. Stages of the basic launcher run one at a time
in this process, in the file's order; stages of a parallel launcher (joblib, ray, submitit) run at
the same time as each other, each driving its own multirun from a thread. A job whose config hash
(and code version, unless ``reuse: config``) already has a FINISHED run is skipped and its outputs
read from that run; an unfinished ``train`` job resumes (``resume=true``). A failed job stops the
pipeline after its stage, or with ``keep_going`` only what depends on it.
"""

from __future__ import annotations

import functools
import importlib
import logging
import queue
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fbcl.commands import hydra_internals
from fbcl.commands.registry import STAGE_COMMANDS
from fbcl.console import show
from fbcl.errors import ConfigError
from fbcl.pipeline.parent import PIPELINE_ROLE, TAG_PIPELINE, ParentRun
from fbcl.pipeline.plan import DONE, Job, Planner, is_hydra
from fbcl.pipeline.spec import TRACKED, PipelineError, PipelineSpec, StageFailed, StageSpec, override_value
from fbcl.pipeline.writers import WriterBusy, writing

log = logging.getLogger(__name__)

__all__ = ["PIPELINE_ROLE", "TAG_PIPELINE", "PipelineResult", "PipelineRunner", "key_result", "run_job", "run_pipeline"]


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
            "stages": {stage: [j.to_dict() for j in jobs] for stage, jobs in self.jobs.items()},
        }


# -- a job, in its launcher's process -------------------------------------------------------------


def run_job(
    command: str, verb: str | None, planned: Mapping[str, str], cfg: Any, *, writers: str | None = None
) -> dict[str, Any]:
    """A pipeline job in its launcher's process: the command's ``run`` (overrides were checked when
    the pipeline was planned), bracketed by the progress lines. A job whose config is no longer the
    one planned (a file under conf/ edited while the pipeline ran) is refused before it records
    anything: the cache was looked up, and its run will be found, by the planned config's hash.
    With ``writers`` (a directory), it holds its config's lock file there while it runs: the one
    writer of its run (fbcl.pipeline.writers)."""
    from fbcl.config.loader import note_hydra_job
    from fbcl.tracking.params import hash_of, resolved_container

    note_hydra_job()  # the job's own search path: layouts of a user's config folder resolve by name
    name = f"{cfg.logger.stage} {cfg.logger.job or ''}".strip()
    expected = planned.get(name)
    actual = hash_of(resolved_container(cfg))
    if expected is not None and actual != expected:
        raise PipelineError(
            f"{name}: its config changed since the pipeline was planned (config hash {actual}, planned "
            f"{expected}): a config file was edited while the pipeline ran; run the same command again "
            f"to plan with the files as they are now"
        )
    module = importlib.import_module(STAGE_COMMANDS[command])
    lock = writing(Path(writers), command, actual, name) if writers and command in TRACKED else None
    with lock if lock is not None else _nothing():
        show(f"[pipeline] {name}: started (fbcl {command}{' ' + verb if verb else ''})")
        start = time.monotonic()
        payload = module.run(cfg, verb)
        wall = time.monotonic() - start
    result = key_result(command, payload)
    show(f"[pipeline] {name}: finished in {wall:.0f} s{': ' + result if result else ''}")
    return {"wall_s": wall, "result": result}


@contextmanager
def _nothing() -> Iterator[None]:
    yield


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


class PipelineRunner(Planner, ParentRun):
    """One run of a pipeline: ``plan`` composes, checks and looks up every job, then ``run`` goes
    through the stages as a DAG, skipping what MLflow says is done and launching the rest (or,
    dry, prints the plan)."""

    def __init__(
        self,
        spec: PipelineSpec,
        *,
        dry_run: bool = False,
        workdir: str | Path | None = None,
        force: Sequence[str] = (),
        downstream: bool = False,
        only: Sequence[str] = (),
        keep_going: bool = False,
    ) -> None:
        super().__init__(spec, workdir=workdir, force=force, downstream=downstream, only=only)
        self.dry_run = dry_run
        self.keep_going = keep_going
        self.parent_id: str | None = None

    # running --------------------------------------------------------------------------------------

    def run(self) -> PipelineResult:
        start = time.monotonic()
        self.plan()
        if self.dry_run:
            self.show_plan()
            return PipelineResult(self.spec.name, None, self.jobs, time.monotonic() - start, str(self.out_dir), True)
        self.refuse_live_writers()
        launchers = {self.launcher_of(s) for s in self.spec.stages.values() if s.name in self.selected}
        from fbcl.tracking.exits import sigterm_as_exit  # as a tracked job's own `kill` handling

        with self.single_writer(launchers), sigterm_as_exit():
            self.start_parent()
            try:
                self.execute()
            except BaseException as exc:
                from fbcl.tracking.exits import exit_status

                status, _ = exit_status(exc)  # KILLED for Ctrl-C or `kill`, as for a job's run
                self.log_report_files()
                self.end_parent(status, None if status == "KILLED" else f"{type(exc).__name__}: {exc}")
                raise
            self.log_report_files()
            failed = [j for jobs in self.jobs.values() for j in jobs if j.status in ("failed", "blocked")]
            if failed:
                message = self.failure_summary()
                self.end_parent("FAILED", message)
                raise StageFailed(message)
            self.end_parent("FINISHED")
        wall = time.monotonic() - start
        show(f"[pipeline] {self.spec.name}: done in {wall:.0f} s; results under {self.out_dir}")
        return PipelineResult(self.spec.name, self.parent_id, self.jobs, wall, str(self.out_dir))

    def refuse_live_writers(self) -> None:
        """A job whose run a live process is writing is not taken over: refused before any job runs."""
        for stage in self.spec.stages.values():
            if stage.name not in self.selected:
                continue
            for job in self.jobs[stage.name]:
                if job.status == "running":
                    run = f"run {job.run_id} is {job.run_status}" if job.run_id else "its run is starting"
                    raise WriterBusy(
                        f"{self.spec.path}: stage {stage.name!r}: job {job.name}: {run}, written by process "
                        f"{job.writer}, which is alive (lock file {self.writer_path(stage, job)}); a second pipeline "
                        f"does not take a run over: wait for it to end or stop that process (a run whose process "
                        f"died is resumed)"
                    )

    def failure_summary(self) -> str:
        failed = [j for jobs in self.jobs.values() for j in jobs if j.status == "failed"]
        blocked = [j for jobs in self.jobs.values() for j in jobs if j.status == "blocked"]
        parts = [f"{j.name} (run {j.run_id}): {j.error}" for j in failed]
        text = f"{self.spec.path}: {len(failed)} job(s) failed: " + "; ".join(parts)
        if blocked:
            text += f"; {len(blocked)} job(s) not run, as they depend on them: " + ", ".join(j.name for j in blocked)
        return text + "; the other jobs ran: fix it and run the same command (finished jobs are not run again)"

    def execute(self) -> None:
        """The selected stages as a DAG: each once every stage it needs has ended. Basic-launcher
        stages run here, alone; parallel-launcher stages in threads, beside each other."""
        pending = [s for s in self.spec.stages.values() if s.name in self.selected]
        ended = {name for name in self.spec.stages if name not in self.selected}
        events: queue.Queue[tuple[str, BaseException | None]] = queue.Queue()
        in_flight: dict[str, threading.Thread] = {}
        first_error: BaseException | None = None

        def finish(name: str, exc: BaseException | None) -> None:
            nonlocal first_error
            ended.add(name)
            if exc is not None and first_error is None:
                first_error = exc

        while pending or in_flight:
            ready = [] if first_error is not None else [s for s in pending if set(s.needs) <= ended]
            launched = False
            for stage in ready:
                if self.launcher_of(stage) == "basic":
                    if in_flight:
                        continue  # in-process jobs share Hydra's and MLflow's globals: alone
                    pending.remove(stage)
                    try:
                        self.run_stage(stage)
                    except StageFailed as exc:
                        finish(stage.name, None if self.keep_going else exc)
                    else:
                        finish(stage.name, None)
                    launched = True
                    break  # what is ready may have changed
                pending.remove(stage)
                if in_flight:
                    show(f"[pipeline] stage {stage.name}: starts beside {', '.join(in_flight)}")
                thread = threading.Thread(
                    target=self._stage_thread, args=(stage, events), name=f"fbcl-stage-{stage.name}", daemon=True
                )
                in_flight[stage.name] = thread
                thread.start()
                launched = True
            if launched:
                continue
            if not in_flight:
                break  # stopped by a failure: what is left does not start
            name, error = self._next_event(events)
            in_flight.pop(name).join()
            finish(name, None if isinstance(error, StageFailed) and self.keep_going else error)
        if first_error is not None:
            raise first_error

    @staticmethod
    def _next_event(events: queue.Queue[tuple[str, BaseException | None]]) -> tuple[str, BaseException | None]:
        while True:
            try:
                return events.get(timeout=0.5)  # a timeout keeps Ctrl-C and SIGTERM responsive
            except queue.Empty:
                continue

    def _stage_thread(self, stage: StageSpec, events: queue.Queue[tuple[str, BaseException | None]]) -> None:
        try:
            self.run_stage(stage)
        except BaseException as exc:  # handed to the scheduler, which raises it in the main thread
            events.put((stage.name, exc))
        else:
            events.put((stage.name, None))

    def blocker(self, stage: StageSpec, job: Job) -> str | None:
        """Why ``job`` cannot run after a failure before it (with keep_going), or None."""
        if stage.base == "report":
            if not any(j.status in DONE for n in stage.needs for j in self.jobs.get(n, [])):
                return f"no finished run in the stages it needs ({', '.join(stage.needs)})"
            return None
        for need in stage.needs:
            if need == stage.foreach and job.upstream is not None:
                if job.upstream.status not in DONE:
                    return f"its job of {need!r}, {job.upstream.name}, {job.upstream.status}"
                continue
            bad = [j for j in self.jobs.get(need, []) if j.status not in DONE]
            if bad:
                return f"stage {need!r} did not finish ({bad[0].name}: {bad[0].status})"
        return None

    def run_stage(self, stage: StageSpec) -> None:
        jobs = self.jobs[stage.name]
        todo: list[Job] = []
        for job in jobs:
            why = self.blocker(stage, job)
            if why is not None:
                job.status, job.error = "blocked", f"not run: {why}"
                show(f"[pipeline] {job.name}: not run: {why}")
                continue
            try:
                self.prepare(stage, job, final=True)
            except ConfigError as exc:
                if not self.keep_going:
                    raise
                job.status, job.error = "failed", str(exc)
                show(f"[pipeline] {job.name}: failed before it ran: {exc}")
                continue
            self.lookup(stage, job)
            if job.status == "cached" and job.run_id is not None:
                same = "same config and code version" if self.spec.reuse == "code" else "same config"
                show(f"[pipeline] {job.name}: skipped, finished run {job.run_id} ({same})")
                continue
            if job.status == "running":
                job.status, job.error = "failed", f"its run is being written by process {job.writer}"
                show(f"[pipeline] {job.name}: not run: {job.error}")
                continue
            todo.append(job)
        failed = [j for j in jobs if j.status == "failed"]
        attempted = len(todo) + len(failed)
        if todo:
            failed += self.launch(stage, todo)
        self.settle(stage)
        if failed:
            first = failed[0]
            raise StageFailed(
                f"{self.spec.path}: stage {stage.name!r}: {len(failed)} of {attempted} job(s) failed; "
                f"first: {first.name}: {first.error} (run {first.run_id}); fix it and run the same command: "
                f"finished jobs are not run again"
            )

    def runner_overrides(self, stage: StageSpec, job: Job) -> list[str]:
        """What the runner adds to a job: its parent, tags, name, resume, the store."""
        extra = ["logger.stage=" + override_value(stage.name), "logger.run_name=" + override_value(job.name)]
        if job.label:
            extra.append("logger.job=" + override_value(job.label))
        if self.parent_id:
            extra.append("logger.parent_run_id=" + self.parent_id)
        if stage.base == "train" and not job.forced:
            extra.append("resume=true")  # an unfinished run of this config continues where it stopped
        if self.tracking_uri.startswith("http"):
            extra.append("logger.tracking_uri=" + override_value(self.tracking_uri))
        return extra

    def launch(self, stage: StageSpec, todo: Sequence[Job]) -> list[Job]:
        """One Hydra multirun of ``todo``; returns the jobs that failed."""
        from hydra.core.utils import JobStatus

        stage_dir = self.out_dir / stage.name
        launcher = self.launcher_of(stage)
        hydra_overrides = [o for o in [*self.spec.common_overrides, *stage.overrides] if is_hydra(o)]
        if not any(o.startswith("hydra/launcher=") for o in hydra_overrides):
            hydra_overrides.append(f"hydra/launcher={launcher}")
        hydra_overrides.append("hydra.sweep.dir=" + override_value(str(stage_dir)))
        job_lists = [
            [*(job.task or []), *self.runner_overrides(stage, job), f"hydra.sweep.subdir={job.index}"] for job in todo
        ]
        show(
            f"[pipeline] stage {stage.name}: {len(todo)} job(s) of fbcl {stage.command} through the {launcher} launcher"
        )
        composer = self.composer(stage)
        planned = {job.name: job.config_hash for job in todo if job.config_hash is not None}
        task = functools.partial(
            run_job, stage.base, stage.verb, planned, writers=str(self.writers) if self.writers else None
        )
        returns = hydra_internals.launch_jobs(
            [*hydra_overrides, f"hydra.job.name={composer.task_name}"], task, job_lists
        )
        failed = []
        for job, ret in zip(todo, returns):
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
        return failed

    def run_of(self, stage: StageSpec, job: Job) -> str | None:
        """The run this pipeline's job just wrote (a failed job's: one that is not FINISHED)."""
        from fbcl.tracking.store import TAG_COMMAND, TAG_CONFIG_HASH, TAG_PARENT, search

        client, exp = self.client, self.experiment_id
        if client is None or exp is None:
            return None
        tags = {TAG_PARENT: self.parent_id or "", TAG_CONFIG_HASH: job.config_hash or "", TAG_COMMAND: stage.base}
        exclude = ("FINISHED",) if job.status == "failed" else ()
        runs = search(client, exp, tags, exclude_statuses=exclude, max_results=1)
        return runs[0].info.run_id if runs else None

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


def run_pipeline(
    spec: PipelineSpec,
    *,
    dry_run: bool = False,
    force: Sequence[str] = (),
    downstream: bool = False,
    only: Sequence[str] = (),
    keep_going: bool = False,
) -> PipelineResult:
    """Plan, check and run (or with ``dry_run`` only print the plan of) a loaded pipeline."""
    try:
        runner = PipelineRunner(
            spec, dry_run=dry_run, force=force, downstream=downstream, only=only, keep_going=keep_going
        )
        return runner.run()
    finally:
        hydra_internals.release_main_hydra()
