"""Exact 2-D geometry of layouts: signed distances from points to obstacles and walls, and gaps
between obstacles, batched with numpy.

Role: distances, nothing else (no judgement of what is valid: :mod:`fbcl.layouts.checks`). The one
place fbcl computes a distance to a circle (:func:`circle_distances`), to a rectangle
(:func:`rectangle_distances`) or to the arena walls (:func:`wall_gaps`); everything else here and
elsewhere (the world's per-step :func:`clearance`, the checks, the generators, Algorithm 2, the
collision diagnosis) calls those three. Imports only :mod:`fbcl.layouts.model`.

Collision is decided here against the true geometry, not by Bullet's contact queries, whose
collision margins would report contact millimetres early.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from fbcl.layouts.model import Circle, Layout, Obstacle, Rectangle


@dataclass(frozen=True)
class ObstacleArrays:
    """Obstacles as arrays for vectorized distance queries (circles and rectangles each in order)."""

    circle_xy: np.ndarray  # (C, 2) m
    circle_r: np.ndarray  # (C,) m
    rect_xy: np.ndarray  # (R, 2) m
    rect_half: np.ndarray  # (R, 2) m, half width and half height
    rect_cos: np.ndarray  # (R,)
    rect_sin: np.ndarray  # (R,)

    @classmethod
    def from_layout(cls, layout: Layout) -> ObstacleArrays:
        return cls.from_obstacles(layout.obstacles)

    @classmethod
    def from_obstacles(cls, obstacles: Iterable[Obstacle]) -> ObstacleArrays:
        obstacles = list(obstacles)
        circle_xy, circle_r = _circle_fields([o for o in obstacles if isinstance(o, Circle)])
        rect_xy, rect_half, rect_cos, rect_sin = _rect_fields([o for o in obstacles if isinstance(o, Rectangle)])
        return cls(
            circle_xy=circle_xy,
            circle_r=circle_r,
            rect_xy=rect_xy,
            rect_half=rect_half,
            rect_cos=rect_cos,
            rect_sin=rect_sin,
        )


def _circle_fields(circles: Sequence[Circle]) -> tuple[np.ndarray, np.ndarray]:
    """Centres (C, 2) and radii (C,) of circles."""
    return (
        np.array([[c.x, c.y] for c in circles], dtype=np.float64).reshape(-1, 2),
        np.array([c.radius for c in circles], dtype=np.float64),
    )


def _rect_fields(rects: Sequence[Rectangle]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Centres (R, 2), half sizes (R, 2) and the cos and sin of the yaws (R,) of rectangles."""
    yaw = np.array([r.yaw for r in rects], dtype=np.float64)
    return (
        np.array([[r.x, r.y] for r in rects], dtype=np.float64).reshape(-1, 2),
        np.array([[r.width / 2, r.height / 2] for r in rects], dtype=np.float64).reshape(-1, 2),
        np.cos(yaw),
        np.sin(yaw),
    )


