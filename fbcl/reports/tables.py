"""What every report kind shares: cells summarised over runs (seeds), Markdown and CSV tables, and
the :class:`Report` a kind builds in memory before anything is written.

A cell over several runs is the mean ± the sample standard deviation (ddof = 1) of the runs'
values: the spread a reader would see rerunning one seed, not the standard error of the mean. Each
mean also has its 95 % percentile bootstrap interval over the runs (:class:`Interval`, what a claim
about the mean rests on), and a column's or group's runs their pass rate k/n with its Wilson score
interval (:class:`PassRate`); :mod:`fbcl.reports.stats` computes both.
"""

from __future__ import annotations

import csv
import io
import logging
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from fbcl.reports.runs import FailedRun, RunRecord

log = logging.getLogger(__name__)

DASH = "–"  # an empty cell: no run fills it
MISSING = "missing"  # a cell whose runs all failed (report.failed): no finished run fills it
TEST_MEAN = "test mean"  # the held-out test suite's mean (test/mean_success_rate)


def mean_std(values: Sequence[float]) -> tuple[float | None, float | None]:
    """(mean, sample std) of ``values``; std None under two values, both None for none."""
    vals = [float(v) for v in values if not math.isnan(float(v))]
    if not vals:
        return None, None
    mean = sum(vals) / len(vals)
    if len(vals) < 2:
        return mean, None
    return mean, math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))


def number(value: float | None, decimals: int = 1) -> str:
    """A count or mean as a table shows it: whole numbers without decimals, DASH for none."""
    if value is None:
        return DASH
    if float(value).is_integer():
        return str(int(value))
    return f"{value:.{decimals}f}"


@dataclass
class SuccessCell:
    """Success on one layout (or the mean over layouts) of one column or group, over its runs."""

    runs: int  # how many runs it summarises (seeds)
    mean: float | None  # success, % of the starts, mean over the runs
    std: float | None  # sample std over the runs, percentage points; None under two runs
    n: float | None  # successful episodes, mean over the runs
    starts: float | None  # starts (episodes) per run, mean over the runs (all equal in practice)
    ci: tuple[float, float] | None = None  # the mean's 95 % bootstrap interval over the runs, %

    @classmethod
    def of(cls, percents: Sequence[float], successes: Sequence[float], starts: Sequence[float]) -> SuccessCell:
        mean, std = mean_std(percents)
        ci = Interval.of(percents)
        return cls(len(percents), mean, std, mean_std(successes)[0], mean_std(starts)[0], ci.bounds)

    def point(self) -> tuple[float, float, float] | None:
        """(mean, lo, hi) in % for a figure, None without a value."""
        if self.mean is None or self.ci is None:
            return None
        return self.mean, self.ci[0], self.ci[1]

    def interval_text(self) -> str:
        """ "62.5 [50.0, 75.0]": the mean % and its 95 % interval."""
        lo, hi = self.ci if self.ci is not None else (None, None)
        return Interval(self.mean, lo, hi, self.runs).text()

    def text(self) -> str:
        """The paper's spelling, "92.3% (369/400)"; over several runs "92.3 ± 1.2% (369.3/400)"."""
        if self.mean is None:
            return DASH
        spread = "" if self.std is None else f" ± {self.std:.1f}"
        return f"{self.mean:.1f}{spread}% ({number(self.n)}/{number(self.starts)})"

    def to_dict(self) -> dict[str, Any]:
        return {
            "runs": self.runs,
            "mean_pct": self.mean,
            "std_pct": self.std,
            "ci_pct": None if self.ci is None else list(self.ci),
            "n": self.n,
            "starts": self.starts,
        }


