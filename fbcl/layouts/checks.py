"""Layout checks: exact edge-to-edge gaps, arena bounds, a clear goal region and free start poses.

Role: validity. What may stand where (:func:`layout_violations`, :func:`check_layout`, the
incremental :class:`Placer`) and what the robot can reach (:func:`reachable_mask`,
:func:`straight_line_blocked`); every distance comes from :mod:`fbcl.layouts.geometry`. Imports
only ``model`` and ``geometry``.

Every layout that enters fbcl passes through :func:`check_layout` (``layout_from_config`` calls it,
the generators and Algorithm 2 place obstacles with the same geometry through :class:`Placer`).

Definitions (docs/layouts.md, docs/architecture.md; lengths in metres):

- **gap**: the free distance between two obstacles' edges (circle-circle, circle-rectangle and
  rectangle-rectangle all exact; rectangles are convex polygons rotated by their yaw). Negative
  when they overlap (minus the penetration depth). Touching (gap 0) is not an overlap.
- **inside the arena**: every point of the obstacle lies in ``[0, w] x [0, h]`` (touching a wall
  is allowed; the world's walls lie outside that box).
- **min_gap**: when a layout declares ``min_gap``, every pair of obstacles keeps at least that gap.
- **goal region clear**: every obstacle edge keeps at least ``goal_radius + robot_radius`` from the
  goal point. Then the robot disc fits (free or at most touching) at every centre position that
  counts as reaching the goal (within ``goal_radius`` of it): nothing stands inside the goal
  region, and no single obstacle can keep the robot from it. That the goal can be *reached* from a
  start through the obstacles is a separate, stronger question answered by
  :func:`reachable_mask` (a flood fill of the robot's free space).
- **start pose free**: a declared start lies in the arena and the robot disc there keeps a positive
  clearance from every obstacle and wall.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import cast

import numpy as np

from fbcl.layouts.geometry import (
    bounding_radius,
    circle_distances,
    extent,
    obstacle_gap,
    pairwise_gaps,
    point_distances,
    rect_point_distance,
    wall_gap,
    wall_gaps,
)
from fbcl.layouts.model import Circle, Layout, LayoutError, Obstacle, Rectangle

# Float slack for comparisons: generated layouts are rounded to 0.1 mm and checked after rounding,
# so only float noise (e.g. 0.14 - 0.05 != 0.09 exactly) has to be forgiven.
TOL = 1e-9


def _describe(o: Obstacle, i: int) -> str:
    if isinstance(o, Circle):
        return f"obstacles[{i}] (circle x={o.x:g}, y={o.y:g}, radius={o.radius:g})"
    return f"obstacles[{i}] (rectangle x={o.x:g}, y={o.y:g}, width={o.width:g}, height={o.height:g}, yaw={o.yaw:g})"


# ----------------------------------------------------------------------------------------- checks
def effective_goal(layout: Layout, goal: Sequence[float]) -> tuple[float, float]:
    """The layout's own goal when it declares one, else the world's."""
    g = layout.goal if layout.goal is not None else goal
    return float(g[0]), float(g[1])


def layout_violations(
    layout: Layout,
    size: Sequence[float] = (2.0, 2.0),
    goal: Sequence[float] = (1.0, 1.0),
    goal_radius: float = 0.1,
    robot_radius: float = 0.035,
) -> list[str]:
    """Everything wrong with ``layout`` in an arena of ``size`` (m), one readable line each.

    See the module docstring for the exact meaning of each check. An empty list means the layout
    can be used.
    """
    w, h = float(size[0]), float(size[1])
    obstacles = layout.obstacles
    out: list[str] = []
    for i, o in enumerate(obstacles):
        sizes = [o.radius] if isinstance(o, Circle) else [o.width, o.height]
        if any(not s > 0 for s in sizes):
            out.append(f"{_describe(o, i)}: sizes must be > 0 m")
            continue
        margin = wall_gap(o, (w, h))
        if margin < -TOL:
            out.append(f"{_describe(o, i)} leaves the arena [0, {w:g}] x [0, {h:g}] by {-margin:.4f} m")
    declared = layout.min_gap or 0.0
    for i, j, gap in pairwise_gaps(obstacles, max(declared, 0.0) - TOL):
        if gap < -TOL:
            out.append(f"obstacles[{i}] and obstacles[{j}] overlap (gap {gap:.4f} m < 0)")
        else:
            out.append(f"obstacles[{i}] and obstacles[{j}]: edge-to-edge gap {gap:.4f} m < min_gap {declared:g} m")
    gx, gy = effective_goal(layout, goal)
    if not (0 < gx < w and 0 < gy < h):
        out.append(f"goal [{gx:g}, {gy:g}] lies outside the arena [0, {w:g}] x [0, {h:g}]")
    need = goal_radius + robot_radius
    if obstacles:
        dist = point_distances(np.array([[gx, gy]]), obstacles)[0]
        for hit in np.nonzero(dist < need - TOL)[0]:
            out.append(
                f"goal region blocked: {_describe(obstacles[hit], int(hit))} is {dist[hit]:.4f} m "
                f"from the goal [{gx:g}, {gy:g}]; the goal region needs {need:g} m clear "
                f"(goal_radius {goal_radius:g} + robot_radius {robot_radius:g})"
            )
    for k, (x, y, heading) in enumerate(layout.starts or ()):
        label = f"starts[{k}] [{x:g}, {y:g}, {heading:g}]"
        if not (0 <= x <= w and 0 <= y <= h):
            out.append(f"{label} lies outside the arena [0, {w:g}] x [0, {h:g}]")
            continue
        walls = min(wall_gaps(x, y, (w, h))) - robot_radius
        if walls <= 0:
            out.append(f"{label}: the robot disc (radius {robot_radius:g} m) touches a wall (clearance {walls:.4f} m)")
        if obstacles:
            dist = point_distances(np.array([[x, y]]), obstacles)[0] - robot_radius
            for hit in np.nonzero(dist <= 0)[0]:
                out.append(
                    f"{label}: the robot disc (radius {robot_radius:g} m) is inside or "
                    f"touching {_describe(obstacles[hit], int(hit))} (clearance {dist[hit]:.4f} m)"
                )
    return out


def check_layout(
    layout: Layout,
    size: Sequence[float] = (2.0, 2.0),
    goal: Sequence[float] = (1.0, 1.0),
    goal_radius: float = 0.1,
    robot_radius: float = 0.035,
) -> Layout:
    """Raise a LayoutError listing every violation; return the layout unchanged when it is fine."""
    problems = layout_violations(layout, size, goal, goal_radius, robot_radius)
    if problems:
        lines = "\n  - ".join(problems)
        raise LayoutError(f"layout {layout.name}: {len(problems)} violation(s):\n  - {lines}")
    return layout


# ---------------------------------------------------------------------------------- reachability
def free_space_grid(
    layout: Layout, size: Sequence[float] = (2.0, 2.0), robot_radius: float = 0.035, resolution: float = 0.005
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Robot-centre grid (xs, ys, free) where free[j, i] means the disc at (xs[i], ys[j]) is free.

    A cell counts as free only with clearance >= resolution / 2, so moving between neighbouring free
    cells (at most one resolution apart, and clearance is 1-Lipschitz) never touches anything: the
    grid under-estimates the free space, never over-estimates it.
    """
    w, h = float(size[0]), float(size[1])
    xs = np.arange(0.0, w + resolution / 2, resolution)
    ys = np.arange(0.0, h + resolution / 2, resolution)
    reach = robot_radius + resolution / 2  # a cell closer than this to anything is blocked
    free = np.ones((len(ys), len(xs)), dtype=bool)
    free[:, xs < reach] = free[:, xs > w - reach] = False
    free[ys < reach, :] = free[ys > h - reach, :] = False
    for o in layout.obstacles:  # each obstacle only touches the cells near its bounding box
        ex, ey = extent(o)
        i0, i1 = np.searchsorted(xs, [o.x - ex - reach, o.x + ex + reach])
        j0, j1 = np.searchsorted(ys, [o.y - ey - reach, o.y + ey + reach])
        if i0 >= i1 or j0 >= j1:
            continue
        gx, gy = np.meshgrid(xs[i0:i1], ys[j0:j1])
        d = point_distances(np.column_stack([gx.ravel(), gy.ravel()]), [o])[:, 0]
        free[j0:j1, i0:i1] &= (d >= reach).reshape(gx.shape)
    return xs, ys, free


