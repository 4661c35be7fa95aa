"""The DQN agent: n-step returns (against hand sums), the fused loss against TorchRL's DQNLoss, the
fused update against the former one, advantage learning, the EMA and learning-rate options, the
network sized by the observation stack (agent.frame_stack)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.objectives import DQNLoss

from fbcl.agents.dqn import DQNAgent, load_greedy_policy, observation_scale
from fbcl.agents.dqn.data import NStepAccumulator, random_transitions
from fbcl.config.loader import load_config
from fbcl.envs import STACK_KEY
from fbcl.errors import ConfigError
from fbcl.world import RobotSpec

GAMMA = 0.9
SCALE = observation_scale(2.83, 0.04, 8)


def make_agent(*overrides: str) -> DQNAgent:
    """A DQNAgent for the 30-value e-puck stack and 6 actions, on the smoke profile plus ``overrides``."""
    cfg = load_config(["experiment=smoke", *overrides])
    turns = RobotSpec.from_config(cfg.robot).turn_direction
    return DQNAgent(OmegaConf.to_object(cfg.agent), 30, 6, SCALE, turn_direction=turns)


def collector_batch(
    rewards: list[list[float]], dones: list[list[bool]], start: int = 0, terminated: list[list[bool]] | None = None
) -> TensorDict:
    """A [robots, time] batch whose observation stack at step t is filled with the step number."""
    n, t = len(rewards), len(rewards[0])
    steps = torch.arange(start, start + t, dtype=torch.float32).expand(n, t)
    obs = steps.unsqueeze(-1).expand(n, t, 30).clone()
    done = torch.tensor(dones).unsqueeze(-1)
    term = done.clone() if terminated is None else torch.tensor(terminated).unsqueeze(-1)
    return TensorDict(
        {
            STACK_KEY: obs,
            "action": torch.zeros(n, t, dtype=torch.int64),
            "next": TensorDict(
                {STACK_KEY: obs + 1, "reward": torch.tensor(rewards).unsqueeze(-1), "done": done, "terminated": term},
                batch_size=[n, t],
            ),
        },
        batch_size=[n, t],
    )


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
    batch = collector_batch(
        [[1.0, -100.0, 7.0, 8.0, 9.0], [1.0, 1.0, 1.0, 5.0, 5.0]],
        [[False, True, False, False, False], [False, False, True, False, False]],
        terminated=[[False, True, False, False, False], [False] * 5],
    )
    out = NStepAccumulator(3, GAMMA)(batch)
    assert out["steps_to_next_obs"].squeeze(-1).tolist() == [[2, 1, 3], [3, 2, 1]]
    assert out["next", "reward"][0, 0, 0].item() == pytest.approx(1 + GAMMA * -100)
    assert out["next", "terminated"].squeeze(-1).tolist() == [[True, True, False], [False, False, False]]
    assert out["next", "done"].squeeze(-1).tolist() == [[True, True, False], [True, True, True]]
    assert out["next", STACK_KEY][1, :, 0].tolist() == [3.0, 3.0, 3.0]  # all end at the truncation


def test_one_step_agent_stores_the_batch_as_it_is():
    agent = make_agent("agent.n_step=1")
    agent.observe(collector_batch([[100.0, 200.0]], [[False, False]]))
    assert len(agent.replay) == 2
    stored = agent.replay[:]
    assert stored["next", "reward"].squeeze(-1).tolist() == pytest.approx([1.0, 2.0])  # scaled by 1/100
    assert "steps_to_next_obs" not in stored.keys()


def test_n_step_agent_learns_from_stored_returns():
    agent = make_agent("agent.n_step=3", "agent.batch_size=4", "agent.warmup_frames=0")
    agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))
    assert len(agent.replay) == 4 and agent.counters.frames == 8
    agent.end_of_data()
    assert len(agent.replay) == 8
    losses = agent.update(2)
    assert len(losses) == 2 and all(np.isfinite(losses))


def reference_loss(agent: DQNAgent, sample: TensorDict) -> torch.Tensor:
    """The definition the fused loss is checked against: TorchRL's own DQNLoss.forward on the
    sample whose rewards carry advantage learning's term, −α (max_b Q′(s, b) − Q′(s, a)) with the
    target network Q′, written here from the paper (Bellemare et al. 2016), not from fbcl's code."""
    alpha = agent.loss.advantage_learning
    if alpha > 0:
        with torch.no_grad(), agent.loss.target_value_network_params.to_module(agent.loss.value_network):
            q = agent.loss.value_network(sample.select(STACK_KEY).clone(False)).get("action_value")
        action = sample.get("action").long().unsqueeze(-1)
        gap = q.max(-1, keepdim=True).values - q.gather(-1, action)
        sample = sample.clone(False)
        reward = sample.get(("next", "reward"))
        sample.set(("next", "reward"), reward - alpha * gap.reshape(reward.shape))
    return DQNLoss.forward(agent.loss, sample)["loss"]


