"""Placement shared by the generator kinds: the fields of random placement, the packing pre-check,
the bounded random drop with its overlap retries, rounding, and what a lattice leaves out.

Random kinds (:class:`PlacedConfig`) fail fast on impossible requests: :func:`precheck` applies a
packing bound (Oler's inequality for points at a minimum mutual distance in a rectangle, and a plain
area bound) before any draw, and :func:`place_random` tries at most ``max_attempts`` positions per
obstacle, :data:`BATCH` at a time, before a clear error; it never returns fewer obstacles than asked.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fbcl.layouts.checks import TOL, Placer
from fbcl.layouts.generators.schema import Box, GeneratorConfig, Keepout, generator_error, param
from fbcl.layouts.geometry import extent, inner_radius, point_distances
from fbcl.layouts.model import Circle, Obstacle, Rectangle

BATCH = 256  # candidate positions drawn per numpy call


@dataclass(kw_only=True)
class PlacedConfig(GeneratorConfig):
    """The fields of the kinds that drop obstacles at random positions."""

    min_gap: float = param(0.0, "m, smallest edge-to-edge gap between any two obstacles")
    wall_gap: float = param(0.0, "m, smallest gap between an obstacle and a wall")
    region: Box | None = param(None, "m, [x_min, y_min, x_max, y_max] the obstacles lie in; null = arena")
    max_attempts: int = param(20000, "random positions tried per obstacle before giving up")


def rounded(value: float, decimals: int) -> float:
    """``value`` rounded to ``decimals`` places, as every stored coordinate and size is."""
    return float(np.round(float(value), decimals))


def declared_gap(gap: float) -> float | None:
    """The ``min_gap`` a layout declares for a gap kept between its obstacles (None for 0)."""
    return gap if gap > 0 else None


def bounding_area(o: Obstacle) -> float:
    """m², the area of a circle or a rectangle (random kinds place the largest first)."""
    return math.pi * o.radius**2 if isinstance(o, Circle) else o.width * o.height


def centre_box(cfg: PlacedConfig, ex: float, ey: float) -> tuple[float, float, float, float]:
    """Where the centre of an obstacle with half extents (ex, ey) may lie (region and wall gap)."""
    w, h = cfg.size
    x0, y0, x1, y1 = cfg.region or (0.0, 0.0, w, h)
    m = cfg.wall_gap
    return (max(x0 + ex, m + ex), max(y0 + ey, m + ey), min(x1 - ex, w - m - ex), min(y1 - ey, h - m - ey))


def check_region(cfg: PlacedConfig, name: str) -> None:
    """Refuse a ``region`` that leaves the arena."""
    w, h = cfg.size
    region = cfg.region
    if region is not None and (region[0] < -TOL or region[1] < -TOL or region[2] > w + TOL or region[3] > h + TOL):
        raise generator_error(name, f"generator.region: {region} leaves the arena [0, {w:g}] x [0, {h:g}]")


def oler_bound(lx: float, ly: float, distance: float) -> float:
    """At most this many points with mutual distance >= ``distance`` fit in an lx x ly rectangle.

    Oler's inequality (1961) for a convex polygon X: N <= 2/sqrt(3) A(X)/d^2 + P(X)/(2d) + 1.
    """
    lx, ly = max(lx, 0.0), max(ly, 0.0)
    if distance <= 0:
        return math.inf
    return 2 / math.sqrt(3) * lx * ly / distance**2 + (lx + ly) / distance + 1


def precheck(cfg: PlacedConfig, name: str, shapes: Sequence[Obstacle], what: str) -> None:
    """Reject requests that no placement could meet (necessary conditions only)."""
    if not shapes:
        return
    g = cfg.min_gap
    w, h = cfg.size
    for o in shapes:
        bx0, by0, bx1, by1 = centre_box(cfg, *extent(o))
        if bx0 > bx1 + TOL or by0 > by1 + TOL:
            raise generator_error(
                name,
                f"impossible request: {what}: an obstacle of half extents "
                f"{[round(v, 4) for v in extent(o)]} m does not fit in the region "
                f"{cfg.region or [0, 0, w, h]} with wall_gap {cfg.wall_gap:g} m",
            )
    # Oler: every centre lies in the box of the smallest extents, and any two sit at least
    # 2 * (smallest inner radius) + min_gap apart (inner discs are inside the obstacles).
    bx0, by0, bx1, by1 = centre_box(cfg, min(extent(o)[0] for o in shapes), min(extent(o)[1] for o in shapes))
    d = 2 * min(inner_radius(o) for o in shapes) + g
    bound = oler_bound(bx1 - bx0, by1 - by0, d)
    # Area: the obstacles grown by min_gap/2 are disjoint and lie in the region grown by min_gap/2.
    x0, y0, x1, y1 = cfg.region or (0.0, 0.0, w, h)
    x0, y0, x1, y1 = (
        max(x0, cfg.wall_gap),
        max(y0, cfg.wall_gap),
        min(x1, w - cfg.wall_gap),
        min(y1, h - cfg.wall_gap),
    )
    room = (x1 - x0) * (y1 - y0) + (g / 2) * 2 * ((x1 - x0) + (y1 - y0)) + math.pi * g * g / 4
    need = sum(
        math.pi * (o.radius + g / 2) ** 2
        if isinstance(o, Circle)
        else o.width * o.height + (g / 2) * 2 * (o.width + o.height) + math.pi * g * g / 4
        for o in shapes
    )
    if len(shapes) > bound or need > room:
        raise generator_error(
            name,
            f"impossible request: {what} with min_gap {g:g} m cannot fit in "
            f"{x1 - x0:g} m x {y1 - y0:g} m (at most {int(bound)} obstacles keep "
            f"{d:g} m between centres; they need {need:.3f} m² of {room:.3f} m²); "
            f"lower the count or min_gap, or enlarge the region",
        )


def place_random(
    cfg: PlacedConfig, name: str, rng: np.random.Generator, shapes: Sequence[Obstacle], placer: Placer, what: str
) -> int:
    """Drop each shape (its size and yaw fixed) at random positions until one fits; returns attempts."""
    total = 0
    dec = cfg.decimals
    for k, shape in enumerate(shapes):
        bx0, by0, bx1, by1 = centre_box(cfg, *extent(shape))
        tried = 0
        while True:
            if tried >= cfg.max_attempts:
                raise generator_error(
                    name,
                    f"could not place the {_shape_text(shape)} ({k + 1} of {what}) "
                    f"after {cfg.max_attempts} random positions (generator."
                    f"max_attempts); the request is too dense for random placement: "
                    f"lower the count or min_gap {cfg.min_gap:g} m, enlarge "
                    f"the region, or try another seed",
                )
            n = min(BATCH, cfg.max_attempts - tried)
            xy = np.round(np.column_stack([rng.uniform(bx0, bx1, n), rng.uniform(by0, by1, n)]), dec)
            if isinstance(shape, Circle):
                ok = placer.fits_circles(xy, shape.radius)
                hit = int(np.argmax(ok)) if ok.any() else -1
                if hit >= 0:
                    placer.add(Circle(float(xy[hit, 0]), float(xy[hit, 1]), shape.radius))
            else:
                hit = -1
                for i in range(n):
                    cand = Rectangle(float(xy[i, 0]), float(xy[i, 1]), shape.width, shape.height, shape.yaw)
                    if placer.reason(cand) is None:
                        placer.add(cand)
                        hit = i
                        break
            if hit >= 0:
                tried += hit + 1
                break
            tried += n
        total += tried
    return total


def _shape_text(o: Obstacle) -> str:
    if isinstance(o, Circle):
        return f"circle of radius {o.radius:g} m"
    return f"rectangle {o.width:g} x {o.height:g} m (yaw {o.yaw:g} rad)"


def keeps_clear(o: Obstacle, goal: tuple[float, float], cfg: GeneratorConfig, keepout: Keepout) -> bool:
    """Whether a lattice keeps ``o``: not when it would block the goal or a declared start."""
    if float(point_distances(np.array([goal]), [o])[0, 0]) < cfg.goal_clearance - TOL:
        return False
    if keepout:
        pts = np.array([(x, y) for x, y, _ in keepout])
        if (point_distances(pts, [o])[:, 0] < np.array([d for *_, d in keepout]) - TOL).any():
            return False
    return True