def reachable_mask(
    layout: Layout,
    points: np.ndarray,
    size: Sequence[float] = (2.0, 2.0),
    goal: Sequence[float] = (1.0, 1.0),
    goal_radius: float = 0.1,
    robot_radius: float = 0.035,
    resolution: float = 0.005,
) -> np.ndarray:
    """For each robot-centre point (P, 2): can the robot disc drive from it into the goal region?

    A flood fill (8-connected, conservative; see :func:`free_space_grid`) of the free space from the
    grid cells within ``goal_radius`` of the goal. A point counts as reachable when one of the four
    grid cells around it is connected to the goal region.
    """
    from scipy import ndimage

    xs, ys, free = free_space_grid(layout, size, robot_radius, resolution)
    labels, _ = ndimage.label(free, structure=np.ones((3, 3), dtype=bool))
    gx, gy = effective_goal(layout, goal)
    mx, my = np.meshgrid(xs, ys)
    in_goal = (np.hypot(mx - gx, my - gy) <= goal_radius) & free
    goal_labels = np.unique(labels[in_goal])
    goal_labels = goal_labels[goal_labels > 0]
    connected = np.isin(labels, goal_labels)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    i0 = np.clip(np.floor(points[:, 0] / resolution).astype(int), 0, len(xs) - 2)
    j0 = np.clip(np.floor(points[:, 1] / resolution).astype(int), 0, len(ys) - 2)
    out = np.zeros(points.shape[0], dtype=bool)
    for di in (0, 1):
        for dj in (0, 1):
            out |= connected[j0 + dj, i0 + di]
    return out


