"""The one home of fbcl's figure plumbing: pyplot-free figures, PNG writing and the shared style.

Figures are plain :class:`matplotlib.figure.Figure` objects with the Agg canvas attached, never
pyplot: library code needs no display, leaves the caller's backend and pyplot's figure list alone,
and a figure is garbage collected like any object (nothing to close).

    fig = new_figure((7, 4), layout="tight")
    ax = fig.subplots()
    ax.plot(x, y)
    save_figure(fig, "out/curve.png")   # or Tracker.log_figure(fig, "plots/curve.png")

This module is fbcl's lowest layer: it imports nothing from fbcl but :mod:`fbcl.errors`, and
matplotlib only when a figure is made.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from fbcl.errors import ConfigError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

log = logging.getLogger(__name__)

# matplotlib's tab10 colours, under the names the figures use them by.
GREEN = "#2ca02c"  # success, the goal
RED = "#d62728"  # collision, moved starts
BLUE = "#1f77b4"  # start positions
ORANGE = "#ff7f0e"  # timeout
PURPLE = "#9467bd"  # immobile


def new_figure(
    figsize: tuple[float, float],
    *,
    layout: Literal["constrained", "compressed", "tight"] | None = None,
    dpi: float | None = None,
) -> Figure:
    """A pyplot-free Figure of ``figsize`` inches with the Agg canvas attached.

    ``layout``: matplotlib's layout engine ("constrained", "tight") or None (the caller places the
    axes, or calls ``fig.tight_layout()`` after drawing). ``dpi``: None is matplotlib's default.
    Add axes with ``fig.subplots(...)`` or ``fig.add_subplot(...)``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout=layout, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Any, path: str | Path, *, dpi: float | None = None, **savefig_kwargs: Any) -> Path:
    """Write ``fig`` as a PNG to ``path`` (folders made as needed) and return the path.

    The file is written beside the target and renamed onto it, so a reader never sees half a
    picture. ``dpi``: None is the figure's own; ``savefig_kwargs`` go to ``Figure.savefig``.
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ConfigError(f"save_figure: path={str(path)!r} must end in .png (figures are written as PNG)")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        fig.savefig(tmp, format="png", dpi=dpi, **savefig_kwargs)
        tmp.replace(path)  # never leave a half-written picture behind
    finally:
        tmp.unlink(missing_ok=True)
    log.info("wrote %s", path)
    return path


def legend_below(ax: Any, *, offset: float = 0.06, ncol: int = 5, fontsize: float = 7) -> None:
    """The axes' legend centred below it (hiding neither the arena's starts nor its obstacles)."""
    ax.legend(
        loc="upper center",
        bbox_to_anchor=(0.5, -offset),
        ncol=ncol,
        fontsize=fontsize,
        frameon=False,
        handletextpad=0.3,
        columnspacing=1.0,
    )
