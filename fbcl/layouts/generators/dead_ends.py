"""The ``dead_ends`` kind: U-shaped pockets whose mouths face away from the goal, and long thin bars,
at random positions keeping ``min_gap`` between them.

A robot that drives straight at the goal from behind a pocket enters it and must turn away from the
goal for a while to back out; a long bar across its path makes it follow the bar away from the goal
before it can go round. These are training layouts for that behaviour; the held-out test suite's
dead ends (conf/obstacles/h5.yaml) are written by hand and are never made by this kind.

A pocket is three walls of thickness ``wall``: a back wall across the side nearer the goal and two
side walls of inner length ``depth``, ``width`` apart. The walls of one pocket stand
:data:`WALL_SEAM` apart (no robot passes), so the layout declares no ``min_gap`` of its own;
``min_gap`` is kept between the walls of different pockets and the bars.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fbcl.layouts.checks import Placer
from fbcl.layouts.generators.placement import PlacedConfig, check_region, place_random, rounded
from fbcl.layouts.generators.schema import Built, Keepout, Range, ResolveRef, generator_error, param
from fbcl.layouts.model import Obstacle, Rectangle

FACINGS = ("away", "random")
WALL_SEAM = 0.001  # m between the walls of one pocket: far below the robot's 0.07 m, and no overlap after rounding


@dataclass(kw_only=True)
class DeadEndsConfig(PlacedConfig):
    """``pockets`` U-shaped pockets and ``bars`` long bars, each size drawn from its range."""

    KIND: ClassVar[str] = "dead_ends"

    pockets: int = param(doc="number of U-shaped pockets")
    width: Range = param([0.14, 0.3], "m, inner width of a pocket's mouth (between its side walls) or [min, max]")
    depth: Range = param([0.12, 0.28], "m, inner length of a pocket's side walls or [min, max]")
    wall: float = param(0.04, "m, thickness of every pocket wall")
    facing: str = param(
        "away", "'away': a pocket's mouth faces away from the goal (the back wall between mouth and goal); 'random'"
    )
    bars: int = param(0, "number of long bars")
    bar_length: Range = param([0.4, 0.7], "m, a bar's length or [min, max]")
    bar_width: float = param(0.04, "m, a bar's thickness")

    def check(self, name: str) -> None:
        if self.facing not in FACINGS:
            raise generator_error(name, f"generator.facing: {self.facing!r}; allowed: {list(FACINGS)}")
        for key in ("width", "depth", "bar_length"):
            lo, _ = getattr(self, key)
            if lo <= 0:
                raise generator_error(name, f"generator.{key}: {getattr(self, key)} must be > 0 (m)")
        for key in ("wall", "bar_width"):
            if getattr(self, key) <= 0:
                raise generator_error(name, f"generator.{key}: {getattr(self, key)} must be > 0 (m)")
        if self.depth[0] <= WALL_SEAM:
            raise generator_error(name, f"generator.depth: {self.depth} must exceed {WALL_SEAM} m (the walls' seam)")
        if self.pockets + self.bars < 1:
            raise generator_error(name, "generator.pockets + generator.bars must be >= 1 (nothing to place)")

    def pocket(self, x: float, y: float, theta: float, width: float, depth: float) -> list[Rectangle]:
        """The three walls of a pocket whose back wall's inner face is centred at (x, y), its mouth
        towards ``theta`` (rad)."""
        dec, t = self.decimals, self.wall
        c, s = math.cos(theta), math.sin(theta)
        yaw = rounded(theta % math.pi, dec)

        def wall(u: float, v: float, along: float, across: float) -> Rectangle:
            # (u, v): the wall's centre in the pocket's frame (u towards the mouth); along: its size in u
            return Rectangle(rounded(x + c * u - s * v, dec), rounded(y + s * u + c * v, dec), along, across, yaw)

        side_u = (WALL_SEAM + depth) / 2
        side_len = rounded(depth - WALL_SEAM, dec)
        return [
            wall(-t / 2, 0.0, t, rounded(width + 2 * t, dec)),
            wall(side_u, (width + t) / 2, side_len, t),
            wall(side_u, -(width + t) / 2, side_len, t),
        ]

    def build(self, name: str, goal: tuple[float, float], keepout: Keepout, resolve_ref: ResolveRef | None) -> Built:
        check_region(self, name)
        rng = np.random.default_rng(self.seed)
        dec = self.decimals
        w, h = self.size
        x0, y0, x1, y1 = self.region or (0.0, 0.0, w, h)
        placer = Placer(self.size, self.min_gap, self.wall_gap, goal, self.goal_clearance, self.region, (), keepout)
        (w_lo, w_hi), (d_lo, d_hi) = self.width, self.depth
        sizes = np.round(
            np.column_stack([rng.uniform(w_lo, w_hi, self.pockets), rng.uniform(d_lo, d_hi, self.pockets)]), dec
        )
        attempts = 0
        for k, (width, depth) in enumerate(sizes):
            for tried in range(1, self.max_attempts + 1):
                x, y = rounded(rng.uniform(x0, x1), dec), rounded(rng.uniform(y0, y1), dec)
                if self.facing == "away":
                    theta = math.atan2(y - goal[1], x - goal[0])
                else:
                    theta = float(rng.uniform(0.0, 2 * math.pi))
                walls = self.pocket(x, y, theta, float(width), float(depth))
                if all(placer.reason(wall) is None for wall in walls):
                    for wall in walls:
                        placer.add(wall)
                    attempts += tried
                    break
            else:
                raise generator_error(
                    name,
                    f"could not place pocket {k + 1} of {self.pockets} (mouth {width:g} m, depth {depth:g} m) after "
                    f"{self.max_attempts} random positions (generator.max_attempts): lower pockets, bars or "
                    f"min_gap {self.min_gap:g} m, enlarge the region, or try another seed",
                )
        b_lo, b_hi = self.bar_length
        lengths = np.round(rng.uniform(b_lo, b_hi, self.bars), dec)
        yaws = np.round(rng.uniform(0.0, math.pi, self.bars), dec) % math.pi
        bars: list[Obstacle] = [
            Rectangle(0.0, 0.0, float(length), rounded(self.bar_width, dec), float(yaw))
            for length, yaw in zip(lengths, yaws, strict=True)
        ]
        attempts += place_random(self, name, rng, bars, placer, f"{self.bars} bars") if bars else 0
        return placer.obstacles, None, {"attempts": attempts}
