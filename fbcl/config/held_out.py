"""Schema of conf/test/*.yaml: the held-out test suite, layouts and starts the curriculum never
sees and never selects on, played by every training run's final network after its final pass."""

from __future__ import annotations

from dataclasses import dataclass, field

from fbcl.config.validation import StartProtocolConfig
from fbcl.config.world import NoiseConfig


@dataclass
class HeldOutPartConfig:
    """Layouts played under one start protocol and one noise level."""

    name: str = "???"  # the part's label in logs and the result JSON
    # Layouts: conf/obstacles/ names (case-insensitive) or layout file paths
    envs: list[str] = field(default_factory=list)
    # appended to each layout's name in metric keys: V1 with "_FRESH" logs test/V1_FRESH/success_rate
    suffix: str = ""
    seed: int = 0  # seeds the start headings (numpy default_rng), and the noise; never the run seed
    starts: StartProtocolConfig = field(default_factory=StartProtocolConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)  # IR and wheel noise of this part's worlds


@dataclass
class HeldOutSuiteConfig:
    name: str = "none"
    parts: list[HeldOutPartConfig] = field(default_factory=list)  # played in order; empty = no test pass
    max_starts: int | None = None  # keep only the first N starts of every layout (smoke tests); null = all
    max_steps: int | None = None  # steps per test episode; null = world.max_steps
