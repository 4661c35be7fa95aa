"""``report=table4``: the paper's Table 4 from fbcl's runs, and the paper's numbers beside them.

Rows: the validation layouts (``report.layouts``, V1..V9) and their mean; columns: as declared in
``report.columns`` (conf/report/table4.yaml: APF, T1..T4, Proposed), each filled by the runs of
one stage of ``report.runs``, optionally picked out by a run param (the training layout of
``fbcl train curriculum=single`` runs). A cell is the success rate of the run's full suite pass in
% of the layout's starts with the successes, "92.3% (369/400)"; over several runs (seeds) the mean
± sample std of the percentages and the mean successes. The mean row is, per run, the mean over
the rows' layouts, then summarised over the runs.

Below it, each cell's mean with its 95 % bootstrap interval over the runs and, per column, the pass
rate over its runs (every layout at success >= the run's P_success) with its Wilson interval.
``report.compare`` adds a column per stage of another stored pipeline; a column whose runs all
failed (``report.failed``) shows "missing", and the failed runs are listed. Where runs played the
held-out test suite (``fbcl train``'s test pass, ``test/<ENV>/success_rate``), a second table gives
each column's test success per entry with its interval ("–": the column's runs have no test pass,
as a ``validate`` run of the validation suite). Figures: ``table4.png``
(each column's means with their intervals beside the paper's) and ``table4_curves.png`` (the train
columns' validation success per curriculum round across seeds).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fbcl.config.report import ColumnConfig, ReportConfig
from fbcl.errors import ConfigError
from fbcl.reports.paper import PAPER_TABLE4, PAPER_TABLE4_MISPRINTS, PaperCell
from fbcl.reports.runs import FailedRun, RunRecord, report_layouts
from fbcl.reports.tables import (
    DASH,
    MEAN,
    MISSING,
    TEST_MEAN,
    PassRate,
    Report,
    SuccessCell,
    csv_text,
    failed_lines,
    markdown_table,
    short_id,
    success_cells,
    test_entries,
    test_intervals,
)

COMMANDS = ("train", "validate")  # the runs a column may hold: a trained network's or a policy's pass
CURVES = True  # the train columns' learning curves
PASS_ROW = "pass"  # the intervals table's row of the pass rate over seeds


def check_columns(columns: Sequence[ColumnConfig]) -> None:
    """Every ``paper`` reference names a column of the paper's Table 4."""
    for i, column in enumerate(columns):
        if column.paper is not None and column.paper not in PAPER_TABLE4:
            raise ConfigError(
                f"report.columns[{i}].paper: {column.paper!r} is not a column of the paper's Table 4; "
                f"allowed: {list(PAPER_TABLE4)} or null"
            )


def column_runs(columns: Sequence[ColumnConfig], records: Sequence[RunRecord]) -> dict[str, list[RunRecord]]:
    """Column label -> its runs; a run that fills no column is refused (a wrong stage or param
    value would otherwise vanish from the table unnoticed)."""
    out: dict[str, list[RunRecord]] = {c.label: [] for c in columns}
    for record in records:
        placed = False
        for column in columns:
            if column.stage != record.stage:
                continue
            if column.param is not None and record.params.get(column.param) != column.value:
                continue
            out[column.label].append(record)
            placed = True
        if not placed:
            options = [
                f"{c.label} ({c.param}={c.value})" if c.param else c.label for c in columns if c.stage == record.stage
            ]
            params = sorted({c.param for c in columns if c.stage == record.stage and c.param})
            found = ", ".join(f"{p}={record.params.get(p, '(absent)')}" for p in params)
            raise ConfigError(
                f"{record.where} fills no column of stage {record.stage!r}: it has {found}; the "
                f"columns take {', '.join(options)}"
            )
    return out


def compare_columns(rc: ReportConfig) -> list[ColumnConfig]:
    """One column per report.compare entry, after the declared ones: its runs' records carry the
    entry's label as their stage."""
    return [ColumnConfig(label=entry.name(), stage=entry.name()) for entry in rc.compare]


def failed_columns(columns: Sequence[ColumnConfig], failed: Sequence[FailedRun]) -> dict[str, list[FailedRun]]:
    """Column label -> the failed runs that would have filled it (its stage, and its param's value
    when it has one; a failed run that never logged the param counts for each column of its stage)."""
    out: dict[str, list[FailedRun]] = {c.label: [] for c in columns}
    for f in failed:
        for column in columns:
            if column.stage != f.stage:
                continue
            if column.param is not None and f.params.get(column.param, column.value) != column.value:
                continue
            out[column.label].append(f)
    return out


