"""The ``warehouse`` kind: rows of rectangular shelves separated by aisles, the block centred on a
point (default the goal); shelves that would block the goal or a declared start are left out."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from fbcl.layouts.generators.placement import declared_gap, keeps_clear
from fbcl.layouts.generators.schema import Built, Keepout, LatticeConfig, Pair, ResolveRef, generator_error, param
from fbcl.layouts.model import Obstacle, Rectangle

ORIENTATIONS = ("horizontal", "vertical")


@dataclass(kw_only=True)
class WarehouseConfig(LatticeConfig):
    """``rows`` x ``cols`` shelves of one size."""

    KIND: ClassVar[str] = "warehouse"

    shelf: Pair = param(
        doc="m, [length, depth] of one shelf (each rounded to an even number of "
        "rounding units, so shelf centres stay on the rounding grid)"
    )
    rows: int = param(doc="shelf rows")
    cols: int = param(doc="shelves per row")
    aisle: float = param(doc="m, gap between neighbouring rows")
    cross_aisle: float | None = param(None, "m, gap between neighbouring shelves of a row; null = aisle")
    center: Pair | None = param(None, "m, centre of the shelf block; null = the goal")
    orientation: str = param(
        "horizontal",
        "'horizontal': shelves' length along x, rows stacked in y; 'vertical': length along y, rows side by side in x",
    )

    def check(self, name: str) -> None:
        if self.orientation not in ORIENTATIONS:
            raise generator_error(name, f"generator.orientation: {self.orientation!r}; allowed: {list(ORIENTATIONS)}")

    def build(self, name: str, goal: tuple[float, float], keepout: Keepout, resolve_ref: ResolveRef | None) -> Built:
        w, h = self.size
        q = 10**self.decimals
        # Integer units of 10^-decimals m; shelf sizes to an even number of units, so every shelf
        # centre lands on the rounding grid and the aisles stay exactly as wide as written.
        length, depth = (2 * max(1, round(v * q / 2)) for v in self.shelf)
        aisle = round(self.aisle * q)
        cross = aisle if self.cross_aisle is None else round(self.cross_aisle * q)
        cx, cy = self.center if self.center is not None else goal
        horizontal = self.orientation == "horizontal"
        # Along a row shelves follow each other (pitch length + cross); rows follow at depth + aisle.
        span_along = self.cols * length + (self.cols - 1) * cross
        span_across = self.rows * depth + (self.rows - 1) * aisle
        sx, sy = (span_along, span_across) if horizontal else (span_across, span_along)
        x0, y0 = round(cx * q - sx / 2), round(cy * q - sy / 2)  # the block's lower-left corner
        if x0 < 0 or y0 < 0 or x0 + sx > w * q + 1e-6 or y0 + sy > h * q + 1e-6:
            raise generator_error(
                name,
                f"impossible request: {self.rows} rows x {self.cols} shelves "
                f"{length / q:g} x {depth / q:g} m with aisles {aisle / q:g}/{cross / q:g} m "
                f"span {sx / q:.3f} x {sy / q:.3f} m around {[cx, cy]}, beyond the arena "
                f"[0, {w:g}] x [0, {h:g}]",
            )
        out: list[Obstacle] = []
        removed = 0
        for j in range(self.rows):
            for i in range(self.cols):
                a = i * (length + cross) + length // 2
                b = j * (depth + aisle) + depth // 2
                x, y = (x0 + a, y0 + b) if horizontal else (x0 + b, y0 + a)
                sw, sh = (length, depth) if horizontal else (depth, length)
                shelf = Rectangle(x / q, y / q, sw / q, sh / q, 0.0)
                if not keeps_clear(shelf, goal, self, keepout):
                    removed += 1
                    continue
                out.append(shelf)
        if not out:
            raise generator_error(name, "every shelf blocks the goal region or a start")
        return out, declared_gap(min(aisle, cross) / q), {"removed_near_goal_or_starts": removed}
