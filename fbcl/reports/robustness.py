"""``report=robustness``: ``fbcl validate`` runs of one model under noise levels, grouped by the
``report.by`` noise params (``world.noise.sensor_std``, ``world.noise.wheel_std``).

A summary (a row per level, a column per layout) and a table per level (a row per layout: success
and the failure rates), each cell over the level's runs (e.g. validation seeds): mean ± sample std.
The runs should play one model; the policies they name are listed, and a warning is logged when
they differ.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from fbcl.config.report import ReportConfig
from fbcl.reports.runs import OUTCOMES, RunRecord, group_runs, report_layouts
from fbcl.reports.tables import MEAN, Report, SpreadCell, csv_text, markdown_table, short_id, success_cells

log = logging.getLogger(__name__)

COMMANDS = ("validate",)


def policy_of(record: RunRecord) -> str:
    """What a validate run played: its policy kind, and the checkpoint for a trained network."""
    kind = record.params.get("policy.kind", "?")
    path = record.params.get("policy.path", "null")
    return kind if path in ("null", "") else f"{kind} {path}"


def _level(by: Sequence[str], key: Sequence[str]) -> str:
    return ", ".join(f"{k}={v}" for k, v in zip(by, key))


def failure_cells(runs: Sequence[RunRecord], layouts: Sequence[str]) -> dict[str, dict[str, SpreadCell]]:
    """Layout -> failure outcome -> its rate in % over ``runs`` (missing metrics stay empty)."""
    return {
        name: {
            outcome: SpreadCell.of([100.0 * r.rate(name, outcome) for r in runs])
            for outcome in OUTCOMES
            if outcome != "success"
        }
        for name in layouts
    }


def build(rc: ReportConfig, records: Sequence[RunRecord]) -> Report:
    layouts = report_layouts(rc.layouts, records)
    groups = group_runs(records, rc.by)
    policies = sorted({policy_of(r) for r in records})
    if len(policies) > 1:
        log.warning("report=robustness: the runs play %d policies (%s), not one model", len(policies), policies)
    summary_rows = []
    sections: list[str] = []
    csv_rows: list[list[Any]] = []
    data_groups = []
    for key, runs in groups:
        cells = success_cells(runs, layouts)
        failures = failure_cells(runs, layouts)
        summary_rows.append([*key, len(runs), *(cells[name].text() for name in [*layouts, MEAN])])
        rows = [[name, cells[name].text(), *(failures[name][o].text() for o in OUTCOMES[1:])] for name in layouts] + [
            [MEAN, cells[MEAN].text(), "", "", ""]
        ]
        ids = ", ".join(f"`{short_id(r.run_id)}`" for r in runs)
        sections += [
            "",
            f"## {_level(rc.by, key)}",
            "",
            f"{len(runs)} run{'s' if len(runs) != 1 else ''}: {ids}",
            "",
            markdown_table(["layout", "success", *(f"{o} %" for o in OUTCOMES[1:])], rows),
        ]
        for name in [*layouts, MEAN]:
            c = cells[name]
            rates = [failures[name][o].mean if name != MEAN else None for o in OUTCOMES[1:]]
            csv_rows.append([*key, name, c.runs, c.mean, c.std, c.n, c.starts, *rates])
        data_groups.append(
            {
                "by": dict(zip(rc.by, key)),
                "runs": [r.run_id for r in runs],
                "cells": {name: cell.to_dict() for name, cell in cells.items()},
                "failures": {name: {o: s.mean for o, s in f.items()} for name, f in failures.items()},
            }
        )
    played = f"the policy {policies[0]}" if len(policies) == 1 else f"the policies {'; '.join(policies)}"
    summary = markdown_table([*rc.by, "runs", *layouts, MEAN], summary_rows)
    md = [
        "# Robustness: success per noise level",
        "",
        f"fbcl validate runs of {played}"
        f", grouped by {', '.join(rc.by)}. A cell: success in % of the layout's starts (successes/starts, "
        "`val/<ENV>/success_rate`); over several runs mean ± sample std and the mean successes.",
        "",
        summary,
        *sections,
    ]
    if len(policies) > 1:
        md[2:2] = ["**The runs play more than one policy**: the levels may not compare one model.", ""]
    headers = [
        *rc.by,
        "layout",
        "runs",
        "success_mean_pct",
        "success_std_pct",
        "n",
        "starts",
        *(f"{o}_mean_pct" for o in OUTCOMES[1:]),
    ]
    return Report(
        kind="robustness",
        texts={"robustness.md": "\n".join(md) + "\n", "robustness.csv": csv_text(headers, csv_rows)},
        data={"by": list(rc.by), "layouts": layouts, "policies": policies, "groups": data_groups},
        summary=summary,
    )
