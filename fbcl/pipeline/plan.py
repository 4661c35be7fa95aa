"""The plan of a pipeline: every job of every stage, composed and checked as its command will compose
it, and what the MLflow store says of it (docs/pipelines.md).

    planner = Planner(load_pipeline("pipelines/smoke.yaml"))
    planner.plan()          # planner.jobs: stage -> [Job], each with its config hash and status

A stage's jobs are the points of its sweep, and for ``foreach: STAGE`` those points for each job of
STAGE. A job whose inputs (a needed stage's outputs, the upstream job's outputs, a report's runs)
are in the store already is hashed and looked up: done (a FINISHED run of its config hash and code
version), being written by a live process, unfinished, or new. A job whose inputs do not exist yet
is composed with stand-ins for the checks, and waits. Nothing is written: the plan is what
``fbcl pipeline status`` and ``--dry-run`` show, and what ``run`` starts from.
"""

from __future__ import annotations

import copy
import importlib
import threading
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf, open_dict, read_write

from fbcl.commands import hydra_internals
from fbcl.commands.registry import STAGE_COMMANDS
from fbcl.console import format_table, show
from fbcl.errors import ConfigError
from fbcl.pipeline.refs import JOB_OUTPUTS, fill, job_refs, output_refs, stand_in_output
from fbcl.pipeline.spec import (
    OUTPUTS,
    TRACKED,
    PipelineError,
    PipelineSpec,
    StageSpec,
    foreach_label,
    job_label,
    needed,
    override_value,
)
from fbcl.pipeline.writers import live_writer, lock_path, writers_dir

PIPELINES_DIR = Path("outputs") / "pipelines"  # under the working directory: job dirs and report files
DONE = ("cached", "ran")  # a job whose run is FINISHED: found in the store, or run now


@dataclass(eq=False)
class Job:
    """One job of a stage: a point of its sweep (for a foreach stage, of one upstream job)."""

    stage: str
    index: int
    label: str  # "obstacles=t1 seed=0"; "train[seed=0]" for a foreach job ("" for a stage of one job)
    overrides: list[str]  # what the pipeline file declares for it (common + stage + sweep), known inputs filled
    values: dict[str, str] = field(default_factory=dict)  # what ${job.<key>} reads below it: key -> override text
    upstream: Job | None = field(default=None, repr=False)  # the job of the foreach stage it was made for
    task: list[str] | None = None  # the overrides it was composed with (stand-ins for inputs that do not exist)
    waits: tuple[str, ...] = ()  # the stages whose outputs it waits for: its config hash is not known yet
    config_hash: str | None = None
    # new | resume | cached | running | ran | failed | blocked | after <stages> | not selected
    status: str = "new"
    forced: bool = False  # --force: run as a new run whatever the store holds
    run_id: str | None = None
    run_status: str | None = None  # the status of the unfinished run found for it (RUNNING, FAILED, KILLED)
    writer: str | None = None  # pid@host of the live process writing its run
    wall_s: float | None = None
    result: str = ""  # the key result, for the progress line and the summary
    error: str | None = None
    outputs: dict[str, str] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.stage} {self.label}".strip()

    def to_dict(self) -> dict[str, Any]:
        return {
            "job": self.label,
            "status": self.status,
            "run_id": self.run_id,
            "config_hash": self.config_hash,
            "wall_s": self.wall_s,
            "result": self.result,
            "overrides": self.overrides,
            "outputs": self.outputs,
            "upstream": self.upstream.name if self.upstream is not None else None,
            "error": self.error,
        }


def is_hydra(override: str) -> bool:
    key = override.lstrip("+~")
    return key.startswith(("hydra.", "hydra/")) or key.split("=", 1)[0] == "hydra"


def launcher_in(overrides: Sequence[str], default: str | None) -> str:
    for text in reversed(overrides):
        if text.startswith("hydra/launcher="):
            return text.split("=", 1)[1]
    return default or "basic"


