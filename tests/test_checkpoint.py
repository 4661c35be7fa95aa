"""Checkpoints: round trip, weights_only loading, size checks, the observation stack they carry, MLflow
artifact URIs."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from fbcl.agents.dqn import DQNAgent, load_greedy_policy, observation_scale
from fbcl.agents.policy import policy_from_config
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.world import RobotSpec


@pytest.fixture
def agent():
    cfg = load_config(["experiment=smoke"])
    torch.manual_seed(0)
    turns = RobotSpec.from_config(cfg.robot).turn_direction
    return DQNAgent(OmegaConf.to_object(cfg.agent), 30, 6, observation_scale(2.83, 0.04, 8), turn_direction=turns)


def test_round_trip_gives_the_same_greedy_actions(agent, tmp_path):
    path = tmp_path / "agent.pt"
    agent.save(str(path))
    policy = load_greedy_policy(str(path), 30, 6)
    obs = np.random.default_rng(0).uniform(0, 1, (50, 30)).astype(np.float32)
    assert np.array_equal(policy.act(obs), agent.greedy().act(obs))
    # the checkpoint carries the default margin and the robot's turn directions that it needs
    assert policy.stateful and policy.turn_hysteresis == 0.2
    assert policy.turn_direction is not None and policy.turn_direction.tolist() == [0, 0, -1, 1, 1, -1]


def test_turn_directions_are_one_per_action():
    cfg = load_config(["experiment=smoke"])
    with pytest.raises(ValueError, match="one per action"):
        DQNAgent(OmegaConf.to_object(cfg.agent), 30, 6, observation_scale(2.83, 0.04, 8), turn_direction=[0, 1])


def test_full_state_restores_optimizer_counters_and_rng(agent, tmp_path):
    agent.counters.frames, agent.counters.updates = 1234, 56
    agent.exploration.eps.fill_(0.37)
    path = tmp_path / "agent.pt"
    agent.save(str(path))
    expected = torch.rand(3)  # the RNG draw right after saving
    cfg = load_config(["experiment=smoke"])
    other = DQNAgent(OmegaConf.to_object(cfg.agent), 30, 6, observation_scale(2.83, 0.04, 8))
    other.load_state_dict(torch.load(path, weights_only=True))
    assert other.counters.frames == 1234 and other.counters.updates == 56
    assert other.epsilon == pytest.approx(0.37)
    assert torch.equal(torch.rand(3), expected)
    for a, b in zip(agent.loss.parameters(), other.loss.parameters()):
        assert torch.equal(a, b)


def test_missing_checkpoint(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        load_greedy_policy(str(tmp_path / "nope.pt"), 30, 6)


def test_not_a_checkpoint(tmp_path):
    path = tmp_path / "junk.pt"
    path.write_text("hello")
    with pytest.raises(ConfigError, match="not a loadable checkpoint"):
        load_greedy_policy(str(path), 30, 6)


class _Payload:  # a pickled object: weights_only loading must refuse to run it
    pass


def test_pickled_objects_are_refused(tmp_path):
    path = tmp_path / "evil.pt"
    torch.save({"format": "fbcl-dqn-1", "payload": _Payload()}, path)
    with pytest.raises(ConfigError, match="not a loadable checkpoint"):
        load_greedy_policy(str(path), 30, 6)


def test_mismatched_sizes_are_refused(agent, tmp_path):
    path = tmp_path / "agent.pt"
    agent.save(str(path))
    with pytest.raises(ConfigError, match="takes 30 observations and gives 6 actions.*has 20 and 6"):
        load_greedy_policy(str(path), obs_dim=20, n_actions=6)


def _stacking_agent(frames: int) -> tuple[DQNAgent, RobotSpec]:
    cfg = load_config(["experiment=smoke", f"agent.frame_stack={frames}"])
    robot = RobotSpec.from_config(cfg.robot)
    return DQNAgent.for_robot(OmegaConf.to_object(cfg.agent), robot, 2.83), robot


def test_a_checkpoint_carries_its_observation_stack_and_validation_plays_it(tmp_path):
    agent, robot = _stacking_agent(6)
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


def test_a_checkpoint_without_agent_frame_stack_stacks_three_states(tmp_path):
    agent, robot = _stacking_agent(3)
    state = agent.state_dict()
    del state["agent_cfg"]["frame_stack"]  # what checkpoints saved before agent.frame_stack hold
    torch.save(state, tmp_path / "old.pt")
    assert load_greedy_policy(str(tmp_path / "old.pt"), None, 6, state_dim=robot.state_dim).frames == 3


def test_runs_uri(agent, tmp_path, monkeypatch):
    import mlflow

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", uri)
    path = tmp_path / "agent.pt"
    agent.save(str(path))
    mlflow.set_tracking_uri(uri)
    with mlflow.start_run() as run:
        mlflow.log_artifact(str(path), "model")
    policy = load_greedy_policy(f"runs:/{run.info.run_id}/model/agent.pt", 30, 6)
    obs = np.zeros((4, 30), dtype=np.float32)
    assert np.array_equal(policy.act(obs), agent.greedy().act(obs))
