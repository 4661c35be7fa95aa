"""Exact differential-drive kinematics: constant wheel speeds over a step trace a circular arc."""

from __future__ import annotations

import numpy as np

_STRAIGHT = 1e-9  # rad/s below which the arc formula is replaced by its straight-line limit


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Wrap radians to (−π, π]."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


def integrate(
    x: np.ndarray,
    y: np.ndarray,
    heading: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    axle_length: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose after ``dt`` seconds at constant wheel speeds (m/s), integrated exactly (no Euler)."""
    v = 0.5 * (left + right)
    w = (right - left) / axle_length
    new_heading = heading + w * dt
    turning = np.abs(w) > _STRAIGHT
    safe_w = np.where(turning, w, 1.0)
    arc_dx = v / safe_w * (np.sin(new_heading) - np.sin(heading))
    arc_dy = -v / safe_w * (np.cos(new_heading) - np.cos(heading))
    dx = np.where(turning, arc_dx, v * dt * np.cos(heading))
    dy = np.where(turning, arc_dy, v * dt * np.sin(heading))
    return x + dx, y + dy, wrap_angle(new_heading)
