"""The DQN's networks (TorchRL's "modules" role): the Q-network with its input normalization, and
the greedy policy validation plays.

The env emits SI units; the network's first layer normalizes them (distance by the arena
diagonal, bearing by π, IR readings by their range), so a checkpoint carries its normalization.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn
from torchrl.modules import MLP

from fbcl.envs.memory import ProgressMemorySpec, ProgressTracker
from fbcl.world.robot import STACK_FRAMES

ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU}


class ObservationScale(nn.Module):
    """Multiplies the SI observation stack by fixed per-feature scales (a buffer, so it is saved)."""

    scale: torch.Tensor  # the buffer registered in __init__

    def __init__(self, scale: torch.Tensor) -> None:
        super().__init__()
        self.register_buffer("scale", scale.clone().float())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.scale


def observation_scale(
    max_goal_distance: float, sensor_range: float, n_sensors: int, frames: int = STACK_FRAMES, memory: int = 0
) -> torch.Tensor:
    """Per-feature scales of a stack of ``frames`` states [d, θ, ps0..ps7] (agent.frame_stack),
    then ``memory`` values of the progress memory, which are scaled already (fbcl.envs.memory)."""
    one = [1.0 / max_goal_distance, 1.0 / math.pi] + [1.0 / sensor_range] * n_sensors
    return torch.tensor(one * int(frames) + [1.0] * int(memory))


def build_q_network(obs_dim: int, n_actions: int, hidden: list[int], activation: str, scale: torch.Tensor) -> nn.Module:
    """ObservationScale, then an MLP with ``hidden`` units per layer and one output per action."""
    head = MLP(
        in_features=obs_dim, out_features=n_actions, num_cells=list(hidden), activation_class=ACTIVATIONS[activation]
    )
    return nn.Sequential(ObservationScale(scale), head)


class GreedyPolicy:
    """argmax_a Q(s, a) on numpy observation stacks: what validation plays (fbcl.agents.Policy).

    With ``turn_hysteresis`` > 0 (Q units, ``agent.turn_hysteresis``) it is stateful
    (``stateful``, ``reset``, ``act(stack, robots)``): a robot whose last action turned one way keeps
    that action while the best action turns the other way and the kept one's Q is within the margin
    of the best's. ``turn_direction`` (``RobotSpec.turn_direction``) says which way each action turns.
    With a ``memory`` (``agent.progress_memory``) it is stateful too: each robot's progress memory,
    kept from the goal distances of the stacks it is shown, follows its stack into the network, as
    the training env's ``ProgressMemory`` transform appends it. ``last_input`` is the network's
    input of the latest ``act``.
    """

    name = "dqn"

    def __init__(
        self,
        q_network: nn.Module,
        device: torch.device | str = "cpu",
        turn_hysteresis: float = 0.0,
        turn_direction: np.ndarray | None = None,
        frames: int = STACK_FRAMES,
        memory: ProgressMemorySpec | None = None,
    ) -> None:
        self.q_network = q_network
        self.frames = int(frames)  # states per input stack (agent.frame_stack); runners build stacks of this
        self.device = torch.device(device)
        self.turn_hysteresis = float(turn_hysteresis)
        self.memory = memory
        self.stateful = self.turn_hysteresis > 0.0 or memory is not None
        if self.turn_hysteresis > 0.0 and turn_direction is None:
            raise ValueError("GreedyPolicy: turn_hysteresis > 0 needs turn_direction (RobotSpec.turn_direction)")
        self.turn_direction = None if turn_direction is None else np.asarray(turn_direction, dtype=np.int64)
        self._last = np.full(0, -1, dtype=np.int64)  # per robot: its last action, -1 before its first
        self._tracker: ProgressTracker | None = None
        self._started = np.zeros(0, dtype=bool)  # per robot: shown its first stack since reset
        self.last_input: np.ndarray | None = None

    def reset(self, num_robots: int) -> None:
        """Forget every robot's last action and progress (before a batch of new episodes)."""
        self._last = np.full(int(num_robots), -1, dtype=np.int64)
        if self.memory is not None:
            self._tracker = ProgressTracker(self.memory, int(num_robots))
            self._started = np.zeros(int(num_robots), dtype=bool)

    def _with_memory(self, stacks: np.ndarray, robots: np.ndarray | None) -> np.ndarray:
        """The stacks with each robot's progress memory appended, after one step of it (the first
        stack a robot is shown after ``reset`` starts its episode)."""
        if self.memory is None:
            return stacks
        if robots is None or self._tracker is None:
            raise ValueError(
                "GreedyPolicy: a network with a progress memory (agent.progress_memory) needs reset(num_robots) "
                "and the robots' indices in act(stacks, robots)"
            )
        robots = np.asarray(robots, dtype=np.int64)
        distance = stacks[:, stacks.shape[1] - stacks.shape[1] // self.frames]  # d of the newest state
        new = ~self._started[robots]
        self._tracker.reset(robots[new], distance[new])
        self._tracker.update(robots[~new], distance[~new])
        self._started[robots] = True
        return np.concatenate([stacks, self._tracker.features(robots)], axis=1)

    @torch.no_grad()
    def act(self, observation_stack: np.ndarray, robots: np.ndarray | None = None) -> np.ndarray:
        """Actions for a batch of stacks; ``robots`` (their indices since ``reset``) lets the
        hysteresis remember each robot's last action. Without them it is a plain argmax."""
        stacks = np.asarray(observation_stack, dtype=np.float32)
        self.last_input = self._with_memory(stacks, robots)
        x = torch.as_tensor(self.last_input, device=self.device)
        q = self.q_network(x)
        best = q.argmax(dim=-1).cpu().numpy().astype(np.int64)
        if self.turn_hysteresis <= 0.0 or robots is None:
            return best
        assert self.turn_direction is not None  # checked in __init__
        q_np = q.cpu().numpy()
        last = self._last[robots]
        rows = np.arange(len(best))
        last_turn = self.turn_direction[np.maximum(last, 0)]
        reverses = (last >= 0) & (last_turn != 0) & (self.turn_direction[best] == -last_turn)
        near_tie = q_np[rows, np.maximum(last, 0)] >= q_np[rows, best] - self.turn_hysteresis
        actions = np.where(reverses & near_tie, last, best)
        self._last[robots] = actions
        return actions
