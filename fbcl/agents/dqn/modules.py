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


def observation_scale(max_goal_distance: float, sensor_range: float, n_sensors: int) -> torch.Tensor:
    """Per-feature scales of a stack of STACK_FRAMES states [d, θ, ps0..ps7]."""
    one = [1.0 / max_goal_distance, 1.0 / math.pi] + [1.0 / sensor_range] * n_sensors
    return torch.tensor(one * STACK_FRAMES)


def build_q_network(obs_dim: int, n_actions: int, hidden: list[int], activation: str, scale: torch.Tensor) -> nn.Module:
    """ObservationScale, then an MLP with ``hidden`` units per layer and one output per action."""
    head = MLP(
        in_features=obs_dim, out_features=n_actions, num_cells=list(hidden), activation_class=ACTIVATIONS[activation]
    )
    return nn.Sequential(ObservationScale(scale), head)


class GreedyPolicy:
    """argmax_a Q(s, a) on numpy observation stacks: what validation plays (fbcl.agents.Policy)."""

    name = "dqn"

    def __init__(self, q_network: nn.Module, device: torch.device | str = "cpu") -> None:
        self.q_network = q_network
        self.device = torch.device(device)

    @torch.no_grad()
    def act(self, observation_stack: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(np.asarray(observation_stack, dtype=np.float32), device=self.device)
        return self.q_network(x).argmax(dim=-1).cpu().numpy().astype(np.int64)
