"""What drives robots in validation and rollouts: the ``Policy`` protocol, frame stacking, simple
policies, and building a policy from the ``policy`` config group.

A policy maps a batch of stacked states to action indices. A state is the world's observation
``[d m, θ rad, ps0..ps7 m]`` in SI units (normalization belongs to the agent); a stack holds the
last ``frames`` states oldest first, ``[s_{t-2}, s_{t-1}, s_t]``, exactly as TorchRL's
``CatFrames(N=3, dim=-1)`` builds it, so a DQN trained through the env sees the same input here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from fbcl.config.policy import POLICY_KINDS, ApfConfig, PolicyConfig
from fbcl.errors import ConfigError
from fbcl.world.robot import STACK_FRAMES, RobotSpec

DEFAULT_FRAMES = STACK_FRAMES  # states per stack (the paper stacks three consecutive states)


@runtime_checkable
class Policy(Protocol):
    """``act`` maps (n, frames * obs_dim) float32 stacks to (n,) int64 action indices, in the
    order of ``RobotSpec.action_names`` (FF, SF, TR, TL, OR, OL). Greedy or not is the policy's
    business: a validation policy wrapping a DQN acts greedily. A policy may declare ``frames``
    (states per stack it expects); runners default to STACK_FRAMES (3). A policy with memory
    per robot is also a :class:`StatefulPolicy`."""

    name: str

    def act(self, observation_stack: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class StatefulPolicy(Protocol):
    """A policy that remembers each robot's past while ``stateful`` is true (the DQN with
    ``agent.turn_hysteresis``): ``reset(num_robots)`` before a batch of episodes, one per robot,
    and ``act`` given the indices of the robots whose stacks it gets."""

    name: str
    stateful: bool

    def reset(self, num_robots: int) -> None: ...

    def act(self, observation_stack: np.ndarray, robots: np.ndarray | None = None) -> np.ndarray: ...


def policy_frames(policy: Any) -> int:
    frames = getattr(policy, "frames", DEFAULT_FRAMES)
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise ConfigError(f"policy {getattr(policy, 'name', policy)!r}: frames={frames!r} must be an integer >= 1")
    return int(frames)


class FrameStack:
    """Per-robot stacks of the last ``frames`` observations, oldest first (numpy, no torch).

    ``reset`` fills every frame with the first observation, like CatFrames' default
    ``padding="same"``; ``push`` drops the oldest frame and appends the newest.
    """

    def __init__(self, num_robots: int, obs_dim: int, frames: int = DEFAULT_FRAMES) -> None:
        if frames < 1:
            raise ValueError(f"FrameStack: frames={frames} must be >= 1")
        self.frames = int(frames)
        self.obs_dim = int(obs_dim)
        self._buf = np.zeros((int(num_robots), self.frames, self.obs_dim), dtype=np.float32)

    def reset(self, idx: np.ndarray, observation: np.ndarray) -> None:
        self._buf[idx] = np.asarray(observation, dtype=np.float32)[:, None, :]

    def push(self, idx: np.ndarray, observation: np.ndarray) -> None:
        if self.frames > 1:
            self._buf[idx, :-1] = self._buf[idx, 1:]
        self._buf[idx, -1] = observation

    def get(self, idx: np.ndarray | slice = slice(None)) -> np.ndarray:
        """(n, frames * obs_dim) float32, oldest state first."""
        sub = self._buf[idx]
        return sub.reshape(sub.shape[0], self.frames * self.obs_dim)


class RandomPolicy:
    """Uniformly random actions from a seeded generator (a floor for any learned policy)."""

    def __init__(self, n_actions: int, seed: int | None = 0, name: str = "random") -> None:
        self.n_actions = int(n_actions)
        self.rng = np.random.default_rng(seed)
        self.name = name
        self.frames = DEFAULT_FRAMES

    def act(self, observation_stack: np.ndarray) -> np.ndarray:
        return self.rng.integers(0, self.n_actions, size=len(observation_stack), dtype=np.int64)


class ConstantPolicy:
    """Always the same action (tests, and a reference for "just drive forward")."""

    def __init__(self, action: int, name: str | None = None) -> None:
        self.action = int(action)
        self.name = name or f"constant-{self.action}"
        self.frames = DEFAULT_FRAMES

    def act(self, observation_stack: np.ndarray) -> np.ndarray:
        return np.full(len(observation_stack), self.action, dtype=np.int64)


# ---------------------------------------------------------------------------- from config
def policy_config(cfg: DictConfig) -> PolicyConfig:
    """``cfg.policy`` as a typed PolicyConfig (type-checked even where the root schema leaves
    ``policy`` untyped), with a clear error when no policy is configured."""
    node = cfg.get("policy") if isinstance(cfg, DictConfig) else None
    if node is None:
        raise ConfigError(
            f"policy: no policy configured; pick one with policy=<name> (or +policy=<name>), "
            f"allowed kinds: {list(POLICY_KINDS)}"
        )
    try:
        merged = OmegaConf.merge(OmegaConf.structured(PolicyConfig), node)
        typed = OmegaConf.to_object(merged)
    except OmegaConfBaseException as exc:
        raise ConfigError(f"policy: {exc}".splitlines()[0]) from None
    assert isinstance(typed, PolicyConfig)
    return typed


def check_policy_config(pcfg: PolicyConfig) -> None:
    """Everything about the policy config that can be checked before any simulation or loading."""
    if pcfg.kind not in POLICY_KINDS:
        raise ConfigError(f"policy.kind: {pcfg.kind!r} is not a policy kind; allowed: {list(POLICY_KINDS)}")
    if pcfg.kind == "checkpoint":
        if not pcfg.path:
            raise ConfigError(
                "policy.path: policy=checkpoint needs a checkpoint, e.g. "
                "'policy.path=outputs/.../final.pt' or 'policy.path=runs:/RUN_ID/model/final.pt'"
            )
        if "://" not in pcfg.path and ":/" not in pcfg.path and not Path(pcfg.path).is_file():
            raise ConfigError(
                f"policy.path: {pcfg.path!r} is not a file (give a checkpoint file or "
                f"an MLflow artifact URI runs:/RUN_ID/PATH)"
            )
        if pcfg.turn_hysteresis is not None:
            from fbcl.config.agent import check_turn_hysteresis

            check_turn_hysteresis(pcfg.turn_hysteresis, "policy.turn_hysteresis")
    elif pcfg.turn_hysteresis is not None:
        raise ConfigError(
            f"policy.turn_hysteresis: {pcfg.turn_hysteresis!r} is a policy=checkpoint setting, "
            f"not one of policy={pcfg.kind}"
        )
    if pcfg.kind == "apf":
        from fbcl.agents.apf import check_apf_config

        check_apf_config(pcfg.apf if pcfg.apf is not None else ApfConfig())


def policy_from_config(cfg: DictConfig, robot: RobotSpec | None = None) -> Policy:
    """Build the configured policy (checks first: a bad config fails before anything is loaded)."""
    pcfg = policy_config(cfg)
    check_policy_config(pcfg)
    if robot is None:
        robot = RobotSpec.from_config(cfg.robot)
    if pcfg.kind == "apf":
        from fbcl.agents.apf import ApfPolicy

        policy: Any = ApfPolicy(robot, pcfg.apf if pcfg.apf is not None else ApfConfig())
    elif pcfg.kind == "random":
        policy = RandomPolicy(robot.n_actions, seed=cfg.seed if pcfg.seed is None else pcfg.seed)
    else:  # checkpoint: torch is imported only here
        from fbcl.agents.dqn.checkpoint import load_greedy_policy

        assert pcfg.path is not None  # check_policy_config refused a checkpoint policy without one
        device = pcfg.device or str(cfg.device)
        policy = load_greedy_policy(
            pcfg.path,
            None,  # stacks of robot.state_dim states, as many as the checkpoint's agent.frame_stack
            robot.n_actions,
            device=device,
            cfg=cfg,  # the tracking URI for runs:/
            turn_hysteresis=pcfg.turn_hysteresis,
            turn_direction=robot.turn_direction,
            state_dim=robot.state_dim,
        )
    if pcfg.name:
        policy.name = pcfg.name
    if not isinstance(policy, Policy):
        raise ConfigError(
            f"policy.kind={pcfg.kind!r} built {type(policy).__name__}, which lacks `name` or `act(observation_stack)`"
        )
    return policy
