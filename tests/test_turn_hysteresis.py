"""The greedy policy's turn hysteresis (agent.turn_hysteresis, policy.turn_hysteresis): which way
each action turns, the rule on hand-made Q values, its per-robot memory in validation, checkpoints,
the final pass of a real run, the default and the stored runs the pipelines still find, and the
refused values."""

from __future__ import annotations

import numpy as np
import pytest
import torch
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


# config_hash of each stage's seed-0 run in the store the measurements of docs/results.md were made
# in: the stages measured before the hysteresis became the default pin agent.turn_hysteresis=0, and
# the stage that measured the hysteresis is now the defaults.
STORED_SEED0_HASHES = {
    "one_ray": "802e2102ea85df21",  # paper_table4's `proposed` jobs of session 11 (91269744)
    "cone3": "458462141b564b1b",  # dabcc3fd
    "train_ray": "f753401d2d94d387",  # d6c98ee3: the defaults of sessions 13 and 14
    "cone_rectangles": "2d855a9d99a3159a",  # a560d448
    "cone_ema": "a7729e3fb6b03e73",  # d34d9d7b
    "cone_hysteresis": "49fc7c716999d786",  # 9ae82f41: the hysteresis, the defaults of sessions 15 and 16
    "hysteresis_rectangles": "4c18f91e329fbba0",  # 458e2ff0
    "stack_rectangles": "c92cd5214e98bc29",  # 065f30a8
    "cone_clearance": "799f10a93848918d",  # 96c0f275
    "restarts": "0eb089320c8efffc",  # 7b52f8e1
    "rectangles_restarts": "0dda02fc8b535ef1",  # b71d6b22: rectangles and restarts, the defaults since session 17
}


def test_blind_arc_stages_keep_the_config_hash_of_their_stored_runs(tmp_path, monkeypatch):
    from pathlib import Path

    from fbcl.pipeline import load_pipeline
    from fbcl.pipeline.runner import run_pipeline
    from fbcl.tracking.params import hash_of, resolved_container

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    spec = load_pipeline(Path(__file__).resolve().parents[1] / "pipelines" / "blind_arc.yaml")
    plan = run_pipeline(spec, dry_run=True)
    hashes = {stage: plan.jobs[stage][0].config_hash for stage in STORED_SEED0_HASHES}
    assert hashes == STORED_SEED0_HASHES
    assert [job.label for job in plan.jobs["train_ray"]] == ["seed=0", "seed=1", "seed=2"]
    assert hash_of(resolved_container(load_config(["seed=0"]))) == STORED_SEED0_HASHES["rectangles_restarts"]


@pytest.mark.parametrize(
    "overrides, key",
    [
        (["agent.turn_hysteresis=-0.1"], "agent.turn_hysteresis"),
        (["agent.turn_hysteresis=nan"], "agent.turn_hysteresis"),
        (["policy=checkpoint", "policy.path=x.pt", "policy.turn_hysteresis=-1"], "policy.turn_hysteresis"),
        (["policy=apf", "policy.turn_hysteresis=0.2"], "policy.turn_hysteresis"),
    ],
)
def test_bad_margins_are_refused_naming_the_key(tmp_path, overrides, key):
    (tmp_path / "x.pt").write_text("")
    if overrides[0].startswith("agent"):
        with pytest.raises(ConfigError, match=key):
            _agent(*overrides)
    else:
        with pytest.raises(ConfigError, match=key):
            policy_from_config(load_config(overrides))


def test_a_run_with_the_margin_validates_and_scores_its_final_pass_with_it(tmp_path, monkeypatch):
    """A real smoke run on the default margin: validation and both final passes (the furthest
    round's checkpoint, reloaded, and the last network) play the hysteresis."""
    from fbcl.training import loop, train

    monkeypatch.chdir(tmp_path)
    margins: list[float] = []
    real = loop.evaluate_suite

    def spy(cfg, policy, *args, **kwargs):
        margins.append(policy.turn_hysteresis)
        return real(cfg, policy, *args, **kwargs)

    monkeypatch.setattr(loop, "evaluate_suite", spy)
    cfg = load_config(
        [
            "experiment=smoke",
            "torch_threads=1",
            f"logger.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
        ]
    )
    result = train(cfg)
    assert result.rounds >= 1 and margins and set(margins) == {0.2}
    assert result.final_round is not None
