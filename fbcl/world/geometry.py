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


def obstacle_distance(points: np.ndarray, obstacles: ObstacleArrays) -> np.ndarray:
    """Distance (m) from each point (P, 2) to the nearest obstacle's boundary; negative inside.

    Returns +inf where the layout has no obstacles.
    """
    best = np.full(points.shape[0], np.inf)
    if obstacles.circle_r.size:
        delta = points[:, None, :] - obstacles.circle_xy[None, :, :]
        dist = np.sqrt(np.einsum("pck,pck->pc", delta, delta)) - obstacles.circle_r[None, :]
        best = np.minimum(best, dist.min(axis=1))
    if obstacles.rect_half.size:
        delta = points[:, None, :] - obstacles.rect_xy[None, :, :]
        c, s = obstacles.rect_cos[None, :], obstacles.rect_sin[None, :]
        local_x = c * delta[..., 0] + s * delta[..., 1]
        local_y = -s * delta[..., 0] + c * delta[..., 1]
        qx = np.abs(local_x) - obstacles.rect_half[None, :, 0]
        qy = np.abs(local_y) - obstacles.rect_half[None, :, 1]
        outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
        inside = np.minimum(np.maximum(qx, qy), 0.0)
        best = np.minimum(best, (outside + inside).min(axis=1))
    return best


def wall_distance(points: np.ndarray, size: tuple[float, float]) -> np.ndarray:
    """Distance (m) from each point to the nearest arena wall (negative outside the arena)."""
    return np.minimum.reduce([points[:, 0], points[:, 1], size[0] - points[:, 0],
                              size[1] - points[:, 1]])


def clearance(points: np.ndarray, radius: float, obstacles: ObstacleArrays,
              size: tuple[float, float]) -> np.ndarray:
    """Free space (m) between a disc of ``radius`` at each point and anything solid; ≤ 0 is contact."""
    return np.minimum(obstacle_distance(points, obstacles), wall_distance(points, size)) - radius
