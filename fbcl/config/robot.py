"""Schema of conf/robot/*.yaml: every physical constant of the robot, with its unit."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Any

from fbcl.errors import ConfigError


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
    # The schema's sensor is the paper's single ray; conf/robot/epuck.yaml sets the adopted cone. A
    # config hash names the keys that differ from the schema, so these stay as the stored runs'.
    sensor_rays: int = 1  # rays per sensor, spread evenly over the cone (1 = the sensor's own direction)
    sensor_aperture: float = 0.0  # rad, the cone's full angle, in [0, π); unused with one ray
    # The sensor the training worlds simulate when it is not the robot's own; None keeps
    # sensor_rays / sensor_aperture. Validation and the final pass always read the robot's own.
    train_sensor_rays: int | None = None  # rays per sensor in the training worlds
    train_sensor_aperture: float | None = None  # rad, the training cone's full angle
    body_height: float = 0.05  # m, only for the Bullet body (robots are kinematic discs)
    actions: list[ActionConfig] = field(default_factory=list)  # in index order


def check_sensor_cone(rays: Any, aperture: Any, key: str = "robot.sensor") -> tuple[int, float]:
    """The cone ``({key}_rays, {key}_aperture)`` as (int, float), refused unless the rays are an
    integer >= 1 and the aperture lies in [0, π); the error names the key and the value. One ray is
    the sensor's own direction whatever the aperture, so it comes back as aperture 0: that keeps
    ``robot.sensor_rays=1`` the single-ray model one override away from a default cone.
    ``key`` is ``robot.sensor`` for the robot's own cone, ``robot.train_sensor`` for training's."""
    rays_key, aperture_key = f"{key}_rays", f"{key}_aperture"
    if isinstance(rays, bool) or not isinstance(rays, Integral) or int(rays) < 1:
        raise ConfigError(f"{rays_key}: {rays!r} must be an integer >= 1 (rays per sensor)")
    if isinstance(aperture, bool) or not isinstance(aperture, Real) or not 0.0 <= float(aperture) < math.pi:
        raise ConfigError(f"{aperture_key}: {aperture!r} must lie in [0, π) (rad, the cone's full angle)")
    return int(rays), float(aperture) if int(rays) > 1 else 0.0
