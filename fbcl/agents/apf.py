"""The artificial potential field (APF) baseline of the paper's Table 4, on the robot's own senses.

The controller sees only what the e-puck has: the goal distance d and bearing θ (relative to the
heading) and the 8 IR readings ρ_i at their known angles α_i (``RobotSpec.sensor_angles``). All
forces live in the robot's frame (x forward, y left), in units of the attraction:

- attraction: ``k_att · (cos θ, sin θ)``, constant magnitude (a conic potential; the goal radius
  ends the episode long before the pull would need to fade);
- repulsion, for each sensor with ρ_i < ρ0 (the influence distance): Khatib's gradient
  ``η (1/ρ_i − 1/ρ0) / ρ_i²`` pointing from the sensed point back through the sensor, i.e. along
  ``−(cos α_i, sin α_i)``; ρ_i is floored at ``min_distance`` to stay finite at contact.

The resultant's direction φ (rad from the heading) is the desired heading; the six discrete actions
are classified from their wheel speeds (not their names) and the one whose motion best matches φ is
taken:

- ``|φ| ≥ turn_in_place``: spin toward φ (TL for φ > 0, TR otherwise): a disc can always turn on
  the spot without touching anything;
- ``turn_arc ≤ |φ| < turn_in_place``: the one-wheel arc that turns toward φ while creeping forward
  (on the e-puck OR drives only the right wheel and so turns left; OL turns right);
- ``|φ| < turn_arc``: drive straight, fast (FF) unless a front or side sensor (|α| ≤ π/2) reads
  below ``slow_distance``, then slow (SF): FF covers 16 mm a step, and a rectangle's corner between
  two rays can be much closer than either ray reads.

Short sensor memory (``sensor_memory``): each reading entering the forces is its minimum over the
newest few states of the stack, so an obstacle that slipped between two rays while the robot turned
or passed still pushes for a moment (this halves corner collisions with rectangles).

Turning hysteresis (``keep_turning``): IR rays are discrete, so while a robot spins beside an
obstacle the obstacle jumps from ray to ray and φ can flip sign every step; a memoryless controller
then dithers left-right on the spot forever. The previous state in the stack tells whether the last
step was a spin (goal distance unchanged, bearing changed) and which way (the bearing falls when
the robot turns left); while a spin is still wanted the robot keeps that direction, which carries
it round until the obstacle is beside it and the pull leads past it.

Beyond the frame stack the policy has no memory, so it inherits APF's
classic flaw: where attraction and repulsion cancel, e.g. in front of an obstacle between the robot
and the goal or in a gap narrower than the repulsion allows, the robot dithers or circles without
progress: the world's immobile rule or the step limit ends such episodes (the paper's "local
minima"). Parameters: conf/policy/apf.yaml (fbcl.config.policy.ApfConfig).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fbcl.config.policy import ApfConfig
from fbcl.errors import ConfigError
from fbcl.world.kinematics import wrap_angle as wrap
from fbcl.world.robot import RobotSpec

_EPS = 1e-9  # m/s and rad/s below which a wheel-speed combination counts as zero
_NOTHING_TOL = 1e-6  # m: a reading this close to the sensor range means the ray hit nothing
_SPIN_TRAVEL = 1e-4  # m: a goal-distance change below this between frames means the robot spun


@dataclass(frozen=True)
class ActionRoles:
    """Which action index plays which motion role, derived from the robot's wheel speeds."""

    fast: int  # straight, fastest forward speed
    slow: int  # straight, slowest forward speed (fast when there is only one)
    spin_left: int  # in place, counter-clockwise
    spin_right: int  # in place, clockwise
    arc_left: int  # forward and counter-clockwise (spin_left when the robot has none)
    arc_right: int  # forward and clockwise (spin_right when the robot has none)

    @classmethod
    def from_robot(cls, robot: RobotSpec) -> ActionRoles:
        left, right = robot.wheel_speeds[:, 0], robot.wheel_speeds[:, 1]
        v = 0.5 * (left + right)
        w = (right - left) / robot.axle_length
        straight = np.flatnonzero((np.abs(w) < _EPS) & (v > _EPS))
        spin_l = np.flatnonzero((np.abs(v) < _EPS) & (w > _EPS))
        spin_r = np.flatnonzero((np.abs(v) < _EPS) & (w < -_EPS))
        arc_l = np.flatnonzero((v > _EPS) & (w > _EPS))
        arc_r = np.flatnonzero((v > _EPS) & (w < -_EPS))
        if not straight.size or not spin_l.size or not spin_r.size:
            raise ConfigError(
                f"policy=apf needs a straight forward action and in-place turns both ways "
                f"among robot.actions {list(robot.action_names)} (wheel speeds "
                f"{robot.wheel_speeds.tolist()} m/s)"
            )
        # Several candidates of one role: the fastest straight, the slowest straight, the arc with the
        # tightest turn, the in-place turn as it comes first.
        return cls(
            fast=int(straight[np.argmax(v[straight])]),
            slow=int(straight[np.argmin(v[straight])]),
            spin_left=int(spin_l[0]),
            spin_right=int(spin_r[0]),
            arc_left=int(arc_l[np.argmax(w[arc_l])]) if arc_l.size else int(spin_l[0]),
            arc_right=int(arc_r[np.argmin(w[arc_r])]) if arc_r.size else int(spin_r[0]),
        )


