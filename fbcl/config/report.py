"""Schema of conf/report/*.yaml: what ``fbcl report report=KIND`` reads from finished MLflow runs
and how it lays the numbers out, plus the value checks that need no other package.

Three kinds, picked with ``report=KIND``:

* ``table4``: the paper's Table 4 (success per validation layout and method). Each column is
  declared in ``columns``: the stage of ``runs`` whose runs fill it and, where one stage fills
  several columns (``single``: one training layout per column), the run param that tells them apart.
* ``sweep``: final success per layout, rounds, layouts made, frames and wall time of ``fbcl train``
  runs, one row group per value of the ``by`` params (e.g. ``curriculum.p_success``).
* ``robustness``: ``fbcl validate`` runs of one model, grouped by the noise params in ``by``.

``runs`` maps a pipeline stage to its MLflow run ids (``'report.runs={apf:[ID1],single:[ID2,ID3]}'``);
the pipeline runner fills it with the stages a report ``needs``. ``compare`` adds the finished runs
of stages of other pipelines in the store, named by pipeline and stage, as extra groups (columns of
``table4``); ``failed`` names the runs of failed jobs, whose columns or groups show as missing. The
root ``report`` node is absent (None) unless a kind is chosen, so it changes no other command's
config hash.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fbcl.errors import ConfigError

REPORT_KINDS = ("table4", "sweep", "robustness")


@dataclass
class ColumnConfig:
    """One column of ``report=table4``: which runs fill it and which paper column it sits beside."""

    label: str = ""  # the column's header in fbcl's table, the CSV and the figure (e.g. T2)
    stage: str = ""  # the key of report.runs whose runs fill this column (e.g. single)
    # A run param (a flattened config key, as MLflow logs it) that picks this column's runs out of
    # the stage's, with `value`; null: every run of the stage. T1..T4 are one stage `single`, told
    # apart by the training layout each run trained in (obstacles.name).
    param: str | None = None
    value: str | None = None  # the param's value as MLflow logged it (a string, e.g. T2)
    # The column of the paper's Table 4 (fbcl.reports.paper.PAPER_TABLE4) shown beside this one in
    # the second table and the figure; null: none.
    paper: str | None = None


@dataclass
class CompareConfig:
    """One ``report.compare`` entry: a stage of another pipeline whose runs the report adds.

    ``'report.compare=[{pipeline: defaults_study, stage: train}]'``: in the store, the newest parent
    run of pipeline ``defaults_study`` (tags fbcl.role=pipeline, fbcl.pipeline=defaults_study) and its
    FINISHED child runs tagged fbcl.stage=train (the newest per job, fbcl.job) become one more
    group of a sweep or robustness report (grouped by report.by within it), or one more column of
    table4. Refused before anything is written when the store has no such pipeline, or no finished
    run of that stage in it.
    """

    pipeline: str = ""  # the pipeline's name (its file's `name:`, tag fbcl.pipeline of its parent run)
    stage: str = ""  # the stage of that pipeline whose runs are added (tag fbcl.stage of its jobs)
    # How tables, figures and sweep.json name the added runs; null: "<pipeline>/<stage>". Must differ
    # from the stages of report.runs and report.failed, the other entries' labels and table4's columns.
    label: str | None = None

    def name(self) -> str:
        return self.label if self.label else f"{self.pipeline}/{self.stage}"


@dataclass
class ReportConfig:
    kind: str = ""  # one of REPORT_KINDS: table4 | sweep | robustness (set by conf/report/<kind>.yaml)
    # Pipeline stage -> MLflow run ids of that stage's finished runs (a mapping of lists of
    # strings). The runner fills it with the stages the report needs; standalone, give it on the
    # command line. Typed Any: Hydra merges a `{stage:[...]}` override into a typed dict as into a
    # struct and refuses new stages; check_report_config checks the shape instead.
    runs: Any = None
    # Directory the report's files go to, relative to the working directory (made if missing);
    # null: outputs/reports/<kind>/. The pipeline runner passes outputs/pipelines/<pipeline>/.
    out_dir: str | None = None
    # Validation layouts reported, in this order (canonical names: V1, T2); null: every layout the
    # runs were validated on, in natural order. A run without one of them is refused.
    layouts: list[str] | None = None
    # table4: the columns, left to right (conf/report/table4.yaml declares the paper's six).
    columns: list[ColumnConfig] = field(default_factory=list)
    # table4: also write the paper's Table 4 (below fbcl's, and beside it in the figure).
    paper: bool = True
    # sweep, robustness: run params (flattened config keys, e.g. curriculum.p_success,
    # world.noise.sensor_std) whose values group the runs; one row group per distinct value.
    # `stage` groups by the keys of `runs` instead, in their order (a pipeline's stages).
    by: list[str] = field(default_factory=list)
    # Stages of other pipelines stored in the same MLflow store (and experiment, logger.experiment)
    # to compare with, each {pipeline: NAME, stage: STAGE, label: optional}: see CompareConfig.
    # With compare, report.runs may be null (a report of stored pipelines only).
    compare: list[CompareConfig] = field(default_factory=list)
    # Pipeline stage -> MLflow run ids of its failed jobs (the shape of runs; a stage may list runs
    # in both). Null: none. The report builds from the finished runs, shows "missing" for a column or
    # group without one, and lists these ids (Markdown, and sweep.json's "failed"). Typed Any as runs.
    failed: Any = None


def default_out_dir(kind: str) -> Path:
    """Where a report writes when ``report.out_dir`` is null: outputs/reports/<kind>/."""
    return Path("outputs") / "reports" / kind


def check_report_config(node: Any) -> ReportConfig:
    """The ``report`` node as a checked ReportConfig: a kind chosen and known, runs given, the
    fields of the kind set. Raised before any run is read or file written."""
    if node is None:
        raise ConfigError(
            f"report: no report kind chosen; pick one with report=KIND ({' | '.join(REPORT_KINDS)}), "
            f"e.g. fbcl report report=table4 'report.runs={{apf:[RUN_ID]}}'"
        )
    from omegaconf import OmegaConf

    cfg = node if isinstance(node, ReportConfig) else OmegaConf.to_object(node)
    assert isinstance(cfg, ReportConfig)  # the schema types the node
    if cfg.kind not in REPORT_KINDS:
        raise ConfigError(f"report.kind: {cfg.kind!r} is not a report kind; allowed: {list(REPORT_KINDS)}")
    cfg.runs = report_runs(cfg.runs, compare=bool(cfg.compare))
    cfg.failed = report_failed(cfg.failed, cfg.runs)
    _check_compare(cfg)
    if cfg.out_dir is not None:
        out = Path(cfg.out_dir)
        if not str(cfg.out_dir).strip():
            raise ConfigError("report.out_dir: empty; give a directory, or null for outputs/reports/<kind>/")
        if out.exists() and not out.is_dir():
            raise ConfigError(f"report.out_dir: {cfg.out_dir!r} is a file; give a directory")
    if cfg.layouts is not None and not cfg.layouts:
        raise ConfigError("report.layouts: empty; list the layouts to report (e.g. [V1,V2]) or null for all")
    if cfg.kind == "table4":
        _check_columns(cfg)
    elif not cfg.by:
        example = "curriculum.p_success" if cfg.kind == "sweep" else "world.noise.sensor_std"
        raise ConfigError(f"report.by: report={cfg.kind} groups runs by params; name them, e.g. report.by=[{example}]")
    return cfg


def report_runs(runs: Any, *, compare: bool = False, name: str = "runs") -> dict[str, list[str]]:
    """``report.runs`` as stage -> run ids, refused unless a mapping of lists of strings with at
    least one id; with ``compare`` (report.compare entries given) it may be null or empty.

    Hydra reads an unquoted all-digit id (or one like ``12e45``) as a number, whose spelling is
    lost: such an entry is refused with the quoting that keeps it a string.
    """
    example = f"'report.{name}={{train:[RUN_ID1,RUN_ID2]}}'"
    if compare and (runs is None or runs == {}):
        return {}
    if not runs or not isinstance(runs, dict):
        if name == "failed":
            raise ConfigError(
                f"report.failed: {runs!r} is not a mapping of stages to run ids; e.g. {example}, or null for none"
            )
        raise ConfigError(
            f"report.runs: no runs given (got {runs!r}); map each stage to its MLflow run ids, e.g. {example}"
            ", or name stages of stored pipelines in report.compare"
        )
    out: dict[str, list[str]] = {}
    stage_of: dict[str, str] = {}  # run id -> the stage that lists it: a run counts once in any report
    for stage, ids in runs.items():
        if isinstance(ids, str):
            ids = [ids]
        if ids is None:
            ids = []
        if not isinstance(ids, list):
            raise ConfigError(f"report.{name}.{stage}: {ids!r} is not a list of run ids; e.g. {example}")
        for run_id in ids:
            if not isinstance(run_id, str):
                raise ConfigError(
                    f"report.{name}.{stage}: {run_id!r} is not a run id string (Hydra read it as a "
                    f"{type(run_id).__name__}); quote it: {stage}:['{run_id}']"
                )
            if not run_id.strip():
                raise ConfigError(f"report.{name}.{stage}: an empty run id in {ids}")
        clean = [str(i).strip() for i in ids]
        twice = sorted({i for i in clean if clean.count(i) > 1})
        if twice:
            raise ConfigError(f"report.{name}.{stage}: run {twice[0]!r} is given twice; each run counts once")
        for run_id in clean:
            if run_id in stage_of:
                raise ConfigError(
                    f"report.{name}.{stage}: run {run_id!r} is also given under {stage_of[run_id]!r}; "
                    f"each run counts once"
                )
            stage_of[run_id] = str(stage)
        out[str(stage)] = clean
    if not any(out.values()) and name == "runs" and not compare:
        raise ConfigError(
            f"report.runs: every stage's list is empty ({out}): no finished run to report; give run ids, "
            f"e.g. {example}, or name stages of stored pipelines in report.compare"
        )
    return out


def report_failed(failed: Any, runs: dict[str, list[str]]) -> dict[str, list[str]]:
    """``report.failed`` as stage -> run ids of failed jobs ({} for null), the shape of
    ``report.runs``; a run is finished or failed, never both."""
    if failed is None or failed == {}:
        return {}
    out = report_runs(failed, name="failed")
    finished = {run_id: stage for stage, ids in runs.items() for run_id in ids}
    for stage, ids in out.items():
        for run_id in ids:
            if run_id in finished:
                raise ConfigError(
                    f"report.failed.{stage}: run {run_id!r} is also in report.runs.{finished[run_id]}; a run "
                    f"is finished (report.runs) or failed (report.failed), not both"
                )
    return {stage: ids for stage, ids in out.items() if ids}


def _check_compare(cfg: ReportConfig) -> None:
    """Each report.compare entry names a pipeline and a stage, once, under a label of its own."""
    taken = {stage: "a stage of report.runs" for stage in cfg.runs}
    taken.update({stage: "a stage of report.failed" for stage in cfg.failed if stage not in taken})
    if cfg.kind == "table4":
        for c in cfg.columns:
            taken.setdefault(c.label, "a column of report.columns")
            taken.setdefault(c.stage, "a stage of report.columns")
    pairs: dict[tuple[str, str], int] = {}
    for i, entry in enumerate(cfg.compare):
        key = f"report.compare[{i}]"
        for name in ("pipeline", "stage"):
            value = getattr(entry, name)
            if not isinstance(value, str) or not value.strip():
                raise ConfigError(
                    f"{key}.{name}: {value!r}; an entry names a stored pipeline and one of its stages, "
                    f"e.g. 'report.compare=[{{pipeline: defaults_study, stage: train}}]'"
                )
        if entry.label is not None and not str(entry.label).strip():
            raise ConfigError(f"{key}.label: empty; give a label, or null for {entry.pipeline}/{entry.stage}")
        pair = (entry.pipeline, entry.stage)
        if pair in pairs:
            raise ConfigError(
                f"{key}: pipeline {entry.pipeline!r} stage {entry.stage!r} is also report.compare[{pairs[pair]}]; "
                f"each stage is compared once"
            )
        pairs[pair] = i
        label = entry.name()
        if label in taken:
            raise ConfigError(
                f"{key}.label: {label!r} is already {taken[label]}; give the entry a label of its own "
                f"({key}.label=NAME)"
            )
        taken[label] = f"the label of report.compare[{i}]"


def _check_columns(cfg: ReportConfig) -> None:
    if not cfg.columns:
        raise ConfigError("report.columns: report=table4 needs its columns (conf/report/table4.yaml declares them)")
    labels = [c.label for c in cfg.columns]
    for i, column in enumerate(cfg.columns):
        key = f"report.columns[{i}]"
        if not column.label or not column.stage:
            raise ConfigError(
                f"{key}: a column needs a label and a stage (got label={column.label!r}, stage={column.stage!r})"
            )
        if labels.count(column.label) > 1:
            raise ConfigError(f"{key}.label: {column.label!r} names two columns; labels must differ")
        if (column.param is None) != (column.value is None):
            raise ConfigError(
                f"{key}: param and value go together (got param={column.param!r}, value={column.value!r})"
            )
    known = {c.stage for c in cfg.columns}
    for name, stages in (("runs", cfg.runs), ("failed", cfg.failed)):
        for stage in stages:
            if stage not in known:
                raise ConfigError(
                    f"report.{name}.{stage}: stage {stage!r} fills no column of report.columns; the columns "
                    f"read the stages {sorted(known)}"
                )