def paper_cells(column: str, layouts: Sequence[str]) -> dict[str, PaperCell | None]:
    """The paper's cells of ``column`` for ``layouts`` (None where the paper has no such layout),
    and their mean (the printed percentages averaged, the counts summed; not printed in the paper)."""
    table = PAPER_TABLE4[column]
    cells: dict[str, PaperCell | None] = {name: table.get(name) for name in layouts}
    present = [c for c in cells.values() if c is not None]
    cells[MEAN] = (
        PaperCell(
            round(sum(c.percent for c in present) / len(present), 2),
            sum(c.successes for c in present),
            sum(c.trials for c in present),
        )
        if present
        else None
    )
    return cells


def _paper_header(label: str, column: ColumnConfig) -> str:
    """The paper table's header: fbcl's label, and the paper's column name where it differs."""
    return label if column.paper == label else f"{label} (paper: {column.paper})"


def _paper_text(cell: PaperCell | None) -> str:
    return DASH if cell is None else f"{cell.percent:.1f}% ({cell.successes}/{cell.trials})"


def build(rc: ReportConfig, records: Sequence[RunRecord], failed: Sequence[FailedRun] = ()) -> Report:
    """The table (Markdown, CSV, figures) from checked runs; every missing metric raises here."""
    check_columns(rc.columns)
    columns = [*rc.columns, *compare_columns(rc)]
    layouts = report_layouts(rc.layouts, records)
    by_column = column_runs(columns, records)
    failed_by_column = failed_columns(columns, failed)
    cells = {label: success_cells(runs, layouts) for label, runs in by_column.items() if runs}
    passes = {label: PassRate.of(runs, layouts) for label, runs in by_column.items() if runs}
    missing = [c.label for c in columns if not by_column[c.label] and failed_by_column[c.label]]
    rows = [*layouts, MEAN]
    labels = [c.label for c in columns]

    def cell_of(label: str, row: str) -> SuccessCell | None:
        return cells[label][row] if label in cells else None

    def text_of(label: str, row: str, intervals: bool = False) -> str:
        cell = cell_of(label, row)
        if cell is None:
            return MISSING if label in missing else DASH
        return cell.interval_text() if intervals else cell.text()

    fbcl_table = markdown_table(
        ["layout", *labels], [[row, *(text_of(label, row) for label in labels)] for row in rows]
    )
    interval_rows = [[row, *(text_of(label, row, intervals=True) for label in labels)] for row in rows]
    interval_rows.append(
        [
            f"{PASS_ROW} (every layout ≥ P_success)",
            *(passes[label].text() if label in passes else (MISSING if label in missing else DASH) for label in labels),
        ]
    )
    interval_rows.append(
        ["P_success", *(passes[label].threshold_text() if label in passes else DASH for label in labels)]
    )
    paper_columns = [c for c in rc.columns if c.paper is not None]
    paper = {c.label: paper_cells(str(c.paper), layouts) for c in paper_columns} if rc.paper else {}
    md = [
        "# Table 4: success rates of reaching the goal with collision avoidance",
        "",
        "fbcl's runs. A cell: success in % of the layout's validation starts (successes/starts) in the "
        "run's full suite pass (fbcl train: the final pass, `final/<ENV>/success_rate`; fbcl validate: "
        "`val/<ENV>/success_rate`). Over several runs (seeds): mean ± sample std of the percentages, and "
        f"the mean successes. `{MEAN}`: per run the mean over the layouts above, then over the runs. "
        f"`{MISSING}`: every run of the column failed (listed below).",
        "",
        fbcl_table,
        "",
        "Runs per column:",
        "",
    ]
    compared = {
        e.name(): f"report.compare[{i}]: pipeline `{e.pipeline}`, stage `{e.stage}`" for i, e in enumerate(rc.compare)
    }
    for column in columns:
        runs = by_column[column.label]
        picked = f", {column.param}={column.value}" if column.param else ""
        ids = ", ".join(f"`{short_id(r.run_id)}`" for r in runs) or (MISSING if column.label in missing else "none")
        lost = failed_by_column[column.label]
        also = f"; failed: {', '.join(f'`{short_id(f.run_id)}`' for f in lost)}" if lost else ""
        origin = compared.get(column.label, f"stage `{column.stage}`{picked}")
        md.append(f"- {column.label} ({origin}): {ids}{also}")
    md += failed_lines(failed)
    md += [
        "",
        "## Means with 95 % intervals over seeds",
        "",
        "Each mean of the table above with its 95 % percentile bootstrap interval over the column's runs "
        "(10,000 resamples, numpy default_rng(0); one run: [x, x]), in %. "
        f"`{PASS_ROW}`: the runs whose every layout above has success ≥ the run's P_success (a train run's "
        "`curriculum.p_success`, a validate run's `validation.p_success`), k/n with its 95 % Wilson score "
        "interval.",
        "",
        markdown_table(["layout", *labels], interval_rows),
    ]
    entries = test_entries(records)
    tests = {label: test_intervals(runs, entries) for label, runs in by_column.items() if runs} if entries else {}
    if entries:
        md += [
            "",
            "## Held-out test suite",
            "",
            "The final network of each column's runs on the held-out test suite (`test/<ENV>/success_rate`; "
            f"`{TEST_MEAN}`: `test/mean_success_rate`), layouts and starts the curriculum never saw and never "
            "selected on: success % over the runs that played it, with its 95 % bootstrap interval, and "
            f"those runs' count in the last row. `{DASH}`: no run of the column played the suite.",
            "",
            markdown_table(
                ["entry", *labels],
                [
                    *(
                        [entry, *(tests[label][entry].text() if label in tests else DASH for label in labels)]
                        for entry in [*entries, TEST_MEAN]
                    ),
                    ["runs", *(str(tests[label][TEST_MEAN].runs) if label in tests else "0" for label in labels)],
                ],
            ),
        ]
    if paper:
        md += [
            "",
            "## The paper's Table 4",
            "",
            "As printed: success rate (# of success/# of trials), for the layouts above; the mean row is "
            "fbcl's (the printed percentages averaged, the counts summed), not the paper's.",
            "",
            markdown_table(
                ["layout", *(_paper_header(label, rc.columns[labels.index(label)]) for label in paper)],
                [[row, *(_paper_text(paper[label][row]) for label in paper)] for row in rows],
            ),
        ]
        misprints = [
            f"{col} {row}" for col, row in sorted(PAPER_TABLE4_MISPRINTS) if row in layouts and col in paper_refs(rc)
        ]
        if misprints:
            md += ["", f"Printed so in the paper, the percentage disagreeing with the counts: {', '.join(misprints)}."]
    headers = ["layout"]
    for label in labels:
        headers += [f"{label}_mean_pct", f"{label}_std_pct", f"{label}_n", f"{label}_starts", f"{label}_runs"]
    for label in labels:
        headers += [f"{label}_ci_lo_pct", f"{label}_ci_hi_pct"]
    csv_rows: list[list[Any]] = []
    for row in rows:
        line: list[Any] = [row]
        for label in labels:
            c = cell_of(label, row)
            line += [None] * 4 + [0] if c is None else [c.mean, c.std, c.n, c.starts, c.runs]
        for label in labels:
            c = cell_of(label, row)
            line += [None, None] if c is None or c.ci is None else list(c.ci)
        csv_rows.append(line)
    data: dict[str, Any] = {
        "layouts": layouts,
        "columns": {
            c.label: {
                "stage": c.stage,
                "param": c.param,
                "value": c.value,
                "paper": c.paper,
                "runs": [r.run_id for r in by_column[c.label]],
                "cells": {row: cell.to_dict() for row, cell in cells.get(c.label, {}).items()},
                **_pass_fields(passes.get(c.label)),
                "missing": c.label in missing,
                "failed": [f.run_id for f in failed_by_column[c.label]],
            }
            for c in columns
        },
        "paper": {
            label: {row: None if cell is None else cell._asdict() for row, cell in column.items()}
            for label, column in paper.items()
        },
        "failed": [f.run_id for f in failed],
        "test": {
            label: {entry: {**interval.to_json(100.0), "runs": interval.runs} for entry, interval in column.items()}
            for label, column in tests.items()
        },
    }
    from fbcl.reports.figures import learning_curves_figure, table4_figure

    figures = {"table4.png": table4_figure(layouts, labels, cells, paper, MEAN, missing)}
    # the train columns only: a validate run (the APF) plays once and has no rounds
    trained = [(c.label, [r.history for r in by_column[c.label] if r.command == "train"]) for c in columns]
    curves = learning_curves_figure(
        "Validation success per curriculum round\n(the mean over seeds; band: the lowest to the highest seed)",
        layouts,
        trained,
    )
    if curves is not None:
        figures["table4_curves.png"] = curves
    else:
        md += ["", "No learning curves: no train run of the columns logged a round's validation (`val/<ENV>/...`)."]
    return Report(
        kind="table4",
        texts={"table4.md": "\n".join(md) + "\n", "table4.csv": csv_text(headers, csv_rows)},
        figures=figures,
        data=data,
        summary=fbcl_table,
    )


def _pass_fields(rate: PassRate | None) -> dict[str, Any]:
    """A column's pass rate in its data: pass (k), pass_n (n), pass_rate, pass_ci, p_success."""
    if rate is None:
        return {"pass": 0, "pass_n": 0, "pass_rate": None, "pass_ci": None, "p_success": []}
    fields = rate.to_dict()
    fields["pass_n"] = fields.pop("runs")
    return fields


def paper_refs(rc: ReportConfig) -> set[str]:
    """The paper columns the report's columns name."""
    return {str(c.paper) for c in rc.columns if c.paper is not None}
