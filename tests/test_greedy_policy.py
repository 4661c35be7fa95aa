"""The greedy policy and its turn hysteresis (agent.turn_hysteresis, policy.turn_hysteresis): which
way each action turns, the rule on hand-made Q values, its per-robot memory in validation,
checkpoints, the final pass of a real run, the default, and the policy's refused margins."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from conftest import smoke_cfg
from omegaconf import OmegaConf
from torch import nn

from fbcl.agents.dqn import DQNAgent, GreedyPolicy, load_greedy_policy, observation_scale
from fbcl.agents.policy import policy_from_config
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.evaluation.runner import play

FF, SF, TR, TL, OR, OL = range(6)


class TableQ(nn.Module):
    """Q values read from the first input feature: row k of ``table`` for stacks whose x[0] = k."""

    def __init__(self, table: list[list[float]]) -> None:
        super().__init__()
        self.register_buffer("table", torch.tensor(table, dtype=torch.float32))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.table[x[:, 0].long()]


def stacks(*rows: int) -> np.ndarray:
    out = np.zeros((len(rows), 30), dtype=np.float32)
    out[:, 0] = rows
    return out


# Row 0: TL best; row 1: TR best by 0.1 over TL; row 2: TR best by 0.5; row 3: FF best, TR 0.05 under.
TABLE = [
    [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.9, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.5, 0.0, 0.0],
    [1.0, 0.0, 0.95, 0.0, 0.0, 0.0],
]
DIRECTIONS = np.array([0, 0, -1, 1, 1, -1])  # the e-puck's FF, SF, TR, TL, OR, OL


def test_turn_directions_come_from_the_wheel_speeds(robot):
    """OR drives only the right wheel, so it turns left (counter-clockwise), like TL."""
    assert robot.action_names == ("FF", "SF", "TR", "TL", "OR", "OL")
    assert robot.turn_direction.tolist() == DIRECTIONS.tolist()


def test_a_reversed_turn_is_kept_only_on_a_near_tie():
    policy = GreedyPolicy(TableQ(TABLE), turn_hysteresis=0.2, turn_direction=DIRECTIONS)
    policy.reset(4)
    robots = np.arange(4)
    # first step: no memory, plain argmax
    assert policy.act(stacks(0, 0, 0, 0), robots).tolist() == [TL] * 4
    # TR now best: kept TL within 0.2 (robot 0), not at 0.5 (robot 1); a straight best is never
    # overridden (robot 2); robot 3 without robots=... is not asked
    assert policy.act(stacks(1, 2, 3), robots[:3]).tolist() == [TL, TR, FF]
    # robot 1 turned TR last: TL best is a reversal of TR, TR's Q 0.0 is 1.0 under, so TL
    assert policy.act(stacks(0), robots[1:2]).tolist() == [TL]
    # robot 3 still remembers its first TL: row 1 keeps it
    assert policy.act(stacks(1), robots[3:4]).tolist() == [TL]


def test_zero_margin_or_no_robot_indices_is_the_plain_argmax():
    obs = stacks(0, 1, 2, 3)
    plain = TableQ(TABLE)(torch.as_tensor(obs)).argmax(-1).numpy()
    off = GreedyPolicy(TableQ(TABLE))
    assert not off.stateful and off.act(obs).tolist() == plain.tolist()
    on = GreedyPolicy(TableQ(TABLE), turn_hysteresis=0.2, turn_direction=DIRECTIONS)
    on.reset(4)
    on.act(stacks(0, 0, 0, 0), np.arange(4))
    assert on.act(obs).tolist() == plain.tolist()  # without robots there is nothing to remember


def test_a_margin_needs_the_turn_directions():
    with pytest.raises(ValueError, match="turn_direction"):
        GreedyPolicy(TableQ(TABLE), turn_hysteresis=0.2)


def test_play_gives_each_robot_its_own_memory_and_forgets_between_batches(world_factory, robot):
    """Two robots in one world: the policy sees each robot's index, and play() resets it."""
    world = world_factory(num_robots=2)
    seen: list[list[int]] = []

    class Spy(GreedyPolicy):
        def reset(self, num_robots: int) -> None:
            seen.append([-num_robots])
            super().reset(num_robots)

        def act(self, observation_stack, robots=None):
            seen.append(list(robots))
            return super().act(observation_stack, robots)

    policy = Spy(TableQ([[0.0, 0.0, 1.0, 0.9, 0.0, 0.0]] * 4), turn_hysteresis=0.2, turn_direction=robot.turn_direction)
    starts = np.array([[0.5, 0.5, 0.0], [1.5, 1.5, 1.0]])
    for t, *_ in play(world, starts, policy):
        if t == 3:
            break
    assert seen[0] == [-2] and seen[1:] == [[0, 1]] * 3
    policy._last[:] = TL
    for _ in play(world, starts, policy):
        break
    assert policy._last.tolist() == [-1, -1]