def check_apf_config(cfg: ApfConfig) -> None:
    checks = [
        ("attractive_gain", cfg.attractive_gain > 0, "> 0"),
        ("repulsive_gain", cfg.repulsive_gain >= 0, ">= 0 (m³)"),
        ("influence_distance", cfg.influence_distance > 0, "> 0 (m)"),
        ("min_distance", 0 < cfg.min_distance < cfg.influence_distance, "in (0, influence_distance) (m)"),
        ("turn_arc", 0 <= cfg.turn_arc <= cfg.turn_in_place, "in [0, turn_in_place] (rad)"),
        ("turn_in_place", 0 <= cfg.turn_in_place <= np.pi, "in [0, π] (rad)"),
        ("slow_distance", cfg.slow_distance >= 0, ">= 0 (m)"),
        ("sensor_memory", isinstance(cfg.sensor_memory, int) and cfg.sensor_memory >= 1, "an integer >= 1 (states)"),
    ]
    for key, ok, allowed in checks:
        if not ok:
            raise ConfigError(f"policy.apf.{key}: {getattr(cfg, key)!r} must be {allowed}")


class ApfPolicy:
    """Batched APF controller; see the module docstring for the force model and the mapping."""

    frames = 3  # the standard stacks: the readings' short memory and the spin test look back in them

    def __init__(self, robot: RobotSpec, cfg: ApfConfig | None = None, name: str = "apf") -> None:
        self.cfg = cfg if cfg is not None else ApfConfig()
        check_apf_config(self.cfg)
        self.name = name
        self.robot = robot
        self.roles = ActionRoles.from_robot(robot)
        angles = robot.sensor_angles
        self._cos = np.cos(angles)
        self._sin = np.sin(angles)
        self._ahead = np.abs(angles) <= np.pi / 2 + 1e-3  # the front and the two side sensors
        self.obs_dim = robot.state_dim

    def readings(self, stack: np.ndarray) -> np.ndarray:
        """(n, n_sensors) float64 distances the forces use: per sensor the minimum over the newest
        ``sensor_memory`` states (an obstacle that slipped between two rays still pushes for a
        moment), +inf where a ray hit nothing (float32 stacks hold the range only approximately)."""
        k = max(1, min(self.cfg.sensor_memory, stack.shape[1] // self.obs_dim))
        frames = stack[:, -k * self.obs_dim :].reshape(len(stack), k, self.obs_dim)
        rho = frames[:, :, 2:].min(axis=1).astype(np.float64)
        return np.where(rho >= self.robot.sensor_range - _NOTHING_TOL, np.inf, rho)

    def desired_heading(self, theta: np.ndarray, rho: np.ndarray) -> np.ndarray:
        """φ (rad, robot frame) of the resultant force for goal bearings θ (n,) and readings ρ (n, 8)."""
        c = self.cfg
        theta = np.asarray(theta, dtype=np.float64)
        fx = c.attractive_gain * np.cos(theta)
        fy = c.attractive_gain * np.sin(theta)
        near = np.maximum(rho, c.min_distance)
        push = np.where(
            rho < c.influence_distance, c.repulsive_gain * (1.0 / near - 1.0 / c.influence_distance) / near**2, 0.0
        )
        fx -= push @ self._cos
        fy -= push @ self._sin
        return np.arctan2(fy, fx)

    def act(self, observation_stack: np.ndarray) -> np.ndarray:
        stack = np.asarray(observation_stack)
        if stack.ndim != 2 or stack.shape[1] % self.obs_dim:
            raise ValueError(f"apf: expected (n, frames*{self.obs_dim}) stacks, got {stack.shape}")
        state = stack[:, -self.obs_dim :]  # the newest state s_t
        rho = self.readings(stack)
        phi = self.desired_heading(state[:, 1], rho)
        r, c = self.roles, self.cfg
        left = phi > 0
        spin = np.abs(phi) >= c.turn_in_place
        if c.keep_turning and stack.shape[1] >= 2 * self.obs_dim:
            # The last step was a spin when the goal distance did not change but its bearing did;
            # the bearing fell when the robot turned left. Keep that direction while a spin is still
            # wanted: the sensors' discrete rays otherwise flip φ every step and the robot dithers.
            prev = stack[:, -2 * self.obs_dim : -self.obs_dim]
            turned = wrap(state[:, 1].astype(np.float64) - prev[:, 1])
            spun = (np.abs(state[:, 0] - prev[:, 0]) < _SPIN_TRAVEL) & (np.abs(turned) > 1e-6)
            left = np.where(spin & spun, turned < 0, left)
        slow = rho[:, self._ahead].min(axis=1) < c.slow_distance
        return np.select(
            [spin, np.abs(phi) >= c.turn_arc, slow],
            [
                np.where(left, r.spin_left, r.spin_right),
                np.where(left, r.arc_left, r.arc_right),
                np.full(phi.shape, r.slow),
            ],
            np.full(phi.shape, r.fast),
        ).astype(np.int64)
