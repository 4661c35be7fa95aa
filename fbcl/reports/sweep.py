"""``report=sweep``: ``fbcl train`` runs of a parameter sweep, one row group per value of the
``report.by`` params (e.g. ``curriculum.p_success``), each run a row and the group's mean ± sample
std over its runs (seeds) below them.

Where each number comes from (docs/tracking.md; fbcl.training.publish):

* final success per layout: ``final/<ENV>/success_rate``, the final pass of the run's scored network;
* rounds: ``curriculum/round``, the last round's number;
* frames: ``curriculum/frames``, env frames trained over the run at its last round;
* layouts made: the ``new_env`` decisions in ``curriculum/decisions.jsonl`` (Algorithm 2's layouts);
* wall: ``final/wall_s``, the run's training and validation time (resumed parts summed); a run
  recorded before that metric existed gets the MLflow run's start-to-end time instead;
* failures (``sweep_failures.csv`` and the second table): per layout the final pass's collisions,
  what they hit (circle, rectangle edge or corner, wall) and the timeout and immobile episodes,
  from its ``validation/final.json``.

``report.by=[stage]`` groups by pipeline stage (the keys of report.runs) instead of params.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fbcl.config.report import ReportConfig
from fbcl.reports.runs import FAILURE_COUNTS, RunRecord, group_runs, report_layouts
from fbcl.reports.tables import Report, SpreadCell, csv_text, markdown_table, number, short_id

COMMANDS = ("train",)
# The per-run quantities besides success, in table order: (column, decimals of a group's mean).
EXTRAS = (("rounds", 1), ("layouts_made", 1), ("frames", 0), ("wall_s", 0))
SUCCESS_DECIMALS = 1  # success %, as the paper prints it


def run_values(record: RunRecord, layouts: Sequence[str]) -> dict[str, float]:
    """One run's numbers: success % per layout and their mean, rounds, layouts made, frames, wall s."""
    values = {name: 100.0 * record.rate(name) for name in layouts}
    values["mean"] = sum(values[name] for name in layouts) / len(layouts)
    values["rounds"] = record.metric("curriculum/round")
    values["frames"] = record.metric("curriculum/frames")
    assert record.decisions is not None  # read_runs(..., decisions=True) for a sweep
    values["layouts_made"] = float(sum(1 for d in record.decisions if d.get("action") == "new_env"))
    values["wall_s"] = record.metrics.get("final/wall_s", record.wall_s)
    return values


