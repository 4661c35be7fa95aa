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

What a claim rests on (the second table, ``sweep.json`` and ``sweep.png``): each group's mean
success per layout (and over them) with its 95 % percentile bootstrap interval over the group's
runs, and the pass rate over its runs, k/n of the runs whose every layout has final success >= the
run's P_success, with its 95 % Wilson score interval (fbcl.reports.stats). When the runs played the
held-out test suite (``test/<ENV>/success_rate``, ``test/mean_success_rate``), its entries and mean
the same way, in a table of their own. ``sweep_curves.png``: validation success per curriculum
round (``val/<ENV>/success_rate``, step = round) across each group's seeds.

``report.compare`` adds the runs of stages of other stored pipelines as groups of their own;
``report.failed`` names failed jobs' runs: a group of failed runs only shows "missing", and every
failed run is listed under the table and in sweep.json's ``failed``.

sweep.json::

    {"groups": [{"group": "curriculum.p_success=0.9", "runs": 3, "pass": 2, "pass_rate": 0.667,
                 "pass_ci": [0.208, 0.939], "layouts": {"V1": {"mean": 0.98, "ci": [0.96, 1.0]}, ...},
                 "test": {"V1_FRESH": {"mean": 0.9, "ci": [0.85, 0.95]}, ...}, ...}, ...],
     "failed": [RUN_ID, ...], "missing": [GROUP, ...], ...}

Success rates in "layouts", "layout_mean", "test" and "test_mean" are fractions (0..1), as the
metrics; "table" and "values" repeat the first table's numbers in its units (success in %).
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Sequence
from typing import Any

from fbcl.config.report import ReportConfig
from fbcl.reports.runs import (
    BY_STAGE,
    FAILURE_COUNTS,
    FailedRun,
    Group,
    RunRecord,
    group_runs,
    report_layouts,
)
from fbcl.reports.stats import LEVEL, RESAMPLES, SEED
from fbcl.reports.tables import (
    DASH,
    MISSING,
    TEST_MEAN,
    Interval,
    PassRate,
    Report,
    SpreadCell,
    csv_text,
    failed_lines,
    markdown_table,
    number,
    short_id,
    test_entries,
    test_intervals,
)

COMMANDS = ("train",)
CURVES = True  # sweep_curves.png: the rounds' validation across seeds
# The per-run quantities besides success, in table order: (column, decimals of a group's mean).
EXTRAS = (("rounds", 1), ("attempts", 1), ("layouts_made", 1), ("frames", 0), ("wall_s", 0))
SUCCESS_DECIMALS = 1  # success %, as the paper prints it
MEAN = "mean"  # the mean over the layouts
MIN = "min"  # the lowest layout: a run's margin over P_success


def run_values(record: RunRecord, layouts: Sequence[str]) -> dict[str, float | None]:
    """One run's numbers: success % per layout, their mean and minimum, rounds, attempts, layouts
    made, frames, wall s."""
    rates = [100.0 * record.rate(name) for name in layouts]
    values: dict[str, float | None] = dict(zip(layouts, rates, strict=True))
    values[MEAN] = sum(rates) / len(rates)
    values[MIN] = min(rates)
    test_mean = record.test_mean()
    values[TEST_MEAN] = None if test_mean is None else 100.0 * test_mean  # None: no test pass
    values["rounds"] = record.metric("curriculum/round")
    values["frames"] = record.metric("curriculum/frames")
    assert record.decisions is not None  # read_runs(..., decisions=True) for a sweep
    values["layouts_made"] = float(sum(1 for d in record.decisions if d.get("action") == "new_env"))
    # attempt 1 until a restart (curriculum.restart_after) starts the run over
    values["attempts"] = float(1 + sum(1 for d in record.decisions if d.get("action") == "restart"))
    values["wall_s"] = record.metrics.get("final/wall_s", record.wall_s)
    return values


