"""The progress memory (``agent.progress_memory``): what a robot remembers of its own way to the goal,
given to the network beside its stack of states.

A stack of 3 states spans 0.2 s, and a robot in front of a dead end cannot tell from it whether it
has just arrived or has been stuck for 14 s, which is what the world's immobile rule counts (an
episode is cut when the goal distance has not fallen by ``world.immobile.min_progress`` below its
best for ``world.immobile.window`` steps). The memory is two numbers per robot, from the goal
distance d the robot observes (no simulator state):

- ``steps / window``: steps since d last fell below its best by ``min_progress``, over the window
  (0 after progress, 1 at the cut);
- ``(d - best) / scale``: how far the robot now lies behind the closest it has been, over the
  arena's largest goal distance (0 at its best, > 0 after backing away).

The same memory runs in training (the TorchRL transform ``fbcl.envs.ProgressMemory``) and in
greedy play (``fbcl.agents.dqn.GreedyPolicy``), from the same :class:`ProgressTracker`, so a
network sees the same inputs in both. The tracker is plain numpy.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fbcl.world.progress import progress_step

if TYPE_CHECKING:
    from fbcl.config.agent import AgentConfig
    from fbcl.world.robot import WorldSpec

MEMORY_FEATURES = 2  # values the memory appends to each network input


@dataclass(frozen=True)
class ProgressMemorySpec:
    window: int  # steps: the world's immobile window (W)
    min_progress: float  # m: the world's immobile δ
    distance_scale: float  # m: the arena's largest goal distance

    def __post_init__(self) -> None:
        if isinstance(self.window, bool) or int(self.window) < 1:
            raise ValueError(f"ProgressMemorySpec: window={self.window!r} must be an integer >= 1 (steps)")
        if not float(self.min_progress) >= 0:
            raise ValueError(f"ProgressMemorySpec: min_progress={self.min_progress!r} must be >= 0 (m)")
        if not float(self.distance_scale) > 0:
            raise ValueError(f"ProgressMemorySpec: distance_scale={self.distance_scale!r} must be > 0 (m)")

    @classmethod
    def from_world(cls, world: WorldSpec) -> ProgressMemorySpec:
        """The memory of the world's own immobile rule."""
        return cls(
            window=int(world.immobile_window),
            min_progress=float(world.immobile_min_progress),
            distance_scale=float(world.max_goal_distance),
        )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def memory_spec(agent: AgentConfig, world: WorldSpec) -> ProgressMemorySpec | None:
    """The progress memory an agent of this config keeps in this world; None when it keeps none."""
    return ProgressMemorySpec.from_world(world) if agent.progress_memory else None


class ProgressTracker:
    """Per-robot goal-distance bests and the steps since each was last improved.

    ``reset(idx, d)`` starts robots' episodes at distance ``d`` (m); ``update(idx, d)`` is one step.
    The rule is the world's immobile rule, one function for both (``fbcl.world.progress``).
    """

    def __init__(self, spec: ProgressMemorySpec, num_robots: int) -> None:
        self.spec = spec
        n = int(num_robots)
        self.best = np.zeros(n)
        self.distance = np.zeros(n)
        self.steps = np.zeros(n, dtype=np.int64)

    def reset(self, idx: np.ndarray | slice, distance: np.ndarray) -> None:
        d = np.asarray(distance, dtype=np.float64)
        self.best[idx] = d
        self.distance[idx] = d
        self.steps[idx] = 0

    def update(self, idx: np.ndarray | slice, distance: np.ndarray) -> None:
        d = np.asarray(distance, dtype=np.float64)
        self.best[idx], self.steps[idx] = progress_step(self.best[idx], self.steps[idx], d, self.spec.min_progress)
        self.distance[idx] = d

    def features(self, idx: np.ndarray | slice = slice(None)) -> np.ndarray:
        """(k, MEMORY_FEATURES) float32: steps over the window, distance behind the best over the scale."""
        spec = self.spec
        steps = self.steps[idx] / float(spec.window)
        behind = (self.distance[idx] - self.best[idx]) / spec.distance_scale
        return np.stack([steps, behind], axis=-1).astype(np.float32)
