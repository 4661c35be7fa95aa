"""Schema of conf/agent/*.yaml (the DQN, its exploration, replay and update schedule), and the value
checks run before any simulation."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from fbcl.errors import ConfigError

ACTIVATIONS = ("relu", "tanh", "elu")
LOSSES = ("l2", "smooth_l1")


@dataclass
class AgentConfig:
    kind: str = "dqn"
    hidden: list[int] = field(default_factory=lambda: [256, 256])  # units per hidden layer
    activation: str = "relu"  # one of ACTIVATIONS
    lr: float = 1.0e-3  # Adam learning rate (at the start, with lr_final)
    lr_final: float | None = None  # learning rate after lr_anneal_frames (linear); null = constant lr
    lr_anneal_frames: int = 3_000_000  # env frames over which the learning rate falls to lr_final
    gamma: float = 0.99  # discount per 0.1 s step
    batch_size: int = 256  # transitions per gradient step
    replay_size: int = 200_000  # transitions kept (LazyTensorStorage)
    target_update_interval: int = 500  # C: optimizer steps between hard target copies
    double_dqn: bool = True  # action chosen by the online net, valued by the target net
    n_step: int = 5  # steps summed in each return before bootstrapping (γ^n on the bootstrap)
    # states s_t = [d, θ, ps0..ps7] per network input, oldest first (the paper stacks 3; 0.1 s each).
    # A checkpoint carries it, so validation stacks what the network was trained on.
    frame_stack: int = 3
    # The network also reads two numbers per robot beside its stack: steps since the goal distance
    # last improved (over world.immobile.window) and how far it lies behind its best (over the
    # arena's largest goal distance); fbcl.envs.memory. A checkpoint carries it. false = the stack alone.
    progress_memory: bool = False
    ema_decay: float = 0.0  # per optimizer step; validation plays this EMA of the online weights (0 = the online net)
    # Q units (rewards × reward_scale): greedy play (validation, the final pass) keeps turning the
    # way its last action turned while that action's Q is within this of the best one's, when the
    # best turns the other way; against dithering TR/TL in front of an obstacle. 0 = plain argmax
    # (the paper's; conf/agent/dqn.yaml's default is 0.2, so runs made without it keep their hash).
    turn_hysteresis: float = 0.0
    advantage_learning: float = 0.9  # α of advantage learning's action-gap term, in [0, 1); 0 = plain DQN
    loss: str = "l2"  # one of LOSSES
    grad_clip: float = 10.0  # max gradient norm (0 = off)
    eps_init: float = 1.0  # ε at the start of training (and of a new layout, if restarted)
    eps_final: float = 0.1  # ε after annealing (paper Table 3)
    eps_anneal_frames: int = 200_000  # env frames over which ε falls linearly
    reward_scale: float = 0.01  # rewards are multiplied by this before learning
    num_robots: int = 128  # robots per training world (one batched env)
    frames_per_batch: int = 512  # env frames per collector batch (a multiple of num_robots)
    updates_per_batch: int = 32  # gradient steps after each collector batch
    warmup_frames: int = 2_000  # frames collected before the first gradient step
    frames_per_round: int = 160_000  # env frames of training per curriculum round
    keep_replay_across_layouts: bool = True  # keep old layouts' transitions when the layout changes


_POSITIVE_INTS = (
    "batch_size",
    "replay_size",
    "target_update_interval",
    "num_robots",
    "frames_per_batch",
    "updates_per_batch",
    "frames_per_round",
    "eps_anneal_frames",
    "n_step",
    "lr_anneal_frames",
    "frame_stack",
)


def check_agent_config(agent: AgentConfig) -> None:
    """Clear errors for values that cannot train, before any simulation runs."""
    for key in _POSITIVE_INTS:
        value = getattr(agent, key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"agent.{key}: {value!r} must be an integer >= 1")
    if not agent.hidden or any(int(h) < 1 for h in agent.hidden):
        raise ConfigError(f"agent.hidden: {list(agent.hidden)} must be a non-empty list of layer sizes >= 1")
    for key in ("eps_init", "eps_final"):
        if not 0.0 <= float(getattr(agent, key)) <= 1.0:
            raise ConfigError(f"agent.{key}: {getattr(agent, key)} must lie in [0, 1]")
    if not float(agent.lr) > 0:
        raise ConfigError(f"agent.lr: {agent.lr} must be > 0")
    if agent.lr_final is not None and not 0 < float(agent.lr_final) <= float(agent.lr):
        raise ConfigError(
            f"agent.lr_final: {agent.lr_final} must lie in (0, agent.lr = {agent.lr}] (null = a constant agent.lr)"
        )
    if not 0.0 <= float(agent.gamma) < 1.0:
        raise ConfigError(f"agent.gamma: {agent.gamma} must lie in [0, 1)")
    if agent.frames_per_batch % agent.num_robots:
        raise ConfigError(
            f"agent.frames_per_batch: {agent.frames_per_batch} must be a multiple of "
            f"agent.num_robots ({agent.num_robots})"
        )
    if agent.activation not in ACTIVATIONS:
        raise ConfigError(f"agent.activation: {agent.activation!r}; allowed: {sorted(ACTIVATIONS)}")
    if agent.loss not in LOSSES:
        raise ConfigError(f"agent.loss: {agent.loss!r}; allowed: {list(LOSSES)}")
    if agent.kind != "dqn":
        raise ConfigError(f"agent.kind: {agent.kind!r}; allowed: ['dqn']")
    if int(agent.warmup_frames) < 0:
        raise ConfigError(f"agent.warmup_frames: {agent.warmup_frames} must be >= 0")
    check_turn_hysteresis(agent.turn_hysteresis, "agent.turn_hysteresis")
    for key in ("ema_decay", "advantage_learning"):  # options that 0 turns off
        value = float(getattr(agent, key))
        if not (math.isfinite(value) and 0.0 <= value < 1.0):
            raise ConfigError(f"agent.{key}: {value} must lie in [0, 1) (0 = off)")


def check_turn_hysteresis(value: object, key: str) -> float:
    """A turn-hysteresis margin (Q units) as a float, refused unless a finite number >= 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0):
        raise ConfigError(f"{key}: {value!r} must be a number >= 0 (Q units; 0 = plain argmax)")
    return float(value)
