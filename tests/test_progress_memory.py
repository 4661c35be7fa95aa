"""The progress memory (agent.progress_memory): the tracker keeps the world's own immobile count, the
TorchRL transform appends it to the training stacks, greedy play appends the same values in
validation, checkpoints carry it, and a run trains, validates and replays with it."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from conftest import smoke_cfg
from omegaconf import OmegaConf
from torchrl.envs.utils import check_env_specs

from fbcl.agents.dqn import DQNAgent, load_greedy_policy
from fbcl.commands.common import make_world
from fbcl.config.loader import load_config
from fbcl.envs import OBSERVATION_KEY, STACK_KEY, stacked_env
from fbcl.envs.memory import MEMORY_FEATURES, ProgressMemorySpec, ProgressTracker, memory_spec
from fbcl.evaluation.runner import evaluate_layout
from fbcl.world.robot import RobotSpec, WorldSpec

SPEC = ProgressMemorySpec(window=4, min_progress=0.01, distance_scale=2.0)


def test_the_tracker_counts_steps_without_progress_and_the_distance_behind_the_best():
    tracker = ProgressTracker(SPEC, 2)
    tracker.reset(np.arange(2), np.array([1.0, 1.0]))
    assert tracker.features().tolist() == [[0.0, 0.0], [0.0, 0.0]]
    # robot 0 gains 5 mm (not progress: δ is 1 cm), robot 1 gains 2 cm
    tracker.update(slice(None), np.array([0.995, 0.98]))
    assert tracker.steps.tolist() == [1, 0] and tracker.best.tolist() == [1.0, 0.98]
    # robot 0 backs away 0.2 m; robot 1 gains 5 mm more: closer than its best, but not by δ
    tracker.update(slice(None), np.array([1.2, 0.975]))
    features = tracker.features()
    assert features[0].tolist() == pytest.approx([2 / 4, 0.2 / 2.0])
    assert features[1].tolist() == pytest.approx([1 / 4, -0.005 / 2.0])
    # a reset of robot 1 alone starts its memory again and leaves robot 0's
    tracker.reset(np.array([1]), np.array([0.5]))
    assert tracker.steps.tolist() == [2, 0] and tracker.best.tolist() == [1.0, 0.5]
    assert features.dtype == np.float32 and features.shape == (2, MEMORY_FEATURES)


@pytest.mark.parametrize("bad", [{"window": 0}, {"window": True}, {"min_progress": -0.1}, {"distance_scale": 0.0}])
def test_a_memory_spec_refuses_bad_values(bad):
    values = {"window": 150, "min_progress": 0.01, "distance_scale": 2.83} | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        ProgressMemorySpec(**values)


def test_the_memory_is_the_worlds_immobile_rule(base_cfg):
    """Fed the distances the robots observe, the tracker keeps the world's own counters exactly."""
    world = make_world(base_cfg, num_robots=8)
    try:
        spec = ProgressMemorySpec.from_world(world.spec)
        assert (spec.window, spec.min_progress) == (150, 0.01)
        tracker = ProgressTracker(spec, 8)
        rng = np.random.default_rng(0)
        idx = np.arange(8)
        world.reset(idx)
        tracker.reset(idx, world.observation()[:, 0])
        for _ in range(300):
            result = world.step(rng.integers(0, world.robot.n_actions, size=8))
            tracker.update(idx, result.observation[:, 0])
            assert np.array_equal(tracker.steps, world.steps_since_progress)
            assert np.allclose(tracker.best, world.best_distance, atol=1e-6)
            done = np.flatnonzero(result.terminated | result.truncated)
            if done.size:
                world.reset(done)
                tracker.reset(done, world.observation(done)[:, 0])
    finally:
        world.close()


def test_the_training_env_appends_the_memory_to_each_stack(base_cfg):
    world = make_world(base_cfg, num_robots=4)
    spec = ProgressMemorySpec.from_world(world.spec)
    env = stacked_env(world, memory=spec)
    try:
        check_env_specs(env, seed=0)
        assert env.observation_spec[STACK_KEY].shape == (4, 30 + MEMORY_FEATURES)
        td = env.reset()
        assert torch.equal(td[STACK_KEY][:, 30:], torch.zeros(4, MEMORY_FEATURES))
        tracker = ProgressTracker(spec, 4)
        tracker.reset(slice(None), td[OBSERVATION_KEY][:, 0].numpy())
        for _ in range(20):
            td["action"] = torch.tensor([0, 1, 2, 3])  # FF, SF, TR, TL
            out = env.step(td)["next"]
            tracker.update(slice(None), out[OBSERVATION_KEY][:, 0].numpy())
            assert torch.equal(out[STACK_KEY][:, 30:], torch.as_tensor(tracker.features()))
            assert torch.equal(out[STACK_KEY][:, 20:30], out[OBSERVATION_KEY])  # the stack is unchanged
            done = out["done"].reshape(-1)
            if done.any():  # as a collector does: reset the robots whose episode ended
                out = env.reset(out.set("_reset", done.reshape(4, 1)))
                tracker.reset(np.flatnonzero(done.numpy()), out[OBSERVATION_KEY][done][:, 0].numpy())
                assert torch.equal(out[STACK_KEY][:, 30:], torch.as_tensor(tracker.features()))
            td = out
        # turning in place makes no progress: robots 2 and 3 (TR, TL) have counted every step
        assert tracker.steps[2:].tolist() == [20, 20]
        # a partial reset as a collector sends it: the robots not reset keep the data they had
        reset = env.reset(td.clone().set("_reset", torch.tensor([[True], [False], [False], [True]])))
        memory = reset[STACK_KEY][:, 30:]
        assert torch.equal(memory[[0, 3]], torch.zeros(2, MEMORY_FEATURES))
        assert memory[2, 0] == pytest.approx(20 / spec.window)
    finally:
        env.close()


