"""A DQN on TorchRL parts: QValueActor on an MLP, EGreedyModule, DQNLoss, Hard/SoftUpdate, replay.

DQNLoss holds the online and target parameters that Hard/SoftUpdate move; the loss an update
minimizes is computed on plain tensors (:meth:`DQNAgent.td_loss`, faster at this network size)
and tested equal to DQNLoss's in value and gradient.

Options (conf/agent): double DQN, a dueling head, n-step returns, hard or soft (Polyak) targets,
advantage learning (a wider action gap), an EMA of the weights for validation to play, rehearsal
(a share of every batch from an archive of the earlier training layouts' transitions), a linearly
falling learning rate and Ape-X per-robot ε. docs/results.md has what each measured.

The env emits SI units; the network's first layer normalizes them (distance by the arena
diagonal, bearing by π, IR readings by their range), so checkpoints carry their normalization.
"""

from __future__ import annotations

import copy
import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictSequential
from tensordict.utils import expand_as_right
from torch import nn
from torchrl.data import Categorical, Composite, LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs.utils import ExplorationType, exploration_type
from torchrl.modules import MLP, EGreedyModule, QValueActor
from torchrl.objectives import DQNLoss, HardUpdate, SoftUpdate

from fbcl.agents.policy import TurnHysteresis
from fbcl.envs import FRAMES, STACK_KEY
from fbcl.errors import ConfigError

log = logging.getLogger(__name__)

_ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU}
_REPLAY_KEYS = [STACK_KEY, "action", ("next", STACK_KEY), ("next", "reward"), ("next", "done"),
                ("next", "terminated")]
# what a stored transition holds: the collector's keys, plus the n-step count where n_step > 1
_TRANSITION_KEYS = [*_REPLAY_KEYS, "steps_to_next_obs"]
_TARGET_UPDATES = ("hard", "soft")


def check_agent_config(agent: Any) -> None:
    """Clear errors for values that cannot train, before any simulation runs."""
    positive_ints = ["batch_size", "replay_size", "target_update_interval", "num_robots",
                     "frames_per_batch", "updates_per_batch", "frames_per_round", "eps_anneal_frames"]
    optional_ints = ["n_step", "lr_anneal_frames", "rehearsal_size"]  # absent from older agent configs
    for key in positive_ints + optional_ints:
        value = agent[key] if key in positive_ints else agent.get(key, 1)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"agent.{key}: {value!r} must be an integer >= 1")
    if not agent.hidden or any(int(h) < 1 for h in agent.hidden):
        raise ConfigError(f"agent.hidden: {list(agent.hidden)} must be a non-empty list of layer sizes >= 1")
    for key in ("eps_init", "eps_final"):
        if not 0.0 <= float(agent[key]) <= 1.0:
            raise ConfigError(f"agent.{key}: {agent[key]} must lie in [0, 1]")
    if not float(agent.lr) > 0:
        raise ConfigError(f"agent.lr: {agent.lr} must be > 0")
    lr_final = agent.get("lr_final")
    if lr_final is not None and not 0 < float(lr_final) <= float(agent.lr):
        raise ConfigError(f"agent.lr_final: {lr_final} must lie in (0, agent.lr = {agent.lr}] "
                          f"(null = a constant agent.lr)")
    if not 0.0 <= float(agent.gamma) < 1.0:
        raise ConfigError(f"agent.gamma: {agent.gamma} must lie in [0, 1)")
    if agent.frames_per_batch % agent.num_robots:
        raise ConfigError(f"agent.frames_per_batch: {agent.frames_per_batch} must be a multiple of "
                          f"agent.num_robots ({agent.num_robots})")
    if agent.activation not in _ACTIVATIONS:
        raise ConfigError(f"agent.activation: {agent.activation!r}; allowed: {sorted(_ACTIVATIONS)}")
    if agent.loss not in ("l2", "smooth_l1"):
        raise ConfigError(f"agent.loss: {agent.loss!r}; allowed: ['l2', 'smooth_l1']")
    if agent.kind != "dqn":
        raise ConfigError(f"agent.kind: {agent.kind!r}; allowed: ['dqn']")
    if int(agent.warmup_frames) < 0:
        raise ConfigError(f"agent.warmup_frames: {agent.warmup_frames} must be >= 0")
    if agent.get("target_update", "hard") not in _TARGET_UPDATES:
        raise ConfigError(f"agent.target_update: {agent.target_update!r}; allowed: {list(_TARGET_UPDATES)}")
    if not 0.0 < float(agent.get("tau", 0.005)) <= 1.0:
        raise ConfigError(f"agent.tau: {agent.tau} must lie in (0, 1]")
    for key in ("ema_decay", "advantage_learning", "rehearsal_fraction"):  # options that 0 turns off
        if not 0.0 <= float(agent.get(key, 0.0)) < 1.0:
            raise ConfigError(f"agent.{key}: {agent[key]} must lie in [0, 1) (0 = off)")
    margin = agent.get("turn_hysteresis", 0.0)
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not math.isfinite(margin) or margin < 0:
        raise ConfigError(f"agent.turn_hysteresis: {margin!r} must be a number >= 0 (Q units; 0 = plain argmax)")
    if not 0.0 <= float(agent.get("eps_spread", 0.0)):
        raise ConfigError(f"agent.eps_spread: {agent.eps_spread} must be >= 0 (0 = one ε for every robot)")