class Composer:
    """Hydra's config loader over conf/, for one command: composes its jobs as its app would."""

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


def _ids(ids: Iterable[str]) -> str:
    # ids quoted: a hex id of digits and one "e" would read as a number
    return "[" + ",".join(repr(str(i)) for i in ids) + "]"


class Planner:
    """Every job of a pipeline composed, checked and looked up in the store (see the module doc)."""

    def __init__(
        self,
        spec: PipelineSpec,
        *,
        workdir: str | Path | None = None,
        force: Sequence[str] = (),
        downstream: bool = False,
        only: Sequence[str] = (),
        progress: Callable[[str], None] = show,
    ) -> None:
        self.spec = spec
        self.workdir = Path(workdir) if workdir is not None else Path.cwd()
        self.out_dir = (self.workdir / PIPELINES_DIR / spec.name).resolve()
        self.progress = progress
        self.forced, self.selected = self._selection(force, downstream, only)
        self.composers: dict[str, Composer] = {}
        self.outputs: dict[str, dict[str, str]] = {}  # stage of one job -> its outputs, once it is done
        self.jobs: dict[str, list[Job]] = {}
        self.planned: dict[tuple[str, int], tuple[list[str], DictConfig]] = {}  # (stage, job) -> task, config
        self.tracking_uri = ""
        self.experiment = "fbcl"
        self.writers: Path | None = None
        self.code_version: str | None = None
        self.client: Any = None  # set by whoever writes (the runner's parent run); else a reader's
        self.experiment_id: str | None = None
        self._reader: tuple[str, Any, str] | None = None  # (uri, client, experiment id) of a store that exists
        self.compose_lock = threading.RLock()  # Hydra's global state: one composition at a time

    # what runs -------------------------------------------------------------------------------------

    def _selection(self, force: Sequence[str], downstream: bool, only: Sequence[str]) -> tuple[set[str], set[str]]:
        stages = self.spec.stages
        for flag, names in (("--force", force), ("--only", only)):
            for name in names:
                if name not in stages:
                    raise PipelineError(
                        f"{self.spec.path}: {flag} {name}: not a stage of this pipeline; "
                        f"its stages: {', '.join(stages)}"
                    )
        if downstream and not force:
            raise PipelineError(f"{self.spec.path}: --downstream reruns what depends on a --force STAGE; give one")
        forced = set(force)
        if downstream:
            for name in force:
                forced |= self.spec.dependents(name)
        selected = set(only) if only else set(stages)
        outside = sorted(set(force) - selected)
        if outside:
            raise PipelineError(
                f"{self.spec.path}: --force {outside[0]}: that stage does not run with --only {' --only '.join(only)}; "
                f"add --only {outside[0]} or drop --force {outside[0]}"
            )
        return forced & selected, selected

    def composer(self, stage: StageSpec) -> Composer:
        if stage.command not in self.composers:
            self.composers[stage.command] = Composer(stage.base, stage.verb)
        return self.composers[stage.command]

    def launcher_of(self, stage: StageSpec) -> str:
        """The stage's ``hydra/launcher``: its own override, the file's common one, else ``launcher:``."""
        return launcher_in([*self.spec.common_overrides, *stage.overrides], self.spec.launcher)

    def expand(self, stage: StageSpec) -> list[Job]:
        """The stage's jobs, with the overrides the pipeline declares for each (the inputs that
        exist filled in); a foreach stage's for each job of its upstream stage."""
        parents: list[Job | None] = list(self.jobs[stage.foreach]) if stage.foreach is not None else [None]
        jobs: list[Job] = []
        for parent in parents:
            for point in stage.jobs():
                own = {k: override_value(v) for k, v in point.items()}
                values = {**(parent.values if parent is not None else {}), **own}
                label = foreach_label(parent.stage, parent.label, point) if parent is not None else job_label(point)
                job = Job(stage=stage.name, index=len(jobs), label=label, overrides=[], values=values, upstream=parent)
                job.overrides = self.declared(stage, job, point)
                job.forced = stage.name in self.forced
                jobs.append(job)
        return jobs

    def declared(self, stage: StageSpec, job: Job, point: dict[str, Any], stand_in: bool = False) -> list[str]:
        parent = job.upstream
        up_values = parent.values if parent is not None else None
        up_outputs = parent.outputs if parent is not None else None
        put = stand_in_output if stand_in else None

        def one(text: Any) -> Any:
            return fill(text, self.outputs, up_values, up_outputs, put)

        sweep = [f"{k}={override_value(one(v))}" for k, v in point.items()]
        return [*self.spec.common_overrides, *(one(o) for o in stage.overrides), *sweep]

    def point_of(self, stage: StageSpec, job: Job) -> dict[str, Any]:
        points = stage.jobs()
        return points[job.index % len(points)]

    def waits_of(self, stage: StageSpec, job: Job, final: bool = False) -> tuple[str, ...]:
        """The stages whose outputs (or, for a report, whose runs) this job still lacks; ``final``:
        the stages before it have ended (a report then reads what finished and what failed)."""
        waits = {ref for ref, key in output_refs(stage.texts) if key not in self.outputs.get(ref, {})}
        if stage.foreach is not None and job.upstream is not None:
            wanted = [p[len(JOB_OUTPUTS) + 1 :] for p in job_refs(stage.texts) if p.startswith(JOB_OUTPUTS + ".")]
            if any(k not in job.upstream.outputs for k in wanted):
                waits.add(stage.foreach)
        if stage.base == "report":
            settled = (*DONE, "failed", "blocked") if final else DONE
            waits |= {n for n in stage.needs if any(j.status not in settled for j in self.jobs.get(n, []))}
        return tuple(sorted(waits))

    def report_extra(self, stage: StageSpec, final: bool) -> list[str]:
        """A report's inputs: the runs of the stages it needs (``report.runs``; with ``final``, the
        failed ones as ``report.failed``) and its output directory."""
        if stage.base != "report":
            return []
        runs: dict[str, list[str]] = {}
        failed: dict[str, list[str]] = {}
        for need in stage.needs:
            jobs = self.jobs.get(need, [])
            if final:
                runs[need] = [j.run_id for j in jobs if j.status in DONE and j.run_id]
                failed[need] = [j.run_id for j in jobs if j.status == "failed" and j.run_id]
            else:
                runs[need] = [j.run_id if j.status in DONE and j.run_id else f"pending-{need}-{j.index}" for j in jobs]
        extra = ["report.runs={" + ",".join(f"{n}:{_ids(ids)}" for n, ids in runs.items()) + "}"]
        if any(failed.values()):
            extra.append("report.failed={" + ",".join(f"{n}:{_ids(i)}" for n, i in failed.items() if i) + "}")
        extra.append("report.out_dir=" + override_value(str(self.out_dir)))
        return extra

    # composing and checking -----------------------------------------------------------------------

    def check(self, stage: StageSpec, job: Job, task: Sequence[str]) -> DictConfig:
        """Compose the job as its command will, and refuse a key it does not have or would not read."""
        from fbcl.commands.overrides import check_overrides

        composer = self.composer(stage)
        where = f"{self.spec.path}: stage {stage.name!r}" + (f": job {job.label}" if job.label else "")
        try:
            with self.compose_lock:
                cfg = composer.compose(task)
        except ConfigError as exc:
            raise PipelineError(f"{where}: {exc}") from None
        except Exception as exc:  # Hydra's composition errors name the override and the key
            text = str(exc).strip().splitlines()
            raise PipelineError(f"{where}: fbcl {stage.command}: {text[0] if text else type(exc).__name__}") from None
        # the file's common overrides go to every stage; only a stage's own must be read by its command
        declared = [o for o in job.overrides if not is_hydra(o)]
        own = declared[len([o for o in self.spec.common_overrides if not is_hydra(o)]) :]
        try:
            check_overrides(own, composer.module.reads(cfg, stage.verb), stage.command)
        except ConfigError as exc:
            raise PipelineError(f"{where}: {exc}") from None
        return cfg

    def prepare(self, stage: StageSpec, job: Job, final: bool = False) -> DictConfig:
        """Compose and check ``job`` with the inputs that exist now (stand-ins for the others), and
        hash it when nothing is missing; a job composed with the same overrides before is reused."""
        from fbcl.tracking.params import hash_of, resolved_container

        point = self.point_of(stage, job)
        job.overrides = self.declared(stage, job, point)
        job.waits = self.waits_of(stage, job, final)
        task = [o for o in self.declared(stage, job, point, stand_in=True) if not is_hydra(o)]
        task += self.report_extra(stage, final and not job.waits)
        key = (stage.name, job.index)
        known = self.planned.get(key)
        if known is not None and known[0] == task:
            cfg = known[1]
        else:
            cfg = self.check(stage, job, task)
            self.planned[key] = (task, cfg)
        job.task = task
        if not self.tracking_uri:
            self.open_store(cfg)
        job.config_hash = None
        if not job.waits and stage.base in TRACKED:
            job.config_hash = hash_of(resolved_container(cfg))
        return cfg

    # the store ---------------------------------------------------------------------------------

    def open_store(self, cfg: DictConfig) -> None:
        """Every job names the same store: the first composed one's."""
        from fbcl.tracking import code_version
        from fbcl.tracking.store import resolve_tracking_uri

        self.tracking_uri = resolve_tracking_uri(cfg)
        self.experiment = str(cfg.logger.experiment)
        self.writers = writers_dir(self.tracking_uri, self.workdir)
        self.code_version = code_version()

    def store_cfg(self) -> DictConfig:
        return OmegaConf.create({"logger": {"tracking_uri": self.tracking_uri, "experiment": self.experiment}})

    def reader(self) -> tuple[Any, str] | None:
        """(client, experiment id) of the store if it exists (a look-up never creates one)."""
        if self.client is not None and self.experiment_id is not None:
            return self.client, self.experiment_id
        if self._reader is not None and self._reader[0] == self.tracking_uri:
            return self._reader[1], self._reader[2]
        if self.tracking_uri.startswith("sqlite:///") and not Path(self.tracking_uri[len("sqlite:///") :]).is_file():
            return None
        from fbcl.tracking.store import client_for

        client = client_for(self.tracking_uri)
        exp = client.get_experiment_by_name(self.experiment)
        if exp is None or exp.lifecycle_stage == "deleted":
            return None
        self._reader = (self.tracking_uri, client, exp.experiment_id)
        return client, exp.experiment_id

    def search(self, tags: dict[str, str], exclude: Sequence[str] = (), max_results: int = 1) -> list[Any]:
        from fbcl.tracking.store import search

        found = self.reader()
        if found is None:
            return []
        client, exp = found
        return search(client, exp, tags, exclude_statuses=exclude, max_results=max_results)

    def lookup(self, stage: StageSpec, job: Job) -> None:
        """What the store says of a hashed job: cached (a FINISHED run of its config, and code
        version with ``reuse: code``), running (its writer alive), resume (an unfinished train), or new."""
        from fbcl.tracking.store import TAG_CODE_VERSION, TAG_COMMAND, TAG_CONFIG_HASH

        job.status, job.run_id, job.run_status, job.writer = "new", None, None, None
        if stage.base not in TRACKED or job.config_hash is None:
            return
        tags = {TAG_CONFIG_HASH: job.config_hash, TAG_COMMAND: stage.base}
        if not job.forced:
            version = {TAG_CODE_VERSION: self.code_version or ""} if self.spec.reuse == "code" else {}
            unfinished_statuses = ("RUNNING", "SCHEDULED", "FAILED", "KILLED")
            done = self.search({**tags, **version}, exclude=unfinished_statuses)
            if done:
                job.status, job.run_id = "cached", done[0].info.run_id
                job.outputs = self.job_outputs(stage.base, job.run_id)
                return
        unfinished = self.search(tags, exclude=("FINISHED",))
        if unfinished:
            job.run_id, job.run_status = unfinished[0].info.run_id, unfinished[0].info.status
        writer = live_writer(self.writers, stage.base, job.config_hash) if self.writers is not None else None
        if writer is not None:
            job.status, job.writer = "running", str(writer)
        elif unfinished and stage.base == "train" and not job.forced:
            job.status = "resume"
        elif job.forced:
            job.run_id = None  # a new run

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

    def settle(self, stage: StageSpec) -> None:
        """A stage of one job that is done gives its outputs to the stages after it."""
        jobs = self.jobs.get(stage.name, [])
        if len(jobs) == 1 and jobs[0].status in DONE:
            self.outputs[stage.name] = jobs[0].outputs

    # the whole plan --------------------------------------------------------------------------------

    def plan(self) -> None:
        """Every stage's jobs composed, checked and looked up, in run order, before any job runs."""
        for stage in self.spec.stages.values():
            jobs = self.expand(stage)
            self.jobs[stage.name] = jobs
            if len(jobs) > 1:
                self.progress(f"[pipeline] planning stage {stage.name}: {len(jobs)} jobs of fbcl {stage.command}")
            for job in jobs:
                self.prepare(stage, job)
                if job.waits:
                    job.status = "after " + ", ".join(job.waits)
                else:
                    self.lookup(stage, job)
            if stage.name not in self.selected:
                for job in jobs:
                    if job.status not in DONE:
                        job.status = "not selected"
            self.settle(stage)
        self.check_only()

    def check_only(self) -> None:
        """``--only``: every stage a selected stage needs must be done already."""
        if self.selected == set(self.spec.stages):
            return
        for name in self.spec.stages:
            if name not in self.selected:
                continue
            for need in sorted(needed(self.spec.stages, name) - self.selected):
                missing = [j for j in self.jobs[need] if j.status not in DONE]
                if missing:
                    raise PipelineError(
                        f"{self.spec.path}: --only {name}: stage {name!r} needs stage {need!r}, which is not done: "
                        f"{len(missing)} of {len(self.jobs[need])} job(s) have no finished run of this config and "
                        f"code (first: {missing[0].name or need}); run it first, or add --only {need}"
                    )

    def writer_path(self, stage: StageSpec, job: Job) -> Path | None:
        if self.writers is None or job.config_hash is None:
            return None
        return lock_path(self.writers, stage.base, job.config_hash)

    def show_plan(self) -> None:
        total = sum(len(j) for j in self.jobs.values())
        show(f"pipeline {self.spec.name} ({self.spec.path}): {len(self.jobs)} stages, {total} jobs")
        show(f"store: {self.tracking_uri}; files under {self.out_dir}")
        for stage in self.spec.stages.values():
            jobs = self.jobs[stage.name]
            launcher = self.launcher_of(stage)
            needs = f", needs {', '.join(stage.needs)}" if stage.needs else ""
            each = f", one per job of {stage.foreach}" if stage.foreach else ""
            show(f"\nstage {stage.name}: fbcl {stage.command}, {len(jobs)} job(s){each}, {launcher} launcher{needs}")
            rows = []
            for job in jobs:
                what = job.status
                if stage.base not in TRACKED and job.status == "new":
                    what = "runs (records no MLflow run)"
                if job.forced and job.status in ("new", "resume"):
                    what = "new (--force)"
                if job.writer:
                    what += f" by {job.writer}"
                what += f" {job.run_id}" if job.run_id else ""
                rows.append((job.label or "-", " ".join(job.overrides) or "-", what))
            show(format_table(rows, ["job", "overrides", "status"]))
