"""``DQNAgent``: the network, its target, the optimizer, ε-greedy exploration and the replay, as one
object the curriculum keeps from round to round and layout to layout.

Built from TorchRL's parts: ``QValueActor`` over the Q-network (:mod:`.modules`),
``EGreedyModule`` for exploration, :class:`~.objectives.FusedDQNLoss` (a ``DQNLoss``) with
``HardUpdate`` for the target, a ``TensorDictReplayBuffer`` fed n-step transitions (:mod:`.data`).
Options and what each measured: conf/agent/dqn.yaml and docs/results.md.
"""

from __future__ import annotations

import copy
import dataclasses
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictSequential
from torch import nn
from torchrl.data import Categorical, RandomSampler
from torchrl.modules import EGreedyModule, QValueActor
from torchrl.objectives import HardUpdate

from fbcl.agents.dqn.checkpoint import CHECKPOINT_FORMAT, check_compatible
from fbcl.agents.dqn.data import TRANSITION_KEYS, NStepAccumulator, new_replay
from fbcl.agents.dqn.modules import GreedyPolicy, build_q_network, observation_scale
from fbcl.agents.dqn.objectives import FusedDQNLoss
from fbcl.config.agent import AgentConfig, check_agent_config
from fbcl.envs import STACK_KEY
from fbcl.envs.memory import MEMORY_FEATURES, ProgressMemorySpec
from fbcl.world.robot import RobotSpec

log = logging.getLogger(__name__)


@dataclass
class Counters:
    frames: int = 0  # env frames collected over the whole run
    updates: int = 0  # optimizer steps
    episodes: int = 0  # finished training episodes

    def to_dict(self) -> dict[str, int]:
        return dataclasses.asdict(self)


