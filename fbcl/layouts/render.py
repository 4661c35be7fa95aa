"""Top-down pictures of layouts (pyplot-free figures from :mod:`fbcl.figures`; no global state).

:func:`draw_layout` draws onto any axes (others draw trajectories or failure maps on top, in the
same metre coordinates); :func:`render_layout_png` and :func:`render_gallery` write PNG files.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fbcl.figures import BLUE, GREEN, RED, legend_below, new_figure, save_figure
from fbcl.layouts.model import Circle, Layout

OBSTACLE_COLOR = "#4a4a4a"
WALL_COLOR = "#9a9a9a"
GOAL_COLOR = GREEN
START_COLOR = BLUE
MOVED_COLOR = RED


def draw_layout(
    ax: Any,
    layout: Layout,
    size: Sequence[float] = (2, 2),
    goal: Sequence[float] = (1, 1),
    goal_radius: float = 0.1,
    starts: np.ndarray | None = None,
    *,
    moved: Sequence[int] | np.ndarray | None = None,
    wall_thickness: float = 0.05,
    title: str | None = None,
    show_headings: bool = False,
    legend: bool = False,
) -> Any:
    """Draw the arena, its walls, the obstacles, the goal radius and start positions on ``ax``.

    Coordinates are metres with the origin at the arena's lower-left corner; the axes' aspect is
    equal. ``moved``: indices of starts the blocked-start rule moved (drawn red). Returns ``ax``.
    """
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon
    from matplotlib.patches import Rectangle as RectPatch

    w, h = float(size[0]), float(size[1])
    t = wall_thickness
    for x, y, rw, rh in ((-t, -t, w + 2 * t, t), (-t, h, w + 2 * t, t), (-t, 0, t, h), (w, 0, t, h)):
        ax.add_patch(RectPatch((x, y), rw, rh, facecolor=WALL_COLOR, edgecolor="none", zorder=1))
    ax.add_patch(RectPatch((0, 0), w, h, facecolor="white", edgecolor="black", linewidth=0.8, zorder=0))
    for o in layout.obstacles:
        if isinstance(o, Circle):
            ax.add_patch(CirclePatch((o.x, o.y), o.radius, facecolor=OBSTACLE_COLOR, edgecolor="none", zorder=3))
        else:
            ax.add_patch(Polygon(o.corners(), closed=True, facecolor=OBSTACLE_COLOR, edgecolor="none", zorder=3))
    g = layout.goal if layout.goal is not None else goal
    ax.add_patch(
        CirclePatch(
            (g[0], g[1]),
            goal_radius,
            facecolor=GOAL_COLOR,
            alpha=0.18,
            edgecolor=GOAL_COLOR,
            linestyle="--",
            linewidth=0.9,
            zorder=2,
            label=f"goal (radius {goal_radius:g} m)",
        )
    )
    ax.plot([g[0]], [g[1]], marker="*", color=GOAL_COLOR, markersize=7, zorder=4, linestyle="none")
    if starts is not None and len(starts):
        pts = np.asarray(starts, dtype=np.float64)
        moved_set = set() if moved is None else {int(i) for i in moved}
        keep = np.array([i not in moved_set for i in range(len(pts))])
        ax.scatter(
            pts[keep, 0], pts[keep, 1], s=2.5, color=START_COLOR, zorder=5, linewidths=0, label=f"starts ({len(pts)})"
        )
        if moved_set:
            ax.scatter(
                pts[~keep, 0],
                pts[~keep, 1],
                s=6,
                color=MOVED_COLOR,
                zorder=6,
                linewidths=0,
                label=f"moved starts ({len(moved_set)})",
            )
        ax.plot(
            [pts[0, 0]],
            [pts[0, 1]],
            marker="o",
            markersize=4,
            markerfacecolor="none",
            markeredgecolor=START_COLOR,
            zorder=6,
            linestyle="none",
        )
        if show_headings and pts.shape[1] >= 3:
            ax.quiver(
                pts[:, 0],
                pts[:, 1],
                np.cos(pts[:, 2]),
                np.sin(pts[:, 2]),
                color=START_COLOR,
                scale=60,
                width=0.002,
                zorder=5,
            )
    ax.set_xlim(-t, w + t)
    ax.set_ylim(-t, h + t)
    ax.set_aspect("equal")
    ax.set_xticks(np.arange(0, w + 1e-9, 0.5))
    ax.set_yticks(np.arange(0, h + 1e-9, 0.5))
    ax.tick_params(labelsize=6, length=2)
    if title:
        ax.set_title(title, fontsize=8)
    if legend:
        # below the arena, so it hides neither obstacles nor starts
        legend_below(ax, offset=0.07, ncol=3, fontsize=5.5)
    return ax


def layout_title(layout: Layout) -> str:
    circles, rects = len(layout.circles), len(layout.rectangles)
    parts = [
        f"{circles} circle{'s' * (circles != 1)}" if circles else "",
        f"{rects} rectangle{'s' * (rects != 1)}" if rects else "",
    ]
    body = ", ".join(p for p in parts if p) or "no obstacles"
    gap = f", gap ≥ {layout.min_gap * 100:g} cm" if layout.min_gap else ""
    return f"{layout.name}: {body}{gap}"


def render_layout_png(
    layout: Layout,
    path: str | Path,
    starts: np.ndarray | None = None,
    title: str | None = None,
    size: Sequence[float] = (2, 2),
    goal: Sequence[float] = (1, 1),
    goal_radius: float = 0.1,
    moved: Sequence[int] | np.ndarray | None = None,
    dpi: int = 110,
    figsize: tuple[float, float] = (3.6, 3.6),
) -> Path:
    """Write a top-down PNG of one layout (about 30-60 KB at the defaults)."""
    fig = new_figure(figsize)
    ax = fig.add_subplot(1, 1, 1)
    draw_layout(
        ax,
        layout,
        size,
        goal,
        goal_radius,
        starts,
        moved=moved,
        title=title if title is not None else layout_title(layout),
        legend=starts is not None,
    )
    fig.tight_layout()
    return save_figure(fig, path, dpi=dpi)


def render_gallery(
    layouts: Sequence[Layout],
    path: str | Path,
    starts: Sequence[np.ndarray | None] | None = None,
    ncols: int | None = None,
    size: Sequence[float] = (2, 2),
    goal: Sequence[float] = (1, 1),
    goal_radius: float = 0.1,
    dpi: int = 100,
    panel: float = 2.4,
    suptitle: str | None = None,
) -> Path:
    """Several layouts side by side in one PNG (like the paper's Fig. 3 and Fig. 4)."""
    ncols = ncols or min(len(layouts), 4)
    nrows = math.ceil(len(layouts) / ncols)
    fig = new_figure((panel * ncols, panel * nrows + (0.3 if suptitle else 0)))
    for k, layout in enumerate(layouts):
        ax = fig.add_subplot(nrows, ncols, k + 1)
        draw_layout(
            ax,
            layout,
            size,
            goal,
            goal_radius,
            None if starts is None else starts[k],
            title=f"({chr(ord('a') + k)}) {layout_title(layout)}",
        )
        ax.title.set_fontsize(6.5)
    if suptitle:
        fig.suptitle(suptitle, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi=dpi)