def greedy_hysteresis(margin: Any, turn_direction: np.ndarray | None) -> TurnHysteresis | None:
    """The greedy policy's TurnHysteresis for ``agent.turn_hysteresis`` (None when 0)."""
    if not float(margin or 0.0) > 0:
        return None
    if turn_direction is None:
        raise ValueError("agent.turn_hysteresis > 0 needs the robot's turn directions: build the "
                         "DQNAgent with turn_direction=RobotSpec.turn_direction")
    return TurnHysteresis(float(margin), turn_direction)


class ObservationScale(nn.Module):
    """Multiplies the SI observation stack by fixed per-feature scales (a buffer, so it is saved)."""

    def __init__(self, scale: torch.Tensor) -> None:
        super().__init__()
        self.register_buffer("scale", scale.clone().float())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.scale


def observation_scale(max_goal_distance: float, sensor_range: float, n_sensors: int) -> torch.Tensor:
    one = [1.0 / max_goal_distance, 1.0 / math.pi] + [1.0 / sensor_range] * n_sensors
    return torch.tensor(one * FRAMES)


class DuelingHead(nn.Module):
    """Q(s, a) = V(s) + A(s, a) − mean_a A(s, a) over a shared MLP trunk (Wang et al., 2016)."""

    def __init__(self, in_features: int, n_actions: int, hidden: list[int], activation: str) -> None:
        super().__init__()
        act = _ACTIVATIONS[activation]
        self.trunk = MLP(in_features=in_features, out_features=hidden[-1], num_cells=list(hidden[:-1]),
                         activation_class=act, activate_last_layer=True)
        self.value = nn.Linear(hidden[-1], 1)
        self.advantage = nn.Linear(hidden[-1], n_actions)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.trunk(x)
        advantage = self.advantage(h)
        return self.value(h) + advantage - advantage.mean(dim=-1, keepdim=True)


def build_q_network(obs_dim: int, n_actions: int, hidden: list[int], activation: str,
                    scale: torch.Tensor, dueling: bool = False) -> nn.Module:
    if dueling:
        head: nn.Module = DuelingHead(obs_dim, n_actions, list(hidden), activation)
    else:
        head = MLP(in_features=obs_dim, out_features=n_actions, num_cells=list(hidden),
                   activation_class=_ACTIVATIONS[activation])
    return nn.Sequential(ObservationScale(scale), head)


