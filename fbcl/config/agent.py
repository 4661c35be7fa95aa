"""Schema of conf/agent/*.yaml: the DQN, its exploration, replay and update schedule."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class AgentConfig:
    kind: str = "dqn"
    hidden: list[int] = field(default_factory=lambda: [256, 256])  # units per hidden layer
    activation: str = "relu"  # relu | tanh | elu
    lr: float = 1.0e-3  # Adam learning rate (at the start, with lr_final)
    lr_final: float | None = None  # learning rate after lr_anneal_frames (linear); null = constant lr
    lr_anneal_frames: int = 3_000_000  # env frames over which the learning rate falls to lr_final
    gamma: float = 0.99  # discount per 0.1 s step
    batch_size: int = 256  # transitions per gradient step
    replay_size: int = 200_000  # transitions kept (LazyTensorStorage)
    target_update_interval: int = 500  # C: optimizer steps between hard target copies
    double_dqn: bool = True  # action chosen by the online net, valued by the target net
    dueling: bool = False  # Q = V + A − mean(A): a value and an advantage head on a shared trunk
    n_step: int = 5  # steps summed in each return before bootstrapping (γ^n on the bootstrap)
    target_update: str = "hard"  # hard (copy every C steps) | soft (Polyak, tau per step)
    tau: float = 0.005  # soft target update: target ← (1 − tau)·target + tau·online, per optimizer step
    ema_decay: float = 0.0  # per optimizer step; validation plays this EMA of the online weights (0 = the online net)
    advantage_learning: float = 0.9  # α of advantage learning's action-gap term, in [0, 1); 0 = plain DQN
    loss: str = "l2"  # l2 | smooth_l1
    grad_clip: float = 10.0  # max gradient norm (0 = off)
    eps_init: float = 1.0  # ε at the start of training (and of a new layout, if restarted)
    eps_final: float = 0.1  # ε after annealing (paper Table 3)
    eps_anneal_frames: int = 200_000  # env frames over which ε falls linearly
    # Ape-X per-robot ε: robot i of N explores with ε^(1 + eps_spread·i/(N − 1)); 0 = one shared ε
    eps_spread: float = 0.0
    reward_scale: float = 0.01  # rewards are multiplied by this before learning
    num_robots: int = 128  # robots per training world (one batched env)
    frames_per_batch: int = 512  # env frames per collector batch (a multiple of num_robots)
    updates_per_batch: int = 32  # gradient steps after each collector batch
    warmup_frames: int = 2_000  # frames collected before the first gradient step
    frames_per_round: int = 160_000  # env frames of training per curriculum round
    keep_replay_across_layouts: bool = True  # keep old layouts' transitions when the layout changes
    # Rehearsal: this fraction of every batch comes from an archive of the earlier training layouts'
    # transitions (an equal share of rehearsal_size each, sampled from the replay as training
    # leaves a layout); 0 = off, every batch from the replay.
    rehearsal_fraction: float = 0.0
    rehearsal_size: int = 100_000  # transitions archived over all earlier layouts
    # Turn hysteresis of the greedy policy (validation, final pass, rollouts; not ε-greedy
    # collection), in Q units (rewards × reward_scale): a robot whose previous action turned one way
    # keeps that action while its Q is within this margin of the best, instead of turning the other
    # way; against TR/TL dithering in front of an obstacle. 0 = plain argmax.
    turn_hysteresis: float = 0.0