@dataclass
class Interval:
    """A mean over runs with its 95 % percentile bootstrap interval (fbcl.reports.stats.bootstrap_ci)."""

    mean: float | None  # None: no run has a value
    lo: float | None
    hi: float | None
    runs: int  # the values it summarises

    @classmethod
    def of(cls, values: Sequence[float]) -> Interval:
        from fbcl.reports.stats import bootstrap_ci

        vals = [float(v) for v in values if v is not None and not math.isnan(float(v))]
        if not vals:
            return cls(None, None, None, 0)
        lo, hi = bootstrap_ci(vals)
        return cls(sum(vals) / len(vals), lo, hi, len(vals))

    @property
    def bounds(self) -> tuple[float, float] | None:
        return None if self.lo is None or self.hi is None else (self.lo, self.hi)

    def point(self) -> tuple[float, float, float] | None:
        """(mean, lo, hi) for a figure, None without a value."""
        if self.mean is None or self.lo is None or self.hi is None:
            return None
        return self.mean, self.lo, self.hi

    def text(self, decimals: int = 1) -> str:
        if self.mean is None or self.lo is None or self.hi is None:
            return DASH
        return f"{self.mean:.{decimals}f} [{self.lo:.{decimals}f}, {self.hi:.{decimals}f}]"

    def to_json(self, scale: float = 1.0) -> dict[str, Any]:
        """``{"mean": m, "ci": [lo, hi]}``, each divided by ``scale`` (100: % to a fraction)."""
        if self.mean is None or self.lo is None or self.hi is None:
            return {"mean": None, "ci": None}
        return {"mean": self.mean / scale, "ci": [self.lo / scale, self.hi / scale]}


@dataclass
class PassRate:
    """How many of the runs pass every layout (rate >= the run's P_success): k/n and its 95 %
    Wilson score interval (fbcl.reports.stats.wilson_interval)."""

    k: int
    n: int
    lo: float | None  # fractions; None for n = 0
    hi: float | None
    p_success: list[float]  # the distinct thresholds the runs were judged by

    @classmethod
    def of(cls, runs: Sequence[RunRecord], layouts: Sequence[str]) -> PassRate:
        from fbcl.reports.stats import wilson_interval

        k = sum(1 for r in runs if r.passes_all(layouts))
        n = len(runs)
        lo, hi = wilson_interval(k, n) if n else (None, None)
        return cls(k, n, lo, hi, sorted({r.p_success() for r in runs}))

    @property
    def rate(self) -> float | None:
        return self.k / self.n if self.n else None

    def text(self) -> str:
        """ "7/7 (100% [64.6, 100.0])"."""
        if not self.n or self.lo is None or self.hi is None:
            return DASH
        return f"{self.k}/{self.n} ({100.0 * self.k / self.n:.0f}% [{100.0 * self.lo:.1f}, {100.0 * self.hi:.1f}])"

    def threshold_text(self) -> str:
        return ", ".join(f"{p:g}" for p in self.p_success) or DASH

    def to_dict(self) -> dict[str, Any]:
        return {
            "pass": self.k,
            "runs": self.n,
            "pass_rate": self.rate,
            "pass_ci": None if self.lo is None or self.hi is None else [self.lo, self.hi],
            "p_success": self.p_success,
        }


