"""The obstacle layout model: circles and rectangles (with yaw), plus optional goal and starts.

One format is read everywhere a layout enters fbcl (a conf/obstacles/*.yaml config, a layout file,
a generated training layout):

```yaml
name: T2                      # canonical upper-case name (a layout file's stem when absent)
obstacles:
  - {type: circle, x: 0.6, y: 1.0, radius: 0.025}
  - {type: rectangle, x: 1.5, y: 0.5, width: 0.10, height: 0.05, yaw: 0.0}
goal: [1.0, 1.0]              # optional: overrides the world's goal (m)
min_gap: 0.12                 # optional: declared minimum edge-to-edge gap (m), checked
starts: [[0.5, 1.0, 0.0]]     # optional: start poses [x m, y m, heading rad]
source: {...}                 # optional: how it was made (generator config + seed, parent, ...)
```

All lengths are metres, angles radians counter-clockwise from +x. A rectangle's ``width`` runs
along its own x axis and ``height`` along its y axis, before ``yaw`` rotates it about its centre.

Role: the data. The bottom of ``fbcl.layouts`` (imports no other module of it): the obstacle and
layout types, parsing and writing the format above, canonical names, and what a layout reference
names (:func:`is_layout_file`). Import graph of ``fbcl.layouts``, each arrow "imports":
``geometry -> model``; ``checks -> geometry, model``; ``generators -> checks, geometry, model``;
``mutate -> checks, model``; ``resolve -> checks, generators, model``; ``suite -> geometry, model,
resolve``; ``render -> model``. ``fbcl.world`` builds on it; nothing here imports ``fbcl.world``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from fbcl.config.obstacles import is_layout_file as is_layout_file  # re-exported beside the layout types
from fbcl.errors import ConfigError


class LayoutError(ConfigError):
    """A layout that cannot be used: the message names the obstacle, the key and the value."""


@dataclass(frozen=True)
class Circle:
    x: float
    y: float
    radius: float
    type: str = field(default="circle", init=False)

    def to_dict(self) -> dict[str, Any]:
        return {"type": "circle", "x": self.x, "y": self.y, "radius": self.radius}


@dataclass(frozen=True)
class Rectangle:
    x: float
    y: float
    width: float
    height: float
    yaw: float = 0.0
    type: str = field(default="rectangle", init=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": "rectangle",
            "x": self.x,
            "y": self.y,
            "width": self.width,
            "height": self.height,
            "yaw": self.yaw,
        }

    def corners(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hw, hh = self.width / 2, self.height / 2
        return [
            (self.x + c * dx - s * dy, self.y + s * dx + c * dy)
            for dx, dy in ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))
        ]


Obstacle = Circle | Rectangle

_FIELDS = {"circle": ("x", "y", "radius"), "rectangle": ("x", "y", "width", "height")}
_OPTIONAL = {"circle": (), "rectangle": ("yaw",)}


def obstacle_from_dict(data: Mapping[str, Any], index: int = 0) -> Obstacle:
    """Parse one obstacle entry; errors name ``obstacles[index]``, the key and the value."""
    where = f"obstacles[{index}]"
    if not isinstance(data, Mapping):
        raise LayoutError(f"{where}: expected a mapping like {{type: circle, x: .., y: .., radius: ..}}, got {data!r}")
    kind = data.get("type")
    if kind not in _FIELDS:
        raise LayoutError(f"{where}.type: {kind!r} is not an obstacle type; allowed: {sorted(_FIELDS)}")
    allowed = {"type", *_FIELDS[kind], *_OPTIONAL[kind]}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise LayoutError(f"{where}: unknown field(s) {unknown} for a {kind}; allowed: {sorted(allowed)}")
    values: dict[str, float] = {}
    for key in (*_FIELDS[kind], *_OPTIONAL[kind]):
        if key not in data:
            if key in _OPTIONAL[kind]:
                continue
            raise LayoutError(f"{where}: missing field {key!r} for a {kind} (needs {list(_FIELDS[kind])})")
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise LayoutError(f"{where}.{key}: {value!r} is not a finite number")
        values[key] = float(value)
    for key in ("radius", "width", "height"):
        if key in values and values[key] <= 0:
            raise LayoutError(f"{where}.{key}: {values[key]} must be > 0 (metres)")
    return Circle(**values) if kind == "circle" else Rectangle(**values)


@dataclass(frozen=True)
class Layout:
    """A named obstacle layout; immutable so a validation layout cannot drift while in use."""

    name: str
    obstacles: tuple[Obstacle, ...] = ()
    goal: tuple[float, float] | None = None
    min_gap: float | None = None
    starts: tuple[tuple[float, float, float], ...] | None = None
    source: Mapping[str, Any] | None = None

    @property
    def circles(self) -> list[Circle]:
        return [o for o in self.obstacles if isinstance(o, Circle)]

    @property
    def rectangles(self) -> list[Rectangle]:
        return [o for o in self.obstacles if isinstance(o, Rectangle)]

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "obstacles": [o.to_dict() for o in self.obstacles]}
        if self.goal is not None:
            out["goal"] = list(self.goal)
        if self.min_gap is not None:
            out["min_gap"] = self.min_gap
        if self.starts is not None:
            out["starts"] = [list(s) for s in self.starts]
        if self.source is not None:
            out["source"] = _plain(self.source)
        return out

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.to_yaml())
        return path


def _plain(value: Any) -> Any:
    """Mappings/sequences (OmegaConf containers included) to plain YAML-safe Python."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)) or (hasattr(value, "__iter__") and not isinstance(value, (str, bytes))):
        return [_plain(v) for v in value]
    return value


