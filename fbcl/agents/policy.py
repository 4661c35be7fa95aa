"""What drives robots in validation and rollouts: the ``Policy`` protocol, frame stacking, simple
policies, and building a policy from the ``policy`` config group.

A policy maps a batch of stacked states to action indices. A state is the world's observation
``[d m, θ rad, ps0..ps7 m]`` in SI units (normalization belongs to the agent); a stack holds the
last ``frames`` states oldest first, ``[s_{t-2}, s_{t-1}, s_t]``, exactly as TorchRL's
``CatFrames(N=3, dim=-1)`` builds it, so a DQN trained through the env sees the same input here.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from fbcl.config.policy import POLICY_KINDS, ApfConfig, PolicyConfig
from fbcl.errors import ConfigError
from fbcl.world.robot import RobotSpec

DEFAULT_FRAMES = 3  # states per stack (the paper stacks three consecutive states)


@runtime_checkable
class Policy(Protocol):
    """``act`` maps (n, frames * obs_dim) float32 stacks to (n,) int64 action indices, in the
    order of ``RobotSpec.action_names`` (FF, SF, TR, TL, OR, OL). Greedy or not is the policy's
    business: a validation policy wrapping a DQN acts greedily. A policy may declare ``frames``
    (states per stack it expects); runners default to 3.

    A policy that remembers each robot's past (``stateful = True``, e.g. a greedy DQN with
    ``agent.turn_hysteresis``) gets ``reset(num_robots)`` before the episodes start and
    ``act(observation_stack, robots)``, where ``robots`` are the rows' robot indices."""

    name: str

    def act(self, observation_stack: np.ndarray) -> np.ndarray: ...


def policy_frames(policy: Any) -> int:
    frames = getattr(policy, "frames", DEFAULT_FRAMES)
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise ConfigError(f"policy {getattr(policy, 'name', policy)!r}: frames={frames!r} must be an "
                          f"integer >= 1")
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


class TurnHysteresis:
    """Greedy action choice that does not reverse a turn on a near tie (``agent.turn_hysteresis``).

    ``margin`` is in Q units; ``turn_direction`` is ``RobotSpec.turn_direction`` (+1 left, -1
    right, 0 straight, per action). A robot whose previous action turned one way keeps it while
    its Q is within ``margin`` of the best action's, if the best one turns the other way; otherwise
    the best action. Why: with Q(TR) and Q(TL) a few hundredths apart in front of an obstacle, a
    plain argmax swings TL, TR, TL... and the episode ends immobile.
    """

    def __init__(self, margin: float, turn_direction: np.ndarray) -> None:
        if not np.isfinite(margin) or margin < 0:
            raise ValueError(f"TurnHysteresis: margin {margin!r} must be a finite number >= 0 (Q units)")
        self.margin = float(margin)
        self.turn_direction = np.asarray(turn_direction, dtype=np.int64)
        self.previous = np.zeros(0, dtype=np.int64)

    def reset(self, num_robots: int) -> None:
        self.previous = np.full(int(num_robots), -1, dtype=np.int64)  # -1: no action yet

    def choose(self, q: np.ndarray, robots: np.ndarray) -> np.ndarray:
        """(n,) actions for the (n, n_actions) Q values of ``robots``; remembers them."""
        best = q.argmax(axis=1)
        if len(robots) and int(np.max(robots)) >= len(self.previous):
            raise RuntimeError(f"TurnHysteresis: robot {int(np.max(robots))} but reset() was for "
                               f"{len(self.previous)} robots; call reset(num_robots) before the episodes")
        prev = self.previous[robots]
        started = prev >= 0
        prev_safe = np.where(started, prev, 0)
        q_prev = q[np.arange(len(best)), prev_safe]
        reverses = self.turn_direction[prev_safe] * self.turn_direction[best] < 0
        keep = started & reverses & (q_prev >= q.max(axis=1) - self.margin)
        actions = np.where(keep, prev_safe, best).astype(np.int64)
        self.previous[robots] = actions
        return actions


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
        raise ConfigError(f"policy: no policy configured; pick one with policy=<name> (or +policy=<name>), "
                          f"allowed kinds: {list(POLICY_KINDS)}")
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
            raise ConfigError("policy.path: policy=checkpoint needs a checkpoint, e.g. "
                              "'policy.path=outputs/.../final.pt' or 'policy.path=runs:/RUN_ID/model/final.pt'")
        if "://" not in pcfg.path and ":/" not in pcfg.path and not Path(pcfg.path).is_file():
            raise ConfigError(f"policy.path: {pcfg.path!r} is not a file (give a checkpoint file or "
                              f"an MLflow artifact URI runs:/RUN_ID/PATH)")
    if pcfg.turn_hysteresis is not None:
        if pcfg.kind != "checkpoint":
            raise ConfigError(f"policy.turn_hysteresis: {pcfg.turn_hysteresis!r} is only for policy=checkpoint "
                              f"(kind is {pcfg.kind!r}); leave it null")
        if not math.isfinite(pcfg.turn_hysteresis) or pcfg.turn_hysteresis < 0:
            raise ConfigError(f"policy.turn_hysteresis: {pcfg.turn_hysteresis!r} must be a number >= 0 "
                              f"(Q units; 0 = plain argmax), or null for the checkpoint's own")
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
        try:
            from fbcl.agents.checkpoint import load_greedy_policy
        except ImportError as exc:
            raise ConfigError(f"policy.kind: 'checkpoint' needs fbcl.agents.checkpoint, which cannot "
                              f"be imported: {exc}") from None
        device = pcfg.device or str(cfg.get("device") or "cpu")
        policy = load_greedy_policy(pcfg.path, device=device, cfg=cfg,  # cfg: tracking URI for runs:/
                                    turn_hysteresis=pcfg.turn_hysteresis, turn_direction=robot.turn_direction)
    if pcfg.name:
        policy.name = pcfg.name
    if not isinstance(policy, Policy):
        raise ConfigError(f"policy.kind={pcfg.kind!r} built {type(policy).__name__}, which lacks "
                          f"`name` or `act(observation_stack)`")
    return policy
