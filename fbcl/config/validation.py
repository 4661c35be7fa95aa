"""Schema of conf/validation/*.yaml: an ordered validation suite and its start protocol."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

from fbcl.errors import ConfigError

T = TypeVar("T")


@dataclass
class StartProtocolConfig:
    per_side: int = 100  # starts per side of the square (4 sides: 400 starts), clockwise from lower-left
    inset: float = 0.1  # m, the square's distance from the walls
    # What to do with a start whose robot disc has less than `clearance` free space:
    # "nearest_free" slides it along the square's perimeter to the nearest free point (1 mm search,
    # ties clockwise, heading kept); "error" rejects the layout (fbcl.layouts.suite, docs/layouts.md).
    blocked_rule: str = "nearest_free"
    clearance: float = 0.005  # m, free space a start must keep around the robot disc (obstacles, walls)


@dataclass
class ValidationConfig:
    name: str = "paper"
    # Ordered layouts: a conf/obstacles/ name, or a layout file path (contains "/" or ends in .yaml)
    envs: list[str] = field(default_factory=list)
    p_success: float = 0.99  # P_success (fraction): a layout passes at success rate >= this
    seed: int = 0  # seeds the random start headings, uniform in [-pi, pi) (never the run seed)
    max_steps: int | None = None  # steps per validation episode; default world.max_steps
    starts: StartProtocolConfig = field(default_factory=StartProtocolConfig)
    max_starts: int | None = None  # use only the first N starts (smoke tests); null = all


def suite_envs(validation: Any) -> list[str]:
    """The suite's layout references (``validation.envs``, in order), refused when empty."""
    return nonempty_suite([str(ref) for ref in validation.envs])


def nonempty_suite(envs: Sequence[T]) -> list[T]:
    """``envs`` (layout references or loaded layouts) as a list; the one empty-suite error."""
    if not envs:
        raise ConfigError(
            "validation.envs: the validation suite is empty; give its layouts in order, "
            "e.g. 'validation.envs=[v1,v2]', or validation=paper"
        )
    return list(envs)