def _agent(*overrides: str) -> DQNAgent:
    cfg = load_config(["experiment=smoke", *overrides])
    torch.manual_seed(0)
    return DQNAgent(OmegaConf.to_object(cfg.agent), 30, 6, observation_scale(2.83, 0.04, 8))


def test_checkpoints_carry_the_margin_and_policy_turn_hysteresis_overrides_it(tmp_path):
    path = tmp_path / "agent.pt"
    _agent("agent.turn_hysteresis=0.3").save(str(path))
    assert load_greedy_policy(str(path), 30, 6, turn_direction=DIRECTIONS).turn_hysteresis == 0.3
    override = load_greedy_policy(str(path), 30, 6, turn_hysteresis=0.0)
    assert override.turn_hysteresis == 0.0 and not override.stateful
    with pytest.raises(ConfigError, match="turn directions"):
        load_greedy_policy(str(path), 30, 6)
    cfg = load_config(["policy=checkpoint", f"policy.path={path}", "policy.turn_hysteresis=0.5"])
    policy = policy_from_config(cfg)
    assert isinstance(policy, GreedyPolicy) and policy.turn_hysteresis == 0.5 and policy.stateful


def test_the_agent_plays_its_margin_in_validation():
    assert _agent("agent.turn_hysteresis=0").greedy(DIRECTIONS).turn_hysteresis == 0.0
    assert not _agent("agent.turn_hysteresis=0").greedy(DIRECTIONS).stateful
    policy = _agent("agent.turn_hysteresis=0.3").greedy(DIRECTIONS)
    assert policy.stateful and policy.turn_hysteresis == 0.3


def test_the_default_keeps_a_turn_and_the_paper_plays_a_plain_argmax():
    assert load_config([]).agent.turn_hysteresis == 0.2
    assert load_config(["experiment=smoke"]).agent.turn_hysteresis == 0.2
    assert load_config(["experiment=paper"]).agent.turn_hysteresis == 0.0
    assert load_config(["agent=paper"]).agent.turn_hysteresis == 0.0


@pytest.mark.parametrize(
    "overrides, key",
    [
        (["policy=checkpoint", "policy.path=x.pt", "policy.turn_hysteresis=-1"], "policy.turn_hysteresis"),
        (["policy=apf", "policy.turn_hysteresis=0.2"], "policy.turn_hysteresis"),
    ],
)
def test_a_bad_policy_margin_is_refused_naming_the_key(tmp_path, overrides, key):
    """policy.turn_hysteresis, as fbcl validate and rollout read it (agent.turn_hysteresis is refused
    by fbcl train's checks: tests/test_config_refusals.py)."""
    (tmp_path / "x.pt").write_text("")
    with pytest.raises(ConfigError, match=key):
        policy_from_config(load_config(overrides))


def test_a_run_with_the_margin_validates_and_scores_its_final_pass_with_it(tmp_path, monkeypatch):
    """A real smoke run on the default margin: validation and both final passes (the furthest
    round's checkpoint, reloaded, and the last network) play the hysteresis."""
    from fbcl.training import loop, train

    margins: list[float] = []
    real = loop.evaluate_suite

    def spy(cfg, policy, *args, **kwargs):
        margins.append(policy.turn_hysteresis)
        return real(cfg, policy, *args, **kwargs)

    monkeypatch.setattr(loop, "evaluate_suite", spy)
    result = train(smoke_cfg(tmp_path))
    assert result.rounds >= 1 and margins and set(margins) == {0.2}
    assert result.final_round is not None
