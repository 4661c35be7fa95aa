"""``fbcl pipeline status`` and ``dag``: what the store says of every job of a pipeline, and why a
job that is not done would run (the config keys that differ from the nearest stored run, or the code
version), without running or recording anything.

    report = pipeline_status(load_pipeline("pipelines/smoke.yaml"))
    report["stages"]["single"] == {"jobs": 2, "done": 2, "running": 0, "failed": 0, "new": 0, "why": {}}
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from typing import Any

from fbcl.console import format_table
from fbcl.pipeline.plan import DONE, Job, Planner
from fbcl.pipeline.spec import TRACKED, PipelineSpec, StageSpec

COUNTS = ("done", "running", "failed", "new")
MAX_KEYS = 6  # config keys a "why" names before "and N more"
NEAREST_POOL = 1000  # stored FINISHED runs of a command searched for the nearest one


def category(job: Job) -> str:
    """done (a FINISHED run of its config and code), running (its writer alive), failed (its last
    run FAILED or KILLED, or RUNNING with its writer dead), else new (nothing, or waiting for
    inputs that do not exist yet)."""
    if job.status in DONE:
        return "done"
    if job.status == "running":
        return "running"
    if job.run_status in ("FAILED", "KILLED", "RUNNING", "SCHEDULED") and not job.forced:
        return "failed"
    return "new"


class Nearest:
    """The stored FINISHED runs of each command, to say why a new job is not one of them."""

    def __init__(self, planner: Planner) -> None:
        from fbcl.config.schema import schema_defaults
        from fbcl.tracking.params import params_of

        self.planner = planner
        self.pool: dict[str, list[Any]] = {}
        # a key a stored run lacks had its schema default then (the config hash reads it so too)
        self.defaults = params_of(schema_defaults())

    def runs(self, command: str) -> list[Any]:
        if command not in self.pool:
            from fbcl.tracking.store import TAG_COMMAND

            exclude = ("RUNNING", "SCHEDULED", "FAILED", "KILLED")
            self.pool[command] = self.planner.search({TAG_COMMAND: command}, exclude, max_results=NEAREST_POOL)
        return self.pool[command]

    def why(self, stage: StageSpec, job: Job) -> str:
        from fbcl.tracking.params import HASH_EXCLUDE, params_of, resolved_container
        from fbcl.tracking.store import TAG_CODE_VERSION, TAG_CONFIG_HASH, TAG_STAGE

        if stage.base not in TRACKED:
            return f"fbcl {stage.command} records no MLflow run: it always runs"
        if job.waits:
            return f"waits for {', '.join(job.waits)} to run first (its inputs)"
        if job.forced:
            return "--force"
        runs = self.runs(stage.base)
        if not runs:
            return "no stored run"
        cfg = self.planner.planned[(stage.name, job.index)][1]
        mine = params_of(resolved_container(cfg))

        def counted(key: str) -> bool:
            return not any(key == p or key.startswith(p + ".") for p in HASH_EXCLUDE)

        defaults = self.defaults

        def diff(run: Any) -> list[str]:
            theirs = run.data.params
            return sorted(
                k
                for k in set(mine) | set(theirs)
                if counted(k) and mine.get(k, defaults.get(k)) != theirs.get(k, defaults.get(k))
            )

        scored = []
        for order, run in enumerate(runs):  # newest first
            same_hash = run.data.tags.get(TAG_CONFIG_HASH) == job.config_hash
            keys = [] if same_hash else diff(run)
            other_stage = run.data.tags.get(TAG_STAGE) != stage.name
            scored.append((0 if same_hash else 1, len(keys), other_stage, order, run, keys))
        _, _, _, _, run, keys = min(scored, key=lambda s: s[:4])
        rid = run.info.run_id
        if run.data.tags.get(TAG_CONFIG_HASH) == job.config_hash:
            theirs = run.data.tags.get(TAG_CODE_VERSION, "none")
            return (
                f"code version: run {rid} has the same config, code {theirs}; this code is {self.planner.code_version}"
            )
        if not keys:
            return f"config: a value not logged as a param differs from run {rid} (config hash {job.config_hash})"
        shown = [f"{k} ({run.data.params.get(k, '<absent>')} -> {mine.get(k, '<absent>')})" for k in keys[:MAX_KEYS]]
        more = f" and {len(keys) - MAX_KEYS} more" if len(keys) > MAX_KEYS else ""
        return f"config: {', '.join(shown)}{more} vs run {rid}"


def pipeline_status(
    spec: PipelineSpec, *, workdir: Any = None, progress: Any = None
) -> dict[str, dict[str, dict[str, Any]]]:
    """``{"stages": {NAME: {"jobs", "done", "running", "failed", "new", "why": {job: reason}}}}``;
    also ``"running_by"`` (job -> pid@host and run) and ``"failed_runs"`` (job -> run id) per stage."""
    from fbcl.commands import hydra_internals

    planner = Planner(spec, workdir=workdir, progress=progress or _stderr)
    try:
        planner.plan()
        nearest = Nearest(planner)
        stages: dict[str, dict[str, Any]] = {}
        for stage in spec.stages.values():
            jobs = planner.jobs[stage.name]
            entry: dict[str, Any] = {"jobs": len(jobs), **{c: 0 for c in COUNTS}}
            why: dict[str, str] = {}
            running: dict[str, str] = {}
            failed: dict[str, str] = {}
            for job in jobs:
                kind = category(job)
                entry[kind] += 1
                if kind == "new":
                    why[job.name] = nearest.why(stage, job)
                elif kind == "running":
                    running[job.name] = f"run {job.run_id or '(not started)'} by {job.writer}"
                elif kind == "failed" and job.run_id:
                    failed[job.name] = f"run {job.run_id} {job.run_status}"
            entry.update(why=why, running_by=running, failed_runs=failed)
            stages[stage.name] = entry
        return {"stages": stages}
    finally:
        hydra_internals.release_main_hydra()


def _stderr(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def status_text(status: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> str:
    """The status as a table of stages and, below it, one line per job that is not done."""
    stages = status["stages"]
    rows = [(name, s["jobs"], *(s[c] for c in COUNTS)) for name, s in stages.items()]
    lines = [format_table(rows, ["stage", "jobs", *COUNTS])]
    for s in stages.values():
        for job, text in s.get("running_by", {}).items():
            lines.append(f"{job}: running: {text}")
        for job, text in s.get("failed_runs", {}).items():
            lines.append(f"{job}: failed: {text}")
        for job, text in s.get("why", {}).items():
            lines.append(f"{job}: new: {text}")
    return "\n".join(lines)


def dag_lines(spec: PipelineSpec) -> list[str]:
    """``A -> B`` for every dependency of the pipeline (``needs`` and ``foreach``)."""
    return [f"{a} -> {b}" for a, b in spec.edges()]


def totals(status: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> dict[str, int]:
    out = {"jobs": 0, **{c: 0 for c in COUNTS}}
    for s in status["stages"].values():
        for key in out:
            out[key] += int(s[key])
    return out


__all__: Sequence[str] = ("dag_lines", "pipeline_status", "status_text", "totals")