def straight_line_blocked(
    layout: Layout,
    starts: np.ndarray,
    goal: Sequence[float] = (1.0, 1.0),
    goal_radius: float = 0.1,
    robot_radius: float = 0.035,
    step: float = 0.002,
) -> np.ndarray:
    """For each start (P, >=2): does the robot disc, swept straight to the goal region, hit an obstacle?

    The segment runs from the start to the point ``goal_radius`` short of the goal (where the robot
    would arrive), sampled every ``step`` m or finer; clearance is 1-Lipschitz, so with 2 mm steps
    a miss is at most 1 mm from a hit.
    """
    starts = np.asarray(starts, dtype=np.float64).reshape(len(starts), -1)[:, :2]
    if not layout.obstacles or not len(starts):
        return np.zeros(len(starts), dtype=bool)
    g = np.asarray(effective_goal(layout, goal))
    d = np.hypot(*(g - starts).T)
    length = np.maximum(d - goal_radius, 0.0)
    m = max(2, int(math.ceil(length.max() / step)) + 1)
    t = np.linspace(0.0, 1.0, m)[None, :, None] * length[:, None, None]
    direction = ((g - starts) / np.maximum(d, 1e-12)[:, None])[:, None, :]
    pts = (starts[:, None, :] + direction * t).reshape(-1, 2)
    near = np.full(len(pts), np.inf)
    for o in layout.obstacles:
        near = np.minimum(near, point_distances(pts, [o])[:, 0])
    # numpy's stubs type any(axis=...) as "bool | ndarray"; along an axis of a 2-D array it is an array
    return cast(np.ndarray, (near.reshape(len(starts), m) <= robot_radius).any(axis=1))


