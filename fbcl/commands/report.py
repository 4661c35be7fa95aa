"""``fbcl report``: tables and figures from finished MLflow runs (of fbcl train and fbcl validate).

    fbcl report report=table4 'report.runs={apf:[ID1],single:[ID2,ID3],proposed:[ID4]}'
    fbcl report report=sweep 'report.runs={train:[ID1,ID2,ID3]}' 'report.by=[curriculum.p_success]'
    fbcl report report=robustness 'report.runs={noise:[ID1,ID2]}' report.out_dir=results/noise/

``report=KIND`` picks conf/report/KIND.yaml; ``report.runs`` maps a stage to its run ids (the
pipeline runner fills it); the files go to ``report.out_dir`` (default outputs/reports/KIND/).
Every run is read and checked before anything is written; then the report is itself one MLflow run
(command ``report``) with every file it wrote as an artifact under ``report/``.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from fbcl.commands.overrides import Reads, Why
from fbcl.config.report import ReportConfig, check_report_config, default_out_dir
from fbcl.console import show
from fbcl.errors import ConfigError

SUMMARY = "tables and figures from finished runs: report=table4|sweep|robustness 'report.runs={stage:[RUN_ID]}'"
log = logging.getLogger(__name__)

ARTIFACT_DIR = "report"  # where the report's run keeps the files it wrote
TAG_REPORT = "fbcl.report"  # the report run's kind

# The report fields each kind reads (besides kind, runs, out_dir, layouts).
KIND_FIELDS = {"table4": ("columns", "paper"), "sweep": ("by",), "robustness": ("by",)}
_NOT_READ = (
    "robot",
    "world",
    "obstacles",
    "validation",
    "mutation",
    "agent",
    "curriculum",
    "policy",
    "rollout",
    "bench",
)


def reads(cfg: DictConfig, verb: str | None = None) -> Reads:
    """What ``fbcl report`` reads: ``report`` (its kind's fields) and the store in ``logger``; the
    runs' own settings were fixed when they ran."""
    why: dict[str, Why] = {
        section: f"{{job}} reads finished MLflow runs (report.runs) and never reads {section}; it was "
        f"fixed when those runs ran (set it on their fbcl train / fbcl validate command)"
        for section in (*_NOT_READ, "test", "suite")
    }
    why["resume"] = "{job} makes a new report each time and never resumes a run; drop resume"
    node = cfg.get("report")
    kind = str(node.kind) if node is not None else None
    if kind not in KIND_FIELDS:  # no kind or an unknown one: the config check names it
        return Reads(frozenset({"report"}), why)
    keys = {"report.kind", "report.runs", "report.out_dir", "report.layouts", "report.compare", "report.failed"}
    keys |= {f"report.{name}" for name in KIND_FIELDS[kind]}
    for name in {n for fields in KIND_FIELDS.values() for n in fields}:
        if f"report.{name}" not in keys:
            users = "/".join(k for k, f in KIND_FIELDS.items() if name in f)
            why[f"report.{name}"] = f"{{job}} with report={kind} never reads report.{name} (a report={users} setting)"
    return Reads(frozenset(keys), why)


def prepare(cfg: DictConfig) -> tuple[ReportConfig, Path]:
    """The checked report config and its output directory, before any run is read."""
    if cfg.get("out") not in (None, ""):
        raise ConfigError(
            f"out: fbcl report writes several files into a directory; give it as report.out_dir={cfg.out} "
            f"(out is a single result file of other commands)"
        )
    rc = check_report_config(cfg.get("report"))
    out_dir = Path(rc.out_dir) if rc.out_dir is not None else default_out_dir(rc.kind)
    return rc, out_dir


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    from fbcl.reports import build_report
    from fbcl.tracking import Tracker

    rc, out_dir = prepare(cfg)
    report = build_report(cfg, rc)  # every run and metric checked: nothing written before this
    with Tracker(cfg, command="report", tags={TAG_REPORT: rc.kind}) as tracker:
        files = report.write(out_dir)
        for path in files:
            tracker.log_artifact(path, ARTIFACT_DIR)
    show(f"fbcl report {rc.kind}: {sum(len(v) for v in rc.runs.values())} runs")
    show(report.summary)
    show(f"wrote {', '.join(str(p) for p in files)}")
    if tracker.ui_command:
        show(tracker.ui_command)
    return {
        "kind": rc.kind,
        "run_id": tracker.run_id,
        "out_dir": str(out_dir),
        "files": [str(p) for p in files],
        "table": report.data,
        "ui": tracker.ui_command,
    }
