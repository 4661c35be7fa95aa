"""A training run's resumable state on disk, and the record of each round.

After every round the whole state (controller, network, target, optimizer, replay, RNG, counters,
history, and the furthest-validated round's network as ``best.pt``) is written atomically to
``outputs/state/<config hash>/``; ``resume=true`` reloads it and continues from the last completed
round (docs/architecture.md, "Resume").
"""

from __future__ import annotations

import json
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch

from fbcl.agents.dqn import DQNAgent
from fbcl.curriculum import CurriculumController

STATE_ROOT = Path("outputs") / "state"


@dataclass
class RoundRecord:
    """What one round did, kept for the figures and for catching up records after a resume."""

    round: int
    training_env: str
    frames: int  # run total after the round
    train_frames: int
    train_wall_s: float  # s
    val_wall_s: float  # s
    validated: list[dict[str, Any]]  # [{"env", "success_rate", "collision_rate", ...}] in validation order
    decision: dict[str, Any]  # Decision.to_record()
    episode_rewards: list[float] = field(default_factory=list)
    train_success_rate: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @property
    def success_rates(self) -> list[tuple[str, float]]:
        return [(v["env"], v["success_rate"]) for v in self.validated]


class RunState:
    """The resumable state of one training run, one directory per config hash."""

    def __init__(self, directory: Path) -> None:
        self.dir = directory
        self.layouts_dir = directory / "layouts"

    def exists(self) -> bool:
        return (self.dir / "state.json").is_file()

    @property
    def agent_path(self) -> Path:
        return self.dir / "agent.pt"

    @property
    def best_path(self) -> Path:
        return self.dir / "best.pt"

    def discard(self) -> None:
        if self.dir.exists():
            shutil.rmtree(self.dir)

    def save(
        self,
        controller: CurriculumController,
        agent: DQNAgent,
        history: list[RoundRecord],
        wall_s: float,
        best: bool = False,
    ) -> None:
        """Write everything to a fresh sibling directory, then swap it in (never a torn state).

        ``best``: this round's network is the furthest validated so far; it becomes ``best.pt``
        (otherwise the earlier ``best.pt`` is carried over)."""
        tmp = self.dir.with_name(self.dir.name + ".tmp")
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir(parents=True)
        agent.save(tmp / "agent.pt")
        if best:
            shutil.copy2(tmp / "agent.pt", tmp / "best.pt")
        elif self.best_path.is_file():
            shutil.copy2(self.best_path, tmp / "best.pt")
        agent.replay.dumps(str(tmp / "replay"))
        if self.layouts_dir.exists():
            shutil.copytree(self.layouts_dir, tmp / "layouts")
        payload = {"controller": controller.state_dict(), "history": [h.to_dict() for h in history], "wall_s": wall_s}
        (tmp / "state.json").write_text(json.dumps(payload))
        old = self.dir.with_name(self.dir.name + ".old")
        if old.exists():
            shutil.rmtree(old)
        if self.dir.exists():
            self.dir.rename(old)
        tmp.rename(self.dir)
        if old.exists():
            shutil.rmtree(old)

    def load(self, controller: CurriculumController, agent: DQNAgent) -> tuple[list[RoundRecord], float]:
        """Restore ``controller`` and ``agent``; the round history and the wall seconds spent so far."""
        payload = json.loads((self.dir / "state.json").read_text())
        controller.load_state_dict(payload["controller"])
        agent.load_state_dict(torch.load(self.agent_path, map_location="cpu", weights_only=True))
        agent.load_replay(self.dir / "replay")
        history = [RoundRecord(**h) for h in payload["history"]]
        return history, float(payload["wall_s"])
