"""The DQN learns: a small budget in a small empty arena beats a random policy by a wide margin."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from fbcl.agents.dqn import DQNAgent, observation_scale
from fbcl.agents.policy import RandomPolicy
from fbcl.commands.common import make_world
from fbcl.config.loader import load_config
from fbcl.evaluation.runner import evaluate_layout
from fbcl.layouts.suite import resolve_layout_ref
from fbcl.training.collect import train_round
from fbcl.world import RobotSpec

pytestmark = pytest.mark.slow  # learning takes seconds of training

# A 1 m x 1 m arena with the goal in the middle: the task in miniature, learnable in seconds.
SMALL_TASK = [
    "world.size=[1.0,1.0]",
    "world.goal=[0.5,0.5]",
    "world.max_steps=200",
    "world.start.min_goal_distance=0.2",
    "world.immobile.window=60",
    "agent.hidden=[64,64]",
    "agent.num_robots=16",
    "agent.frames_per_batch=64",
    "agent.updates_per_batch=16",
    "agent.warmup_frames=500",
    "agent.eps_anneal_frames=8000",
    "agent.batch_size=128",
    "agent.target_update_interval=200",
]


def test_dqn_learns_to_reach_the_goal():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # bitwise-repeatable training
    torch.manual_seed(0)
    try:
        cfg = load_config(SMALL_TASK)
        layout = resolve_layout_ref("t1")
        world = make_world(cfg, layout, num_robots=16)
        agent = DQNAgent(
            OmegaConf.to_object(cfg.agent),
            30,
            6,
            observation_scale(world.spec.max_goal_distance, 0.04, 8),
            turn_direction=RobotSpec.from_config(cfg.robot).turn_direction,  # greedy play's turn hysteresis
        )
        stats = train_round(agent, world, 16_000, seed=0)
        assert stats.frames == 16_000 and stats.updates > 3000
        angles = np.linspace(0, 2 * np.pi, 32, endpoint=False)
        starts = np.column_stack(
            [
                0.5 + 0.38 * np.cos(angles),
                0.5 + 0.38 * np.sin(angles),
                np.random.default_rng(0).uniform(-np.pi, np.pi, 32),
            ]
        )
        learned = evaluate_layout(cfg, layout, starts, agent.greedy(), keep_trajectories=False)
        random = evaluate_layout(cfg, layout, starts, RandomPolicy(6, seed=0), keep_trajectories=False)
    finally:
        torch.set_num_threads(threads)
    assert random.success_rate < 0.3
    assert learned.success_rate >= 0.8, learned.counts()
    assert learned.success_rate >= random.success_rate + 0.5


def test_training_metrics_come_every_few_batches_as_means_over_them():
    cfg = load_config(
        [*SMALL_TASK, "agent.warmup_frames=0", "agent.updates_per_batch=2", "agent.n_step=1", "agent.batch_size=32"]
    )
    layout = resolve_layout_ref("t1")
    world = make_world(cfg, layout, num_robots=16)
    agent = DQNAgent(OmegaConf.to_object(cfg.agent), 30, 6, observation_scale(world.spec.max_goal_distance, 0.04, 8))
    calls: list[tuple[dict[str, float], int]] = []
    stats = train_round(
        agent, world, 10 * 64, seed=0, metrics_every=4, on_batch=lambda metrics, frames: calls.append((metrics, frames))
    )
    # 10 batches of 64 frames: after batches 4 and 8, and the round's last two at its end
    assert [frames for _, frames in calls] == [256, 512, 640]
    assert stats.updates == 20
    per_call_losses = [stats.losses[0:8], stats.losses[8:16], stats.losses[16:20]]
    for (metrics, _), losses in zip(calls, per_call_losses):
        assert metrics["train/loss"] == pytest.approx(float(np.mean(losses)))
        assert {"train/epsilon", "train/lr", "train/frames_per_s"} <= set(metrics)
