"""What every report kind shares: cells summarised over runs (seeds), Markdown and CSV tables, and
the :class:`Report` a kind builds in memory before anything is written.

A cell over several runs is the mean ± the sample standard deviation (ddof = 1) of the runs'
values: the spread a reader would see rerunning one seed, not the standard error of the mean.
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
    from fbcl.reports.runs import RunRecord

log = logging.getLogger(__name__)

DASH = "–"  # an empty cell: no run fills it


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

    @classmethod
    def of(cls, percents: Sequence[float], successes: Sequence[float], starts: Sequence[float]) -> SuccessCell:
        mean, std = mean_std(percents)
        return cls(len(percents), mean, std, mean_std(successes)[0], mean_std(starts)[0])

    def text(self) -> str:
        """The paper's spelling, "92.3% (369/400)"; over several runs "92.3 ± 1.2% (369.3/400)"."""
        if self.mean is None:
            return DASH
        spread = "" if self.std is None else f" ± {self.std:.1f}"
        return f"{self.mean:.1f}{spread}% ({number(self.n)}/{number(self.starts)})"

    def to_dict(self) -> dict[str, Any]:
        return {"runs": self.runs, "mean_pct": self.mean, "std_pct": self.std, "n": self.n, "starts": self.starts}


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