def build(rc: ReportConfig, records: Sequence[RunRecord], failed: Sequence[FailedRun] = ()) -> Report:
    layouts = report_layouts(rc.layouts, records)
    groups = group_runs(records, rc.by, failed, stages=list(rc.runs), sources=[e.name() for e in rc.compare])
    entries = test_entries(records)
    quantities = [*layouts, MEAN, MIN, *([TEST_MEAN] if entries else []), *(name for name, _ in EXTRAS)]
    success_rows = [*layouts, MEAN]
    percents = [*success_rows, MIN, TEST_MEAN]  # the quantities in % of the starts
    decimals = {**{q: SUCCESS_DECIMALS for q in percents}, **dict(EXTRAS)}
    # a run's own rounds, layouts and frames are whole numbers; its success keeps the decimal
    run_decimals = {q: SUCCESS_DECIMALS if q in percents else 0 for q in quantities}
    # runs of report.compare grouped by params: say where each group's runs come from
    show_source = any(g.source for g in groups) and BY_STAGE not in rc.by
    key_headers = (["from"] if show_source else []) + list(rc.by)

    def key_cells(g: Group) -> list[str]:
        return ([g.source or "report.runs"] if show_source else []) + list(g.key)

    headers = [
        *key_headers,
        "seed",
        "run",
        *(f"{q} %" for q in success_rows),
        f"{MIN} %",
        *([f"{TEST_MEAN} %"] if entries else []),
        "rounds",
        "attempts",
        "layouts made",
        "frames",
        "wall s",
    ]
    md_rows: list[list[Any]] = []
    csv_rows: list[list[Any]] = []
    interval_rows: list[list[Any]] = []
    test_rows: list[list[Any]] = []
    json_groups: list[dict[str, Any]] = []
    missing: list[dict[str, Any]] = []
    for g in groups:
        lost = [f.run_id for f in g.failed]
        if g.missing:
            md_rows.append([*key_cells(g), DASH, f"**{MISSING}**", *(MISSING for _ in quantities)])
            interval_rows.append([g.label, 0, DASH, MISSING, MISSING, *(MISSING for _ in success_rows)])
            if entries:
                test_rows.append([g.label, 0, *(MISSING for _ in [*entries, TEST_MEAN])])
            csv_rows.append([*key_cells(g), 0, "", *([None, None] * len(quantities)), g.label, 1, " ".join(lost)])
            missing.append({"group": g.label, "by": dict(zip(rc.by, g.key)), "failed": lost})
            continue
        runs = g.runs
        per_run = [run_values(r, layouts) for r in runs]
        for r, values in zip(runs, per_run):
            md_rows.append(
                [
                    *key_cells(g),
                    r.params.get("seed", "?"),
                    f"`{short_id(r.run_id)}`",
                    *(SpreadCell(values[q], None, run_decimals[q]).text() for q in quantities),
                ]
            )
        spread = {q: SpreadCell.of([x for v in per_run if (x := v[q]) is not None], decimals[q]) for q in quantities}
        failed_note = f", {len(lost)} failed" if lost else ""
        md_rows.append(
            [
                *(f"**{k}**" for k in key_cells(g)),
                f"**mean ± std ({len(runs)} runs{failed_note})**",
                "",
                *(f"**{spread[q].text()}**" for q in quantities),
            ]
        )
        success = {q: Interval.of([x for v in per_run if (x := v[q]) is not None]) for q in success_rows}
        margin = statistics.median(x for v in per_run if (x := v[MIN]) is not None)
        rate = PassRate.of(runs, layouts)
        tests = test_intervals(runs, entries) if entries else {}
        interval_rows.append(
            [
                g.label,
                len(runs),
                rate.threshold_text(),
                rate.text(),
                f"{margin:.{SUCCESS_DECIMALS}f}",
                *(success[q].text() for q in success_rows),
            ]
        )
        if entries:
            tested = sum(1 for r in runs if r.test_entries())
            test_rows.append([g.label, tested, *(tests[e].text() for e in [*entries, TEST_MEAN])])
        csv_line: list[Any] = [*key_cells(g), len(runs), " ".join(r.params.get("seed", "?") for r in runs)]
        for q in quantities:
            csv_line += [spread[q].mean, spread[q].std]
        csv_line += [g.label, 0, " ".join(lost), rate.k, rate.n, rate.rate, rate.lo, rate.hi]
        for q in success_rows:
            csv_line += [success[q].lo, success[q].hi]
        for e in [*entries, TEST_MEAN] if entries else []:
            csv_line += [tests[e].mean, tests[e].lo, tests[e].hi]
        csv_rows.append(csv_line)
        json_groups.append(
            {
                "group": g.label,
                "by": dict(zip(rc.by, g.key)),
                "source": g.source or None,
                "runs": len(runs),
                "run_ids": [r.run_id for r in runs],
                "seeds": [r.params.get("seed") for r in runs],
                "failed": lost,
                "pass": rate.k,
                "pass_rate": rate.rate,
                "pass_ci": [rate.lo, rate.hi],
                "p_success": rate.p_success,
                "layouts": {name: success[name].to_json(100.0) for name in layouts},
                "layout_mean": success[MEAN].to_json(100.0),
                # the margin over P_success: the median over runs of each run's lowest layout
                "layout_min_median": margin / 100.0,
                "test": {e: tests[e].to_json(100.0) for e in entries if tests[e].mean is not None},
                "test_mean": tests[TEST_MEAN].to_json(100.0) if entries and tests[TEST_MEAN].mean is not None else None,
                # the first table's numbers, in its units (success in %): the mean ± std row, each run's row
                "table": {
                    "mean": {q: spread[q].mean for q in quantities},
                    "std": {q: spread[q].std for q in quantities},
                },
                "values": [{"run_id": r.run_id, **v} for r, v in zip(runs, per_run)],
            }
        )
    # the rows of groups with runs only (a missing group's line is shorter); fill them to the header
    csv_headers = [*key_headers, "runs", "seeds"]
    for q in quantities:
        unit = "_pct" if q in percents else ""
        name = q.replace(" ", "_")  # "test mean" -> test_mean_mean_pct
        csv_headers += [f"{name}_mean{unit}", f"{name}_std{unit}"]
    csv_headers += ["group", "missing", "failed", "pass", "pass_n", "pass_rate", "pass_ci_lo", "pass_ci_hi"]
    csv_headers += [f"{q}_ci_{end}_pct" for q in success_rows for end in ("lo", "hi")]
    if entries:
        csv_headers += [f"test_{e}_{part}_pct" for e in entries for part in ("mean", "ci_lo", "ci_hi")]
        csv_headers += ["test_mean_pct", "test_mean_ci_lo_pct", "test_mean_ci_hi_pct"]
    csv_rows = [row + [None] * (len(csv_headers) - len(row)) for row in csv_rows]
    table = markdown_table(headers, md_rows)
    failures_md, failures_csv, failures_data = failure_table(
        key_headers, [(key_cells(g), g.runs) for g in groups if g.runs], layouts, rc.by
    )
    md = [
        f"# Sweep over {', '.join(rc.by)}",
        "",
        "fbcl train runs, one row group per value; each run a row (its seed and run id), then the group's "
        "mean ± sample std over its runs. Success: % of the layout's starts in the final pass "
        "(`final/<ENV>/success_rate`); mean: over the layouts; min: the lowest layout (the run's margin); "
        f"{TEST_MEAN}: the held-out test suite's (`test/mean_success_rate`, when the runs played it). "
        "rounds: `curriculum/round`; attempts: 1 + the run's `restart` decisions; layouts made: "
        "Algorithm 2's new layouts (`new_env` in `curriculum/decisions.jsonl`); frames: `curriculum/frames`; "
        f"wall s: `final/wall_s`, training and validation (resumed parts summed). `{MISSING}`: every run of "
        "the group failed (listed below).",
        "",
        table,
        *failed_lines(failed),
        "",
        "## Means with 95 % intervals over seeds",
        "",
        f"Per group (as sweep.json names it): its finished runs, the P_success its runs were judged by (a "
        f"train run's `curriculum.p_success`), the pass rate over seeds (the runs whose every layout above "
        f"has final success ≥ P_success, k/n, with its {LEVEL:.0%} Wilson score interval), the median over "
        f"its runs of each run's lowest layout (the margin), and each mean "
        f"success % with its {LEVEL:.0%} percentile bootstrap interval over the runs ({RESAMPLES:,} "
        f"resamples, numpy default_rng({SEED}); one run: [x, x]).",
        "",
        markdown_table(
            ["group", "runs", "P_success", "pass", f"median {MIN} %", *(f"{q} %" for q in success_rows)],
            interval_rows,
        ),
    ]
    if entries:
        md += [
            "",
            "## Held-out test suite",
            "",
            "The final network's pass of the held-out test suite (`test/<ENV>/success_rate`; test mean: "
            "`test/mean_success_rate`), layouts and starts the curriculum never saw: success % over the runs "
            "that played it (runs), with its 95 % bootstrap interval.",
            "",
            markdown_table(["group", "runs", *(f"{e} %" for e in [*entries, TEST_MEAN])], test_rows),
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
    from fbcl.reports.figures import interval_figure, learning_curves_figure

    series = []
    by_label = {g["group"]: g for g in json_groups}
    for g in groups:
        entry = by_label.get(g.label)
        points: dict[str, Any] = {}
        if entry is not None:
            points = {name: _point(entry["layouts"][name]) for name in layouts}
            points[MEAN] = _point(entry["layout_mean"])
            points.update({e: _point(v) for e, v in entry["test"].items()})
            if entry["test_mean"] is not None:
                points[TEST_MEAN] = _point(entry["test_mean"])
        series.append((g.label, points))
    panels: list[tuple[str, Sequence[str]]] = [("final pass (validation suite)", success_rows)]
    if entries:
        panels.append(("held-out test suite", [*entries, TEST_MEAN]))
    figures: dict[str, Any] = {
        "sweep.png": interval_figure(
            f"Success per layout and group: mean over seeds, {LEVEL:.0%} bootstrap interval", panels, series
        )
    }
    curves = learning_curves_figure(
        "Validation success per curriculum round\n(the mean over seeds; band: the lowest to the highest seed)",
        layouts,
        [(g.label, [r.history for r in g.runs]) for g in groups],  # every group: the colours of sweep.png
    )
    if curves is not None:
        figures["sweep_curves.png"] = curves
    else:
        md += ["", "No learning curves: the runs logged no round's validation (`val/<ENV>/success_rate`)."]
    data: dict[str, Any] = {
        "kind": "sweep",
        "by": list(rc.by),
        "layouts": layouts,
        "test_entries": entries,
        "level": LEVEL,
        "bootstrap": {"resamples": RESAMPLES, "seed": SEED},
        "groups": json_groups,
        "missing": missing,
        "failed": [f.run_id for f in failed],
        "failures": failures_data,
    }
    texts["sweep.json"] = json.dumps(data, indent=2) + "\n"
    return Report(
        kind="sweep",
        texts={"sweep.md": "\n".join(md) + "\n", **texts},
        figures=figures,
        data=data,
        summary=table,
    )


def _point(value: dict[str, Any]) -> tuple[float, float, float] | None:
    """A sweep.json {"mean", "ci"} as a figure's (mean, lo, hi) in %."""
    if value.get("mean") is None or value.get("ci") is None:
        return None
    lo, hi = value["ci"]
    return 100.0 * value["mean"], 100.0 * lo, 100.0 * hi


def failure_table(
    headers: Sequence[str],
    groups: Sequence[tuple[Sequence[str], Sequence[RunRecord]]],
    layouts: Sequence[str],
    by: Sequence[str] = (),
) -> tuple[str, str, list[dict[str, Any]]]:
    """(Markdown, CSV, data) of each group's failed episodes per layout; empty when no run has
    its pass JSON. A layout where no run of the group failed gets no row. ``groups``: (the group's
    key cells under ``headers``, its runs)."""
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
            data.append({"by": dict(zip(by, key[-len(by) :])), "layout": name, "runs": per_run, "mean": means})
    labels = [c.removeprefix("hit.").replace("_", " ") for c in FAILURE_COUNTS]
    md = markdown_table([*headers, "layout", "runs", *labels], md_rows) if md_rows else "No run failed an episode."
    csv = csv_text([*headers, "layout", "runs", *(f"{c.replace('.', '_')}_mean" for c in FAILURE_COUNTS)], csv_rows)
    return md, csv, data


def _count_cell(mean: float, values: Sequence[int]) -> str:
    """ "26.7 (29, 44, 7)": the mean and each run's count; one run: its count."""
    if len(values) == 1:
        return str(values[0])
    return f"{number(mean)} ({', '.join(str(v) for v in values)})"
