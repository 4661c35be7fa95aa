"""Schema of conf/obstacles/*.yaml: one layout, explicit or made by a generator from a seed."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


def is_layout_file(ref: str) -> bool:
    """Whether a layout reference names a layout file rather than a conf/obstacles/ layout.

    A reference (``validation.envs``, ``curriculum.initial``/``layouts``/``extra_layouts``, a
    generator's ``base``, ...) is a file path when it contains "/" or ends in .yaml/.yml (any case),
    else a conf/obstacles/ name such as ``v1``. The one place fbcl decides this.
    """
    ref = str(ref)
    return "/" in ref or ref.lower().endswith((".yaml", ".yml"))


@dataclass
class ObstaclesConfig:
    name: str = "???"  # canonical upper-case name, e.g. "T2", "V6"
    file: str | None = None  # a layout file (YAML); when set it replaces everything below
    obstacles: list[Any] = field(default_factory=list)  # explicit obstacles (see fbcl.layouts.model)
    generator: Any | None = None  # a generator config {kind: ..., seed: ..., ...} instead of a list
    goal: list[float] | None = None  # m, overrides world.goal
    min_gap: float | None = None  # m, declared minimum edge-to-edge gap, checked on load
    starts: list[Any] | None = None  # [[x m, y m, heading rad], ...]
    source: Any | None = None  # how an explicit list was made (generator config + seed, notes)