def canonical_name(name: str) -> str:
    """Canonical layout names are upper-case, as in the paper ("T2", "V6")."""
    return str(name).upper()


def layout_from_dict(data: Mapping[str, Any], name: str | None = None) -> Layout:
    """Build a Layout from a plain mapping; unknown top-level keys are errors."""
    if not isinstance(data, Mapping):
        raise LayoutError(f"a layout must be a mapping with an 'obstacles' list, got {type(data).__name__}")
    allowed = {"name", "obstacles", "goal", "min_gap", "starts", "source"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise LayoutError(f"layout: unknown key(s) {unknown}; allowed: {sorted(allowed)}")
    raw_obstacles = data.get("obstacles")
    if raw_obstacles is None:
        raw_obstacles = []
    if isinstance(raw_obstacles, (str, bytes)) or not isinstance(raw_obstacles, Sequence):
        raise LayoutError(f"obstacles: expected a list, got {raw_obstacles!r}")
    obstacles = tuple(obstacle_from_dict(o, i) for i, o in enumerate(raw_obstacles))
    goal = data.get("goal")
    if goal is not None:
        goal = _pair(goal, "goal")
    min_gap = data.get("min_gap")
    if min_gap is not None:
        if isinstance(min_gap, bool) or not isinstance(min_gap, (int, float)) or min_gap < 0:
            raise LayoutError(f"min_gap: {min_gap!r} must be a number >= 0 (metres)")
        min_gap = float(min_gap)
    starts = data.get("starts")
    if starts is not None:
        starts = tuple(_pose(s, f"starts[{i}]") for i, s in enumerate(starts))
    layout_name = canonical_name(name or data.get("name") or "LAYOUT")
    return Layout(
        name=layout_name,
        obstacles=obstacles,
        goal=goal,
        min_gap=min_gap,
        starts=starts,
        source=_plain(data["source"]) if data.get("source") else None,
    )


def _pair(value: Any, key: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise LayoutError(f"{key}: {value!r} must be [x, y] in metres") from None
    return (x, y)


def _pose(value: Any, key: str) -> tuple[float, float, float]:
    try:
        x, y, h = (float(v) for v in value)
    except (TypeError, ValueError):
        raise LayoutError(f"{key}: {value!r} must be [x m, y m, heading rad]") from None
    return (x, y, h)