@pytest.mark.parametrize(
    "options",
    [
        [],  # the defaults: double DQN, 5-step, advantage learning 0.9, l2
        ["agent.double_dqn=false"],
        ["agent.advantage_learning=0"],
        ["agent.n_step=1"],
        ["agent.loss=smooth_l1"],
        ["agent=paper"],
    ],
)
def test_fused_loss_equals_torchrls_dqn_loss_in_value_and_gradient(options):
    torch.manual_seed(0)
    agent = make_agent(*options)
    # a target network that differs from the online one, as it does between hard updates
    with torch.no_grad():
        for p in agent.loss.target_value_network_params.values(True, True):
            p.add_(0.05 * torch.randn_like(p))
    sample = random_transitions(64, agent.cfg.n_step)

    def loss_and_grads(loss_fn):
        agent.optimizer.zero_grad(set_to_none=True)
        loss = loss_fn(sample)
        loss.backward()
        return loss.detach(), [p.grad.clone() for p in agent.q_network.parameters()]

    fused, fused_grads = loss_and_grads(lambda s: agent.loss(s)["loss"])
    reference, reference_grads = loss_and_grads(lambda s: reference_loss(agent, s))
    assert fused.item() == pytest.approx(reference.item(), rel=1e-5, abs=1e-7)
    assert fused.item() > 0
    for a, b in zip(fused_grads, reference_grads):
        assert torch.allclose(a, b, rtol=1e-4, atol=1e-7)


def former_update(agent: DQNAgent, steps: int) -> list[float]:
    """DQNAgent.update as it was before its fusions (benchmarks/bench_update.py's "before"): the
    replay's sample as a tensordict, the loss's forward with the networks run as modules (the target
    swapped in by to_module), optimizer.zero_grad, clip_grad_norm_ over the loss's parameters."""
    agent.loss._layers = None  # the modules' path of FusedDQNLoss.online_q / target_q
    losses = []
    for _ in range(steps):
        loss = agent.loss(agent.replay.sample(batch_size=agent.cfg.batch_size))["loss"]
        agent.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if float(agent.cfg.grad_clip) > 0:
            torch.nn.utils.clip_grad_norm_(agent.loss.parameters(), float(agent.cfg.grad_clip))
        agent.optimizer.step()
        agent.target_updater.step()
        agent.counters.updates += 1
        losses.append(float(loss.detach()))
    return losses


@pytest.mark.parametrize(
    "options",
    [
        ["agent.hidden=[256,256]", "agent.batch_size=256"],  # the default network and batch
        [],  # smoke: 32x32, batch 64, a hard target copy every 50 updates
        ["agent.n_step=1", "agent.double_dqn=false", "agent.grad_clip=0"],
        ["agent.advantage_learning=0", "agent.loss=smooth_l1", "agent.activation=tanh"],
        ["agent.activation=elu", "agent.grad_clip=0.01"],  # every step clipped
    ],
)
def test_update_is_bit_for_bit_the_former_update(options):
    """The fused update (rows gathered from the storage, the networks as their layers' functions,
    the optimizer's parameter list) gives the same losses, gradients, weights (online and target)
    and Adam moments as the former one, bit for bit, over updates that cross hard target copies."""
    data = random_transitions(2000, 5)
    runs = []
    for update in (DQNAgent.update, former_update):
        torch.manual_seed(0)
        agent = make_agent("agent.target_update_interval=10", *options)
        if agent.cfg.n_step == 1:
            data = data.exclude("steps_to_next_obs")
        agent.replay.extend(data)
        torch.manual_seed(1)
        losses = update(agent, 25)
        params = agent.optimizer.param_groups[0]["params"]
        runs.append(
            (
                losses,
                [p.grad.clone() for p in params],
                [p.detach().clone() for p in params],
                [t.clone() for t in agent.loss.target_value_network_params.values(True, True)],
                [agent.optimizer.state[p][k].clone() for p in params for k in ("exp_avg", "exp_avg_sq")],
            )
        )
    fused, former = runs
    assert fused[0] == former[0]
    assert not all(torch.equal(a, b) for a, b in zip(fused[2], fused[3]))  # the target lags the online net
    for fused_tensors, former_tensors in zip(fused[1:], former[1:]):
        assert all(torch.equal(a, b) for a, b in zip(fused_tensors, former_tensors))


@pytest.mark.parametrize("activation", ["relu", "tanh", "elu"])
def test_networks_run_as_their_layers_functions_equal_the_modules_bit_for_bit(activation):
    torch.manual_seed(0)
    agent = make_agent(f"agent.activation={activation}")
    loss = agent.loss
    assert loss._layers is not None  # ObservationScale, then torchrl's MLP of Linear and activations
    with torch.no_grad():
        for p in loss.target_value_network_params.values(True, True):
            p.add_(0.05 * torch.randn_like(p))
    x = random_transitions(300, 1)[STACK_KEY]
    with torch.no_grad():
        assert torch.equal(loss.online_q(x), agent.q_network(x))
        with loss.target_value_network_params.to_module(loss.value_network):
            target = agent.q_network(x)
        assert torch.equal(loss.target_q(x), target)
        assert not torch.equal(target, agent.q_network(x))
    assert loss.online_q(x).requires_grad and not loss.target_q(x).requires_grad