@dataclass
class SpreadCell:
    """Any other number over runs (rounds, frames, wall s, a failure rate): mean ± sample std."""

    mean: float | None
    std: float | None
    decimals: int = 1  # shown with this many decimals

    @classmethod
    def of(cls, values: Sequence[float], decimals: int = 1) -> SpreadCell:
        mean, std = mean_std(values)
        return cls(mean, std, decimals)

    def text(self) -> str:
        if self.mean is None:
            return DASH
        body = f"{self.mean:.{self.decimals}f}"
        return body if self.std is None else f"{body} ± {self.std:.{self.decimals}f}"


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[Any]], align_first_left: bool = True) -> str:
    """A GitHub Markdown table (``|`` in cells escaped), the first column left-aligned."""

    def cell(v: Any) -> str:
        return (DASH if v is None else str(v)).replace("|", "\\|")

    rule = [":---" if i == 0 and align_first_left else "---:" for i in range(len(headers))]
    lines = ["| " + " | ".join(cell(h) for h in headers) + " |", "| " + " | ".join(rule) + " |"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def csv_text(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """CSV with empty fields for missing values and floats rounded to 6 decimals."""

    def value(v: Any) -> Any:
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return ""
        if isinstance(v, float):
            return round(v, 6)
        return v

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(headers)
    writer.writerows([[value(v) for v in row] for row in rows])
    return buf.getvalue()


def short_id(run_id: str) -> str:
    """The first 8 hex digits of a run id, as the MLflow UI shows it."""
    return run_id[:8]


@dataclass
class Report:
    """A report built in memory: the files it will write (name -> text or figure) and its data.

    Building reads and checks every run first; :meth:`write` is the only step that touches disk.
    """

    kind: str
    texts: dict[str, str] = field(default_factory=dict)  # file name -> content (Markdown, CSV)
    figures: dict[str, Any] = field(default_factory=dict)  # file name -> matplotlib Figure (PNG)
    data: dict[str, Any] = field(default_factory=dict)  # the table data, JSON-safe
    summary: str = ""  # fbcl's main table, for the terminal

    def write(self, out_dir: Path) -> list[Path]:
        """Every file into ``out_dir`` (made if missing), each written beside and renamed onto its
        name so that a reader never sees half a table; returns the paths in order."""
        from fbcl.figures import save_figure

        out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        for name, text in self.texts.items():
            path = out_dir / name
            tmp = path.with_name(f".{name}.{os.getpid()}.tmp")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(path)
            log.info("wrote %s", path)
            written.append(path)
        for name, fig in self.figures.items():
            written.append(save_figure(fig, out_dir / name, dpi=120))
        return written


MEAN = "mean"  # the label of the mean row


def failed_lines(failed: Sequence[FailedRun]) -> list[str]:
    """Markdown lines listing the failed jobs' runs (report.failed), none when there are none."""
    if not failed:
        return []
    lines = [
        "",
        f"Failed runs (report.failed), not counted in any cell; a column or group without a finished run "
        f"shows `{MISSING}`:",
        "",
    ]
    for f in failed:
        error = f": {f.error.splitlines()[0][:200]}" if f.error else ""
        lines.append(f"- `{f.run_id}` (stage `{f.stage}`, {f.name or 'unnamed'}, {f.status}{error})")
    return lines


def success_cells(runs: Sequence[RunRecord], layouts: Sequence[str]) -> dict[str, SuccessCell]:
    """Layout (and MEAN) -> success over ``runs``."""
    counts = {r.run_id: {name: r.count(name) for name in layouts} for r in runs}
    cells = {
        name: SuccessCell.of(
            [100.0 * r.rate(name) for r in runs],
            [counts[r.run_id][name][0] for r in runs],
            [counts[r.run_id][name][1] for r in runs],
        )
        for name in layouts
    }
    cells[MEAN] = SuccessCell.of(
        [100.0 * sum(r.rate(name) for name in layouts) / len(layouts) for r in runs],
        [sum(counts[r.run_id][n][0] for n in layouts) for r in runs],
        [sum(counts[r.run_id][n][1] for n in layouts) for r in runs],
    )
    return cells


def test_entries(records: Sequence[RunRecord]) -> list[str]:
    """Every held-out test entry any run logged, in natural order (empty: no run played the suite)."""
    from fbcl.reports.runs import natural_key

    return sorted({e for r in records for e in r.test_entries()}, key=natural_key)


def test_intervals(runs: Sequence[RunRecord], entries: Sequence[str]) -> dict[str, Interval]:
    """Entry (and TEST_MEAN) -> success % over the runs that logged it."""
    out = {e: Interval.of([100.0 * rate for r in runs if (rate := r.test_rate(e)) is not None]) for e in entries}
    out[TEST_MEAN] = Interval.of([100.0 * mean for r in runs if (mean := r.test_mean()) is not None])
    return out