class DQNAgent:
    """Network, target, optimizer, exploration and replay; one object the curriculum keeps.

    ``cfg`` is checked (:func:`fbcl.config.agent.check_agent_config`) before anything is built.
    """

    def __init__(
        self,
        cfg: AgentConfig,
        obs_dim: int,
        n_actions: int,
        scale: torch.Tensor,
        device: str = "cpu",
        turn_direction: np.ndarray | None = None,
        memory: ProgressMemorySpec | None = None,
    ) -> None:
        check_agent_config(cfg)
        self.cfg = cfg
        self.obs_dim, self.n_actions = obs_dim, n_actions
        if bool(cfg.progress_memory) != (memory is not None):
            raise ValueError(
                f"DQNAgent: agent.progress_memory={cfg.progress_memory} needs a memory spec exactly when true "
                f"(got {memory!r}; fbcl.envs.memory.memory_spec)"
            )
        # the progress memory's values follow the stack in every input (fbcl.envs.memory)
        self.memory = memory
        stacked = obs_dim - (MEMORY_FEATURES if memory is not None else 0)
        if stacked <= 0 or stacked % cfg.frame_stack:
            raise ValueError(
                f"DQNAgent: obs_dim {obs_dim} is not agent.frame_stack ({cfg.frame_stack}) states"
                + (f" and {MEMORY_FEATURES} memory values" if memory is not None else "")
            )
        # which way each action turns (RobotSpec.turn_direction): the turn hysteresis of greedy play
        # needs it, and checkpoints carry it so that a saved network plays as it was validated
        self.turn_direction = None if turn_direction is None else np.asarray(turn_direction, dtype=np.int64)
        if self.turn_direction is not None and self.turn_direction.shape != (n_actions,):
            raise ValueError(
                f"DQNAgent: turn_direction has shape {self.turn_direction.shape}, not one per action ({n_actions})"
            )
        self.device = torch.device(device)
        self.q_network = build_q_network(obs_dim, n_actions, list(cfg.hidden), cfg.activation, scale).to(self.device)
        spec = Categorical(n_actions, device=self.device)
        self.actor = QValueActor(self.q_network, in_keys=[STACK_KEY], spec=spec)
        self.exploration = EGreedyModule(
            spec, eps_init=cfg.eps_init, eps_end=cfg.eps_final, annealing_num_steps=cfg.eps_anneal_frames
        )
        self.policy = TensorDictSequential(self.actor, self.exploration)  # what the collector plays
        self.loss = FusedDQNLoss(
            self.actor,
            loss_function=cfg.loss,
            double_dqn=cfg.double_dqn,
            gamma=cfg.gamma,
            advantage_learning=cfg.advantage_learning,
        )
        self.target_updater = HardUpdate(self.loss, value_network_update_interval=cfg.target_update_interval)
        self.n_step = NStepAccumulator(cfg.n_step, cfg.gamma)
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=cfg.lr)
        # The network validation plays: the online one, or an exponential moving average of it
        # (agent.ema_decay > 0; conf/experiment/ablation/ema.yaml).
        self.ema_network: nn.Module | None = None
        if cfg.ema_decay > 0.0:
            self.ema_network = copy.deepcopy(self.q_network).requires_grad_(False)
        self.replay = new_replay(cfg.replay_size, self.device)
        self.counters = Counters()

    @classmethod
    def for_robot(
        cls,
        cfg: AgentConfig,
        robot: RobotSpec,
        max_goal_distance: float,
        device: str = "cpu",
        memory: ProgressMemorySpec | None = None,
    ) -> DQNAgent:
        """An agent for ``robot``: inputs of agent.frame_stack states, scaled by the arena's
        largest goal distance (m) and the sensor range, and the robot's turn directions; then the
        progress memory's values when ``memory`` is given (agent.progress_memory)."""
        frames = cfg.frame_stack
        extra = MEMORY_FEATURES if memory is not None else 0
        scale = observation_scale(max_goal_distance, robot.sensor_range, robot.n_sensors, frames, memory=extra)
        return cls(
            cfg,
            obs_dim=frames * robot.state_dim + extra,
            n_actions=robot.n_actions,
            scale=scale,
            device=device,
            turn_direction=robot.turn_direction,
            memory=memory,
        )

    # ------------------------------------------------------------------ exploration
    @property
    def epsilon(self) -> float:
        return float(self.exploration.eps)

    def restart_exploration(self) -> None:
        """ε back to ε_init and annealing starts over (e.g. on a new training layout)."""
        self.exploration.eps.copy_(torch.tensor(float(self.cfg.eps_init)))

    def clear_replay(self) -> None:
        self.replay = new_replay(self.cfg.replay_size, self.device)

    # ------------------------------------------------------------------ learning
    def observe(self, batch: TensorDictBase) -> None:
        """Store a [robots, time] collector batch as flat transitions with scaled rewards.

        With ``agent.n_step`` > 1 the transitions are n-step ones (:class:`NStepAccumulator`); call
        :meth:`end_of_data` when the data stream stops (a round ends) to store the waiting steps.
        """
        data = batch.select(*TRANSITION_KEYS)
        data.set(("next", "reward"), data.get(("next", "reward")) * float(self.cfg.reward_scale))
        self.exploration.step(data.numel())
        self.counters.frames += data.numel()
        self._store(self.n_step(data))

    def end_of_data(self) -> None:
        """The collector stopped: store the n-step transitions still waiting for later steps."""
        self._store(self.n_step.flush())

    def _store(self, data: TensorDictBase | None) -> None:
        if data is not None and data.numel():
            self.replay.extend(data.reshape(-1))

    def ready(self) -> bool:
        return len(self.replay) >= max(self.cfg.warmup_frames, self.cfg.batch_size)

    @property
    def learning_rate(self) -> float:
        """agent.lr, falling linearly to agent.lr_final over agent.lr_anneal_frames env frames."""
        lr, final = float(self.cfg.lr), self.cfg.lr_final
        if final is None:
            return lr
        progress = min(1.0, self.counters.frames / int(self.cfg.lr_anneal_frames))
        return lr + (float(final) - lr) * progress

    def update(self, steps: int) -> list[float]:
        """``steps`` gradient steps on batches of agent.batch_size replayed transitions; their losses.

        Bit for bit what ``loss(replay.sample(batch_size))``, ``optimizer.zero_grad(set_to_none=True)``
        and ``clip_grad_norm_(loss.parameters())`` compute, with less bookkeeping: the batch is drawn
        by the replay's own sampler (the same random indices) and gathered from its storage straight
        into the loss's tensors (``FusedDQNLoss.loss_of_rows``), and the parameters are the
        optimizer's, listed once (benchmarks/bench_update.py). The replay's sample counters, which
        nothing reads, stay at 0. A replay with transforms or another sampler samples as usual.
        """
        losses = []
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate
        params = [p for group in self.optimizer.param_groups for p in group["params"]]
        grad_clip = float(self.cfg.grad_clip)
        replay, batch_size = self.replay, int(self.cfg.batch_size)
        direct = type(replay.sampler) is RandomSampler and not len(replay.transform)
        for _ in range(steps):
            if direct:
                index, _ = replay.sampler.sample(replay.storage, batch_size)
                loss = self.loss.loss_of_rows(replay.storage.get(slice(None)), index)
            else:
                loss = self.loss(replay.sample(batch_size=batch_size))["loss"]
            for p in params:
                p.grad = None
            loss.backward()
            if grad_clip > 0:
                torch.nn.utils.clip_grad_norm_(params, grad_clip)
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
        ema: list[torch.Tensor] = list(self.ema_network.parameters())
        online = [p.detach() for p in self.q_network.parameters()]
        torch._foreach_lerp_(ema, online, 1.0 - float(self.cfg.ema_decay))

    # ------------------------------------------------------------------ acting
    @property
    def scored_network(self) -> nn.Module:
        """What validation and checkpoints' greedy policies play (the EMA when agent.ema_decay > 0)."""
        return self.q_network if self.ema_network is None else self.ema_network

    def greedy(self, turn_direction: np.ndarray | None = None) -> GreedyPolicy:
        """What validation plays; ``turn_direction`` (``RobotSpec.turn_direction``, default the
        agent's own) is needed when agent.turn_hysteresis > 0."""
        directions = self.turn_direction if turn_direction is None else turn_direction
        return GreedyPolicy(
            self.scored_network,
            self.device,
            self.cfg.turn_hysteresis,
            turn_direction=directions,
            frames=self.cfg.frame_stack,
            memory=self.memory,
        )

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, Any]:
        """The whole learner (fbcl.agents.dqn.checkpoint reads the greedy part of it)."""
        return {
            "format": CHECKPOINT_FORMAT,
            "obs_dim": self.obs_dim,
            "n_actions": self.n_actions,
            "agent_cfg": dataclasses.asdict(self.cfg),
            "turn_direction": None if self.turn_direction is None else self.turn_direction.tolist(),
            "progress_memory": None if self.memory is None else self.memory.to_dict(),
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
            self.ema_network.load_state_dict(state["greedy_network"])
        self.loss.load_state_dict(state["loss"])
        self.optimizer.load_state_dict(state["optimizer"])
        if hasattr(self.target_updater, "counter"):
            self.target_updater.counter = int(state["target_updater_counter"])
        self.exploration.eps.copy_(torch.tensor(float(state["epsilon"])))
        self.counters = Counters(**state["counters"])
        torch.set_rng_state(state["torch_rng"])

    def save(self, path: str | Path) -> None:
        """Write :meth:`state_dict` atomically (a temporary file, then a rename)."""
        path_ = Path(path)
        path_.parent.mkdir(parents=True, exist_ok=True)
        tmp = path_.with_suffix(path_.suffix + ".tmp")
        torch.save(self.state_dict(), tmp)
        tmp.replace(path_)

    def load_replay(self, directory: str | Path) -> None:
        self.replay.loads(str(directory))
