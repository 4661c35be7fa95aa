"""Exact 2-D clearances between robot discs and obstacles, batched with numpy.

Collision is decided here against the true geometry, not by Bullet's contact queries, whose
collision margins would report contact millimetres early.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fbcl.layouts.model import Circle, Layout, Rectangle


@dataclass(frozen=True)
class ObstacleArrays:
    """A layout's obstacles as arrays for vectorized distance queries."""

    circle_xy: np.ndarray  # (C, 2) m
    circle_r: np.ndarray  # (C,) m
    rect_xy: np.ndarray  # (R, 2) m
    rect_half: np.ndarray  # (R, 2) m, half width and half height
    rect_cos: np.ndarray  # (R,)
    rect_sin: np.ndarray  # (R,)

    @classmethod
    def from_layout(cls, layout: Layout) -> "ObstacleArrays":
        circles = [o for o in layout.obstacles if isinstance(o, Circle)]
        rects = [o for o in layout.obstacles if isinstance(o, Rectangle)]
        return cls(
            circle_xy=np.array([[c.x, c.y] for c in circles], dtype=np.float64).reshape(-1, 2),
            circle_r=np.array([c.radius for c in circles], dtype=np.float64),
            rect_xy=np.array([[r.x, r.y] for r in rects], dtype=np.float64).reshape(-1, 2),
            rect_half=np.array([[r.width / 2, r.height / 2] for r in rects],
                               dtype=np.float64).reshape(-1, 2),
            rect_cos=np.cos(np.array([r.yaw for r in rects], dtype=np.float64)),
            rect_sin=np.sin(np.array([r.yaw for r in rects], dtype=np.float64)),
        )


def _circle_distances(points: np.ndarray, obstacles: ObstacleArrays
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(delta, norm, dist), each (P, C): point minus centre, its length, and the signed distance to
    the circle's boundary."""
    delta = points[:, None, :] - obstacles.circle_xy[None, :, :]
    norm = np.sqrt(np.einsum("pck,pck->pc", delta, delta))
    return delta, norm, norm - obstacles.circle_r[None, :]


def _rectangle_distances(points: np.ndarray, obstacles: ObstacleArrays
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(local_x, local_y, qx, qy, dist), each (P, R): the point in each rectangle's own frame, how
    far beyond its half sizes it lies (negative inside), and the signed distance to its boundary."""
    delta = points[:, None, :] - obstacles.rect_xy[None, :, :]
    c, s = obstacles.rect_cos[None, :], obstacles.rect_sin[None, :]
    local_x = c * delta[..., 0] + s * delta[..., 1]
    local_y = -s * delta[..., 0] + c * delta[..., 1]
    qx = np.abs(local_x) - obstacles.rect_half[None, :, 0]
    qy = np.abs(local_y) - obstacles.rect_half[None, :, 1]
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return local_x, local_y, qx, qy, outside + inside


def obstacle_distance(points: np.ndarray, obstacles: ObstacleArrays) -> np.ndarray:
    """Distance (m) from each point (P, 2) to the nearest obstacle's boundary; negative inside.

    Returns +inf where the layout has no obstacles.
    """
    best = np.full(points.shape[0], np.inf)
    if obstacles.circle_r.size:
        best = np.minimum(best, _circle_distances(points, obstacles)[2].min(axis=1))
    if obstacles.rect_half.size:
        best = np.minimum(best, _rectangle_distances(points, obstacles)[4].min(axis=1))
    return best


def _wall_gaps(points: np.ndarray, size: tuple[float, float]) -> list[np.ndarray]:
    """Distances (P,) to the left, bottom, right and top walls."""
    return [points[:, 0], points[:, 1], size[0] - points[:, 0], size[1] - points[:, 1]]


def wall_distance(points: np.ndarray, size: tuple[float, float]) -> np.ndarray:
    """Distance (m) from each point to the nearest arena wall (negative outside the arena)."""
    return np.minimum.reduce(_wall_gaps(points, size))


def clearance(points: np.ndarray, radius: float, obstacles: ObstacleArrays,
              size: tuple[float, float]) -> np.ndarray:
    """Free space (m) between a disc of ``radius`` at each point and anything solid; ≤ 0 is contact."""
    return np.minimum(obstacle_distance(points, obstacles), wall_distance(points, size)) - radius


# What a robot touched, for diagnosing collisions (fbcl.evaluation.results.LayoutResult.collisions).
CONTACT_KINDS = ("circle", "rectangle_edge", "rectangle_corner", "wall")


def nearest_contact(points: np.ndarray, obstacles: ObstacleArrays, size: tuple[float, float]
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
        delta, norm, dist = _circle_distances(points, obstacles)
        j = dist.argmin(axis=1)
        d = dist[rows, j]
        unit = delta[rows, j] / np.maximum(norm[rows, j], 1e-12)[:, None]
        better = d < best
        best = np.where(better, d, best)
        kind[better] = CONTACT_KINDS.index("circle")
        xy[better] = (obstacles.circle_xy[j] + unit * obstacles.circle_r[j][:, None])[better]
    if obstacles.rect_half.size:
        local_x, local_y, qx, qy, dist = _rectangle_distances(points, obstacles)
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
        kind[better] = np.where(corner, CONTACT_KINDS.index("rectangle_corner"),
                                CONTACT_KINDS.index("rectangle_edge"))[better]
        xy[better] = near[better]
    gaps = np.column_stack(_wall_gaps(points, size))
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
