"""The DQN's options: n-step returns (against hand sums), the dueling head, soft targets, bad values."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from fbcl.agents.checkpoint import load_greedy_policy
from fbcl.agents.dqn import DQNAgent, NStepAccumulator, RehearsalArchive, observation_scale
from fbcl.config.loader import load_config
from fbcl.envs import STACK_KEY
from fbcl.errors import ConfigError

GAMMA = 0.9


def collector_batch(rewards: list[list[float]], dones: list[list[bool]], start: int = 0,
                    terminated: list[list[bool]] | None = None) -> TensorDict:
    """A [robots, time] batch whose observation stack at step t is filled with the step number."""
    n, t = len(rewards), len(rewards[0])
    steps = torch.arange(start, start + t, dtype=torch.float32).expand(n, t)
    obs = steps.unsqueeze(-1).expand(n, t, 30).clone()
    done = torch.tensor(dones).unsqueeze(-1)
    term = done.clone() if terminated is None else torch.tensor(terminated).unsqueeze(-1)
    return TensorDict({
        STACK_KEY: obs, "action": torch.zeros(n, t, dtype=torch.int64),
        "next": TensorDict({STACK_KEY: obs + 1, "reward": torch.tensor(rewards).unsqueeze(-1),
                            "done": done, "terminated": term}, batch_size=[n, t]),
    }, batch_size=[n, t])


def test_n_step_sums_rewards_and_points_at_the_observation_n_steps_later():
    acc = NStepAccumulator(3, GAMMA)
    out = acc(collector_batch([[1.0, 2.0, 3.0, 4.0, 5.0]], [[False] * 5]))
    # steps 0..2 have their three steps; steps 3 and 4 wait for the next batch
    assert out.shape == (1, 3)
    expected = [1 + GAMMA * 2 + GAMMA**2 * 3, 2 + GAMMA * 3 + GAMMA**2 * 4, 3 + GAMMA * 4 + GAMMA**2 * 5]
    assert out["next", "reward"].squeeze(-1)[0].tolist() == pytest.approx(expected)
    assert out["steps_to_next_obs"].squeeze(-1)[0].tolist() == [3, 3, 3]
    # the bootstrap observation is the one after step t+2
    assert out["next", STACK_KEY][0, :, 0].tolist() == [3.0, 4.0, 5.0]
    assert out[STACK_KEY][0, :, 0].tolist() == [0.0, 1.0, 2.0]


def test_n_step_carries_steps_across_batches_and_flushes_shorter_returns():
    acc = NStepAccumulator(3, GAMMA)
    acc(collector_batch([[1.0, 2.0, 3.0, 4.0]], [[False] * 4]))
    out = acc(collector_batch([[5.0, 6.0]], [[False] * 2], start=4))
    assert out[STACK_KEY][0, :, 0].tolist() == [2.0, 3.0]  # steps 2 and 3 completed by this batch
    assert out["next", "reward"][0, 1, 0].item() == pytest.approx(4 + GAMMA * 5 + GAMMA**2 * 6)
    rest = acc.flush()
    assert rest[STACK_KEY][0, :, 0].tolist() == [4.0, 5.0]
    assert rest["steps_to_next_obs"].squeeze(-1)[0].tolist() == [2, 1]
    assert rest["next", "reward"].squeeze(-1)[0].tolist() == pytest.approx([5 + GAMMA * 6, 6.0])
    assert acc.flush() is None


def test_n_step_stops_at_the_end_of_an_episode():
    # robot 0 terminates at step 1 (a collision); robot 1 is truncated at step 2 (bootstraps)
    batch = collector_batch([[1.0, -100.0, 7.0, 8.0, 9.0], [1.0, 1.0, 1.0, 5.0, 5.0]],
                            [[False, True, False, False, False], [False, False, True, False, False]],
                            terminated=[[False, True, False, False, False], [False] * 5])
    out = NStepAccumulator(3, GAMMA)(batch)
    assert out["steps_to_next_obs"].squeeze(-1).tolist() == [[2, 1, 3], [3, 2, 1]]
    assert out["next", "reward"][0, 0, 0].item() == pytest.approx(1 + GAMMA * -100)
    assert out["next", "terminated"].squeeze(-1).tolist() == [[True, True, False], [False, False, False]]
    assert out["next", "done"].squeeze(-1).tolist() == [[True, True, False], [True, True, True]]
    assert out["next", STACK_KEY][1, :, 0].tolist() == [3.0, 3.0, 3.0]  # all end at the truncation


def test_one_step_agent_stores_the_batch_as_it_is():
    cfg = load_config(["experiment=smoke", "agent.n_step=1"])
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    agent.observe(collector_batch([[100.0, 200.0]], [[False, False]]))
    assert len(agent.replay) == 2
    stored = agent.replay[:]
    assert stored["next", "reward"].squeeze(-1).tolist() == pytest.approx([1.0, 2.0])  # scaled by 1/100
    assert "steps_to_next_obs" not in stored.keys()


def test_n_step_agent_learns_from_stored_returns():
    cfg = load_config(["experiment=smoke", "agent.n_step=3", "agent.batch_size=4", "agent.warmup_frames=0"])
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))
    assert len(agent.replay) == 4 and agent.counters.frames == 8
    agent.end_of_data()
    assert len(agent.replay) == 8
    losses = agent.update(2)
    assert len(losses) == 2 and all(np.isfinite(losses))


def test_dueling_network_round_trips_through_a_checkpoint(tmp_path):
    cfg = load_config(["experiment=smoke", "agent.dueling=true"])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    obs = torch.rand(5, 30)
    q = agent.q_network(obs)
    head = agent.q_network[1]
    advantage = head.advantage(head.trunk(obs * agent.q_network[0].scale))
    # Q minus the state value is the advantage with its mean taken out
    centred = q - head.value(head.trunk(obs * agent.q_network[0].scale))
    assert torch.allclose(centred, advantage - advantage.mean(-1, keepdim=True), atol=1e-6)
    agent.save(str(tmp_path / "a.pt"))
    policy = load_greedy_policy(str(tmp_path / "a.pt"))
    assert np.array_equal(policy.act(obs.numpy()), agent.greedy().act(obs.numpy()))


def test_soft_target_moves_by_tau_per_update():
    cfg = load_config(["experiment=smoke", "agent.target_update=soft", "agent.tau=0.5", "agent.n_step=1",
                       "agent.batch_size=4", "agent.warmup_frames=0"])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))
    online = {k: v.clone() for k, v in agent.loss.value_network_params.flatten_keys().items()}
    target_before = {k: v.clone() for k, v in agent.loss.target_value_network_params.flatten_keys().items()}
    agent.update(1)
    online_after = dict(agent.loss.value_network_params.flatten_keys().items())
    for key, target in agent.loss.target_value_network_params.flatten_keys().items():
        expected = 0.5 * target_before[key] + 0.5 * online_after[key]
        assert torch.allclose(target, expected, atol=1e-6), key
    assert any(not torch.equal(online[k], online_after[k]) for k in online)


def test_advantage_learning_subtracts_the_target_networks_action_gap():
    cfg = load_config(["experiment=smoke", "agent.advantage_learning=0.75", "agent.n_step=1",
                       "agent.batch_size=4", "agent.warmup_frames=0"])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    batch = collector_batch([[1.0, 2.0, 3.0, 4.0]], [[False] * 4]).reshape(-1)
    batch.set("action", torch.tensor([0, 1, 2, 5]))
    with torch.no_grad():
        q_start = agent.q_network(batch[STACK_KEY]).clone()  # the target is a copy of it until C updates
    def expected(q):
        gap = q.max(-1).values - q[torch.arange(4), batch["action"]]
        assert (gap >= 0).all() and (gap > 0).any()
        return batch["next", "reward"].squeeze(-1) - 0.75 * gap
    corrected = agent.action_gap_correction(batch)
    assert corrected["next", "reward"].squeeze(-1).tolist() == pytest.approx(expected(q_start).tolist(), abs=1e-6)
    assert batch["next", "reward"].squeeze(-1).tolist() == [1.0, 2.0, 3.0, 4.0]  # the sample is not changed
    # after an update the online network moves, the hard target (C = 500) does not: the gap is the target's
    agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))
    agent.update(1)
    with torch.no_grad():
        assert not torch.allclose(agent.q_network(batch[STACK_KEY]), q_start)
    corrected = agent.action_gap_correction(batch)
    assert corrected["next", "reward"].squeeze(-1).tolist() == pytest.approx(expected(q_start).tolist(), abs=1e-6)


def test_ema_follows_the_online_weights_and_is_what_validation_and_checkpoints_play(tmp_path):
    cfg = load_config(["experiment=smoke", "agent.ema_decay=0.75", "agent.n_step=1", "agent.batch_size=4",
                       "agent.warmup_frames=0"])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))
    expected = [p.detach().clone() for p in agent.q_network.parameters()]
    for _ in range(3):
        agent.update(1)
        expected = [0.75 * e + 0.25 * p.detach() for e, p in zip(expected, agent.q_network.parameters())]
    for e, p in zip(expected, agent.ema_network.parameters()):
        assert torch.allclose(e, p, atol=1e-6)
    obs = torch.rand(64, 30) * torch.tensor([2.0, 3.0] + [0.04] * 8).repeat(3)
    assert agent.greedy().q_network is agent.ema_network
    agent.save(str(tmp_path / "a.pt"))
    policy = load_greedy_policy(str(tmp_path / "a.pt"))
    with torch.no_grad():
        assert torch.allclose(policy.q_network(obs), agent.ema_network(obs))
        assert not torch.allclose(policy.q_network(obs), agent.q_network(obs))
    resumed = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    resumed.load_state_dict(torch.load(tmp_path / "a.pt", weights_only=True))
    for a, b in zip(resumed.ema_network.parameters(), agent.ema_network.parameters()):
        assert torch.equal(a, b)


def test_advantage_learning_off_leaves_the_sample_alone():
    cfg = load_config(["experiment=smoke", "agent.advantage_learning=0"])
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    batch = collector_batch([[1.0, 2.0]], [[False] * 2]).reshape(-1)
    assert agent.action_gap_correction(batch) is batch


@pytest.mark.parametrize("override, message", [
    ("agent.advantage_learning=1.0", "agent.advantage_learning"),
    ("agent.ema_decay=1.0", "agent.ema_decay"),
    ("agent.advantage_learning=-0.1", "agent.advantage_learning"),
    ("agent.n_step=0", "agent.n_step"),
    ("agent.target_update=polyak", "agent.target_update"),
    ("agent.tau=0", "agent.tau"),
    ("agent.tau=1.5", "agent.tau"),
    ("agent.rehearsal_fraction=1.0", "agent.rehearsal_fraction"),
    ("agent.rehearsal_fraction=-0.5", "agent.rehearsal_fraction"),
    ("agent.rehearsal_size=0", "agent.rehearsal_size"),
    ("agent.lr_final=0.01", "agent.lr_final"),
    ("agent.lr_final=0", "agent.lr_final"),
    ("agent.lr_anneal_frames=0", "agent.lr_anneal_frames"),
    ("agent.eps_spread=-1", "agent.eps_spread"),
])
def test_bad_options_are_refused(override, message):
    cfg = load_config(["experiment=smoke", override])
    with pytest.raises(ConfigError, match=message):
        DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))


def numbered_transitions(first: int, count: int, reward: float = 0.0) -> TensorDict:
    """Flat transitions whose observation stack holds their number (first, first + 1, ...)."""
    ids = torch.arange(first, first + count, dtype=torch.float32).unsqueeze(-1).expand(count, 30).clone()
    return TensorDict({
        STACK_KEY: ids, "action": torch.zeros(count, dtype=torch.int64),
        "next": TensorDict({STACK_KEY: ids, "reward": torch.full((count, 1), reward),
                            "done": torch.zeros(count, 1, dtype=torch.bool),
                            "terminated": torch.zeros(count, 1, dtype=torch.bool)}, batch_size=[count]),
    }, batch_size=[count])


def test_rehearsal_archive_keeps_an_equal_uniform_share_of_every_layout(tmp_path):
    archive = RehearsalArchive(capacity=600)
    gen = torch.Generator().manual_seed(0)
    archive.add("T1", numbered_transitions(0, 1000), generator=gen)
    assert archive.counts() == {"T1": 600}
    t1_ids = archive.chunks["T1"][STACK_KEY][:, 0]
    assert len(set(t1_ids.tolist())) == 600 and t1_ids.max() < 1000  # a sample without repeats
    assert t1_ids[:300].mean() > 300  # drawn over the whole replay, not its first items
    archive.add("T2", numbered_transitions(1000, 1000), generator=gen)
    assert archive.counts() == {"T1": 300, "T2": 300} and len(archive) == 600
    assert torch.equal(archive.chunks["T1"][STACK_KEY][:, 0], t1_ids[:300])
    archive.add("T1", numbered_transitions(5000, 50), generator=gen)  # left again: its new data
    assert archive.counts() == {"T2": 300, "T1": 50}
    assert archive.chunks["T1"][STACK_KEY][:, 0].min() >= 5000
    drawn = archive.sample(4000)[STACK_KEY][:, 0]
    assert ((drawn >= 1000) & (drawn < 2000)).float().mean() == pytest.approx(300 / 350, abs=0.03)
    torch.save(archive.state_dict(), tmp_path / "r.pt")
    restored = RehearsalArchive(capacity=600)
    restored.load_state_dict(torch.load(tmp_path / "r.pt", weights_only=True))
    assert restored.counts() == archive.counts()
    assert (restored.chunks["T2"] == archive.chunks["T2"]).all()


def test_rehearsal_mixes_its_fraction_into_every_batch_once_a_layout_is_archived():
    cfg = load_config(["experiment=smoke", "agent.rehearsal_fraction=0.25", "agent.batch_size=8",
                       "agent.n_step=1", "agent.warmup_frames=0", "agent.reward_scale=1"])
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    agent.observe(collector_batch([[-7.0] * 8] * 4, [[False] * 8] * 4))  # the layout being left
    assert (agent.sample()["next", "reward"] == -7.0).all()  # nothing archived yet: all replay
    agent.archive_layout("T1")
    assert agent.rehearsal.counts() == {"T1": 32}
    agent.clear_replay()
    agent.observe(collector_batch([[1.0] * 8] * 4, [[False] * 8] * 4))
    for _ in range(5):
        rewards = agent.sample()["next", "reward"].squeeze(-1)
        assert rewards.shape == (8,) and int((rewards == -7.0).sum()) == 2
    assert len(agent.update(3)) == 3


def test_rehearsal_batches_keep_the_n_step_counts():
    # without steps_to_next_obs the bootstrap of an n-step return would be discounted by γ, not γ^n
    cfg = load_config(["experiment=smoke", "agent.rehearsal_fraction=0.5", "agent.batch_size=8",
                       "agent.n_step=3", "agent.warmup_frames=0"])
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    agent.observe(collector_batch([[1.0] * 8] * 4, [[False] * 8] * 4))
    agent.end_of_data()
    agent.archive_layout("T1")
    agent.observe(collector_batch([[1.0] * 8] * 4, [[False] * 8] * 4))
    sample = agent.sample()
    assert sample.shape == (8,)
    assert set(sample["steps_to_next_obs"].reshape(-1).tolist()) <= {1, 2, 3}
    assert (sample["steps_to_next_obs"] == 3).any()


def random_transitions(n: int, n_step: int, seed: int = 0) -> TensorDict:
    """n stored transitions with random stacks, actions, rewards, terminations and step counts."""
    gen = torch.Generator().manual_seed(seed)
    scale = torch.tensor([2.0, 3.0] + [0.04] * 8).repeat(3)
    obs, nxt = torch.rand(n, 30, generator=gen) * scale, torch.rand(n, 30, generator=gen) * scale
    terminated = torch.rand(n, 1, generator=gen) < 0.3
    data = {STACK_KEY: obs, "action": torch.randint(0, 6, (n,), generator=gen),
            "next": TensorDict({STACK_KEY: nxt, "reward": torch.randn(n, 1, generator=gen),
                                "done": terminated.clone(), "terminated": terminated}, batch_size=[n])}
    if n_step > 1:
        data["steps_to_next_obs"] = torch.randint(1, n_step + 1, (n, 1), generator=gen)
    return TensorDict(data, batch_size=[n])


@pytest.mark.parametrize("options", [
    [],  # the defaults: double DQN, 5-step, advantage learning 0.9, l2
    ["agent.double_dqn=false"],
    ["agent.advantage_learning=0"],
    ["agent.n_step=1"],
    ["agent.loss=smooth_l1"],
    ["agent.dueling=true"],
    ["agent=paper"],
])
def test_fused_loss_equals_torchrls_dqn_loss_in_value_and_gradient(options):
    cfg = load_config(["experiment=smoke", *options])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    # a target network that differs from the online one, as it does between hard updates
    with torch.no_grad():
        for p in agent.loss.target_value_network_params.values(True, True):
            p.add_(0.05 * torch.randn_like(p))
    sample = random_transitions(64, int(cfg.agent.n_step))

    def loss_and_grads(loss_fn):
        agent.optimizer.zero_grad(set_to_none=True)
        loss = loss_fn(sample)
        loss.backward()
        return loss.detach(), [p.grad.clone() for p in agent.q_network.parameters()]

    fused, fused_grads = loss_and_grads(agent.td_loss)
    reference, reference_grads = loss_and_grads(agent.reference_loss)
    assert fused.item() == pytest.approx(reference.item(), rel=1e-5, abs=1e-7)
    assert fused.item() > 0
    for a, b in zip(fused_grads, reference_grads):
        assert torch.allclose(a, b, rtol=1e-4, atol=1e-7)


def test_fused_loss_uses_the_target_network_for_bootstrap_and_action_gap():
    cfg = load_config(["experiment=smoke"])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    sample = random_transitions(32, int(cfg.agent.n_step))
    before = agent.td_loss(sample).item()
    with torch.no_grad():  # moving the target alone must change the loss
        for p in agent.loss.target_value_network_params.values(True, True):
            p.mul_(1.5)
    assert agent.td_loss(sample).item() != pytest.approx(before, rel=1e-3)


def test_rehearsal_off_archives_nothing():
    cfg = load_config(["experiment=smoke", "agent.n_step=1"])
    assert cfg.agent.rehearsal_fraction == 0.0
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))
    agent.archive_layout("T1")
    assert len(agent.rehearsal) == 0


def test_learning_rate_falls_linearly_to_lr_final_over_its_frames_then_stays():
    cfg = load_config(["experiment=smoke", "agent.lr=1e-3", "agent.lr_final=1e-4", "agent.lr_anneal_frames=16",
                       "agent.n_step=1", "agent.batch_size=4", "agent.warmup_frames=0"])
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    seen = []
    for _ in range(3):
        agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))  # 8 frames a batch
        agent.update(1)
        seen.append(agent.optimizer.param_groups[0]["lr"])
    assert seen == pytest.approx([5.5e-4, 1e-4, 1e-4])  # after 8, 16 and 24 of 16 frames
    constant = DQNAgent(load_config(["experiment=smoke"]).agent, 30, 6, observation_scale(2.83, 0.04, 8))
    constant.counters.frames = 10**9
    assert constant.learning_rate == pytest.approx(float(constant.cfg.lr))


def test_eps_spread_gives_each_robot_its_own_ape_x_epsilon():
    cfg = load_config(["experiment=smoke", "agent.num_robots=4", "agent.frames_per_batch=64", "agent.eps_spread=3",
                       "agent.eps_init=0.5", "agent.eps_final=0.5"])
    torch.manual_seed(0)
    agent = DQNAgent(cfg.agent, 30, 6, observation_scale(2.83, 0.04, 8))
    expected = torch.tensor([0.5, 0.5**2, 0.5**3, 0.5**4])  # ε^(1 + 3·i/3)
    assert torch.allclose(agent.exploration.robot_epsilons(), expected)
    obs = TensorDict({STACK_KEY: torch.rand(4, 30)}, batch_size=[4])
    greedy = agent.actor(obs.clone())["action"]
    calls = 3000
    differs = torch.stack([agent.policy(obs.clone())["action"] != greedy for _ in range(calls)]).float().mean(0)
    # a random action is the greedy one 1 time in 6
    assert differs.tolist() == pytest.approx((expected * 5 / 6).tolist(), abs=0.02)
    shared = DQNAgent(load_config(["experiment=smoke", "agent.num_robots=4", "agent.frames_per_batch=64",
                                   "agent.eps_init=0.5", "agent.eps_final=0.5"]).agent,
                      30, 6, observation_scale(2.83, 0.04, 8))
    greedy = shared.actor(obs.clone())["action"]
    differs = torch.stack([shared.policy(obs.clone())["action"] != greedy for _ in range(calls)]).float().mean(0)
    assert differs.tolist() == pytest.approx([0.5 * 5 / 6] * 4, abs=0.03)
