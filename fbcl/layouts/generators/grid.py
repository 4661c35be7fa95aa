"""The ``grid`` kind: equal circles on a square (or, with ``stagger``, hexagonal) lattice centred in
a region, neighbouring edges exactly ``gap`` apart; circles that would block the goal, a declared
start or an ``exclude`` box are left out."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fbcl.layouts.checks import TOL
from fbcl.layouts.generators.placement import declared_gap, keeps_clear, rounded
from fbcl.layouts.generators.schema import Box, Built, Keepout, LatticeConfig, ResolveRef, generator_error, param
from fbcl.layouts.geometry import point_distances
from fbcl.layouts.model import Circle, Obstacle, Rectangle


@dataclass(kw_only=True)
class GridConfig(LatticeConfig):
    """A lattice of circles of one radius."""

    KIND: ClassVar[str] = "grid"

    radius: float = param(doc="m, circle radius")
    gap: float = param(doc="m, edge-to-edge gap between neighbouring circles")
    region: Box = param(doc="m, [x_min, y_min, x_max, y_max]; circles lie inside, the lattice is centred in it")
    stagger: bool = param(
        False,
        "offset every other row by half a pitch (hexagonal lattice, "
        "rows sqrt(3)/2 pitch apart, all neighbours gap apart)",
    )
    exclude: list[Box] = param([], "m, boxes no circle may touch (e.g. to open a corridor)")

    def build(self, name: str, goal: tuple[float, float], keepout: Keepout, resolve_ref: ResolveRef | None) -> Built:
        w, h = self.size
        x0, y0, x1, y1 = self.region
        if x0 < -TOL or y0 < -TOL or x1 > w + TOL or y1 > h + TOL:
            raise generator_error(name, f"generator.region: {self.region} leaves the arena [0, {w:g}] x [0, {h:g}]")
        dec = self.decimals
        r, gap = rounded(self.radius, dec), rounded(self.gap, dec)
        # Work in integer units of 10^-decimals m so the rounded lattice keeps its gaps exactly.
        q = 10**dec
        pitch = round((2 * r + gap) * q)
        shift = (pitch + 1) // 2 if self.stagger else 0
        if self.stagger:  # smallest row pitch keeping the diagonal neighbours a full pitch apart
            need = pitch * pitch - (pitch - shift) ** 2
            row_pitch = math.isqrt(need - 1) + 1
        else:
            row_pitch = pitch
        ri = round(r * q)
        # Centre range in integer units (circles inside the region), then as many pitches as fit.
        lo_x, hi_x = math.ceil(x0 * q - 1e-6) + ri, math.floor(x1 * q + 1e-6) - ri
        lo_y, hi_y = math.ceil(y0 * q - 1e-6) + ri, math.floor(y1 * q + 1e-6) - ri
        if hi_x - lo_x < shift or hi_y < lo_y:
            raise generator_error(
                name,
                f"impossible request: generator.region {self.region} is too small for one circle of radius {r:g} m",
            )
        cols = (hi_x - lo_x - shift) // pitch + 1
        rows = (hi_y - lo_y) // row_pitch + 1
        # Centred in the region (the slack split evenly, rounded down to whole units).
        cx = lo_x + (hi_x - lo_x - (cols - 1) * pitch - shift) // 2
        cy = lo_y + (hi_y - lo_y - (rows - 1) * row_pitch) // 2
        excluded = [Rectangle((b[0] + b[2]) / 2, (b[1] + b[3]) / 2, b[2] - b[0], b[3] - b[1]) for b in self.exclude]
        out: list[Obstacle] = []
        removed_goal = removed_excluded = 0
        for j in range(rows):
            for i in range(cols):
                c = Circle((cx + i * pitch + (shift if j % 2 else 0)) / q, (cy + j * row_pitch) / q, r)
                if any(float(point_distances(np.array([[c.x, c.y]]), [box])[0, 0]) < r for box in excluded):
                    removed_excluded += 1
                    continue
                if not keeps_clear(c, goal, self, keepout):
                    removed_goal += 1
                    continue
                out.append(c)
        if not out:
            raise generator_error(
                name, "the grid is empty once the goal region, starts and exclude boxes are kept free"
            )
        stats = {
            "rows": rows,
            "cols": cols,
            "removed_near_goal_or_starts": removed_goal,
            "removed_excluded": removed_excluded,
        }
        return out, declared_gap((pitch - 2 * ri) / q), stats