class NStepAccumulator:
    """Turns [robots, time] collector batches into n-step transitions, across batch boundaries.

    A transition from step t carries R = Σ_{k<m} γ^k r_{t+k}, the observation after step t+m−1, that
    step's done/terminated flags and ``steps_to_next_obs`` = m (TorchRL's TD(0) estimator then
    discounts the bootstrap by γ^m). m = n, or less where the episode ends within n steps. The last
    n−1 steps of a batch wait for the next batch; :meth:`flush` emits them with the steps they have
    (a shorter return, still a correct bootstrap) when a round ends.
    """

    def __init__(self, n_step: int, gamma: float) -> None:
        self.n_step, self.gamma = int(n_step), float(gamma)
        self._tail: TensorDictBase | None = None

    def __call__(self, batch: TensorDictBase) -> TensorDictBase | None:
        window = batch if self._tail is None else torch.cat([self._tail, batch], dim=-1)
        ready = window.shape[-1] - (self.n_step - 1)
        self._tail = window[..., max(ready, 0):].clone()
        return self._transitions(window, max(ready, 0)) if ready > 0 else None

    def flush(self) -> TensorDictBase | None:
        tail, self._tail = self._tail, None
        return None if tail is None or tail.shape[-1] == 0 else self._transitions(tail, tail.shape[-1])

    def _transitions(self, window: TensorDictBase, count: int) -> TensorDictBase:
        reward = window.get(("next", "reward"))  # [N, L, 1]
        done = window.get(("next", "done"))
        length = window.shape[-1]
        total = torch.zeros_like(reward[:, :count])
        steps = torch.zeros_like(total, dtype=torch.int64)
        alive = torch.ones_like(total, dtype=torch.bool)
        for k in range(self.n_step):
            idx = torch.arange(count) + k
            valid = idx < length  # flush: fewer steps are left
            idx = idx.clamp_max(length - 1)
            take = alive & valid.view(1, -1, 1)
            total = total + take * (self.gamma ** k) * reward[:, idx]
            steps = steps + take
            alive = take & ~done[:, idx]
        last = (torch.arange(count).view(1, -1, 1) + steps - 1).squeeze(-1)  # [N, count]
        head = window[:, :count]
        nxt = window.get("next")
        gathered = nxt.select(STACK_KEY, "done", "terminated").apply(
            lambda x: torch.gather(x, 1, last.view(*last.shape, *([1] * (x.ndim - 2))).expand(-1, -1, *x.shape[2:])),
            batch_size=last.shape)
        out = head.select(STACK_KEY, "action")
        out.set("next", gathered)
        out.set(("next", "reward"), total)
        out.set("steps_to_next_obs", steps)
        return out


@dataclass
class Counters:
    frames: int = 0  # env frames collected over the whole run
    updates: int = 0  # optimizer steps
    episodes: int = 0  # finished training episodes

    def to_dict(self) -> dict[str, int]:
        return {"frames": self.frames, "updates": self.updates, "episodes": self.episodes}


@dataclass
class UpdateStats:
    losses: list[float] = field(default_factory=list)


