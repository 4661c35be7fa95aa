"""``report=table4``: the paper's Table 4 from fbcl's runs, and the paper's numbers beside them.

Rows: the validation layouts (``report.layouts``, V1..V9) and their mean; columns: as declared in
``report.columns`` (conf/report/table4.yaml: APF, T1..T4, Proposed), each filled by the runs of
one stage of ``report.runs``, optionally picked out by a run param (the training layout of
``fbcl train curriculum=single`` runs). A cell is the success rate of the run's full suite pass in
% of the layout's starts with the successes, "92.3% (369/400)"; over several runs (seeds) the mean
± sample std of the percentages and the mean successes. The mean row is, per run, the mean over
the rows' layouts, then summarised over the runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fbcl.config.report import ColumnConfig, ReportConfig
from fbcl.errors import ConfigError
from fbcl.reports.paper import PAPER_TABLE4, PAPER_TABLE4_MISPRINTS, PaperCell
from fbcl.reports.runs import RunRecord, report_layouts
from fbcl.reports.tables import DASH, MEAN, Report, SuccessCell, csv_text, markdown_table, short_id, success_cells

COMMANDS = ("train", "validate")  # the runs a column may hold: a trained network's or a policy's pass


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


def build(rc: ReportConfig, records: Sequence[RunRecord]) -> Report:
    """The table (Markdown, CSV, figure) from checked runs; every missing metric raises here."""
    check_columns(rc.columns)
    layouts = report_layouts(rc.layouts, records)
    by_column = column_runs(rc.columns, records)
    cells = {label: success_cells(runs, layouts) for label, runs in by_column.items() if runs}
    rows = [*layouts, MEAN]
    labels = [c.label for c in rc.columns]

    def cell_of(label: str, row: str) -> SuccessCell | None:
        return cells[label][row] if label in cells else None

    def text_of(label: str, row: str) -> str:
        cell = cell_of(label, row)
        return DASH if cell is None else cell.text()

    fbcl_table = markdown_table(
        ["layout", *labels], [[row, *(text_of(label, row) for label in labels)] for row in rows]
    )
    paper_columns = [c for c in rc.columns if c.paper is not None]
    paper = {c.label: paper_cells(str(c.paper), layouts) for c in paper_columns} if rc.paper else {}
    md = [
        "# Table 4: success rates of reaching the goal with collision avoidance",
        "",
        "fbcl's runs. A cell: success in % of the layout's validation starts (successes/starts) in the "
        "run's full suite pass (fbcl train: the final pass, `final/<ENV>/success_rate`; fbcl validate: "
        "`val/<ENV>/success_rate`). Over several runs (seeds): mean ± sample std of the percentages, and "
        f"the mean successes. `{MEAN}`: per run the mean over the layouts above, then over the runs.",
        "",
        fbcl_table,
        "",
        "Runs per column:",
        "",
    ]
    for column in rc.columns:
        runs = by_column[column.label]
        picked = f", {column.param}={column.value}" if column.param else ""
        ids = ", ".join(f"`{short_id(r.run_id)}`" for r in runs) or "none"
        md.append(f"- {column.label} (stage `{column.stage}`{picked}): {ids}")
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
    csv_rows: list[list[Any]] = []
    for row in rows:
        line: list[Any] = [row]
        for label in labels:
            c = cell_of(label, row)
            line += [None] * 4 + [0] if c is None else [c.mean, c.std, c.n, c.starts, c.runs]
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
            }
            for c in rc.columns
        },
        "paper": {
            label: {row: None if cell is None else cell._asdict() for row, cell in column.items()}
            for label, column in paper.items()
        },
    }
    from fbcl.reports.figures import table4_figure

    figure = table4_figure(layouts, labels, cells, paper, MEAN)
    return Report(
        kind="table4",
        texts={"table4.md": "\n".join(md) + "\n", "table4.csv": csv_text(headers, csv_rows)},
        figures={"table4.png": figure},
        data=data,
        summary=fbcl_table,
    )


def paper_refs(rc: ReportConfig) -> set[str]:
    """The paper columns the report's columns name."""
    return {str(c.paper) for c in rc.columns if c.paper is not None}
