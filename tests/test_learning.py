"""The DQN learns: a small budget in a small empty arena beats a random policy by a wide margin."""

from __future__ import annotations

import numpy as np
import torch

from fbcl.agents.dqn import DQNAgent, observation_scale
from fbcl.agents.policy import RandomPolicy
from fbcl.agents.training import train_round
from fbcl.commands.common import make_world
from fbcl.config.loader import load_config
from fbcl.evaluation.runner import evaluate_layout
from fbcl.layouts.suite import resolve_layout_ref

# A 1 m x 1 m arena with the goal in the middle: the task in miniature, learnable in seconds.
SMALL_TASK = ["world.size=[1.0,1.0]", "world.goal=[0.5,0.5]", "world.max_steps=200",
              "world.start.min_goal_distance=0.2", "world.immobile.window=60",
              "agent.hidden=[64,64]", "agent.num_robots=16", "agent.frames_per_batch=64",
              "agent.updates_per_batch=16", "agent.warmup_frames=500", "agent.eps_anneal_frames=8000",
              "agent.batch_size=128", "agent.target_update_interval=200"]


def test_dqn_learns_to_reach_the_goal():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # bitwise-repeatable training
    torch.manual_seed(0)
    try:
        cfg = load_config(SMALL_TASK)
        layout = resolve_layout_ref("t1")
        world = make_world(cfg, layout, num_robots=16)
        agent = DQNAgent(cfg.agent, 30, 6, observation_scale(world.spec.max_goal_distance, 0.04, 8))
        stats = train_round(agent, world, 16_000, seed=0)
        assert stats.frames == 16_000 and stats.updates > 3000
        angles = np.linspace(0, 2 * np.pi, 32, endpoint=False)
        starts = np.column_stack([0.5 + 0.38 * np.cos(angles), 0.5 + 0.38 * np.sin(angles),
                                  np.random.default_rng(0).uniform(-np.pi, np.pi, 32)])
        learned = evaluate_layout(cfg, layout, starts, agent.greedy(), keep_trajectories=False)
        random = evaluate_layout(cfg, layout, starts, RandomPolicy(6, seed=0), keep_trajectories=False)
    finally:
        torch.set_num_threads(threads)
    assert random.success_rate < 0.3
    assert learned.success_rate >= 0.8, learned.counts()
    assert learned.success_rate >= random.success_rate + 0.5
