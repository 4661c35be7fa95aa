"""The ``mixed`` kind: circles and rectangles of random sizes and yaws at random positions,
largest first, keeping ``min_gap``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fbcl.layouts.checks import Placer
from fbcl.layouts.generators.placement import (
    PlacedConfig,
    bounding_area,
    check_region,
    declared_gap,
    place_random,
    precheck,
    rounded,
)
from fbcl.layouts.generators.schema import Built, Keepout, Range, ResolveRef, generator_error, param
from fbcl.layouts.model import Circle, Obstacle, Rectangle


@dataclass(kw_only=True)
class MixedConfig(PlacedConfig):
    """``circles`` circles and ``rectangles`` rectangles, each size drawn from its range."""

    KIND: ClassVar[str] = "mixed"

    circles: int = param(doc="number of circles")
    radius: Range | None = param(None, "m, circle radius or [min, max] (needed when circles > 0)")
    rectangles: int = param(doc="number of rectangles")
    side: Range | None = param(
        None, "m, each rectangle side or [min, max] drawn independently (needed when rectangles > 0)"
    )
    yaw: Range = param([0.0, math.pi], "rad, rectangle yaw or [min, max] drawn uniformly")

    def build(self, name: str, goal: tuple[float, float], keepout: Keepout, resolve_ref: ResolveRef | None) -> Built:
        check_region(self, name)
        rng = np.random.default_rng(self.seed)
        dec = self.decimals
        for count_key, size_key in (("circles", "radius"), ("rectangles", "side")):
            if getattr(self, count_key) > 0 and getattr(self, size_key) is None:
                raise generator_error(
                    name,
                    f"generator.{size_key} is needed (m, or [min, max]) for {count_key}={getattr(self, count_key)}",
                )
        shapes: list[Obstacle] = []
        if self.circles:
            assert self.radius is not None  # checked above
            r_lo, r_hi = self.radius
            shapes += [Circle(0.0, 0.0, rounded(r, dec)) for r in rng.uniform(r_lo, r_hi, self.circles)]
        if self.rectangles:
            assert self.side is not None  # checked above
            (s_lo, s_hi), (y_lo, y_hi) = self.side, self.yaw
            sides = np.round(rng.uniform(s_lo, s_hi, (self.rectangles, 2)), dec)
            # rounding may step past the range's end (π rounds up to 3.1416): clip back into it
            yaws = np.clip(np.round(rng.uniform(y_lo, y_hi, self.rectangles), dec), y_lo, y_hi)
            shapes += [Rectangle(0.0, 0.0, float(a), float(b), float(y)) for (a, b), y in zip(sides, yaws, strict=True)]
        if any((o.radius if isinstance(o, Circle) else min(o.width, o.height)) <= 0 for o in shapes):
            raise generator_error(name, f"rounded to {dec} decimals a size becomes 0")
        shapes.sort(key=lambda o: -bounding_area(o))  # largest first, as for scattered
        what = f"{self.circles} circles and {self.rectangles} rectangles"
        precheck(self, name, shapes, what)
        placer = Placer(self.size, self.min_gap, self.wall_gap, goal, self.goal_clearance, self.region, (), keepout)
        attempts = place_random(self, name, rng, shapes, placer, what)
        return placer.obstacles, declared_gap(self.min_gap), {"attempts": attempts}
