"""agent.turn_hysteresis: the greedy policy does not reverse a turn on a near tie."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from fbcl.agents.checkpoint import load_greedy_policy
from fbcl.agents.dqn import DQNAgent, GreedyPolicy, observation_scale
from fbcl.agents.policy import TurnHysteresis, policy_from_config
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.evaluation.runner import play
from fbcl.world.robot import RobotSpec

FF, SF, TR, TL, OR, OL = range(6)
EPUCK_TURNS = np.array([0, 0, -1, 1, 1, -1])


def _q(*rows):
    return np.asarray(rows, dtype=np.float64)


def test_epuck_turn_directions_come_from_the_wheel_speeds():
    robot = RobotSpec.from_config(load_config([]).robot)
    assert robot.action_names == ("FF", "SF", "TR", "TL", "OR", "OL")
    # OR drives the right wheel alone, so it turns left (counter-clockwise), like TL
    assert robot.turn_direction.tolist() == EPUCK_TURNS.tolist()


def test_a_turn_is_kept_on_a_near_tie_and_given_up_otherwise():
    h = TurnHysteresis(0.2, EPUCK_TURNS)
    h.reset(4)
    first = h.choose(_q([0, 0, 1.0, 0.9, 0, 0], [0, 0, 0.5, 1.0, 0, 0], [1, 0, 0, 0, 0, 0],
                        [0, 0, 0, 0, 1.0, 0]), np.arange(4))
    assert first.tolist() == [TR, TL, FF, OR]  # no history: the argmax
    second = h.choose(_q([0, 0, 0.9, 1.0, 0, 0],    # TR then TL best by 0.1: keeps TR
                         [0, 0, 1.0, 0.5, 0, 0],    # TL then TR best by 0.5: TR
                         [0, 0, 0.95, 1.0, 0, 0],   # FF then TL: not a reversal, TL
                         [0, 0, 1.0, 0.0, 0.85, 0]), np.arange(4))  # OR (left) then TR by 0.15: keeps OR
    assert second.tolist() == [TR, TR, TL, OR]
    third = h.choose(_q([2.0, 0, 0.9, 1.0, 0, 0]), np.array([0]))  # going straight is never held back
    assert third.tolist() == [FF]


def test_each_robot_keeps_its_own_history_whatever_the_row_order():
    h = TurnHysteresis(0.2, EPUCK_TURNS)
    h.reset(3)
    h.choose(_q([0, 0, 1.0, 0, 0, 0], [0, 0, 0, 1.0, 0, 0]), np.array([2, 0]))  # robot 2 TR, robot 0 TL
    tie_tr_best = [0, 0, 1.0, 0.9, 0, 0]
    tie_tl_best = [0, 0, 0.9, 1.0, 0, 0]
    out = h.choose(_q(tie_tr_best, tie_tl_best, tie_tl_best), np.array([0, 1, 2]))
    assert out.tolist() == [TL, TL, TR]  # robot 0 keeps TL, robot 1 had no action, robot 2 keeps TR
    h.reset(3)
    assert h.choose(_q(tie_tl_best), np.array([2])).tolist() == [TL]  # reset forgets


def test_choosing_before_reset_is_a_clear_error():
    with pytest.raises(RuntimeError, match="reset"):
        TurnHysteresis(0.2, EPUCK_TURNS).choose(_q([0, 0, 1.0, 0, 0, 0]), np.array([0]))


@pytest.mark.parametrize("margin", [-0.1, float("nan"), float("inf")])
def test_bad_margin_is_refused(margin):
    with pytest.raises(ValueError, match="margin"):
        TurnHysteresis(margin, EPUCK_TURNS)


class _FixedQ(nn.Module):
    """Q values read from the first two inputs: Q(TR) = x0, Q(TL) = x1, others -1."""

    def forward(self, x):
        q = torch.full((x.shape[0], 6), -1.0)
        q[:, TR], q[:, TL] = x[:, 0], x[:, 1]
        return q


def test_greedy_policy_is_stateful_only_with_hysteresis():
    plain = GreedyPolicy(_FixedQ())
    assert not plain.stateful
    sticky = GreedyPolicy(_FixedQ(), hysteresis=TurnHysteresis(0.2, EPUCK_TURNS))
    assert sticky.stateful
    sticky.reset(1)
    robots = np.array([0])
    assert sticky.act(np.array([[1.0, 0.9]], np.float32), robots).tolist() == [TR]
    assert sticky.act(np.array([[0.9, 1.0]], np.float32), robots).tolist() == [TR]
    assert plain.act(np.array([[0.9, 1.0]], np.float32)).tolist() == [TL]
    assert sticky.act(np.array([[0.9, 1.0]], np.float32)).tolist() == [TL]  # no robots given: plain argmax


class _Recorder:
    """A stateful policy that always drives forward and records what play() hands it."""

    name, stateful = "recorder", True

    def __init__(self):
        self.resets, self.calls = [], []

    def reset(self, n):
        self.resets.append(n)

    def act(self, stacks, robots):
        self.calls.append(np.asarray(robots).tolist())
        return np.zeros(len(stacks), dtype=np.int64)


def test_play_resets_a_stateful_policy_and_names_the_robots_of_each_row():
    from fbcl.evaluation.runner import _default_starts
    from fbcl.layouts.suite import load_suite
    from fbcl.world.arena import World
    from fbcl.world.robot import specs_from_config

    cfg = load_config(["validation.envs=[v1]", "world.max_steps=40"])
    (layout,) = load_suite(cfg.validation)
    starts = _default_starts(cfg)(layout)[:6]
    robot, spec = specs_from_config(cfg, layout)
    world = World(robot, spec, layout, len(starts), seed=0)
    policy = _Recorder()
    try:
        seen = [active.tolist() for t, active, *_ in play(world, starts, policy) if t > 0]
    finally:
        world.close()
    assert policy.resets == [6]
    assert policy.calls == seen  # each step's rows are the robots still moving, in order
    assert policy.calls[0] == list(range(6)) and len(policy.calls[-1]) < 6  # some robots ended early


@pytest.fixture
def sticky_checkpoint(tmp_path):
    cfg = load_config(["experiment=smoke", "agent.turn_hysteresis=0.2"])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8), turn_direction=EPUCK_TURNS)
    path = tmp_path / "agent.pt"
    agent.save(str(path))
    return agent, path


def test_a_checkpoint_plays_with_its_own_margin_and_turns_unless_overridden(sticky_checkpoint):
    agent, path = sticky_checkpoint
    own = load_greedy_policy(str(path))  # margin and turn directions from the checkpoint
    assert own.hysteresis is not None and own.hysteresis.margin == 0.2
    assert own.hysteresis.turn_direction.tolist() == EPUCK_TURNS.tolist()
    assert agent.greedy().hysteresis.margin == 0.2
    assert load_greedy_policy(str(path), turn_hysteresis=0.0).hysteresis is None


def test_a_margin_without_the_robots_turns_is_refused():
    cfg = load_config(["experiment=smoke", "agent.turn_hysteresis=0.2"])
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    with pytest.raises(ValueError, match="turn_direction"):
        agent.greedy()


def test_validate_cli_override_reaches_the_policy(sticky_checkpoint):
    _, path = sticky_checkpoint
    cfg = load_config(["policy=checkpoint", f"policy.path={path}", "policy.turn_hysteresis=0.5"])
    assert policy_from_config(cfg).hysteresis.margin == 0.5
    cfg = load_config(["policy=checkpoint", f"policy.path={path}", "policy.turn_hysteresis=0"])
    assert policy_from_config(cfg).hysteresis is None


@pytest.mark.parametrize("overrides, message", [
    (["policy=checkpoint", "policy.turn_hysteresis=-1"], "policy.turn_hysteresis"),
    (["policy=apf", "policy.turn_hysteresis=0.2"], "only for policy=checkpoint"),
])
def test_bad_policy_margin_is_refused_before_loading(sticky_checkpoint, overrides, message):
    _, path = sticky_checkpoint
    cfg = load_config([*overrides, f"policy.path={path}"])
    with pytest.raises(ConfigError, match=message):
        policy_from_config(cfg)
