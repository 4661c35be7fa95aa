"""The TorchRL env over the world: specs, partial resets, frame stacking, seeding."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from fbcl.commands.common import make_world
from fbcl.envs import OUTCOME_KEY, STACK_KEY, EpuckEnv, stacked_env


@pytest.mark.parametrize("num_robots", [1, 64])
def test_check_env_specs(base_cfg, num_robots):
    env = stacked_env(make_world(base_cfg, num_robots=num_robots))
    try:
        check_env_specs(env, seed=0)
        assert env.batch_size == torch.Size([num_robots])
        assert env.observation_spec[STACK_KEY].shape == (num_robots, 30)
    finally:
        env.close()


def test_partial_reset_only_resets_flagged_robots(base_cfg):
    env = EpuckEnv(make_world(base_cfg, num_robots=4))
    try:
        env.reset()
        world = env.world
        env.step(TensorDict({"action": torch.zeros(4, dtype=torch.int64)}, batch_size=[4]))
        before = np.column_stack([world.x, world.y]).copy()
        mask = torch.tensor([[True], [False], [True], [False]])
        env.reset(TensorDict({"_reset": mask}, batch_size=[4]))
        after = np.column_stack([world.x, world.y])
        assert np.array_equal(after[[1, 3]], before[[1, 3]])
        assert not np.array_equal(after[[0, 2]], before[[0, 2]])
        assert world.steps.tolist() == [0, 1, 0, 1]
    finally:
        env.close()


def test_frame_stack_pads_with_first_observation_and_shifts(base_cfg):
    env = stacked_env(make_world(base_cfg, num_robots=2))
    try:
        td = env.reset()
        first = td["observation"]
        assert torch.equal(td[STACK_KEY], first.repeat(1, 3))
        td["action"] = torch.tensor([0, 3])
        out = env.step(td)["next"]
        assert torch.equal(out[STACK_KEY][:, :20], first.repeat(1, 2))
        assert torch.equal(out[STACK_KEY][:, 20:], out["observation"])
    finally:
        env.close()


def test_the_env_declares_a_stack_of_any_length(base_cfg):
    # that validation's numpy stack fills as CatFrames does: tests/test_evaluation.py
    env = stacked_env(make_world(base_cfg, num_robots=4), frames=8)
    try:
        check_env_specs(env, seed=0)
        assert env.observation_spec[STACK_KEY].shape == (4, 80)
    finally:
        env.close()


def test_env_reports_outcomes_and_dones(base_cfg):
    cfg = base_cfg.copy()
    cfg.world.max_steps = 3
    env = EpuckEnv(make_world(cfg, num_robots=3))
    try:
        env.reset()
        td = None
        for _ in range(3):
            td = env.step(TensorDict({"action": torch.full((3,), 3)}, batch_size=[3]))["next"]
        assert td["truncated"].all() and not td["terminated"].any() and td["done"].all()
        assert (td[OUTCOME_KEY] == 3).all()  # timeout
    finally:
        env.close()


def test_same_seed_same_rollout(base_cfg):
    def roll(seed):
        env = stacked_env(make_world(base_cfg, num_robots=8))
        try:
            env.set_seed(seed)
            torch.manual_seed(seed)
            return env.rollout(40, break_when_any_done=False)["next", STACK_KEY]
        finally:
            env.close()

    assert torch.equal(roll(5), roll(5))
    assert not torch.equal(roll(5), roll(6))
