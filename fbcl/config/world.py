"""Schema of conf/world/*.yaml: the arena, episode rules, reward terms and noise."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class RewardConfig:
    goal: float = 100.0  # reward on reaching the goal (terminal)
    collision: float = -100.0  # reward on touching an obstacle or wall (terminal)
    progress_weight: float = 500.0  # ω, reward per metre of goal distance gained: ω·(d_t − d_{t+1})
    step: float = -1.0  # reward every step, discourages wandering
    safe_state_bonus: float = 0.0  # per step with no sensor seeing anything (the paper used +5 in T2)
    immobile: float = -100.0  # reward when an episode is cut as immobile (a local minimum); 0 = none
    # Reward lost per step at contact distance, falling linearly to 0 at clearance_margin (exact
    # body-to-obstacle geometry, so it also reaches what lies between the IR rays); 0 = off.
    clearance_penalty: float = 0.0
    clearance_margin: float = 0.02  # m of free space from the body below which clearance_penalty applies


@dataclass
class ImmobileConfig:
    window: int = 150  # steps (W): truncate when the goal distance has not improved by min_progress
    min_progress: float = 0.01  # m (δ)


@dataclass
class NoiseConfig:
    sensor_std: float = 0.0  # m, Gaussian noise on each IR reading (clipped to [0, range])
    wheel_std: float = 0.0  # m/s, Gaussian noise on each wheel's speed per step


@dataclass
class StartConfig:
    clearance: float = 0.02  # m, free space kept around a random start pose
    min_goal_distance: float = 0.3  # m, random training starts keep at least this far from the goal


@dataclass
class WorldConfig:
    name: str = "arena"
    size: list[float] = field(default_factory=lambda: [2.0, 2.0])  # m, [width x, height y]
    goal: list[float] = field(default_factory=lambda: [1.0, 1.0])  # m, a layout may override it
    goal_radius: float = 0.1  # m (ε_goal): reached when the robot centre is this close
    dt: float = 0.1  # s per step
    max_steps: int = 1000  # steps (T_step) before an episode is truncated as a timeout
    wall_thickness: float = 0.05  # m, walls lie outside [0, size]
    wall_height: float = 0.1  # m
    circle_tolerance: float = 1.0e-5  # m, max gap between a circle and its polygon in Bullet (rays)
    reward: RewardConfig = field(default_factory=RewardConfig)
    immobile: ImmobileConfig = field(default_factory=ImmobileConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    start: StartConfig = field(default_factory=StartConfig)
    sync_robot_bodies: bool = False  # give robots Bullet bodies following their poses (inspection)
