"""Where a report's runs come from besides ``report.runs``: the stages of other stored pipelines
(``report.compare``) and the runs of failed jobs (``report.failed``), found and checked in the
store before anything is written.

A pipeline is recorded as one parent run (tags ``fbcl.role=pipeline``, ``fbcl.pipeline=<name>``)
whose jobs are child runs (``mlflow.parentRunId``) tagged ``fbcl.stage`` and ``fbcl.job``
(docs/pipelines.md). A compare entry reads the newest parent of its pipeline and the FINISHED
children of its stage, keeping the newest run of each job: a job rerun under the same parent (its
code changed) counts once, as its latest result. Jobs the runner skipped because a run of the same
config was already stored elsewhere are that other run's, not this parent's children.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from fbcl.config.report import ReportConfig
from fbcl.errors import ConfigError
from fbcl.reports.runs import FailedRun, RunSource, fetch_run
from fbcl.tracking import TAG_COMMAND, TAG_ERROR, TAG_JOB, TAG_PARENT, TAG_ROLE, TAG_STAGE, logger_config
from fbcl.tracking.store import search

if TYPE_CHECKING:
    from mlflow import MlflowClient

log = logging.getLogger(__name__)

# The pipeline runner's tags on its parent run (fbcl.pipeline.runner.TAG_PIPELINE, PIPELINE_ROLE)
TAG_PIPELINE = "fbcl.pipeline"
PIPELINE_ROLE = "pipeline"
UNFINISHED = ("RUNNING", "SCHEDULED", "FAILED", "KILLED")
MAX_CHILDREN = 5000  # child runs read per pipeline stage


def compare_sources(cfg: Any, rc: ReportConfig, client: MlflowClient, uri: str) -> list[RunSource]:
    """One source per ``report.compare`` entry: the finished runs of that stage of that stored
    pipeline, refused (naming the entry) when there is no such pipeline or no such finished run."""
    if not rc.compare:
        return []
    experiment = logger_config(cfg).experiment
    exp = client.get_experiment_by_name(experiment)
    given = {run_id: stage for stage, ids in rc.runs.items() for run_id in ids}
    out: list[RunSource] = []
    seen: dict[str, str] = {}  # run id -> the entry that found it
    for i, entry in enumerate(rc.compare):
        key = f"report.compare[{i}]"
        if exp is None or exp.lifecycle_stage == "deleted":
            raise ConfigError(
                f"{key}.pipeline: no pipeline {entry.pipeline!r} in the MLflow store {uri}: it has no experiment "
                f"{experiment!r} (logger.experiment) to look in"
            )
        parents = search(client, exp.experiment_id, {TAG_ROLE: PIPELINE_ROLE, TAG_PIPELINE: entry.pipeline})
        if not parents:
            stored = stored_pipelines(client, exp.experiment_id)
            raise ConfigError(
                f"{key}.pipeline: no pipeline {entry.pipeline!r} in the MLflow store {uri} (experiment "
                f"{experiment!r}); its pipelines: {stored or 'none'}"
            )
        parent = parents[0]  # the newest: the same file with other overrides is another parent
        runs = search(
            client,
            exp.experiment_id,
            {TAG_PARENT: parent.info.run_id, TAG_STAGE: entry.stage},
            exclude_statuses=UNFINISHED,
            max_results=MAX_CHILDREN,
        )
        if not runs:
            stages = stage_counts(client, exp.experiment_id, parent.info.run_id)
            older = f"; {len(parents) - 1} older parent run(s) of it are not read" if len(parents) > 1 else ""
            raise ConfigError(
                f"{key}.stage: pipeline {entry.pipeline!r} (parent run {parent.info.run_id}) has no FINISHED run of "
                f"stage {entry.stage!r}; its stages: {stages or 'none'}{older}"
            )
        newest: dict[str, str] = {}  # job label -> run id, newest first
        for run in runs:
            newest.setdefault(run.data.tags.get(TAG_JOB, ""), run.info.run_id)
        label = entry.name()
        where = f"{key} ({entry.pipeline}/{entry.stage})"
        for run_id in newest.values():
            if run_id in given:
                raise ConfigError(
                    f"{where}: run {run_id!r} is also in report.runs.{given[run_id]}; each run counts once "
                    f"(drop it there, or drop the entry)"
                )
            if run_id in seen:
                raise ConfigError(f"{where}: run {run_id!r} is also found by {seen[run_id]}; each run counts once")
            seen[run_id] = key
        ids = tuple(sorted(newest.values()))
        log.info("%s: %d finished run(s) of parent run %s", where, len(ids), parent.info.run_id)
        out.append(RunSource(stage=label, key=where, ids=ids, source=label))
    return out


def stored_pipelines(client: MlflowClient, experiment_id: str) -> list[str]:
    """The names of the pipelines with a parent run in the experiment, sorted."""
    parents = search(client, experiment_id, {TAG_ROLE: PIPELINE_ROLE}, max_results=MAX_CHILDREN)
    return sorted({name for r in parents if (name := r.data.tags.get(TAG_PIPELINE))})


def stage_counts(client: MlflowClient, experiment_id: str, parent_id: str) -> str:
    """ "train (3 FINISHED, 1 FAILED), table (1 FINISHED)": a parent run's children by stage and status."""
    counts: dict[str, dict[str, int]] = {}
    for run in search(client, experiment_id, {TAG_PARENT: parent_id}, max_results=MAX_CHILDREN, oldest_first=True):
        stage = run.data.tags.get(TAG_STAGE, "(no stage)")
        by_status = counts.setdefault(stage, {})
        by_status[run.info.status] = by_status.get(run.info.status, 0) + 1
    parts = [f"{stage} ({', '.join(f'{n} {s}' for s, n in statuses.items())})" for stage, statuses in counts.items()]
    return ", ".join(parts)


def read_failed(
    client: MlflowClient, uri: str, failed: Mapping[str, Sequence[str]], commands: Sequence[str]
) -> list[FailedRun]:
    """Each run of ``report.failed`` (stage -> ids), checked: in the store, not deleted, not
    FINISHED (a finished run belongs in report.runs), and a run of one of ``commands``."""
    out = []
    for stage, ids in failed.items():
        for run_id in ids:
            where = f"report.failed.{stage}: run {run_id!r}"
            run = fetch_run(client, uri, run_id, where)
            if run.info.status == "FINISHED":
                raise ConfigError(
                    f"{where} is FINISHED: a finished run is reported, give it in report.runs.{stage} instead"
                )
            command = run.data.tags.get(TAG_COMMAND, "")
            if command and command not in commands:
                raise ConfigError(
                    f"{where} is a run of fbcl {command}; this report reads runs of "
                    f"{' or '.join('fbcl ' + c for c in commands)}"
                )
            out.append(
                FailedRun(
                    run_id=run.info.run_id,
                    stage=str(stage),
                    name=run.info.run_name or "",
                    status=run.info.status,
                    params=dict(run.data.params),
                    error=run.data.tags.get(TAG_ERROR, ""),
                )
            )
    return out
