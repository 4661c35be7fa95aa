"""Robot and world constants, read once from the config into plain arrays.

The numbers live in conf/robot/*.yaml and conf/world/*.yaml; this module only converts them
(actions given as body velocities become wheel speeds) and checks them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from fbcl.config.robot import check_sensor_cone
from fbcl.errors import ConfigError

STACK_FRAMES = 3
"""States per policy input by default: three consecutive states s_{t-2}, s_{t-1}, s_t (paper V-A);
a DQN's own count is agent.frame_stack, which its checkpoint carries."""

OUTCOMES = ("none", "goal", "collision", "timeout", "immobile")
"""Episode outcome codes, in the order of their integer ids (0 = still running)."""
OUTCOME_ID = {name: i for i, name in enumerate(OUTCOMES)}


@dataclass(frozen=True)
class RobotSpec:
    radius: float  # m
    axle_length: float  # m
    sensor_angles: np.ndarray  # (8,) rad from heading, CCW positive, e-puck order ps0..ps7
    sensor_range: float  # m
    sensor_height: float  # m
    body_height: float  # m
    action_names: tuple[str, ...]
    wheel_speeds: np.ndarray  # (n_actions, 2) m/s, [left, right]
    sensor_rays: int = 1  # rays per sensor (1: the sensor's own direction, the single-ray model)
    sensor_aperture: float = 0.0  # rad, full angle of each sensor's cone of rays

    def __post_init__(self) -> None:
        check_sensor_cone(self.sensor_rays, self.sensor_aperture)

    @property
    def n_sensors(self) -> int:
        return int(self.sensor_angles.shape[0])

    @property
    def ray_offsets(self) -> np.ndarray:
        """(sensor_rays,) rad: each ray's direction relative to its sensor's, evenly spaced from
        −aperture/2 to +aperture/2, both ends included; [0.0] for one ray."""
        k = self.sensor_rays
        if k == 1:
            return np.zeros(1)
        return self.sensor_aperture * (np.arange(k) / (k - 1) - 0.5)

    @property
    def rays_per_robot(self) -> int:
        """Rays one robot casts per step: sensor_rays for each sensor."""
        return self.n_sensors * self.sensor_rays

    @property
    def n_actions(self) -> int:
        return len(self.action_names)

    @property
    def turn_direction(self) -> np.ndarray:
        """(n_actions,) int64: +1 for an action that turns the robot counter-clockwise (left), −1
        clockwise (right), 0 straight, read from the wheel speeds (OR drives only the right wheel,
        so it turns left)."""
        return np.sign(self.wheel_speeds[:, 1] - self.wheel_speeds[:, 0]).astype(np.int64)

    @property
    def state_dim(self) -> int:
        """Values in one state s_t = [d, θ, ps0..ps7]: goal distance, bearing, one per sensor."""
        return 2 + self.n_sensors

    def action_index(self, names: Sequence[str], key: str = "actions") -> np.ndarray:
        """Action names to indices, with an error naming the bad entry and the allowed names."""
        out = []
        for i, name in enumerate(names):
            name_u = str(name).upper()
            if name_u not in self.action_names:
                raise ConfigError(f"{key}[{i}]: unknown action {name!r}; allowed: {list(self.action_names)}")
            out.append(self.action_names.index(name_u))
        return np.asarray(out, dtype=np.int64)

    @classmethod
    def from_config(cls, cfg: Any) -> RobotSpec:
        diameter = float(cfg.diameter)
        axle = float(cfg.axle_length)
        for key, value in (("diameter", diameter), ("axle_length", axle), ("sensor_range", float(cfg.sensor_range))):
            if not value > 0:
                raise ConfigError(f"robot.{key}: {value} must be > 0 (metres)")
        rays, aperture = check_sensor_cone(cfg.sensor_rays, cfg.sensor_aperture)
        if not cfg.actions:
            raise ConfigError("robot.actions: the robot needs at least one action")
        names, speeds = [], []
        for i, action in enumerate(cfg.actions):
            where = f"robot.actions[{i}]"
            body = action.linear is not None or action.angular is not None
            wheels = action.left_wheel is not None or action.right_wheel is not None
            if body == wheels:
                raise ConfigError(
                    f"{where} ({action.name}): give either linear+angular (m/s, rad/s) "
                    f"or left_wheel+right_wheel (m/s), not both or neither"
                )
            if body:
                v = float(action.linear or 0.0)
                w = float(action.angular or 0.0)
                speeds.append((v - w * axle / 2, v + w * axle / 2))
            else:
                speeds.append((float(action.left_wheel or 0.0), float(action.right_wheel or 0.0)))
            names.append(str(action.name).upper())
        if len(set(names)) != len(names):
            raise ConfigError(f"robot.actions: duplicate action names in {names}")
        return cls(
            radius=diameter / 2,
            axle_length=axle,
            sensor_angles=np.asarray(list(cfg.sensor_angles), dtype=np.float64),
            sensor_range=float(cfg.sensor_range),
            sensor_height=float(cfg.sensor_height),
            body_height=float(cfg.body_height),
            action_names=tuple(names),
            wheel_speeds=np.asarray(speeds, dtype=np.float64),
            sensor_rays=rays,
            sensor_aperture=aperture,
        )


