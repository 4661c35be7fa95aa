"""Schema of conf/robot/*.yaml: every physical constant of the robot, with its unit."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class ActionConfig:
    """One discrete action: either (linear, angular) body velocities or (left, right) wheel speeds."""

    name: str = "???"
    linear: float | None = None  # m/s, forward velocity of the body centre
    angular: float | None = None  # rad/s, counter-clockwise positive
    left_wheel: float | None = None  # m/s, left wheel rim speed
    right_wheel: float | None = None  # m/s, right wheel rim speed


@dataclass
class RobotConfig:
    name: str = "epuck"
    diameter: float = 0.07  # m, body disc
    axle_length: float = 0.052  # m, distance between the wheels
    sensor_angles: list[float] = field(default_factory=list)  # rad from heading, CCW +, ps0..ps7
    sensor_range: float = 0.04  # m, ray length from the body surface; reading when nothing is hit
    sensor_height: float = 0.02  # m above the floor, where rays are cast
    body_height: float = 0.05  # m, only for the Bullet body (robots are kinematic discs)
    actions: list[ActionConfig] = field(default_factory=list)  # in index order
