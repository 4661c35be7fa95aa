"""``report=robustness``: ``fbcl validate`` runs of one model under noise levels, grouped by the
``report.by`` noise params (``world.noise.sensor_std``, ``world.noise.wheel_std``).

A summary (a row per level, a column per layout) and a table per level (a row per layout: success
and the failure rates), each cell over the level's runs (e.g. validation seeds): mean ± sample std.
The runs should play one model; the policies they name are listed, and a warning is logged when
they differ.

Each mean also has its 95 % percentile bootstrap interval over the level's runs, and each level the
pass rate over its runs (every layout at success >= the run's ``validation.p_success``) with its
Wilson score interval: a table of them and ``robustness.png`` (the means with their intervals per
layout and level). Validate runs play one pass and have no curriculum rounds, so this report has no
learning curves. ``report.compare`` adds levels of another stored pipeline's stage as groups of their
own; a level of failed runs only (``report.failed``) shows "missing".
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from fbcl.config.report import ReportConfig
from fbcl.reports.runs import OUTCOMES, FailedRun, RunRecord, group_runs, report_layouts
from fbcl.reports.tables import (
    DASH,
    MEAN,
    MISSING,
    PassRate,
    Report,
    SpreadCell,
    csv_text,
    failed_lines,
    markdown_table,
    short_id,
    success_cells,
)

log = logging.getLogger(__name__)

COMMANDS = ("validate",)
# Learning curves do not apply: a validate run is one pass of a fixed policy, no curriculum rounds
# (no val/<ENV>/success_rate per round), so there is nothing to draw per round.
CURVES = False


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


def build(rc: ReportConfig, records: Sequence[RunRecord], failed: Sequence[FailedRun] = ()) -> Report:
    layouts = report_layouts(rc.layouts, records)
    groups = group_runs(records, rc.by, failed, stages=list(rc.runs), sources=[e.name() for e in rc.compare])
    policies = sorted({policy_of(r) for r in records})
    if len(policies) > 1:
        log.warning("report=robustness: the runs play %d policies (%s), not one model", len(policies), policies)
    show_source = any(g.source for g in groups)
    key_headers = (["from"] if show_source else []) + list(rc.by)
    summary_rows = []
    interval_rows = []
    sections: list[str] = []
    csv_rows: list[list[Any]] = []
    data_groups = []
    series: list[tuple[str, dict[str, tuple[float, float, float] | None]]] = []
    for g in groups:
        key_cells = ([g.source or "report.runs"] if show_source else []) + list(g.key)
        lost = [f.run_id for f in g.failed]
        if g.missing:
            summary_rows.append([*key_cells, 0, *(MISSING for _ in [*layouts, MEAN])])
            interval_rows.append([g.label, 0, DASH, MISSING, *(MISSING for _ in [*layouts, MEAN])])
            sections += ["", f"## {g.label}", "", f"{MISSING}: every run failed ({', '.join(f'`{i}`' for i in lost)})"]
            data_groups.append({"by": dict(zip(rc.by, g.key)), "group": g.label, "missing": True, "failed": lost})
            series.append((g.label, {}))
            continue
        runs = g.runs
        cells = success_cells(runs, layouts)
        failures = failure_cells(runs, layouts)
        rate = PassRate.of(runs, layouts)
        summary_rows.append([*key_cells, len(runs), *(cells[name].text() for name in [*layouts, MEAN])])
        interval_rows.append(
            [
                g.label,
                len(runs),
                rate.threshold_text(),
                rate.text(),
                *(cells[n].interval_text() for n in [*layouts, MEAN]),
            ]
        )
        rows = [[name, cells[name].text(), *(failures[name][o].text() for o in OUTCOMES[1:])] for name in layouts] + [
            [MEAN, cells[MEAN].text(), "", "", ""]
        ]
        ids = ", ".join(f"`{short_id(r.run_id)}`" for r in runs)
        also = f"; failed: {', '.join(f'`{short_id(i)}`' for i in lost)}" if lost else ""
        sections += [
            "",
            f"## {g.label}",
            "",
            f"{len(runs)} run{'s' if len(runs) != 1 else ''}: {ids}{also}",
            "",
            markdown_table(["layout", "success", *(f"{o} %" for o in OUTCOMES[1:])], rows),
        ]
        for name in [*layouts, MEAN]:
            c = cells[name]
            rates = [failures[name][o].mean if name != MEAN else None for o in OUTCOMES[1:]]
            lo, hi = c.ci if c.ci is not None else (None, None)
            csv_rows.append([*key_cells, name, c.runs, c.mean, c.std, c.n, c.starts, *rates, lo, hi])
        data_groups.append(
            {
                "by": dict(zip(rc.by, g.key)),
                "group": g.label,
                "source": g.source or None,
                "runs": [r.run_id for r in runs],
                "cells": {name: cell.to_dict() for name, cell in cells.items()},
                "failures": {name: {o: s.mean for o, s in f.items()} for name, f in failures.items()},
                **{k: v for k, v in rate.to_dict().items() if k != "runs"},
                "missing": False,
                "failed": lost,
            }
        )
        series.append((g.label, {n: c.point() for n, c in cells.items()}))
    played = f"the policy {policies[0]}" if len(policies) == 1 else f"the policies {'; '.join(policies)}"
    summary = markdown_table([*key_headers, "runs", *layouts, MEAN], summary_rows)
    md = [
        "# Robustness: success per noise level",
        "",
        f"fbcl validate runs of {played}"
        f", grouped by {', '.join(rc.by)}. A cell: success in % of the layout's starts (successes/starts, "
        "`val/<ENV>/success_rate`); over several runs mean ± sample std and the mean successes. "
        f"`{MISSING}`: every run of the level failed (listed below).",
        "",
        summary,
        *failed_lines(failed),
        "",
        "## Means with 95 % intervals",
        "",
        "Per level: its finished runs, the P_success they were judged by (`validation.p_success`), the pass "
        "rate over the runs (every layout at success ≥ P_success, k/n, with its 95 % Wilson score interval), "
        "and each mean success % with its 95 % percentile bootstrap interval over the runs (10,000 "
        "resamples, numpy default_rng(0); one run: [x, x]).",
        "",
        markdown_table(["level", "runs", "P_success", "pass", *(f"{n} %" for n in [*layouts, MEAN])], interval_rows),
        *sections,
    ]
    if len(policies) > 1:
        md[2:2] = ["**The runs play more than one policy**: the levels may not compare one model.", ""]
    headers = [
        *key_headers,
        "layout",
        "runs",
        "success_mean_pct",
        "success_std_pct",
        "n",
        "starts",
        *(f"{o}_mean_pct" for o in OUTCOMES[1:]),
        "success_ci_lo_pct",
        "success_ci_hi_pct",
    ]
    from fbcl.reports.figures import interval_figure

    figure = interval_figure(
        "Success per layout and noise level: mean over runs, 95 % bootstrap interval",
        [("validation suite", [*layouts, MEAN])],
        series,
    )
    return Report(
        kind="robustness",
        texts={"robustness.md": "\n".join(md) + "\n", "robustness.csv": csv_text(headers, csv_rows)},
        figures={"robustness.png": figure},
        data={
            "by": list(rc.by),
            "layouts": layouts,
            "policies": policies,
            "groups": data_groups,
            "failed": [f.run_id for f in failed],
        },
        summary=summary,
    )