# ---------------------------------------------------------------------------------------- placing
class Placer:
    """Incremental, exact placement test shared by the generators and Algorithm 2.

    Holds the obstacles accepted so far; :meth:`reason` says why a candidate cannot join (None when
    it can): a non-positive size, leaving the arena (or coming closer than ``wall_gap`` to a wall),
    a gap below ``min_gap`` to an accepted obstacle (an overlap when ``min_gap`` is 0), or an edge
    closer than ``goal_clearance`` to the goal.
    """

    def __init__(
        self,
        size: Sequence[float] = (2.0, 2.0),
        min_gap: float = 0.0,
        wall_gap: float = 0.0,
        goal: Sequence[float] | None = (1.0, 1.0),
        goal_clearance: float = 0.0,
        region: Sequence[float] | None = None,
        obstacles: Iterable[Obstacle] = (),
        keepout: Sequence[tuple[float, float, float]] = (),
    ) -> None:
        self.size = (float(size[0]), float(size[1]))
        self.min_gap = float(min_gap)
        self.wall_gap = float(wall_gap)
        self.goal = None if goal is None else (float(goal[0]), float(goal[1]))
        self.goal_clearance = float(goal_clearance)
        w, h = self.size
        self.region = (0.0, 0.0, w, h) if region is None else tuple(float(v) for v in region)
        # Points (x, y, distance) every obstacle edge keeps away from, e.g. declared start poses.
        self.keepout = np.asarray([tuple(map(float, k)) for k in keepout]).reshape(-1, 3)
        self.obstacles: list[Obstacle] = []
        self._xy = np.empty((0, 2))
        self._outer = np.empty(0)
        self._circle_xy = np.empty((0, 2))
        self._circle_r = np.empty(0)
        self._rects: list[Rectangle] = []
        for o in obstacles:
            self.add(o)

    def add(self, o: Obstacle) -> None:
        self.obstacles.append(o)
        self._xy = np.vstack([self._xy, [o.x, o.y]])
        self._outer = np.append(self._outer, bounding_radius(o))
        if isinstance(o, Circle):
            self._circle_xy = np.vstack([self._circle_xy, [o.x, o.y]])
            self._circle_r = np.append(self._circle_r, o.radius)
        else:
            self._rects.append(o)

    def reason(self, o: Obstacle, skip: int | None = None) -> str | None:
        """Why ``o`` cannot be placed among the accepted obstacles (``skip``: one to ignore)."""
        sizes = [o.radius] if isinstance(o, Circle) else [o.width, o.height]
        if any(not s > 0 for s in sizes):
            return f"non-positive size {sizes}"
        margin = wall_gap(o, self.size)
        if margin < self.wall_gap - TOL:
            return "leaves the arena" if margin < -TOL else f"{margin:.4f} m from a wall < wall_gap {self.wall_gap:g} m"
        x0, y0, x1, y1 = self.region
        ex, ey = extent(o)
        if o.x - ex < x0 - TOL or o.y - ey < y0 - TOL or o.x + ex > x1 + TOL or o.y + ey > y1 + TOL:
            return f"leaves the region {list(self.region)}"
        if self.goal is not None and self.goal_clearance > 0:
            d = float(point_distances(np.array([self.goal]), [o])[0, 0])
            if d < self.goal_clearance - TOL:
                return f"{d:.4f} m from the goal < {self.goal_clearance:g} m (blocks the goal)"
        if len(self.keepout):
            dk = point_distances(self.keepout[:, :2], [o])[:, 0]
            bad = np.nonzero(dk < self.keepout[:, 2] - TOL)[0]
            if bad.size:
                k = int(bad[0])
                return (
                    f"{dk[k]:.4f} m from the kept-out point {self.keepout[k, :2].tolist()} < {self.keepout[k, 2]:g} m"
                )
        if self.obstacles:
            dist = np.hypot(self._xy[:, 0] - o.x, self._xy[:, 1] - o.y)
            lower = dist - self._outer - bounding_radius(o)
            for j in np.nonzero(lower < self.min_gap - TOL)[0]:
                if skip is not None and j == skip:
                    continue
                gap = obstacle_gap(o, self.obstacles[j])
                if gap < self.min_gap - TOL:
                    what = "overlaps" if gap < -TOL else f"gap {gap:.4f} m < {self.min_gap:g} m to"
                    return f"{what} obstacles[{j}]"
        return None

    def fits_circles(self, xy: np.ndarray, radius: float) -> np.ndarray:
        """Vectorized :meth:`reason` is None for many candidate circles of one radius (K, 2)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        w, h = self.size
        x0, y0, x1, y1 = self.region
        lo, m = radius, radius + self.wall_gap
        ok = (
            (xy[:, 0] >= max(x0 + lo, m) - TOL)
            & (xy[:, 1] >= max(y0 + lo, m) - TOL)
            & (xy[:, 0] <= min(x1 - lo, w - m) + TOL)
            & (xy[:, 1] <= min(y1 - lo, h - m) + TOL)
        )
        if self.goal is not None and self.goal_clearance > 0:  # the goal point's distance to each circle
            ok &= (
                circle_distances(np.array([self.goal]), xy, np.full(len(xy), radius))[2][0] >= self.goal_clearance - TOL
            )
        if len(self.keepout) and ok.any():  # each kept-out point's distance to each circle
            d = circle_distances(self.keepout[:, :2], xy, np.full(len(xy), radius))[2].T
            ok &= (d >= self.keepout[None, :, 2] - TOL).all(axis=1)
        if len(self._circle_r) and ok.any():
            dist = circle_distances(xy, self._circle_xy, self._circle_r)[2]
            ok &= (dist - radius >= self.min_gap - TOL).all(axis=1)
        for rect in self._rects:
            if not ok.any():
                break
            ok &= rect_point_distance(xy, rect) - radius >= self.min_gap - TOL
        return ok
