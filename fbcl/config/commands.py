"""Schema of the per-command sections of conf/config.yaml."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class RolloutConfig:
    start: list[Any] | None = None  # [x m, y m, heading rad], or a list of such poses
    actions: list[str] | None = None  # scripted action names (robot.actions), played in order
    max_steps: int | None = None  # steps when driven by a policy; default world.max_steps


@dataclass
class BenchConfig:
    robots: list[int] = field(default_factory=lambda: [1, 16, 64, 400])  # batch sizes measured
    obstacles: str = "v3"  # conf/obstacles/ layout benchmarked (V3: 40 circles)
    steps: int = 200  # env steps timed per batch size
    warmup: int = 10  # steps before timing
    repeats: int = 3  # timed repetitions; the best is reported