@dataclass(frozen=True)
class WorldSpec:
    size: tuple[float, float]  # m
    goal: tuple[float, float]  # m
    goal_radius: float  # m
    dt: float  # s
    max_steps: int
    wall_thickness: float
    wall_height: float
    circle_tolerance: float
    reward_goal: float
    reward_collision: float
    progress_weight: float
    reward_step: float
    safe_state_bonus: float
    reward_immobile: float
    clearance_penalty: float
    clearance_margin: float
    immobile_window: int
    immobile_min_progress: float
    sensor_noise_std: float
    wheel_noise_std: float
    start_clearance: float
    start_min_goal_distance: float
    sync_robot_bodies: bool

    @classmethod
    def from_config(cls, cfg: Any, goal: Sequence[float] | None = None) -> WorldSpec:
        size = tuple(float(v) for v in cfg.size)
        goal_xy = tuple(float(v) for v in (goal if goal is not None else cfg.goal))
        checks = [
            ("world.size", size, all(s > 0 for s in size) and len(size) == 2),
            ("world.goal_radius", cfg.goal_radius, cfg.goal_radius > 0),
            ("world.dt", cfg.dt, cfg.dt > 0),
            ("world.max_steps", cfg.max_steps, cfg.max_steps >= 1),
            ("world.immobile.window", cfg.immobile.window, cfg.immobile.window >= 1),
            ("world.immobile.min_progress", cfg.immobile.min_progress, cfg.immobile.min_progress >= 0),
            ("world.noise.sensor_std", cfg.noise.sensor_std, cfg.noise.sensor_std >= 0),
            ("world.noise.wheel_std", cfg.noise.wheel_std, cfg.noise.wheel_std >= 0),
            ("world.reward.clearance_penalty", cfg.reward.clearance_penalty, cfg.reward.clearance_penalty >= 0),
            ("world.reward.clearance_margin", cfg.reward.clearance_margin, cfg.reward.clearance_margin > 0),
        ]
        for key, value, ok in checks:
            if not ok:
                raise ConfigError(
                    f"{key}: {value} is out of range "
                    f"(must be positive; noise, min_progress and clearance_penalty may be 0)"
                )
        if len(goal_xy) != 2:
            raise ConfigError(f"goal: {list(goal_xy)} must be [x, y] (m)")
        if not (0 < goal_xy[0] < size[0] and 0 < goal_xy[1] < size[1]):
            raise ConfigError(f"goal: {list(goal_xy)} lies outside the arena [0, {size[0]}] x [0, {size[1]}]")
        return cls(
            size=(size[0], size[1]),
            goal=(goal_xy[0], goal_xy[1]),
            goal_radius=float(cfg.goal_radius),
            dt=float(cfg.dt),
            max_steps=int(cfg.max_steps),
            wall_thickness=float(cfg.wall_thickness),
            wall_height=float(cfg.wall_height),
            circle_tolerance=float(cfg.circle_tolerance),
            reward_goal=float(cfg.reward.goal),
            reward_collision=float(cfg.reward.collision),
            progress_weight=float(cfg.reward.progress_weight),
            reward_step=float(cfg.reward.step),
            safe_state_bonus=float(cfg.reward.safe_state_bonus),
            reward_immobile=float(cfg.reward.immobile),
            clearance_penalty=float(cfg.reward.clearance_penalty),
            clearance_margin=float(cfg.reward.clearance_margin),
            immobile_window=int(cfg.immobile.window),
            immobile_min_progress=float(cfg.immobile.min_progress),
            sensor_noise_std=float(cfg.noise.sensor_std),
            wheel_noise_std=float(cfg.noise.wheel_std),
            start_clearance=float(cfg.start.clearance),
            start_min_goal_distance=float(cfg.start.min_goal_distance),
            sync_robot_bodies=bool(cfg.sync_robot_bodies),
        )

    @property
    def max_goal_distance(self) -> float:
        return math.hypot(*self.size)


def training_robot(robot: RobotSpec, cfg: Any) -> RobotSpec:
    """``robot`` as the training worlds simulate it: with ``robot.train_sensor_rays`` and
    ``train_sensor_aperture`` (``cfg`` is the ``robot`` config) in place of its own cone where they
    are set; ``robot`` itself when neither is. A training cone that could not be built is refused,
    naming its key, before any work."""
    rays, aperture = cfg.get("train_sensor_rays"), cfg.get("train_sensor_aperture")
    if rays is None and aperture is None:
        return robot
    rays = robot.sensor_rays if rays is None else rays
    aperture = robot.sensor_aperture if aperture is None else aperture
    rays, aperture = check_sensor_cone(rays, aperture, key="robot.train_sensor")
    return replace(robot, sensor_rays=rays, sensor_aperture=aperture)


def specs_from_config(cfg: Any, layout: Any = None) -> tuple[RobotSpec, WorldSpec]:
    """The robot and world specs of a full config; a layout's own goal overrides ``world.goal``."""
    goal = getattr(layout, "goal", None) if layout is not None else None
    return RobotSpec.from_config(cfg.robot), WorldSpec.from_config(cfg.world, goal=goal)
