"""Validation pictures: a failure map per layout and trajectories like the paper's Fig. 7.

Figures come from :mod:`fbcl.figures` (a plain ``Figure`` with the Agg canvas, never pyplot), so
library code neither needs a display nor changes the caller's backend.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fbcl.evaluation.results import RESULT_OUTCOMES, LayoutResult, SuiteResult
from fbcl.figures import GREEN, ORANGE, PURPLE, RED, legend_below, new_figure, save_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

# Outcome styles: colour, marker, marker size (points²). Success is drawn small so failures stand out.
OUTCOME_STYLE = {
    "success": (GREEN, "o", 10),
    "collision": (RED, "x", 28),
    "timeout": (ORANGE, "s", 22),
    "immobile": (PURPLE, "^", 24),
}
# The paper's Fig. 7 shows V5, V8 and V9; these are drawn when a suite has them.
FIG7_LAYOUTS = ("V5", "V8", "V9")
DPI = 120  # the PNGs this module writes


def _panels(ncols: int = 1, size: float = 5.0) -> tuple[Figure, list[Any]]:
    """A figure of ``ncols`` panels side by side, with room for a legend below each."""
    fig = new_figure((size * ncols, size + 0.4), layout="constrained")
    axes = fig.subplots(1, ncols, squeeze=False)[0]
    return fig, list(axes)


def _save(fig: Figure, path: str | Path) -> Path:
    return save_figure(fig, path, dpi=DPI)


def _draw_layout(ax: Any, result: LayoutResult) -> None:
    from fbcl.layouts.render import draw_layout

    draw_layout(ax, result.layout, size=result.size, goal=result.goal, goal_radius=result.goal_radius)


def draw_failure_map(ax: Any, result: LayoutResult, show_ends: bool = True) -> None:
    """Each start marked by its outcome over the layout; failed episodes' end points as faint dots."""
    _draw_layout(ax, result)
    counts = result.counts()
    for label in RESULT_OUTCOMES:
        mask = result.mask(label)
        colour, marker, size = OUTCOME_STYLE[label]
        ax.scatter(
            result.starts[mask, 0],
            result.starts[mask, 1],
            c=colour,
            marker=marker,
            s=size,
            linewidths=1.0,
            label=f"{label} {counts[label]}",
            zorder=4,
        )
        if show_ends and label != "success" and mask.any() and result.trajectories is not None:
            ends = np.array([result.trajectories[i][-1] for i in np.flatnonzero(mask)])
            ax.scatter(ends[:, 0], ends[:, 1], c=colour, marker=".", s=12, alpha=0.6, zorder=4)
    ax.set_title(f"{result.name}: success {result.success_rate:.1%} ({counts['success']}/{result.episodes})")
    legend_below(ax)


def failure_map(result: LayoutResult, path: str | Path | None = None) -> Figure:
    """The failure map of one layout as a Figure; written as PNG when ``path`` is given."""
    fig, (ax,) = _panels(1)
    draw_failure_map(ax, result)
    if path is not None:
        _save(fig, path)
    return fig


def draw_trajectories(ax: Any, result: LayoutResult, successful_only: bool = True) -> None:
    """Trajectories over the layout, coloured by start index (hue runs around the start square)."""
    from matplotlib import colormaps
    from matplotlib.collections import LineCollection

    _draw_layout(ax, result)
    if result.trajectories is None:
        raise ValueError(f"{result.name}: trajectories were not kept (keep_trajectories=False)")
    chosen = np.flatnonzero(result.mask("success")) if successful_only else np.arange(result.episodes)
    cmap = colormaps["hsv"]
    colours = cmap(chosen / max(result.episodes, 1))
    lines = LineCollection(
        [result.trajectories[i] for i in chosen], colors=colours, linewidths=0.6, alpha=0.8, zorder=3
    )
    ax.add_collection(lines)
    shown = "reached the goal" if successful_only else "episodes"
    ax.set_title(f"{result.name}: {len(chosen)}/{result.episodes} {shown}")


def trajectory_figure(
    results: Sequence[LayoutResult], path: str | Path | None = None, successful_only: bool = True
) -> Figure:
    """Layouts side by side with their (successful) trajectories, like the paper's Fig. 7."""
    results = list(results)
    if not results:
        raise ValueError("trajectory_figure: no layouts to draw")
    fig, axes = _panels(len(results), size=4.5)
    for ax, result in zip(axes, results):
        draw_trajectories(ax, result, successful_only=successful_only)
    if path is not None:
        _save(fig, path)
    return fig


def fig7_layouts(result: SuiteResult, names: Sequence[str] | None = None) -> list[LayoutResult]:
    """The layouts a Fig. 7-like figure shows: ``names``, else V5/V8/V9 if present, else the first 3."""
    if names:
        return [result[name.upper()] for name in names]
    chosen = [r for r in result.layouts if r.name in FIG7_LAYOUTS]
    return chosen or result.layouts[:3]


def write_figures(
    result: SuiteResult | LayoutResult, directory: str | Path, trajectory_layouts: Sequence[str] | None = None
) -> list[Path]:
    """Write ``failure_<NAME>.png`` per layout and ``trajectories.png`` (Fig. 7-like) to ``directory``.

    Returns the written paths (MLflow can log them as artifacts).
    """
    directory = Path(directory)
    layouts = result.layouts if isinstance(result, SuiteResult) else [result]
    written = []
    for layout_result in layouts:
        fig = failure_map(layout_result)
        written.append(_save(fig, directory / f"failure_{layout_result.name}.png"))
    with_paths = [r for r in layouts if r.trajectories is not None]
    if with_paths:
        chosen = fig7_layouts(result, trajectory_layouts) if isinstance(result, SuiteResult) else with_paths
        chosen = [r for r in chosen if r.trajectories is not None]
        if chosen:
            written.append(_save(trajectory_figure(chosen), directory / "trajectories.png"))
    return written


def rollout_figure(
    layout: Any,
    starts: np.ndarray,
    paths: Sequence[np.ndarray],
    reasons: Sequence[str | None],
    path: str | Path | None = None,
    *,
    size: Sequence[float] = (2.0, 2.0),
    goal: Sequence[float] = (1.0, 1.0),
    goal_radius: float = 0.1,
    title: str | None = None,
) -> Figure:
    """A few robots' paths over the layout (``fbcl rollout out=FILE.png``): one colour per robot,
    the start with its heading, the end marked by its outcome (a plain dot while still running)."""
    from matplotlib import colormaps

    from fbcl.layouts.render import draw_layout

    fig, (ax,) = _panels(1)
    draw_layout(ax, layout, size=size, goal=goal, goal_radius=goal_radius)
    colours = colormaps["tab10"]
    labelled: set[str] = set()
    for i, (start, xy, reason) in enumerate(zip(np.asarray(starts), paths, reasons)):
        colour = colours(i % 10)
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.0, zorder=5)
        ax.quiver(
            [start[0]],
            [start[1]],
            [np.cos(start[2])],
            [np.sin(start[2])],
            color=colour,
            scale=25,
            width=0.005,
            zorder=6,
        )
        label = "success" if reason == "goal" else reason
        style = OUTCOME_STYLE.get(label or "", ("k", ".", 30))
        ax.scatter(
            [xy[-1, 0]],
            [xy[-1, 1]],
            c=style[0],
            marker=style[1],
            s=max(style[2], 30),
            zorder=7,
            label=(label or "running") if (label or "running") not in labelled else None,
        )
        labelled.add(label or "running")
    ax.set_title(title or layout.name)
    legend_below(ax)
    if path is not None:
        _save(fig, path)
    return fig