def build(rc: ReportConfig, records: Sequence[RunRecord]) -> Report:
    layouts = report_layouts(rc.layouts, records)
    groups = group_runs(records, rc.by)
    quantities = [*layouts, "mean", *(name for name, _ in EXTRAS)]
    decimals = {**{q: SUCCESS_DECIMALS for q in [*layouts, "mean"]}, **dict(EXTRAS)}
    # a run's own rounds, layouts and frames are whole numbers; its success keeps the decimal
    run_decimals = {q: SUCCESS_DECIMALS if q in layouts or q == "mean" else 0 for q in quantities}
    headers = [
        *rc.by,
        "seed",
        "run",
        *(f"{q} %" for q in [*layouts, "mean"]),
        "rounds",
        "layouts made",
        "frames",
        "wall s",
    ]
    md_rows: list[list[Any]] = []
    csv_rows: list[list[Any]] = []
    data_groups = []
    for key, runs in groups:
        per_run = [run_values(r, layouts) for r in runs]
        for r, values in zip(runs, per_run):
            md_rows.append(
                [
                    *key,
                    r.params.get("seed", "?"),
                    f"`{short_id(r.run_id)}`",
                    *(SpreadCell(values[q], None, run_decimals[q]).text() for q in quantities),
                ]
            )
        spread = {q: SpreadCell.of([v[q] for v in per_run], decimals[q]) for q in quantities}
        md_rows.append(
            [
                *(f"**{k}**" for k in key),
                f"**mean ± std ({len(runs)} runs)**",
                "",
                *(f"**{spread[q].text()}**" for q in quantities),
            ]
        )
        csv_line: list[Any] = [*key, len(runs), " ".join(r.params.get("seed", "?") for r in runs)]
        for q in quantities:
            csv_line += [spread[q].mean, spread[q].std]
        csv_rows.append(csv_line)
        data_groups.append(
            {
                "by": dict(zip(rc.by, key)),
                "runs": [r.run_id for r in runs],
                "values": [{"run_id": r.run_id, **v} for r, v in zip(runs, per_run)],
                "mean": {q: spread[q].mean for q in quantities},
                "std": {q: spread[q].std for q in quantities},
            }
        )
    table = markdown_table(headers, md_rows)
    failures_md, failures_csv, failures_data = failure_table(rc.by, groups, layouts)
    csv_headers = [*rc.by, "runs", "seeds"]
    for q in quantities:
        unit = "_pct" if q in layouts or q == "mean" else ""
        csv_headers += [f"{q}_mean{unit}", f"{q}_std{unit}"]
    md = [
        f"# Sweep over {', '.join(rc.by)}",
        "",
        "fbcl train runs, one row group per value; each run a row (its seed and run id), then the group's "
        "mean ± sample std over its runs. Success: % of the layout's starts in the final pass "
        "(`final/<ENV>/success_rate`); mean: over the layouts. rounds: `curriculum/round`; layouts made: "
        "Algorithm 2's new layouts (`new_env` in `curriculum/decisions.jsonl`); frames: `curriculum/frames`; "
        "wall s: `final/wall_s`, training and validation (resumed parts summed).",
        "",
        table,
    ]
    texts = {"sweep.csv": csv_text(csv_headers, csv_rows)}
    if failures_md:
        md += [
            "",
            "## Failures in the final pass",
            "",
            "Episodes of the layout's starts per run, the group's mean and each run's count in seed order, "
            "for the layouts where a run failed: collisions, split by what the body touched (the nearest "
            "solid feature at the end pose), then timeout and immobile episodes.",
            "",
            failures_md,
        ]
        texts["sweep_failures.csv"] = failures_csv
    return Report(
        kind="sweep",
        texts={"sweep.md": "\n".join(md) + "\n", **texts},
        data={"by": list(rc.by), "layouts": layouts, "groups": data_groups, "failures": failures_data},
        summary=table,
    )


def failure_table(
    by: Sequence[str], groups: Sequence[tuple[tuple[str, ...], Sequence[RunRecord]]], layouts: Sequence[str]
) -> tuple[str, str, list[dict[str, Any]]]:
    """(Markdown, CSV, data) of each group's failed episodes per layout; empty when no run has
    its pass JSON. A layout where no run of the group failed gets no row."""
    if not any(r.failures for _, runs in groups for r in runs):
        return "", "", []
    md_rows: list[list[Any]] = []
    csv_rows: list[list[Any]] = []
    data: list[dict[str, Any]] = []
    for key, runs in groups:
        counted = [r for r in runs if r.failures]
        for name in layouts:
            per_run = [r.failures[name] for r in counted if name in r.failures]
            if not per_run or not any(any(c.values()) for c in per_run):
                continue
            means = {c: sum(p[c] for p in per_run) / len(per_run) for c in FAILURE_COUNTS}
            md_rows.append(
                [*key, name, len(per_run), *(_count_cell(means[c], [p[c] for p in per_run]) for c in FAILURE_COUNTS)]
            )
            csv_rows.append([*key, name, len(per_run), *(means[c] for c in FAILURE_COUNTS)])
            data.append({"by": dict(zip(by, key)), "layout": name, "runs": per_run, "mean": means})
    labels = [c.removeprefix("hit.").replace("_", " ") for c in FAILURE_COUNTS]
    md = markdown_table([*by, "layout", "runs", *labels], md_rows) if md_rows else "No run failed an episode."
    csv = csv_text([*by, "layout", "runs", *(f"{c.replace('.', '_')}_mean" for c in FAILURE_COUNTS)], csv_rows)
    return md, csv, data


def _count_cell(mean: float, values: Sequence[int]) -> str:
    """ "26.7 (29, 44, 7)": the mean and each run's count; one run: its count."""
    if len(values) == 1:
        return str(values[0])
    return f"{number(mean)} ({', '.join(str(v) for v in values)})"
