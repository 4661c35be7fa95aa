"""The ``scattered`` kind: circles dropped at random positions, largest first, keeping ``min_gap``.

The radii are one value, a range drawn uniformly, or an explicit list; the circles may join the
obstacles of a ``base`` layout (as the paper's T3 adds four circles to T2), looked up through the
``resolve_ref`` the caller passes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fbcl.layouts.checks import Placer
from fbcl.layouts.generators.placement import (
    PlacedConfig,
    check_region,
    declared_gap,
    place_random,
    precheck,
    rounded,
)
from fbcl.layouts.generators.schema import Built, Keepout, LayoutName, Range, ResolveRef, generator_error, param
from fbcl.layouts.model import Circle, Obstacle


@dataclass(kw_only=True)
class ScatteredConfig(PlacedConfig):
    """Circles at random positions: ``count`` + ``radius``, or ``radii``."""

    KIND: ClassVar[str] = "scattered"

    count: int | None = param(None, "number of circles (with radius); omit when radii is given")
    radius: Range | None = param(None, "m, one radius or a [min, max] range drawn uniformly")
    radii: list[float] | None = param(None, "m, one circle per listed radius (instead of count + radius)")
    base: LayoutName | None = param(None, "layout (conf/obstacles name or file) whose obstacles are kept first")

    def build(self, name: str, goal: tuple[float, float], keepout: Keepout, resolve_ref: ResolveRef | None) -> Built:
        check_region(self, name)
        rng = np.random.default_rng(self.seed)
        dec = self.decimals
        if self.radii is not None:
            if self.count is not None or self.radius is not None:
                raise generator_error(
                    name, "give either generator.radii or generator.count + generator.radius, not both"
                )
            radii = [rounded(r, dec) for r in self.radii]
        else:
            if self.count is None or self.radius is None:
                raise generator_error(name, "a 'scattered' generator needs count + radius (m, or [min, max]) or radii")
            lo, hi = self.radius
            radii = (
                [rounded(r, dec) for r in rng.uniform(lo, hi, self.count)]
                if lo < hi
                else [rounded(lo, dec)] * self.count
            )
        if any(r <= 0 for r in radii):
            raise generator_error(name, f"generator.radius: rounded to {dec} decimals a radius becomes 0")
        # Largest first: big circles find room while the arena is empty, small ones fill the gaps.
        shapes: list[Obstacle] = [Circle(0.0, 0.0, r) for r in sorted(radii, reverse=True)]
        lo, hi = min(radii, default=0.0), max(radii, default=0.0)
        what = (
            f"{len(shapes)} circles (radius {lo:g} m)"
            if lo == hi
            else f"{len(shapes)} circles (radius {lo:g}-{hi:g} m)"
        )
        precheck(self, name, shapes, what)
        base_obstacles: tuple[Obstacle, ...] = ()
        min_gap = declared_gap(self.min_gap)
        if self.base is not None:
            if resolve_ref is None:
                raise generator_error(
                    name,
                    f"generator.base: {self.base!r} is a layout reference; generate through "
                    f"fbcl.layouts.resolve.generate (or layout_from_config), which resolves it",
                )
            base = resolve_ref(self.base)
            base_obstacles = base.obstacles
            min_gap = None if base.min_gap is None else min(base.min_gap, self.min_gap)
            min_gap = declared_gap(min_gap) if min_gap is not None else None
        placer = Placer(
            self.size, self.min_gap, self.wall_gap, goal, self.goal_clearance, self.region, base_obstacles, keepout
        )
        attempts = place_random(self, name, rng, shapes, placer, what)
        return placer.obstacles, min_gap, {"attempts": attempts}
