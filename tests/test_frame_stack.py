"""agent.frame_stack: how many states the network sees, in training, validation and checkpoints."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from torchrl.envs.utils import check_env_specs

from fbcl.agents.dqn import DQNAgent, load_greedy_policy
from fbcl.agents.policy import policy_from_config
from fbcl.commands.common import make_world
from fbcl.config.loader import load_config
from fbcl.envs import STACK_KEY, stacked_env
from fbcl.errors import ConfigError
from fbcl.training import train
from fbcl.training.checks import check_train_config
from fbcl.world.robot import RobotSpec


def test_the_default_stacks_the_papers_three_states():
    assert load_config([]).agent.frame_stack == 3
    assert load_config(["experiment=paper"]).agent.frame_stack == 3


@pytest.mark.parametrize("value", ["0", "-2"])
def test_a_stack_of_no_states_is_refused_before_any_work(value):
    with pytest.raises(ConfigError, match=rf"agent.frame_stack: {value} must be an integer >= 1"):
        check_train_config(load_config([f"agent.frame_stack={value}"]))


@pytest.mark.parametrize("value", ["2.5", "three"])
def test_a_stack_that_is_not_a_whole_number_fails_at_compose(value):
    with pytest.raises(Exception, match="frame_stack"):
        load_config([f"agent.frame_stack={value}"])


def test_the_env_declares_a_stack_of_any_length(base_cfg):
    # that validation's numpy stack fills as CatFrames does: tests/test_evaluation_framestack.py
    env = stacked_env(make_world(base_cfg, num_robots=4), frames=8)
    try:
        check_env_specs(env, seed=0)
        assert env.observation_spec[STACK_KEY].shape == (4, 80)
    finally:
        env.close()


def _agent(frames: int) -> tuple[DQNAgent, RobotSpec]:
    cfg = load_config(["experiment=smoke", f"agent.frame_stack={frames}"])
    robot = RobotSpec.from_config(cfg.robot)
    return DQNAgent.for_robot(OmegaConf.to_object(cfg.agent), robot, 2.83), robot


def test_an_agent_sizes_its_network_by_the_stack():
    agent, robot = _agent(5)
    assert agent.obs_dim == 5 * robot.state_dim == 50
    assert agent.greedy().frames == 5
    assert agent.q_network(torch.zeros(2, 50)).shape == (2, 6)
    with pytest.raises(ValueError, match="frame_stack"):
        DQNAgent(agent.cfg, 32, 6, torch.ones(32))  # 32 values are not 5 states of a whole size


def test_a_checkpoint_carries_its_stack_and_validation_plays_it(tmp_path):
    agent, robot = _agent(6)
    path = tmp_path / "six.pt"
    agent.save(path)
    policy = load_greedy_policy(str(path), None, 6, state_dim=robot.state_dim)
    assert policy.frames == 6
    x = np.random.default_rng(0).random((4, 60)).astype(np.float32)
    assert np.array_equal(policy.act(x), agent.greedy().act(x))
    # a robot config given on the command line (its own 3-state default) still gets the checkpoint's 6
    cfg = load_config(["experiment=smoke", "policy=checkpoint", f"policy.path={path}"])
    assert policy_from_config(cfg).frames == 6  # type: ignore[attr-defined]
    with pytest.raises(ConfigError, match="takes 60 observations"):
        load_greedy_policy(str(path), 30, 6)


def test_a_checkpoint_from_before_the_option_stacks_three_states(tmp_path):
    agent, robot = _agent(3)
    state = agent.state_dict()
    del state["agent_cfg"]["frame_stack"]  # what checkpoints saved before agent.frame_stack hold
    torch.save(state, tmp_path / "old.pt")
    assert load_greedy_policy(str(tmp_path / "old.pt"), None, 6, state_dim=robot.state_dim).frames == 3


def test_a_run_trains_validates_and_scores_with_a_longer_stack(tmp_path):
    cfg = load_config(
        [
            f"logger.tracking_uri=sqlite:///{tmp_path}/m.db",
            "experiment=smoke",
            "torch_threads=1",
            "agent.frame_stack=4",
            "curriculum.max_rounds=1",
        ]
    )
    result = train(cfg)
    policy = load_greedy_policy(result.checkpoint, None, 6, state_dim=10)
    assert policy.frames == 4 and policy.q_network[1][0].in_features == 40
    assert set(result.final) == {"V1", "V4"}
