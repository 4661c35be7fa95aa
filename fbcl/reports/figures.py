"""The reports' figures, on pyplot-free figures (fbcl.figures)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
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
) -> Figure:
    """Success per layout, one panel per method: fbcl's bar (± the std over seeds) beside the
    paper's. ``cells``: label -> row -> SuccessCell (absent: no runs); ``paper``: label -> row ->
    PaperCell or None (absent: not compared)."""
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
            errors = [mine[r].std or 0.0 for r in rows]
            ax.bar(
                [v - width / 2 for v in x],
                values,
                width,
                yerr=errors if any(errors) else None,  # the spread over seeds; none for one run
                color=BLUE,
                label="fbcl",
                error_kw={"elinewidth": 0.8, "capsize": 2},
            )
        theirs = paper.get(label)
        if theirs is not None:
            values = [c.percent if (c := theirs[r]) is not None else 0.0 for r in rows]
            ax.bar([v + width / 2 for v in x], values, width, color=PAPER_GREY, label="paper")
        runs = mine[mean].runs if mine is not None else 0
        ax.set_title(f"{label} ({runs or 'no'} run{'s' if runs != 1 else ''})", fontsize=9)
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