def test_the_memory_transform_refuses_stored_data(base_cfg):
    world = make_world(base_cfg, num_robots=2)
    env = stacked_env(world, memory=ProgressMemorySpec.from_world(world.spec))
    try:
        with pytest.raises(RuntimeError, match="does not transform stored data"):
            env.transform[-1](env.reset())
    finally:
        env.close()


def _memory_agent() -> tuple[DQNAgent, RobotSpec, ProgressMemorySpec]:
    cfg = load_config(["experiment=smoke", "agent.progress_memory=true"])
    agent_cfg = OmegaConf.to_object(cfg.agent)
    robot = RobotSpec.from_config(cfg.robot)
    world = WorldSpec.from_config(cfg.world)
    spec = memory_spec(agent_cfg, world)  # type: ignore[arg-type]
    assert spec is not None
    return DQNAgent.for_robot(agent_cfg, robot, world.max_goal_distance, memory=spec), robot, spec  # type: ignore[arg-type]


def test_an_agent_with_the_memory_has_two_more_inputs_and_needs_its_spec():
    agent, robot, spec = _memory_agent()
    assert agent.obs_dim == 3 * robot.state_dim + MEMORY_FEATURES
    assert agent.q_network[1][0].in_features == 32
    with pytest.raises(ValueError, match="progress_memory"):
        DQNAgent.for_robot(agent.cfg, robot, 2.83)
    assert memory_spec(OmegaConf.to_object(load_config([]).agent), WorldSpec.from_config(load_config([]).world)) is None  # type: ignore[arg-type]


def test_greedy_play_appends_the_memory_of_the_stacks_it_is_shown():
    agent, robot, spec = _memory_agent()
    policy = agent.greedy()
    assert policy.stateful
    rng = np.random.default_rng(0)
    stacks = rng.random((3, 30)).astype(np.float32)
    with pytest.raises(ValueError, match="robots' indices"):
        policy.act(stacks)
    policy.reset(3)
    tracker = ProgressTracker(spec, 3)
    robots = np.array([0, 1, 2])
    policy.act(stacks, robots)
    tracker.reset(robots, stacks[:, 20])
    assert policy.last_input is not None
    assert np.array_equal(policy.last_input[:, 30:], tracker.features())
    for _ in range(5):  # robot 1 has left the batch (its episode ended)
        stacks = rng.random((2, 30)).astype(np.float32)
        policy.act(stacks, np.array([0, 2]))
        tracker.update(np.array([0, 2]), stacks[:, 20])
        assert np.array_equal(policy.last_input[:, 30:], tracker.features(np.array([0, 2])))
        assert np.array_equal(policy.last_input[:, :30], stacks)


def test_a_checkpoint_carries_the_memory_and_validation_plays_it(tmp_path, base_cfg):
    agent, robot, spec = _memory_agent()
    agent.save(tmp_path / "memory.pt")
    policy = load_greedy_policy(str(tmp_path / "memory.pt"), None, robot.n_actions, state_dim=robot.state_dim)
    assert policy.memory == spec
    from fbcl.layouts.resolve import arena_params
    from fbcl.layouts.suite import load_suite, validation_starts

    layout = load_suite(base_cfg.validation, **arena_params(base_cfg))[8]  # V9
    starts = validation_starts(base_cfg.validation, layout, float(base_cfg.robot.diameter) / 2)[::50]
    replayed = evaluate_layout(base_cfg, layout, starts, policy, keep_trajectories=False)
    direct = evaluate_layout(base_cfg, layout, starts, agent.greedy(), keep_trajectories=False)
    assert replayed.outcome.tolist() == direct.outcome.tolist()
    assert replayed.steps.tolist() == direct.steps.tolist()


def test_a_run_trains_validates_and_scores_with_the_memory(tmp_path):
    result = _train(tmp_path)
    policy = load_greedy_policy(result.checkpoint, None, 6, state_dim=10)
    assert policy.memory is not None and policy.q_network[1][0].in_features == 32
    assert set(result.final) == {"V1", "V4"}


def _train(tmp_path):
    from fbcl.training import train

    return train(smoke_cfg(tmp_path, "agent.progress_memory=true", "curriculum.max_rounds=1"))
