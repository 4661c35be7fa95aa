"""``fbcl report``'s library: reading finished MLflow runs, each kind's tables and figures, and the
paper's numbers they are set beside.

:func:`build_report` does everything that can fail (the config, every run and metric) and returns
a :class:`~fbcl.reports.tables.Report` in memory; writing it and tracking it is the command's
(fbcl.commands.report), so that a bad run id fails before any file or MLflow run exists.
One module per role: :mod:`.runs` (reading and checking runs, grouping them), :mod:`.sources`
(the stages of other stored pipelines, ``report.compare``, and the failed jobs' runs,
``report.failed``), :mod:`.stats` (bootstrap and Wilson intervals), :mod:`.tables` (cells,
Markdown, CSV), :mod:`.paper` (the paper's Table 4), :mod:`.figures`, and one module per kind
(:mod:`.table4`, :mod:`.sweep`, :mod:`.robustness`).
"""

from __future__ import annotations

from typing import Any

from fbcl.config.report import ReportConfig, check_report_config
from fbcl.errors import ConfigError
from fbcl.reports.tables import Report

__all__ = ["Report", "build_report", "kind_module"]


def kind_module(kind: str) -> Any:
    """The module that builds ``kind``: its ``COMMANDS``, ``CURVES`` (whether it draws learning
    curves, so reads the rounds' validation) and ``build(rc, records, failed)``."""
    from fbcl.reports import robustness, sweep, table4

    return {"table4": table4, "sweep": sweep, "robustness": robustness}[kind]


def build_report(cfg: Any, rc: ReportConfig | None = None) -> Report:
    """The report ``cfg.report`` asks for, from the runs in the store ``cfg`` names (checked first)."""
    from fbcl.reports.runs import open_store, read_runs, sources_of
    from fbcl.reports.sources import compare_sources, read_failed

    rc = rc if rc is not None else check_report_config(cfg.report)
    module = kind_module(rc.kind)
    uri, client = open_store(cfg)
    sources = [*sources_of(rc.runs), *compare_sources(cfg, rc, client, uri)]
    failed = read_failed(client, uri, rc.failed, module.COMMANDS)
    records = read_runs(cfg, sources, module.COMMANDS, decisions=rc.kind == "sweep", curves=module.CURVES)
    if not records:
        raise ConfigError(
            f"report.runs: no finished run to report ({len(failed)} failed: report.failed); give finished runs "
            f"in report.runs or stages of stored pipelines in report.compare"
        )
    report: Report = module.build(rc, records, failed)
    return report
