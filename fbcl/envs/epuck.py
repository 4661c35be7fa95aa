"""A TorchRL environment over the batched PyBullet world: N robots as a batch of size [N].

The env emits SI units ([d m, θ rad, ps0..ps7 m]); normalization belongs to the agent. Partial
resets arrive through ``_reset`` (TorchRL's collectors send it for the robots whose episode ended).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import CatFrames, Compose, EnvBase, RewardSum, Transform, TransformedEnv

from fbcl.envs.memory import MEMORY_FEATURES, ProgressMemorySpec, ProgressTracker
from fbcl.world.arena import World
from fbcl.world.robot import STACK_FRAMES

if TYPE_CHECKING:
    from fbcl.world.group import WorldGroup

OBSERVATION_KEY = "observation"
STACK_KEY = "observation_stack"  # the policy's input: three consecutive observations
OUTCOME_KEY = "outcome"  # int code per robot, see fbcl.world.robot.OUTCOMES (0 = running)
EPISODE_REWARD_KEY = "episode_reward"  # RewardSum's running return of each robot's episode


class EpuckEnv(EnvBase):
    """N e-puck robots in one world, batch_size=[N]; the learner never touches PyBullet."""

    batch_locked = True

    def __init__(self, world: World | WorldGroup, device: str | torch.device = "cpu") -> None:
        super().__init__(device=device, batch_size=torch.Size([world.num_robots]))
        self.world = world
        n = world.num_robots
        robot = world.robot
        n_obs = robot.state_dim
        low = torch.tensor([0.0, -math.pi] + [0.0] * robot.n_sensors)
        high = torch.tensor([world.spec.max_goal_distance, math.pi] + [robot.sensor_range] * robot.n_sensors)
        self.observation_spec = Composite(
            {
                OBSERVATION_KEY: Bounded(
                    low=low.expand(n, n_obs),
                    high=high.expand(n, n_obs),
                    shape=(n, n_obs),
                    dtype=torch.float32,
                    device=self.device,
                ),
                OUTCOME_KEY: Unbounded(shape=(n, 1), dtype=torch.int64, device=self.device),
            },
            shape=(n,),
            device=self.device,
        )
        self.action_spec = Categorical(n=robot.n_actions, shape=(n,), dtype=torch.int64, device=self.device)
        self.reward_spec = Unbounded(shape=(n, 1), dtype=torch.float32, device=self.device)
        self.done_spec = Composite(
            {
                key: Categorical(n=2, shape=(n, 1), dtype=torch.bool, device=self.device)
                for key in ("done", "terminated", "truncated")
            },
            shape=(n,),
            device=self.device,
        )

    def _obs(self, array: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(array, dtype=torch.float32, device=self.device)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        n = self.world.num_robots
        mask = None
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict.get("_reset").reshape(n).cpu().numpy()
        idx = np.arange(n) if mask is None else np.flatnonzero(mask)
        if idx.size:
            self.world.reset(idx)
        false = torch.zeros(n, 1, dtype=torch.bool, device=self.device)
        return TensorDict(
            {
                OBSERVATION_KEY: self._obs(self.world.observation()),
                OUTCOME_KEY: torch.zeros(n, 1, dtype=torch.int64, device=self.device),
                "done": false,
                "terminated": false.clone(),
                "truncated": false.clone(),
            },
            batch_size=self.batch_size,
            device=self.device,
        )

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get("action").reshape(-1).cpu().numpy()
        result = self.world.step(action)
        terminated = torch.as_tensor(result.terminated, device=self.device).unsqueeze(-1)
        truncated = torch.as_tensor(result.truncated, device=self.device).unsqueeze(-1)
        return TensorDict(
            {
                OBSERVATION_KEY: self._obs(result.observation),
                OUTCOME_KEY: torch.as_tensor(result.outcome, device=self.device).unsqueeze(-1),
                "reward": torch.as_tensor(result.reward, dtype=torch.float32, device=self.device).unsqueeze(-1),
                "done": terminated | truncated,
                "terminated": terminated,
                "truncated": truncated,
            },
            batch_size=self.batch_size,
            device=self.device,
        )

    def _set_seed(self, seed: int | None) -> None:
        self.world.seed(seed)

    def close(self, *, raise_if_closed: bool = True) -> None:  # noqa: D401 - TorchRL signature
        self.world.close()
        super().close(raise_if_closed=raise_if_closed)


class ProgressMemory(Transform):
    """Appends each robot's progress memory (``agent.progress_memory``; fbcl.envs.memory) to its
    stack under STACK_KEY, after CatFrames: MEMORY_FEATURES more values per input, kept from the goal
    distance d of the observations (``[d, θ, ps0..ps7]``). A reset starts the memory of the robots
    it resets (all of them, or those of the ``_reset`` mask); a step advances every robot's.
    Stateful, so it transforms an env's outputs only, never stored data."""

    def __init__(self, spec: ProgressMemorySpec, num_robots: int) -> None:
        super().__init__(in_keys=[OBSERVATION_KEY], out_keys=[STACK_KEY])
        self.spec = spec
        self.tracker = ProgressTracker(spec, num_robots)

    def _distance(self, tensordict: TensorDictBase) -> np.ndarray:
        return tensordict.get(OBSERVATION_KEY)[..., 0].reshape(-1).cpu().numpy()

    def _append(self, tensordict: TensorDictBase) -> TensorDictBase:
        stack = tensordict.get(STACK_KEY)
        memory = torch.as_tensor(self.tracker.features(), dtype=stack.dtype, device=stack.device)
        tensordict.set(STACK_KEY, torch.cat([stack, memory.reshape(*stack.shape[:-1], MEMORY_FEATURES)], dim=-1))
        return tensordict

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        self.tracker.update(slice(None), self._distance(next_tensordict))
        return self._append(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        distance = self._distance(tensordict_reset)
        mask = tensordict.get("_reset", None) if tensordict is not None else None
        idx = np.arange(distance.size) if mask is None else np.flatnonzero(mask.reshape(-1).cpu().numpy())
        self.tracker.reset(idx, distance[idx])
        return self._append(tensordict_reset)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        raise RuntimeError("ProgressMemory keeps per-robot state of a running env; it does not transform stored data")

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        stack = observation_spec[STACK_KEY]
        lead = stack.shape[:-1]
        shape = (*lead, stack.shape[-1] + MEMORY_FEATURES)
        if isinstance(stack, Bounded):
            # steps over the window in [0, 1]; the distance behind the best in [-δ, D] over D
            low = torch.tensor([0.0, -self.spec.min_progress / self.spec.distance_scale], dtype=stack.dtype)
            high = torch.tensor([1.0, 1.0], dtype=stack.dtype)
            observation_spec[STACK_KEY] = Bounded(
                low=torch.cat([stack.space.low, low.to(stack.device).expand(*lead, MEMORY_FEATURES)], dim=-1),
                high=torch.cat([stack.space.high, high.to(stack.device).expand(*lead, MEMORY_FEATURES)], dim=-1),
                shape=shape,
                dtype=stack.dtype,
                device=stack.device,
            )
        else:
            observation_spec[STACK_KEY] = Unbounded(shape=shape, dtype=stack.dtype, device=stack.device)
        return observation_spec


def stacked_env(
    world: World | WorldGroup,
    device: str | torch.device = "cpu",
    episode_reward: bool = False,
    frames: int = STACK_FRAMES,
    memory: ProgressMemorySpec | None = None,
) -> TransformedEnv:
    """The env the policy sees: the base env plus a stack of the last ``frames`` states
    (agent.frame_stack; the paper's 3 give [s_{t-2}, s_{t-1}, s_t], 30 values for the e-puck) under
    STACK_KEY, followed by the progress memory when ``memory`` is given (agent.progress_memory);
    with ``episode_reward`` also each robot's running return under EPISODE_REWARD_KEY (RewardSum),
    as training logs it.

    At a reset the stack is padded with copies of the first observation (CatFrames' "same" padding);
    fbcl.agents.policy.FrameStack does the same for validation, so both feed the network alike.
    """
    transforms: list[Transform] = [CatFrames(N=int(frames), dim=-1, in_keys=[OBSERVATION_KEY], out_keys=[STACK_KEY])]
    if memory is not None:
        transforms.append(ProgressMemory(memory, world.num_robots))
    if episode_reward:
        transforms.append(RewardSum(in_keys=["reward"], out_keys=[EPISODE_REWARD_KEY]))
    return TransformedEnv(EpuckEnv(world, device=device), Compose(*transforms))
