"""One training round: a TorchRL collector over a batched world, the DQN learning as it goes.

The curriculum calls :func:`train_round` again and again on new layouts with the same agent, so
network, target, optimizer, ε and (optionally) replay carry over between layouts.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from torchrl.collectors import Collector

from fbcl.agents.dqn import DQNAgent
from fbcl.envs import EPISODE_REWARD_KEY, OUTCOME_KEY, stacked_env
from fbcl.progress import Progress
from fbcl.world.arena import World
from fbcl.world.robot import OUTCOMES

if TYPE_CHECKING:
    from fbcl.world.group import WorldGroup

log = logging.getLogger(__name__)


@dataclass
class RoundStats:
    frames: int = 0
    updates: int = 0
    wall_s: float = 0.0
    episodes: int = 0
    outcomes: dict[str, int] = field(default_factory=lambda: {k: 0 for k in OUTCOMES[1:]})
    episode_rewards: list[float] = field(default_factory=list)
    losses: list[float] = field(default_factory=list)

    @property
    def frames_per_s(self) -> float:
        return self.frames / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def train_success_rate(self) -> float:
        return self.outcomes["goal"] / self.episodes if self.episodes else 0.0


# metrics: dict of train/... values; step: env frames over the whole run
BatchCallback = Callable[[dict[str, float], int], None]


@dataclass
class _MetricsWindow:
    """The training metrics of the collector batches since the last on_batch call."""

    batches: int = 0
    losses: list[float] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    successes: list[bool] = field(default_factory=list)

    def flush(self, agent: DQNAgent, stats: RoundStats) -> dict[str, float]:
        metrics: dict[str, float] = {
            "train/epsilon": agent.epsilon,
            "train/lr": agent.learning_rate,
            "train/frames_per_s": stats.frames_per_s,
        }
        if self.losses:
            metrics["train/loss"] = float(np.mean(self.losses))
        if self.rewards:
            metrics["train/episode_reward"] = float(np.mean(self.rewards))
            metrics["train/episode_success"] = float(np.mean(self.successes))
        self.batches = 0
        self.losses, self.rewards, self.successes = [], [], []
        return metrics


def train_round(
    agent: DQNAgent,
    world: World | WorldGroup,
    frames: int,
    *,
    seed: int,
    on_batch: BatchCallback | None = None,
    metrics_every: int = 1,
    log_every_s: float = 10.0,
    label: str = "train",
    should_stop: Callable[[], bool] | None = None,
) -> RoundStats:
    """Collect ``frames`` env frames in ``world`` with ε-greedy exploration, learning as they come.

    ``on_batch(metrics, frames)`` gets the training metrics every ``metrics_every`` collector
    batches and at the round's end: loss, episode reward and success are means over the batches
    since the last call, the rest are the latest values. (One MLflow write per batch cost ~5 % of a
    round on 2 cores.) ``should_stop`` is asked after every batch (a budget ran out mid-round): the
    round ends there.
    """
    cfg = agent.cfg
    per_batch = int(cfg.frames_per_batch)
    frames = max(per_batch, int(np.ceil(frames / per_batch)) * per_batch)
    try:
        env = stacked_env(world, episode_reward=True, frames=cfg.frame_stack, memory=agent.memory)
        env.set_seed(seed)
        collector = Collector(
            env,
            agent.policy,
            frames_per_batch=per_batch,
            total_frames=frames,
            device=agent.device,
            auto_register_policy_transforms=False,
        )
    except BaseException:
        world.close()  # the round owns the world (closed with the env below)
        raise
    stats = RoundStats()
    start = time.perf_counter()
    progress = Progress(total=frames, label=label, unit="frames", log_every_s=log_every_s)
    window = _MetricsWindow()
    try:
        for batch in collector:
            agent.observe(batch)
            losses = agent.update(int(cfg.updates_per_batch)) if agent.ready() else []
            stats.frames += batch.numel()
            stats.updates += len(losses)
            stats.losses.extend(losses)
            window.losses.extend(losses)
            window.batches += 1
            done = batch.get(("next", "done")).reshape(-1)
            finished = int(done.sum())
            if finished:
                rewards = batch.get(("next", EPISODE_REWARD_KEY)).reshape(-1)[done].tolist()
                outcomes = batch.get(("next", OUTCOME_KEY)).reshape(-1)[done].tolist()
                stats.episode_rewards.extend(rewards)
                stats.episodes += finished
                agent.counters.episodes += finished
                for code in outcomes:
                    if code > 0:
                        stats.outcomes[OUTCOMES[code]] += 1
                window.rewards.extend(rewards)
                window.successes.extend(c == 1 for c in outcomes)
            stats.wall_s = time.perf_counter() - start
            recent = stats.episode_rewards[-100:]
            progress.update(batch.numel(), reward=float(np.mean(recent)) if recent else float("nan"), eps=agent.epsilon)
            stop = should_stop is not None and should_stop()
            if on_batch is not None and (window.batches >= metrics_every or stop):
                on_batch(window.flush(agent, stats), agent.counters.frames)
            if stop:
                log.info("%s: a budget ran out after %d frames; ending the round", label, stats.frames)
                break
        if on_batch is not None and window.batches:
            on_batch(window.flush(agent, stats), agent.counters.frames)
    finally:
        agent.end_of_data()  # n-step transitions still waiting for later steps
        collector.shutdown()
        progress.close()
        env.close()  # closes the world too
    log.info(
        "%s: %d frames, %d updates, %d episodes (success %.2f) in %.1f s (%.0f frames/s)",
        label,
        stats.frames,
        stats.updates,
        stats.episodes,
        stats.train_success_rate,
        stats.wall_s,
        stats.frames_per_s,
    )
    return stats
