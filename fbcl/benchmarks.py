"""Speed measurements behind ``fbcl bench``: figures, never pass/fail (targets live in docs)."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import torch
from omegaconf import DictConfig

from fbcl.envs import EpuckEnv
from fbcl.layouts.model import Layout
from fbcl.world.arena import World, cast_rays, sensor_rays, sensor_readings
from fbcl.world.robot import RobotSpec, WorldSpec, specs_from_config, training_robot

if TYPE_CHECKING:
    from fbcl.agents.dqn import DQNAgent

log = logging.getLogger(__name__)


@dataclass
class EnvBenchRow:
    robots: int
    rays_per_step: int  # IR rays the world casts per step: robots x sensors x robot.sensor_rays
    robot_steps_per_s: float  # random actions through the TorchRL env, partial resets included
    floor_robot_steps_per_s: float  # the same rays and collision queries alone, same poses
    env_step_ms: float
    floor_step_ms: float

    def to_dict(self) -> dict:
        return {
            "robots": self.robots,
            "rays_per_step": self.rays_per_step,
            "robot_steps_per_s": self.robot_steps_per_s,
            "floor_robot_steps_per_s": self.floor_robot_steps_per_s,
            "env_step_ms": self.env_step_ms,
            "floor_step_ms": self.floor_step_ms,
        }


def training_specs(cfg: DictConfig, layout: Layout) -> tuple[RobotSpec, WorldSpec]:
    """The robot as the training worlds simulate it (``robot.train_sensor_*``, else its own cone)
    and the world spec: the speed benchmarks time training's worlds, as ``fbcl train`` runs them."""
    robot, spec = specs_from_config(cfg, layout)
    return training_robot(robot, cfg.robot), spec


def bench_env(
    cfg: DictConfig, layout: Layout, robots: int, steps: int, warmup: int, repeats: int, seed: int = 0
) -> EnvBenchRow:
    """Best-of-``repeats`` robot-steps/s of the env and of its physics floor for one batch size,
    with the training worlds' sensor (:func:`training_specs`)."""
    robot, spec = training_specs(cfg, layout)
    world = World(robot, spec, layout, robots, seed=seed)
    env = EpuckEnv(world)
    generator = torch.Generator().manual_seed(seed)
    try:
        td = env.reset()
        for _ in range(warmup):
            td["action"] = torch.randint(0, robot.n_actions, (robots,), generator=generator)
            _, td = env.step_and_maybe_reset(td)
        best_env, poses_log = float("inf"), []
        for rep in range(repeats):
            poses = []
            start = time.perf_counter()
            for _ in range(steps):
                td["action"] = torch.randint(0, robot.n_actions, (robots,), generator=generator)
                _, td = env.step_and_maybe_reset(td)
                if rep == 0:
                    poses.append(np.column_stack([world.x, world.y, world.heading]))
            best_env = min(best_env, time.perf_counter() - start)
            if rep == 0:
                poses_log = poses
        # The floor replays the recorded poses: the world's own rays (every sensor's cone) in one
        # rayTestBatch, each sensor's nearest hit, and the exact clearance per step.
        batches = [sensor_rays(robot, p[:, 0], p[:, 1], p[:, 2]) for p in poses_log]
        best_floor = float("inf")
        for _ in range(repeats):
            start = time.perf_counter()
            for (ray_from, ray_to), p in zip(batches, poses_log):
                sensor_readings(robot, cast_rays(world.client, ray_from, ray_to))
                world.clearance(p[:, :2])
            best_floor = min(best_floor, time.perf_counter() - start)
    finally:
        env.close()
    row = EnvBenchRow(
        robots=robots,
        rays_per_step=robots * robot.rays_per_robot,
        robot_steps_per_s=robots * steps / best_env,
        floor_robot_steps_per_s=robots * steps / best_floor,
        env_step_ms=1e3 * best_env / steps,
        floor_step_ms=1e3 * best_floor / steps,
    )
    log.info(
        "bench env: %d robots (%d rays/step): %.0f robot-steps/s (floor %.0f, %.0f%%)",
        robots,
        row.rays_per_step,
        row.robot_steps_per_s,
        row.floor_robot_steps_per_s,
        100 * row.robot_steps_per_s / row.floor_robot_steps_per_s,
    )
    return row


def bench_agent(cfg: DictConfig, layout: Layout) -> tuple[RobotSpec, WorldSpec, DQNAgent]:
    """(robot, world spec, fresh DQNAgent) for a training benchmark in ``layout``, with the
    config's torch threads and seed applied, as ``fbcl train`` would build them (the robot with
    the training worlds' sensor)."""
    from omegaconf import OmegaConf

    from fbcl.agents.dqn import DQNAgent
    from fbcl.config.agent import AgentConfig
    from fbcl.envs.memory import memory_spec
    from fbcl.runtime import set_torch_threads

    set_torch_threads(cfg.torch_threads)
    torch.manual_seed(int(cfg.seed))
    robot, world_spec = training_specs(cfg, layout)
    agent_cfg = OmegaConf.to_object(cfg.agent)
    assert isinstance(agent_cfg, AgentConfig)  # cfg.agent is typed by the schema
    agent = DQNAgent.for_robot(
        agent_cfg, robot, world_spec.max_goal_distance, memory=memory_spec(agent_cfg, world_spec)
    )
    return robot, world_spec, agent
