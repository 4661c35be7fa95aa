"""Schema of conf/obstacles/*.yaml: one layout, explicit or made by a generator from a seed."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional


@dataclass
class ObstaclesConfig:
    name: str = "???"  # canonical upper-case name, e.g. "T2", "V6"
    file: Optional[str] = None  # a layout file (YAML); when set it replaces everything below
    obstacles: list[Any] = field(default_factory=list)  # explicit obstacles (see fbcl.layouts.model)
    generator: Optional[Any] = None  # a generator config {kind: ..., seed: ..., ...} instead of a list
    goal: Optional[list[float]] = None  # m, overrides world.goal
    min_gap: Optional[float] = None  # m, declared minimum edge-to-edge gap, checked on load
    starts: Optional[list[Any]] = None  # [[x m, y m, heading rad], ...]
    source: Optional[Any] = None  # how an explicit list was made (generator config + seed, notes)