def test_a_network_of_other_layers_runs_as_modules():
    from fbcl.agents.dqn.objectives import _sequential_layers

    assert _sequential_layers(torch.nn.Sequential(torch.nn.Linear(3, 3), torch.nn.ReLU()), ()) is not None
    assert _sequential_layers(torch.nn.Sequential(torch.nn.Linear(3, 3), torch.nn.LayerNorm(3)), ()) is None
    assert _sequential_layers(torch.nn.GRU(3, 3), ()) is None


def test_fused_loss_uses_the_target_network_for_bootstrap_and_action_gap():
    torch.manual_seed(0)
    agent = make_agent()
    sample = random_transitions(32, agent.cfg.n_step)
    before = agent.loss(sample)["loss"].item()
    with torch.no_grad():  # moving the target alone must change the loss
        for p in agent.loss.target_value_network_params.values(True, True):
            p.mul_(1.5)
    assert agent.loss(sample)["loss"].item() != pytest.approx(before, rel=1e-3)


def test_advantage_learning_widens_the_loss_by_the_target_networks_action_gap():
    """With every transition terminal the target is R − α·gap alone, so the loss is known by hand."""
    torch.manual_seed(0)
    agent = make_agent("agent.advantage_learning=0.75", "agent.n_step=1")
    sample = random_transitions(16, 1)
    sample.set(("next", "terminated"), torch.ones(16, 1, dtype=torch.bool))
    with torch.no_grad():
        q = agent.q_network(sample[STACK_KEY])  # the target equals the online net until C updates
        a = sample["action"]
        gap = q.max(-1).values - q[torch.arange(16), a]
        target = sample["next", "reward"].squeeze(-1) - 0.75 * gap
        expected = torch.mean((q[torch.arange(16), a] - target) ** 2)
        assert (gap > 0).any()
        assert agent.loss(sample)["loss"].item() == pytest.approx(expected.item(), rel=1e-5)


@pytest.mark.parametrize(
    "override, message",
    [
        ("agent.n_step=0", r"^agent\.n_step: 0 must be an integer >= 1"),
        ("agent.turn_hysteresis=-0.1", r"^agent\.turn_hysteresis: -0\.1 must be a number >= 0"),
    ],
)
def test_an_agent_built_directly_runs_the_train_checks_agent_rules(override, message):
    """DQNAgent checks its config as fbcl train does (every rule: tests/test_config_refusals.py)."""
    with pytest.raises(ConfigError, match=message):
        make_agent(override)


def test_the_default_stacks_the_papers_three_states():
    assert load_config([]).agent.frame_stack == 3
    assert load_config(["experiment=paper"]).agent.frame_stack == 3


def test_an_agent_sizes_its_network_by_the_observation_stack():
    cfg = load_config(["experiment=smoke", "agent.frame_stack=5"])
    robot = RobotSpec.from_config(cfg.robot)
    agent = DQNAgent.for_robot(OmegaConf.to_object(cfg.agent), robot, 2.83)
    assert agent.obs_dim == 5 * robot.state_dim == 50
    assert agent.greedy().frames == 5
    assert agent.q_network(torch.zeros(2, 50)).shape == (2, 6)
    with pytest.raises(ValueError, match="frame_stack"):
        DQNAgent(agent.cfg, 32, 6, torch.ones(32))  # 32 values are not 5 states of a whole size


def test_ema_follows_the_online_weights_and_is_what_validation_and_checkpoints_play(tmp_path):
    options = ("agent.ema_decay=0.75", "agent.n_step=1", "agent.batch_size=4", "agent.warmup_frames=0")
    torch.manual_seed(0)
    agent = make_agent(*options)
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
    policy = load_greedy_policy(str(tmp_path / "a.pt"), 30, 6)
    with torch.no_grad():
        assert torch.allclose(policy.q_network(obs), agent.ema_network(obs))
        assert not torch.allclose(policy.q_network(obs), agent.q_network(obs))
    resumed = make_agent(*options)
    resumed.load_state_dict(torch.load(tmp_path / "a.pt", weights_only=True))
    for a, b in zip(resumed.ema_network.parameters(), agent.ema_network.parameters()):
        assert torch.equal(a, b)


def test_learning_rate_falls_linearly_to_lr_final_over_its_frames_then_stays():
    agent = make_agent(
        "agent.lr=1e-3",
        "agent.lr_final=1e-4",
        "agent.lr_anneal_frames=16",
        "agent.n_step=1",
        "agent.batch_size=4",
        "agent.warmup_frames=0",
    )
    seen = []
    for _ in range(3):
        agent.observe(collector_batch([[1.0] * 4] * 2, [[False] * 4] * 2))  # 8 frames a batch
        agent.update(1)
        seen.append(agent.optimizer.param_groups[0]["lr"])
    assert seen == pytest.approx([5.5e-4, 1e-4, 1e-4])  # after 8, 16 and 24 of 16 frames
    constant = make_agent()
    constant.counters.frames = 10**9
    assert constant.learning_rate == pytest.approx(float(constant.cfg.lr))