# ------------------------------------------------------------------- the three distance helpers
def circle_distances(
    points: np.ndarray, centres: np.ndarray, radii: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(delta, norm, dist), each (P, C) (delta (P, C, 2)): each point (P, 2) minus each circle's
    centre (C, 2), its length, and the signed distance to the circle's boundary (negative inside).

    A point is a circle of radius 0: ``norm`` is the point-to-point distance.
    """
    delta = points[:, None, :] - centres[None, :, :]
    norm = np.sqrt(np.einsum("pck,pck->pc", delta, delta))
    return delta, norm, norm - radii[None, :]


def rectangle_distances(
    points: np.ndarray, centres: np.ndarray, half: np.ndarray, cos: np.ndarray, sin: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(local_x, local_y, qx, qy, dist), each (P, R): each point (P, 2) in each rectangle's own frame
    (centres (R, 2), half sizes (R, 2), cos and sin of the yaws (R,)), how far beyond its half sizes
    it lies (negative inside), and the signed distance to its boundary (negative inside)."""
    delta = points[:, None, :] - centres[None, :, :]
    c, s = cos[None, :], sin[None, :]
    local_x = c * delta[..., 0] + s * delta[..., 1]
    local_y = -s * delta[..., 0] + c * delta[..., 1]
    qx = np.abs(local_x) - half[None, :, 0]
    qy = np.abs(local_y) - half[None, :, 1]
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return local_x, local_y, qx, qy, outside + inside


def wall_gaps(x: np.ndarray | float, y: np.ndarray | float, size: Sequence[float]) -> list:
    """Distances from x, y (arrays or floats, m) to the left, bottom, right and top walls of an
    arena ``[0, w] x [0, h]`` (negative beyond a wall)."""
    w, h = size
    return [x, y, w - x, h - y]


# -------------------------------------------------------------------------- the world's queries
def _circles(points: np.ndarray, obstacles: ObstacleArrays) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return circle_distances(points, obstacles.circle_xy, obstacles.circle_r)


def _rectangles(
    points: np.ndarray, obstacles: ObstacleArrays
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return rectangle_distances(points, obstacles.rect_xy, obstacles.rect_half, obstacles.rect_cos, obstacles.rect_sin)


def obstacle_distance(points: np.ndarray, obstacles: ObstacleArrays) -> np.ndarray:
    """Distance (m) from each point (P, 2) to the nearest obstacle's boundary; negative inside.

    Returns +inf where the layout has no obstacles.
    """
    best = np.full(points.shape[0], np.inf)
    if obstacles.circle_r.size:
        best = np.minimum(best, _circles(points, obstacles)[2].min(axis=1))
    if obstacles.rect_half.size:
        best = np.minimum(best, _rectangles(points, obstacles)[4].min(axis=1))
    return best


def wall_distance(points: np.ndarray, size: tuple[float, float]) -> np.ndarray:
    """Distance (m) from each point to the nearest arena wall (negative outside the arena)."""
    return np.minimum.reduce(wall_gaps(points[:, 0], points[:, 1], size))


def clearance(points: np.ndarray, radius: float, obstacles: ObstacleArrays, size: tuple[float, float]) -> np.ndarray:
    """Free space (m) between a disc of ``radius`` at each point and anything solid; ≤ 0 is contact."""
    return np.minimum(obstacle_distance(points, obstacles), wall_distance(points, size)) - radius


# What a robot touched, for diagnosing collisions (fbcl.evaluation.results.LayoutResult.collisions).
CONTACT_KINDS = ("circle", "rectangle_edge", "rectangle_corner", "wall")


def nearest_contact(
    points: np.ndarray, obstacles: ObstacleArrays, size: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The nearest solid point to each point (P, 2), and what it belongs to.

    Returns ``(kind, xy)``: ``kind`` (P,) indexes CONTACT_KINDS, ``xy`` (P, 2) is the nearest point
    (m). A rectangle's nearest point is a corner when the point lies beyond both of its half sizes
    (the corner's own region), else on an edge. Walls are the arena's four edges.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    n = points.shape[0]
    best = np.full(n, np.inf)
    kind = np.full(n, CONTACT_KINDS.index("wall"), dtype=np.int64)
    xy = np.zeros((n, 2))
    rows = np.arange(n)
    if obstacles.circle_r.size:
        delta, norm, dist = _circles(points, obstacles)
        j = dist.argmin(axis=1)
        d = dist[rows, j]
        unit = delta[rows, j] / np.maximum(norm[rows, j], 1e-12)[:, None]
        better = d < best
        best = np.where(better, d, best)
        kind[better] = CONTACT_KINDS.index("circle")
        xy[better] = (obstacles.circle_xy[j] + unit * obstacles.circle_r[j][:, None])[better]
    if obstacles.rect_half.size:
        local_x, local_y, qx, qy, dist = _rectangles(points, obstacles)
        j = dist.argmin(axis=1)
        d = dist[rows, j]
        corner = (qx[rows, j] > 0) & (qy[rows, j] > 0)
        hx, hy = obstacles.rect_half[j, 0], obstacles.rect_half[j, 1]
        near_x = np.clip(local_x[rows, j], -hx, hx)
        near_y = np.clip(local_y[rows, j], -hy, hy)
        cj, sj = obstacles.rect_cos[j], obstacles.rect_sin[j]
        near = obstacles.rect_xy[j] + np.column_stack([cj * near_x - sj * near_y, sj * near_x + cj * near_y])
        better = d < best
        best = np.where(better, d, best)
        kind[better] = np.where(corner, CONTACT_KINDS.index("rectangle_corner"), CONTACT_KINDS.index("rectangle_edge"))[
            better
        ]
        xy[better] = near[better]
    gaps = np.column_stack(wall_gaps(points[:, 0], points[:, 1], size))
    closer = gaps.min(axis=1) < best
    if closer.any():
        w, h = size
        side = gaps[closer].argmin(axis=1)
        on_wall = points[closer].copy()
        on_wall[side == 0, 0] = 0.0
        on_wall[side == 1, 1] = 0.0
        on_wall[side == 2, 0] = w
        on_wall[side == 3, 1] = h
        kind[closer] = CONTACT_KINDS.index("wall")
        xy[closer] = on_wall
    return kind, xy


# ------------------------------------------------------------------------ single obstacles
def bounding_radius(o: Obstacle) -> float:
    """Radius of the smallest disc about the obstacle's centre that holds it."""
    return o.radius if isinstance(o, Circle) else 0.5 * math.hypot(o.width, o.height)


def inner_radius(o: Obstacle) -> float:
    """Radius of the largest disc about the obstacle's centre inside it."""
    return o.radius if isinstance(o, Circle) else 0.5 * min(o.width, o.height)


def extent(o: Obstacle) -> tuple[float, float]:
    """Half extents of the obstacle's axis-aligned bounding box (m)."""
    if isinstance(o, Circle):
        return o.radius, o.radius
    c, s = abs(math.cos(o.yaw)), abs(math.sin(o.yaw))
    return 0.5 * (o.width * c + o.height * s), 0.5 * (o.width * s + o.height * c)


def _points(points: np.ndarray) -> np.ndarray:
    return np.asarray(points, dtype=np.float64).reshape(-1, 2)


def rect_point_distance(points: np.ndarray, rect: Rectangle) -> np.ndarray:
    """Signed distance (m) from each point (P, 2) to a rectangle's boundary; negative inside."""
    return rectangle_distances(_points(points), *_rect_fields([rect]))[4][:, 0]


def point_distances(points: np.ndarray, obstacles: Sequence[Obstacle]) -> np.ndarray:
    """Signed distance (m) from each point (P, 2) to each obstacle's edge: a (P, N) matrix."""
    points = _points(points)
    circles = [o for o in obstacles if isinstance(o, Circle)]
    rects = [o for o in obstacles if isinstance(o, Rectangle)]
    if not rects:
        return circle_distances(points, *_circle_fields(circles))[2]
    if not circles:
        return rectangle_distances(points, *_rect_fields(rects))[4]
    out = np.empty((points.shape[0], len(obstacles)))
    is_circle = np.array([isinstance(o, Circle) for o in obstacles], dtype=bool)
    out[:, np.flatnonzero(is_circle)] = circle_distances(points, *_circle_fields(circles))[2]
    out[:, np.flatnonzero(~is_circle)] = rectangle_distances(points, *_rect_fields(rects))[4]
    return out


def _segment_point_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points p (k, 2) to the segment a-b."""
    ab = b - a
    t = np.clip(((p - a) @ ab) / float(ab @ ab), 0.0, 1.0)
    return np.hypot(*(p - (a + t[:, None] * ab)).T)


def _polygon_gap(pa: np.ndarray, pb: np.ndarray) -> float:
    """Exact gap between two convex polygons (k, 2); minus the SAT penetration when they overlap."""
    overlap = math.inf
    for poly in (pa, pb):
        edges = np.roll(poly, -1, axis=0) - poly
        for ex, ey in edges:
            norm = math.hypot(ex, ey)
            axis = np.array([-ey / norm, ex / norm])
            a, b = pa @ axis, pb @ axis
            overlap = min(overlap, min(a.max(), b.max()) - max(a.min(), b.min()))
            if overlap <= 0:  # a separating axis: the polygons are apart (or touch)
                break
        if overlap <= 0:
            break
    if overlap > 0:
        return -overlap
    best = math.inf
    for p, q in ((pa, pb), (pb, pa)):
        for i in range(len(q)):
            best = min(best, float(_segment_point_distance(p, q[i], q[(i + 1) % len(q)]).min()))
    return best


def _corners(rect: Rectangle) -> np.ndarray:
    return np.asarray(rect.corners(), dtype=np.float64)


def obstacle_gap(a: Obstacle, b: Obstacle) -> float:
    """Edge-to-edge gap (m) between two obstacles, exact; negative when they overlap."""
    if isinstance(a, Circle):
        if isinstance(b, Circle):
            # b's centre to circle a, less b's radius
            return float(circle_distances(np.array([[b.x, b.y]]), *_circle_fields([a]))[2][0, 0]) - b.radius
        return float(rect_point_distance(np.array([[a.x, a.y]]), b)[0]) - a.radius
    if isinstance(b, Circle):
        return float(rect_point_distance(np.array([[b.x, b.y]]), a)[0]) - b.radius
    return _polygon_gap(_corners(a), _corners(b))


def wall_gap(o: Obstacle, size: Sequence[float]) -> float:
    """Smallest distance (m) from the obstacle to the arena's walls; negative when it sticks out."""
    ex, ey = extent(o)
    return min(g - e for g, e in zip(wall_gaps(o.x, o.y, size), (ex, ey, ex, ey), strict=True))


def pairwise_gaps(obstacles: Sequence[Obstacle], limit: float = math.inf) -> list[tuple[int, int, float]]:
    """Every pair (i, j, gap) with i < j whose gap is below ``limit`` (exact, bounding-disc pruned)."""
    n = len(obstacles)
    if n < 2:
        return []
    xy = np.array([[o.x, o.y] for o in obstacles])
    outer = np.array([bounding_radius(o) for o in obstacles])
    dist = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    lower = dist - outer[:, None] - outer[None, :]  # a gap is never smaller than this
    out = []
    for i, j in zip(*np.nonzero(np.triu(lower < limit, k=1)), strict=True):
        gap = obstacle_gap(obstacles[i], obstacles[j])
        if gap < limit:
            out.append((int(i), int(j), gap))
    return out


def min_pair_gap(obstacles: Sequence[Obstacle]) -> float | None:
    """The smallest edge-to-edge gap (m) between any two obstacles; None for fewer than two."""
    if len(obstacles) < 2:
        return None
    # Grow the pruning limit until some pair is found: cheap for the layouts fbcl uses.
    limit = 0.05
    while True:
        gaps = pairwise_gaps(obstacles, limit)
        if gaps:
            return min(g for _, _, g in gaps)
        limit *= 4