class DQNAgent:
    """Network, target, optimizer, exploration and replay; one object the curriculum keeps."""

    def __init__(self, agent_cfg: Any, obs_dim: int, n_actions: int, scale: torch.Tensor,
                 device: str = "cpu", turn_direction: Any = None) -> None:
        check_agent_config(agent_cfg)
        self.cfg = agent_cfg
        self.obs_dim, self.n_actions = obs_dim, n_actions
        # RobotSpec.turn_direction, for agent.turn_hysteresis; saved in checkpoints so that a loaded
        # one plays as its run validated without knowing the robot
        self.turn_direction = None if turn_direction is None else [int(d) for d in turn_direction]
        self.device = torch.device(device)
        self.q_network = build_q_network(obs_dim, n_actions, list(agent_cfg.hidden), agent_cfg.activation,
                                         scale, dueling=bool(agent_cfg.get("dueling", False))).to(self.device)
        spec = Categorical(n_actions, device=self.device)
        self.actor = QValueActor(self.q_network, in_keys=[STACK_KEY], spec=spec)
        self.exploration = SpreadEGreedyModule(spec, eps_init=float(agent_cfg.eps_init),
                                               eps_end=float(agent_cfg.eps_final),
                                               annealing_num_steps=int(agent_cfg.eps_anneal_frames),
                                               spread=float(agent_cfg.get("eps_spread", 0.0)),
                                               robots=int(agent_cfg.num_robots))
        self.policy = TensorDictSequential(self.actor, self.exploration)
        self.loss = DQNLoss(self.actor, loss_function=agent_cfg.loss, delay_value=True,
                            double_dqn=bool(agent_cfg.double_dqn))
        self.loss.make_value_estimator(gamma=float(agent_cfg.gamma))
        if agent_cfg.get("target_update", "hard") == "soft":
            self.target_updater = SoftUpdate(self.loss, tau=float(agent_cfg.tau))
        else:
            self.target_updater = HardUpdate(self.loss, value_network_update_interval=int(agent_cfg.target_update_interval))
        self.n_step = NStepAccumulator(int(agent_cfg.get("n_step", 1)), float(agent_cfg.gamma))
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=float(agent_cfg.lr))
        # The network validation plays: the online one, or an exponential moving average of it
        # (agent.ema_decay), which smooths the round-to-round swings of the greedy policy.
        self.ema_decay = float(agent_cfg.get("ema_decay", 0.0))
        self.ema_network: nn.Module | None = None
        if self.ema_decay > 0.0:
            self.ema_network = copy.deepcopy(self.q_network).requires_grad_(False)
        self.replay = self._new_replay()
        self.rehearsal = RehearsalArchive(int(agent_cfg.get("rehearsal_size", 100_000)))
        self.counters = Counters()

    def _new_replay(self) -> TensorDictReplayBuffer:
        # no batch size of its own: sample() asks for batch_size less the rehearsal share
        return TensorDictReplayBuffer(storage=LazyTensorStorage(int(self.cfg.replay_size), device=self.device))

    # ------------------------------------------------------------------ exploration
    @property
    def epsilon(self) -> float:
        return float(self.exploration.eps)

    def restart_exploration(self) -> None:
        """ε back to ε_init and annealing starts over (e.g. on a new training layout)."""
        self.exploration.eps.copy_(torch.tensor(float(self.cfg.eps_init)))

    def clear_replay(self) -> None:
        self.replay = self._new_replay()

    # ------------------------------------------------------------------ learning
    def observe(self, batch: TensorDictBase) -> None:
        """Store a [robots, time] collector batch as flat transitions with scaled rewards.

        With ``agent.n_step`` > 1 the transitions are n-step ones (:class:`NStepAccumulator`); call
        :meth:`end_of_data` when the data stream stops (a round ends) to store the waiting steps.
        """
        data = batch.select(*_REPLAY_KEYS)
        data.set(("next", "reward"), data.get(("next", "reward")) * float(self.cfg.reward_scale))
        self.exploration.step(data.numel())
        self.counters.frames += data.numel()
        if self.n_step.n_step > 1:
            self._store(self.n_step(data))
        else:
            self._store(data)

    def end_of_data(self) -> None:
        """The collector stopped: store the n-step transitions still waiting for later steps."""
        self._store(self.n_step.flush())

    def _store(self, data: TensorDictBase | None) -> None:
        if data is not None and data.numel():
            self.replay.extend(data.reshape(-1))

    def ready(self) -> bool:
        return len(self.replay) >= max(int(self.cfg.warmup_frames), int(self.cfg.batch_size))

    def action_gap_correction(self, sample: TensorDictBase) -> TensorDictBase:
        """Advantage learning (Bellemare et al. 2016, "Increasing the action gap"): the target
        becomes ``R + γ^m Q'(s', a*) − α (max_b Q'(s, b) − Q'(s, a))`` with the target network Q'.

        At 0.1 s per step one action's effect on the return is a few hundredths of a Q value
        (measured: FF over TR by 0.01–0.08 at Q ≈ 1–3), so approximation noise flips the greedy
        action and validation swings; the extra term widens the gaps between actions to about
        1/(1 − α) times theirs while leaving the greedy action's value alone. Folded into the reward
        so TorchRL's loss and value estimator are used unchanged.
        """
        alpha = float(self.cfg.get("advantage_learning", 0.0))
        if alpha <= 0.0:
            return sample
        with torch.no_grad(), self.loss.target_value_network_params.to_module(
                self.loss.value_network, preserve_module_state=False):
            q = self.loss.value_network(sample.select(STACK_KEY).clone(False)).get("action_value")
        action = sample.get("action").long()
        q_taken = q.gather(-1, action.unsqueeze(-1))
        gap = q.max(-1, keepdim=True).values - q_taken
        out = sample.clone(False)
        reward = out.get(("next", "reward"))
        out.set(("next", "reward"), reward - alpha * gap.reshape(reward.shape))
        return out

    def archive_layout(self, layout_name: str, generator: torch.Generator | None = None) -> None:
        """The training layout is changing: keep a random share of the replay as ``layout_name``'s
        rehearsal chunk (only with agent.rehearsal_fraction > 0)."""
        if float(self.cfg.get("rehearsal_fraction", 0.0)) > 0.0 and len(self.replay):
            stored = self.replay[torch.arange(len(self.replay))].select(*_TRANSITION_KEYS, strict=False)
            self.rehearsal.add(layout_name, stored, generator=generator)
            log.info("rehearsal archive: %s", ", ".join(f"{n} {c}" for n, c in self.rehearsal.counts().items()))

    def sample(self) -> TensorDictBase:
        """One training batch: agent.batch_size transitions, agent.rehearsal_fraction of them (rounded)
        from the rehearsal archive once it holds any, the rest from the replay."""
        batch = int(self.cfg.batch_size)
        n_old = int(round(float(self.cfg.get("rehearsal_fraction", 0.0)) * batch)) if len(self.rehearsal) else 0
        if n_old == 0:
            return self.replay.sample(batch_size=batch)
        recent = self.replay.sample(batch_size=batch - n_old).select(*_TRANSITION_KEYS, strict=False)
        return torch.cat([recent, self.rehearsal.sample(n_old)], dim=0)

    @property
    def learning_rate(self) -> float:
        """agent.lr, falling linearly to agent.lr_final over agent.lr_anneal_frames env frames."""
        lr, final = float(self.cfg.lr), self.cfg.get("lr_final")
        if final is None:
            return lr
        progress = min(1.0, self.counters.frames / int(self.cfg.lr_anneal_frames))
        return lr + (float(final) - lr) * progress

    def td_loss(self, sample: TensorDictBase) -> torch.Tensor:
        """The loss of :meth:`reference_loss`, computed on plain tensors in three network calls.

        Why: updates take ~90 % of a training round, and at this network size TorchRL's DQNLoss
        spends 8 % (2 torch threads) to 19 % (1 thread) of an update in tensordict bookkeeping and
        parameter swaps (benchmarks/bench_train.py). Same targets: R − α(max_b Q'(s,b) − Q'(s,a)) +
        γ^m (1 − terminated) Q'(s', a*), a* = argmax Q(s') for double DQN, else argmax Q'(s');
        tests/test_dqn_options.py checks loss and gradients against DQNLoss.
        """
        obs = sample.get(STACK_KEY)
        next_obs = sample.get(("next", STACK_KEY))
        action = sample.get("action").long().reshape(-1, 1)
        reward = sample.get(("next", "reward")).reshape(-1)
        not_terminated = (~sample.get(("next", "terminated")).reshape(-1)).to(reward.dtype)
        steps = sample.get("steps_to_next_obs", None)
        discount = torch.full_like(reward, float(self.cfg.gamma))
        if steps is not None:
            discount = discount ** steps.reshape(-1).to(reward.dtype)
        alpha = float(self.cfg.get("advantage_learning", 0.0))
        n = obs.shape[0]
        with torch.no_grad():
            with self.loss.target_value_network_params.to_module(self.loss.value_network,
                                                                 preserve_module_state=False):
                target_q = self.q_network(torch.cat([next_obs, obs]) if alpha > 0.0 else next_obs)
            next_target_q = target_q[:n]
            if self.cfg.double_dqn:
                next_action = self.q_network(next_obs).argmax(-1, keepdim=True)
                next_value = next_target_q.gather(-1, next_action).squeeze(-1)
            else:
                next_value = next_target_q.max(-1).values
            if alpha > 0.0:
                start_target_q = target_q[n:]
                reward = reward - alpha * (start_target_q.max(-1).values
                                           - start_target_q.gather(-1, action).squeeze(-1))
            target = reward + discount * not_terminated * next_value
        predicted = self.q_network(obs).gather(-1, action).squeeze(-1)
        if self.cfg.loss == "smooth_l1":
            return torch.nn.functional.smooth_l1_loss(predicted, target)
        return torch.nn.functional.mse_loss(predicted, target)

    def reference_loss(self, sample: TensorDictBase) -> torch.Tensor:
        """TorchRL's DQNLoss on the advantage-corrected sample: the definition :meth:`td_loss`
        is tested against."""
        return self.loss(self.action_gap_correction(sample))["loss"]

    def update(self, steps: int) -> list[float]:
        losses = []
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate
        for _ in range(steps):
            loss = self.td_loss(self.sample())
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            if float(self.cfg.grad_clip) > 0:
                torch.nn.utils.clip_grad_norm_(self.loss.parameters(), float(self.cfg.grad_clip))
            self.optimizer.step()
            self._update_ema()
            self.target_updater.step()
            self.counters.updates += 1
            losses.append(float(loss.detach()))
        return losses

    @torch.no_grad()
    def _update_ema(self) -> None:
        if self.ema_network is None:
            return
        ema = list(self.ema_network.parameters())
        online = [p.detach() for p in self.q_network.parameters()]
        torch._foreach_lerp_(ema, online, 1.0 - self.ema_decay)

    # ------------------------------------------------------------------ acting
    @property
    def scored_network(self) -> nn.Module:
        """What validation and checkpoints' greedy policies play (the EMA when agent.ema_decay > 0)."""
        return self.q_network if self.ema_network is None else self.ema_network

    def greedy(self) -> "GreedyPolicy":
        """The validation policy (with agent.turn_hysteresis, stateful)."""
        return GreedyPolicy(self.scored_network, self.device,
                            hysteresis=greedy_hysteresis(self.cfg.get("turn_hysteresis", 0.0), self.turn_direction))

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, Any]:
        return {
            "format": CHECKPOINT_FORMAT,
            "obs_dim": self.obs_dim,
            "n_actions": self.n_actions,
            "turn_direction": self.turn_direction,  # None: the agent was built without the robot's
            "agent_cfg": OmegaConf.to_container(self.cfg, resolve=True) if isinstance(self.cfg, DictConfig) else dict(self.cfg),
            "q_network": self.q_network.state_dict(),
            # what a checkpoint's greedy policy plays; the online network unless agent.ema_decay > 0
            "greedy_network": self.scored_network.state_dict(),
            "loss": self.loss.state_dict(),  # online and target parameters
            "optimizer": self.optimizer.state_dict(),
            "target_updater_counter": int(getattr(self.target_updater, "counter", 0)),
            "epsilon": self.epsilon,
            "counters": self.counters.to_dict(),
            "torch_rng": torch.get_rng_state(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        check_compatible(state, self.obs_dim, self.n_actions, source="checkpoint")
        self.q_network.load_state_dict(state["q_network"])
        if self.ema_network is not None:
            self.ema_network.load_state_dict(state.get("greedy_network", state["q_network"]))
        self.loss.load_state_dict(state["loss"])
        self.optimizer.load_state_dict(state["optimizer"])
        if hasattr(self.target_updater, "counter"):
            self.target_updater.counter = int(state.get("target_updater_counter", 0))
        self.exploration.eps.copy_(torch.tensor(float(state["epsilon"])))
        self.counters = Counters(**state["counters"])
        torch.set_rng_state(state["torch_rng"])

    def save(self, path: str, include_replay: bool = False) -> None:
        from pathlib import Path

        path_ = Path(path)
        path_.parent.mkdir(parents=True, exist_ok=True)
        tmp = path_.with_suffix(path_.suffix + ".tmp")
        torch.save(self.state_dict(), tmp)
        tmp.replace(path_)
        if include_replay:
            self.replay.dumps(str(path_.with_suffix(".replay")))

    def load_replay(self, directory: str) -> None:
        self.replay.loads(directory)


class SpreadEGreedyModule(EGreedyModule):
    """ε-greedy with one ε per robot, Ape-X style (Horgan et al. 2018): robot i of N explores with
    ``ε^(1 + spread·i/(N − 1))`` where ε is the annealed schedule; spread 0 = every robot at ε.

    Why: at one shared ε 0.1 a random action comes every 10 steps, so the greedy policy's loops
    (turning left and right in front of an obstacle, the commonest validation failure) rarely last
    the 150 steps that end an episode as immobile, and training never pays for them. With a spread
    some robots act all but greedily, and their loops are punished where validation would fail.
    (Measured: the loops went but collisions came; off by default, docs/results.md.)
    Batches of another size than N robots (none in fbcl) use the shared ε.
    """

    def __init__(self, spec: Categorical, *, eps_init: float, eps_end: float, annealing_num_steps: int,
                 spread: float = 0.0, robots: int = 1) -> None:
        super().__init__(spec, eps_init=eps_init, eps_end=eps_end, annealing_num_steps=annealing_num_steps)
        self.spread = float(spread)
        self.register_buffer("exponents", 1.0 + self.spread * torch.linspace(0.0, 1.0, max(int(robots), 1)))

    def robot_epsilons(self) -> torch.Tensor:
        return self.eps.clamp_min(0.0) ** self.exponents

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.spread == 0.0 or tensordict.batch_dims != 1 or tensordict.shape[0] != self.exponents.numel() \
                or exploration_type() not in (ExplorationType.RANDOM, None):
            return super().forward(tensordict)
        action = tensordict.get(self.action_key)
        explore = torch.rand(tensordict.shape, device=action.device) < self.robot_epsilons().to(action.device)
        spec = self.spec[self.action_key] if isinstance(self.spec, Composite) else self.spec
        random_action = spec.rand(tensordict.shape).to(action.device)
        tensordict.set(self.action_key, torch.where(expand_as_right(explore, action), random_action, action))
        return tensordict


class RehearsalArchive:
    """Transitions kept from earlier training layouts, an equal share of ``capacity`` each.

    With k layouts archived each keeps ``capacity // k`` transitions: a new layout's chunk is a
    uniform sample of the replay when training leaves it, and the older chunks shrink to make room
    (each already a uniform sample, so keeping its first items keeps it uniform). Sampling draws
    uniformly over all archived transitions, so every earlier layout stays in every batch however
    long the curriculum retrains in the newest.
    """

    def __init__(self, capacity: int) -> None:
        self.capacity = int(capacity)
        self.chunks: dict[str, TensorDictBase] = {}
        self._all: TensorDictBase | None = None

    def __len__(self) -> int:
        return 0 if self._all is None else int(self._all.shape[0])

    def counts(self) -> dict[str, int]:
        return {name: int(chunk.shape[0]) for name, chunk in self.chunks.items()}

    def add(self, name: str, data: TensorDictBase, generator: torch.Generator | None = None) -> None:
        chunks = {k: v for k, v in self.chunks.items() if k != name}  # a layout left twice: its latest data
        share = max(1, self.capacity // (len(chunks) + 1))
        chunks = {k: v[:share] for k, v in chunks.items()}
        order = torch.randperm(int(data.shape[0]), generator=generator)[:share]
        chunks[name] = data[order].clone()
        self.chunks = chunks
        self._all = torch.cat(list(chunks.values()), dim=0)

    def sample(self, n: int) -> TensorDictBase:
        return self._all[torch.randint(len(self), (n,))]

    def state_dict(self) -> dict[str, Any]:
        return {"names": list(self.chunks), "sizes": [int(c.shape[0]) for c in self.chunks.values()],
                "chunks": [chunk.to_dict() for chunk in self.chunks.values()]}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.chunks = {name: TensorDict(chunk, batch_size=[size])
                       for name, size, chunk in zip(state["names"], state["sizes"], state["chunks"])}
        self._all = torch.cat(list(self.chunks.values()), dim=0) if self.chunks else None


CHECKPOINT_FORMAT = "fbcl-dqn-1"


def check_compatible(state: dict[str, Any], obs_dim: int, n_actions: int, source: str) -> None:
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise ConfigError(f"{source}: not an fbcl DQN checkpoint (format {state.get('format') if isinstance(state, dict) else None!r}, "
                          f"expected {CHECKPOINT_FORMAT!r})")
    if int(state["obs_dim"]) != obs_dim or int(state["n_actions"]) != n_actions:
        raise ConfigError(f"{source}: the checkpoint's network takes {state['obs_dim']} observations and "
                          f"gives {state['n_actions']} actions, but this robot has {obs_dim} and {n_actions}")


class GreedyPolicy:
    """argmax_a Q(s, a) on numpy observation stacks: what validation plays. With ``hysteresis``
    (``agent.turn_hysteresis`` > 0) it is stateful: see ``fbcl.agents.policy.TurnHysteresis``."""

    name = "dqn"

    def __init__(self, q_network: nn.Module, device: torch.device | str = "cpu",
                 hysteresis: TurnHysteresis | None = None) -> None:
        self.q_network = q_network
        self.device = torch.device(device)
        self.hysteresis = hysteresis
        self.stateful = hysteresis is not None

    def reset(self, num_robots: int) -> None:
        if self.hysteresis is not None:
            self.hysteresis.reset(num_robots)

    @torch.no_grad()
    def act(self, observation_stack: np.ndarray, robots: np.ndarray | None = None) -> np.ndarray:
        """Actions for a batch of stacks; ``robots`` (their robot indices) lets hysteresis remember
        each robot's last action. Without it every row is a fresh decision (plain argmax)."""
        x = torch.as_tensor(np.asarray(observation_stack, dtype=np.float32), device=self.device)
        q = self.q_network(x)
        if self.hysteresis is None or robots is None:
            return q.argmax(dim=-1).cpu().numpy().astype(np.int64)
        return self.hysteresis.choose(q.cpu().numpy(), np.asarray(robots))
