"""The reports' figures, on pyplot-free figures (fbcl.figures)."""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from fbcl.figures import BLUE, new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

PAPER_GREY = "#9e9e9e"  # the paper's bars: neutral, so fbcl's stand out


def table4_figure(
    layouts: Sequence[str],
    labels: Sequence[str],
    cells: Mapping[str, Mapping[str, Any]],
    paper: Mapping[str, Mapping[str, Any]],
    mean: str,
    missing: Collection[str] = (),
) -> Figure:
    """Success per layout, one panel per method: fbcl's bar (the mean over seeds, its 95 % interval
    as the error bar) beside the paper's. ``cells``: label -> row -> SuccessCell (absent: no runs);
    ``paper``: label -> row -> PaperCell or None (absent: not compared)."""
    rows = [*layouts, mean]
    ncols = min(3, max(1, len(labels)))
    nrows = math.ceil(len(labels) / ncols)
    fig = new_figure((4.2 * ncols, 2.8 * nrows + 0.5), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharey=True)
    width = 0.4
    x = list(range(len(rows)))
    for i, label in enumerate(labels):
        ax = axes[i // ncols][i % ncols]
        mine = cells.get(label)
        if mine is not None:
            values = [mine[r].mean if mine[r].mean is not None else 0.0 for r in rows]
            cis = [mine[r].ci or (v, v) for r, v in zip(rows, values)]
            errors = [
                [max(0.0, v - lo) for v, (lo, _) in zip(values, cis)],
                [max(0.0, hi - v) for v, (_, hi) in zip(values, cis)],
            ]
            ax.bar(
                [v - width / 2 for v in x],
                values,
                width,
                yerr=errors if any(any(e) for e in errors) else None,  # the 95 % interval; none for one run
                color=BLUE,
                label="fbcl",
                error_kw={"elinewidth": 0.8, "capsize": 2},
            )
        theirs = paper.get(label)
        if theirs is not None:
            values = [c.percent if (c := theirs[r]) is not None else 0.0 for r in rows]
            ax.bar([v + width / 2 for v in x], values, width, color=PAPER_GREY, label="paper")
        runs = mine[mean].runs if mine is not None else 0
        what = "missing: its runs failed" if label in missing else f"{runs or 'no'} run{'s' if runs != 1 else ''}"
        ax.set_title(f"{label} ({what})", fontsize=9)
        ax.set_xticks(x, rows, fontsize=7)
        ax.set_xlim(-0.6, len(rows) - 0.4)  # the same slots whichever bars a panel has
        ax.set_ylim(0, 105)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(axis="y", alpha=0.3)
        if i % ncols == 0:
            ax.set_ylabel("success (%)", fontsize=8)
    for j in range(len(labels), nrows * ncols):  # unused panels of the last row
        axes[j // ncols][j % ncols].set_visible(False)
    handles, names = [], []
    for ax in fig.axes:
        for handle, name in zip(*ax.get_legend_handles_labels()):
            if name not in names:
                handles.append(handle)
                names.append(name)
    if handles:
        fig.legend(handles, names, loc="outside lower center", ncol=len(names), fontsize=8, frameon=False)
    fig.suptitle("Table 4: success per validation layout, fbcl beside the paper", fontsize=10)
    return fig


# One colour per group or column, the same in every panel of a figure (matplotlib's tab10, then tab20's others).
_PALETTE = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
    "#aec7e8",
    "#ffbb78",
    "#98df8a",
    "#ff9896",
    "#c5b0d5",
    "#c49c94",
)

# A point of an interval figure: (mean, lo, hi) in %, or None where the series has no value.
Point = tuple[float, float, float] | None


def colour(i: int) -> str:
    return _PALETTE[i % len(_PALETTE)]


def _legend_below(fig: Figure, handles: Sequence[Any], names: Sequence[str]) -> None:
    if handles:
        ncol = min(4, len(names))
        fig.legend(handles, names, loc="outside lower center", ncol=ncol, fontsize=7, frameon=False)


def interval_figure(
    title: str,
    panels: Sequence[tuple[str, Sequence[str]]],
    series: Sequence[tuple[str, Mapping[str, Point]]],
    ylabel: str = "success (%)",
) -> Figure:
    """Means with their intervals as error bars: one panel per ``panels`` entry (title, its rows on
    the x axis, e.g. the layouts and their mean), one marker per series (a group or column) at each
    row, side by side. ``series``: (label, row -> Point); a series without any value (a missing
    group) keeps its legend entry, marked missing."""
    width = max(6.0, min(16.0, 0.5 * sum(len(rows) for _, rows in panels) * max(1, len(series)) ** 0.5 + 2.0))
    fig = new_figure((width, 3.3 * len(panels) + 0.6), layout="constrained")
    axes = fig.subplots(len(panels), 1, squeeze=False)
    step = 0.8 / max(1, len(series))
    handles: list[Any] = []
    names: list[str] = []
    for p, (panel_title, rows) in enumerate(panels):
        ax = axes[p][0]
        for s, (label, points) in enumerate(series):
            xs, ys, lows, highs = [], [], [], []
            for i, row in enumerate(rows):
                point = points.get(row)
                if point is None:
                    continue
                mean, lo, hi = point
                xs.append(i - 0.4 + step * (s + 0.5))
                ys.append(mean)
                lows.append(max(0.0, mean - lo))
                highs.append(max(0.0, hi - mean))
            name = label if xs or p else f"{label} (missing)"
            if xs:
                handle = ax.errorbar(
                    xs, ys, yerr=[lows, highs], fmt="o", ms=4, color=colour(s), elinewidth=1.0, capsize=2
                )
            else:
                (handle,) = ax.plot([], [], "o", ms=4, color=colour(s), alpha=0.3)
            if p == 0:
                handles.append(handle)
                names.append(name)
        ax.set_title(panel_title, fontsize=9)
        ax.set_xticks(list(range(len(rows))), list(rows), fontsize=7)
        ax.set_xlim(-0.6, len(rows) - 0.4)
        ax.set_ylim(0, 105)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(axis="y", alpha=0.3)
    _legend_below(fig, handles, names)
    fig.suptitle(title, fontsize=10)
    return fig


# A curve's runs: per run, layout -> [(round, success rate)] (RunRecord.history)
Histories = Sequence[Mapping[str, Sequence[tuple[int, float]]]]


def learning_curves_figure(
    title: str, layouts: Sequence[str], series: Sequence[tuple[str, Histories]]
) -> Figure | None:
    """Validation success per curriculum round across seeds: one panel per layout, one line per
    series (a group or column): at each round the mean over the series' runs that validated the
    layout in that round, and a band from the lowest to the highest of them (the seeds' range).
    A series without runs draws nothing but keeps its colour (the colours of the report's other figure).
    A round validates the suite in order up to its first failure, so a layout's line starts at the
    round a first seed reached it. None when no run logged a round's validation."""
    shown = [name for name in layouts if any(name in h for _, runs in series for h in runs)]
    if not shown:
        return None
    ncols = min(3, len(shown))
    nrows = math.ceil(len(shown) / ncols)
    from matplotlib.ticker import MaxNLocator

    fig = new_figure((max(7.0, 4.2 * ncols), 2.6 * nrows + 0.9), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    handles: dict[str, Any] = {}
    for i, name in enumerate(shown):
        ax = axes[i // ncols][i % ncols]
        for s, (label, runs) in enumerate(series):
            per_round: dict[int, list[float]] = {}
            for history in runs:
                for rnd, rate in history.get(name, ()):
                    per_round.setdefault(int(rnd), []).append(100.0 * float(rate))
            if not per_round:
                continue
            rounds = sorted(per_round)
            means = [sum(per_round[r]) / len(per_round[r]) for r in rounds]
            (line,) = ax.plot(rounds, means, color=colour(s), lw=1.2, marker="." if len(rounds) < 3 else None)
            if len(runs) > 1:
                ax.fill_between(
                    rounds,
                    [min(per_round[r]) for r in rounds],
                    [max(per_round[r]) for r in rounds],
                    color=colour(s),
                    alpha=0.18,
                    lw=0,
                )
            handles.setdefault(label, line)
        ax.set_title(name, fontsize=9)
        ax.set_ylim(0, 105)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # rounds are whole numbers
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
        if i % ncols == 0:
            ax.set_ylabel("success (%)", fontsize=8)
        if i // ncols == nrows - 1:
            ax.set_xlabel("curriculum round", fontsize=8)
    every = sorted({int(rnd) for _, runs in series for h in runs for points in h.values() for rnd, _ in points})
    if every and every[-1] - every[0] < 6:  # a few rounds: one tick each, not fractions of a round
        axes[0][0].set_xticks(list(range(every[0], every[-1] + 1)))
        axes[0][0].set_xlim(every[0] - 0.5, every[-1] + 0.5)
    for j in range(len(shown), nrows * ncols):
        axes[j // ncols][j % ncols].set_visible(False)
    _legend_below(fig, list(handles.values()), list(handles))
    fig.suptitle(title, fontsize=10)
    return fig
