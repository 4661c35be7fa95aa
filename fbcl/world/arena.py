"""A PyBullet world holding one obstacle layout and N kinematic e-puck robots.

Robots never see or touch each other: their bodies sit in their own collision group whose mask
admits only the obstacle group, while obstacles admit only their own group (Bullet filters pairs
with AND, so no pair involving a robot ever collides), and the IR rays are cast with a mask that
admits only the obstacle group, so one ``rayTestBatch`` call senses the whole batch and no ray
sees a robot body. Bullet answers only
the rays (against triangle-mesh prisms, which it intersects exactly); collisions are decided by the
exact analytic clearances of :mod:`fbcl.layouts.geometry`, so no collision margin leaks in.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from fbcl.errors import ConfigError
from fbcl.layouts.geometry import ObstacleArrays, clearance
from fbcl.layouts.model import Circle, Layout, Rectangle
from fbcl.world._bullet import pybullet
from fbcl.world.kinematics import integrate, wrap_angle
from fbcl.world.progress import progress_step
from fbcl.world.robot import OUTCOME_ID, RobotSpec, WorldSpec

OBSTACLE_GROUP = 0b01  # walls and obstacles: what the IR rays can hit
ROBOT_GROUP = 0b10  # robot bodies: excluded from the rays' mask, colliding with nothing
# pybullet 3.2.x refuses more than 16384 rays per rayTestBatch call and, at exactly 16384, returns
# an empty list without an error; larger batches are split below that, and every call's answer is
# checked for one hit per ray.
_MAX_RAYS_PER_CALL = 16383
# Contact is clearance <= this: exact geometry up to floating-point rounding of the pose (1 nm),
# far inside the 0.1 mm the collision test promises.
CONTACT_TOLERANCE = 1e-9  # m


@dataclass
class StepResult:
    """What one step returns for the robots it moved (all arrays indexed like ``idx``)."""

    observation: np.ndarray  # (n, 2 + n_sensors): [d m, θ rad, ps0..ps7 m]
    reward: np.ndarray  # (n,)
    terminated: np.ndarray  # (n,) bool: goal or collision
    truncated: np.ndarray  # (n,) bool: timeout or immobile
    outcome: np.ndarray  # (n,) int, see fbcl.world.robot.OUTCOMES


def _prism_mesh(polygon: Sequence[tuple[float, float]], height: float) -> tuple[list[list[float]], list[int]]:
    """A closed triangle mesh of a vertical prism over a convex polygon (CCW), z in [0, height]."""
    n = len(polygon)
    vertices = [[x, y, 0.0] for x, y in polygon] + [[x, y, height] for x, y in polygon]
    indices: list[int] = []
    for i in range(n):
        j = (i + 1) % n
        indices += [i, j, n + j, i, n + j, n + i]
    for i in range(1, n - 1):
        indices += [0, i + 1, i, n, n + i, n + i + 1]
    return vertices, indices


def sensor_rays(robot: RobotSpec, x: np.ndarray, y: np.ndarray, heading: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end points (n * n_sensors * sensor_rays, 3) of every robot's IR rays: robot-major,
    then sensor in e-puck order, then ray from −aperture/2 to +aperture/2 about the sensor.

    Each sensor sits on the body surface at its angle; its rays all leave that point, each along its
    own direction, and reach ``sensor_range`` beyond it. With one ray per sensor that is the single
    radial ray, computed bit for bit as it always was.
    """
    r, reach, k = robot.radius, robot.sensor_range, robot.sensor_rays
    angles = (heading[:, None] + robot.sensor_angles[None, :]).ravel()
    cos, sin = np.cos(angles), np.sin(angles)
    cx = np.repeat(x, robot.n_sensors)
    cy = np.repeat(y, robot.n_sensors)
    # The sensor's point and the end of its radial ray.
    start_x, start_y = cx + r * cos, cy + r * sin
    end_x, end_y = cx + (r + reach) * cos, cy + (r + reach) * sin
    if k > 1:
        rays = angles[:, None] + robot.ray_offsets[None, :]
        # start + reach * (cos, sin) of the ray's own angle, written as the radial end plus a shift
        # that is exactly 0 at offset 0, so a cone's middle ray keeps the single ray's endpoints.
        end_x = (end_x[:, None] + reach * (np.cos(rays) - cos[:, None])).ravel()
        end_y = (end_y[:, None] + reach * (np.sin(rays) - sin[:, None])).ravel()
        start_x, start_y = np.repeat(start_x, k), np.repeat(start_y, k)
    z = np.full(start_x.shape, robot.sensor_height)
    return np.column_stack([start_x, start_y, z]), np.column_stack([end_x, end_y, z])


def sensor_readings(robot: RobotSpec, fractions: np.ndarray) -> np.ndarray:
    """Noise-free readings (n, n_sensors) in m from the hit fractions of ``sensor_rays``' rays:
    each sensor's nearest hit over its cone (``sensor_range`` when none of its rays hits)."""
    return fractions.reshape(-1, robot.n_sensors, robot.sensor_rays).min(axis=2) * robot.sensor_range


def _ray_test(client: int, starts: np.ndarray, ends: np.ndarray) -> Iterator[tuple[int, list]]:
    """``(first ray, answers)`` of rayTestBatch calls below its cap over the rays ``starts[i] ->
    ends[i]`` against the obstacle group, every answer checked for one hit per ray."""
    for lo in range(0, starts.shape[0], _MAX_RAYS_PER_CALL):
        expected = min(_MAX_RAYS_PER_CALL, starts.shape[0] - lo)
        hits = pybullet.rayTestBatch(
            starts[lo : lo + expected],
            ends[lo : lo + expected],
            collisionFilterMask=OBSTACLE_GROUP,
            numThreads=1,
            physicsClientId=client,
        )
        if len(hits) != expected:
            raise RuntimeError(f"pybullet.rayTestBatch answered {len(hits)} of {expected} rays")
        yield lo, hits


def cast_rays(client: int, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Hit fractions (n,) of the rays ``starts[i] -> ends[i]`` against the obstacle group, 1.0 for
    a miss; batched by ``rayTestBatch`` below its cap, every answer checked for one hit per ray."""
    fractions = np.empty(starts.shape[0])
    for lo, hits in _ray_test(client, starts, ends):
        fractions[lo : lo + len(hits)] = [hit[2] for hit in hits]
    return fractions


def ray_hits(client: int, starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`cast_rays`' hit fractions (n,) and the Bullet body (n,) each ray hit first (-1 for a
    miss), for diagnostics that ask what a ray saw (``World.obstacle_bodies``, ``World.wall_bodies``)."""
    fractions = np.empty(starts.shape[0])
    bodies = np.empty(starts.shape[0], dtype=np.int64)
    for lo, hits in _ray_test(client, starts, ends):
        fractions[lo : lo + len(hits)] = [hit[2] for hit in hits]
        bodies[lo : lo + len(hits)] = [hit[0] for hit in hits]
    return fractions, bodies


def circle_segments(radius: float, tolerance: float) -> int:
    """Polygon sides so that the inscribed polygon stays within ``tolerance`` of the circle."""
    if tolerance >= radius:
        return 16
    return max(32, math.ceil(math.pi / math.acos(1.0 - tolerance / radius)))


def check_step_actions(actions: Sequence[int] | np.ndarray, n_robots: int, n_actions: int) -> np.ndarray:
    """The actions of one step as int64, refused unless one valid action index per robot."""
    actions = np.asarray(actions, dtype=np.int64).reshape(-1)
    if actions.shape[0] != n_robots:
        raise ValueError(f"step: {actions.shape[0]} actions for {n_robots} robots")
    if actions.size and (actions.min() < 0 or actions.max() >= n_actions):
        raise ValueError(f"step: action indices must lie in [0, {n_actions}), got {np.unique(actions).tolist()}")
    return actions


class World:
    """N robots in one arena; every array attribute is indexed by robot."""

    def __init__(
        self, robot: RobotSpec, spec: WorldSpec, layout: Layout, num_robots: int, seed: int | None = 0
    ) -> None:
        if isinstance(num_robots, bool) or not isinstance(num_robots, (int, np.integer)) or num_robots < 1:
            raise ConfigError(f"num_robots: {num_robots!r} must be an integer >= 1")
        self.robot = robot
        self.spec = spec
        self.layout = layout
        self.num_robots = int(num_robots)
        self.goal = np.asarray(layout.goal if layout.goal is not None else spec.goal, dtype=np.float64)
        self.obstacles = ObstacleArrays.from_layout(layout)
        self._check_layout_fits()
        self.rng = np.random.default_rng(seed)
        self.client = pybullet.connect(pybullet.DIRECT)
        self._build_static()
        self._build_robots()
        n = self.num_robots
        self.x = np.zeros(n)
        self.y = np.zeros(n)
        self.heading = np.zeros(n)
        self.sensors = np.full((n, robot.n_sensors), robot.sensor_range)
        self.steps = np.zeros(n, dtype=np.int64)
        self.best_distance = np.zeros(n)
        self.steps_since_progress = np.zeros(n, dtype=np.int64)
        self.done = np.ones(n, dtype=bool)  # nothing has been reset yet
        self.outcome = np.zeros(n, dtype=np.int64)

    # ------------------------------------------------------------------ construction
    def _check_layout_fits(self) -> None:
        w, h = self.spec.size
        for i, o in enumerate(self.layout.obstacles):
            pts = (
                [(o.x - o.radius, o.y - o.radius), (o.x + o.radius, o.y + o.radius)]
                if isinstance(o, Circle)
                else o.corners()
            )
            if any(not (0 <= px <= w and 0 <= py <= h) for px, py in pts):
                raise ConfigError(
                    f"layout {self.layout.name}: obstacles[{i}] {o.to_dict()} leaves the arena [0, {w}] x [0, {h}]"
                )

    def _add_static(
        self, vertices: list[list[float]], indices: list[int], position: Sequence[float], yaw: float = 0.0
    ) -> int:
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_MESH,
            vertices=vertices,
            indices=indices,
            flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH,
            physicsClientId=self.client,
        )
        body = pybullet.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=shape,
            basePosition=list(position),
            baseOrientation=pybullet.getQuaternionFromEuler([0.0, 0.0, yaw]),
            physicsClientId=self.client,
        )
        pybullet.setCollisionFilterGroupMask(body, -1, OBSTACLE_GROUP, OBSTACLE_GROUP, physicsClientId=self.client)
        return body

    def _build_static(self) -> None:
        w, h = self.spec.size
        t, height = self.spec.wall_thickness, self.spec.wall_height
        self.obstacle_bodies: list[int] = []  # in the layout's order
        self.wall_bodies: list[int] = []  # bottom, top, left, right
        # Walls lie just outside [0, w] x [0, h], so their inner faces are the arena's edges.
        for cx, cy, hx, hy in (
            (w / 2, -t / 2, w / 2 + t, t / 2),
            (w / 2, h + t / 2, w / 2 + t, t / 2),
            (-t / 2, h / 2, t / 2, h / 2 + t),
            (w + t / 2, h / 2, t / 2, h / 2 + t),
        ):
            verts, idx = _prism_mesh([(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)], height)
            self.wall_bodies.append(self._add_static(verts, idx, (cx, cy, 0.0)))
        for o in self.layout.obstacles:
            if isinstance(o, Circle):
                n = circle_segments(o.radius, self.spec.circle_tolerance)
                poly = [
                    (o.radius * math.cos(2 * math.pi * k / n), o.radius * math.sin(2 * math.pi * k / n))
                    for k in range(n)
                ]
                verts, idx = _prism_mesh(poly, self.spec.wall_height)
                self.obstacle_bodies.append(self._add_static(verts, idx, (o.x, o.y, 0.0)))
            elif isinstance(o, Rectangle):
                hw, hh = o.width / 2, o.height / 2
                verts, idx = _prism_mesh([(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)], self.spec.wall_height)
                self.obstacle_bodies.append(self._add_static(verts, idx, (o.x, o.y, 0.0), o.yaw))

    def _build_robots(self) -> None:
        self.robot_bodies = []
        if not self.spec.sync_robot_bodies:
            # Filtered-out bodies still slow every ray that passes them (3200 rays among 400 robot
            # bodies: 28 ms vs 1.8 ms without), so robots get Bullet bodies only for inspection.
            return
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_CYLINDER, radius=self.robot.radius, height=self.robot.body_height, physicsClientId=self.client
        )
        for _ in range(self.num_robots):
            body = pybullet.createMultiBody(
                baseMass=0.0,
                baseCollisionShapeIndex=shape,
                basePosition=[0.0, 0.0, self.robot.body_height / 2],
                physicsClientId=self.client,
            )
            pybullet.setCollisionFilterGroupMask(body, -1, ROBOT_GROUP, OBSTACLE_GROUP, physicsClientId=self.client)
            self.robot_bodies.append(body)

    def close(self) -> None:
        if self.client is not None and pybullet.isConnected(self.client):
            pybullet.disconnect(self.client)
        self.client = None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def seed(self, seed: int | None) -> None:
        self.rng = np.random.default_rng(seed)

    # ------------------------------------------------------------------ queries
    def goal_distance(self, idx: np.ndarray | slice = slice(None)) -> np.ndarray:
        return np.hypot(self.goal[0] - self.x[idx], self.goal[1] - self.y[idx])

    def clearance(self, xy: np.ndarray) -> np.ndarray:
        """Free space (m) around robot discs centred at ``xy`` (P, 2); ≤ 0 means contact."""
        return clearance(
            np.asarray(xy, dtype=np.float64).reshape(-1, 2), self.robot.radius, self.obstacles, self.spec.size
        )

    def observation(self, idx: np.ndarray | slice = slice(None)) -> np.ndarray:
        """[d, θ, ps0..ps7] in SI units: goal distance (m), goal bearing from heading (rad, (−π, π])."""
        dx = self.goal[0] - self.x[idx]
        dy = self.goal[1] - self.y[idx]
        bearing = wrap_angle(np.arctan2(dy, dx) - self.heading[idx])
        return np.column_stack([np.hypot(dx, dy), bearing, self.sensors[idx]])

    def _sense(self, idx: np.ndarray) -> None:
        """Cast every selected robot's IR rays (n_sensors * sensor_rays each) in one rayTestBatch call
        (split only past Bullet's cap); each sensor reads its cone's nearest hit, then the noise."""
        reach = self.robot.sensor_range
        starts, ends = sensor_rays(self.robot, self.x[idx], self.y[idx], self.heading[idx])
        fractions = cast_rays(self.client, starts, ends)  # a miss reports 1.0, i.e. the full range
        readings = sensor_readings(self.robot, fractions)  # the nearest hit of each sensor's cone
        if self.spec.sensor_noise_std > 0:
            readings = np.clip(readings + self.rng.normal(0.0, self.spec.sensor_noise_std, readings.shape), 0.0, reach)
        self.sensors[idx] = readings

    def _sync_bodies(self, idx: np.ndarray) -> None:
        if not self.spec.sync_robot_bodies:
            return
        z = self.robot.body_height / 2
        for i in idx:
            half = 0.5 * self.heading[i]
            pybullet.resetBasePositionAndOrientation(
                self.robot_bodies[i],
                [self.x[i], self.y[i], z],
                [0.0, 0.0, math.sin(half), math.cos(half)],
                physicsClientId=self.client,
            )

    # ------------------------------------------------------------------ episodes
    def _index(self, idx: Sequence[int] | np.ndarray | None) -> np.ndarray:
        if idx is None:
            return np.arange(self.num_robots)
        return np.asarray(idx, dtype=np.int64).reshape(-1)

    def check_poses(self, poses: np.ndarray, key: str = "start") -> None:
        """Raise a ConfigError naming the first pose outside the arena or touching an obstacle."""
        poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        w, h = self.spec.size
        free = self.clearance(poses[:, :2])
        for i, (x, y, _) in enumerate(poses):
            label = f"{key}[{i}]" if len(poses) > 1 else key
            if not (0 <= x <= w and 0 <= y <= h):
                raise ConfigError(f"{label}: pose {poses[i].tolist()} lies outside the arena [0, {w}] x [0, {h}]")
            if free[i] <= CONTACT_TOLERANCE:
                raise ConfigError(
                    f"{label}: pose {poses[i].tolist()} puts the robot (radius "
                    f"{self.robot.radius} m) inside or touching an obstacle or wall "
                    f"(clearance {free[i]:.4f} m)"
                )

    def sample_free_poses(self, count: int, max_rounds: int = 1000) -> np.ndarray:
        """Uniform random poses with ``start.clearance`` free space, away from the goal."""
        w, h = self.spec.size
        margin = self.robot.radius + self.spec.start_clearance
        out = np.empty((0, 3))
        for _ in range(max_rounds):
            need = count - len(out)
            if need <= 0:
                break
            batch = max(2 * need, 16)
            xy = np.column_stack(
                [self.rng.uniform(margin, w - margin, batch), self.rng.uniform(margin, h - margin, batch)]
            )
            ok = self.clearance(xy) >= self.spec.start_clearance
            ok &= np.hypot(*(xy - self.goal).T) >= self.spec.start_min_goal_distance
            heading = self.rng.uniform(-math.pi, math.pi, batch)
            out = np.vstack([out, np.column_stack([xy, heading])[ok][:need]])
        if len(out) < count:
            raise ConfigError(
                f"layout {self.layout.name}: found only {len(out)} of {count} free start "
                f"poses (world.start.clearance={self.spec.start_clearance} m, "
                f"world.start.min_goal_distance={self.spec.start_min_goal_distance} m)"
            )
        return out

    def reset(
        self, idx: Sequence[int] | np.ndarray | None = None, poses: np.ndarray | Sequence[Sequence[float]] | None = None
    ) -> np.ndarray:
        """Start new episodes for robots ``idx`` at ``poses`` (x, y, heading) or random free poses."""
        idx = self._index(idx)
        if poses is None:
            poses = self.sample_free_poses(len(idx))
        else:
            poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
            if len(poses) != len(idx):
                raise ConfigError(f"reset: {len(poses)} poses for {len(idx)} robots")
            self.check_poses(poses)
        self.x[idx], self.y[idx], self.heading[idx] = poses[:, 0], poses[:, 1], wrap_angle(poses[:, 2])
        self.steps[idx] = 0
        self.best_distance[idx] = self.goal_distance(idx)
        self.steps_since_progress[idx] = 0
        self.done[idx] = False
        self.outcome[idx] = 0
        self._sync_bodies(idx)
        self._sense(idx)
        return self.observation(idx)

    def step(self, actions: Sequence[int] | np.ndarray, idx: Sequence[int] | np.ndarray | None = None) -> StepResult:
        """Advance robots ``idx`` by one step of ``dt`` with the given action indices."""
        idx = self._index(idx)
        actions = check_step_actions(actions, idx.shape[0], self.robot.n_actions)
        if self.done[idx].any():
            raise RuntimeError(f"step: robots {idx[self.done[idx]].tolist()} finished their episode; reset them first")
        spec = self.spec
        wheels = self.robot.wheel_speeds[actions]
        if spec.wheel_noise_std > 0:
            wheels = wheels + self.rng.normal(0.0, spec.wheel_noise_std, wheels.shape)
        before = self.goal_distance(idx)
        x, y, heading = integrate(
            self.x[idx], self.y[idx], self.heading[idx], wheels[:, 0], wheels[:, 1], self.robot.axle_length, spec.dt
        )
        self.x[idx], self.y[idx], self.heading[idx] = x, y, heading
        self.steps[idx] += 1
        self._sync_bodies(idx)
        self._sense(idx)

        after = self.goal_distance(idx)
        free = self.clearance(np.column_stack([x, y]))
        collided = free <= CONTACT_TOLERANCE
        reached = (after <= spec.goal_radius) & ~collided  # collision beats goal in the same step
        self.best_distance[idx], self.steps_since_progress[idx] = progress_step(
            self.best_distance[idx], self.steps_since_progress[idx], after, spec.immobile_min_progress
        )
        terminated = collided | reached
        timeout = ~terminated & (self.steps[idx] >= spec.max_steps)
        immobile = ~terminated & ~timeout & (self.steps_since_progress[idx] >= spec.immobile_window)

        reward = spec.progress_weight * (before - after) + spec.reward_step
        if spec.safe_state_bonus:
            reward += spec.safe_state_bonus * np.all(self.sensors[idx] >= self.robot.sensor_range, axis=1)
        reward += np.where(reached, spec.reward_goal, 0.0) + np.where(collided, spec.reward_collision, 0.0)
        if spec.reward_immobile:
            reward += np.where(immobile, spec.reward_immobile, 0.0)
        if spec.clearance_penalty:
            # a collision has its own reward; near misses pay by how close they came
            near = np.clip(1.0 - free / spec.clearance_margin, 0.0, 1.0)
            reward -= spec.clearance_penalty * np.where(collided, 0.0, near)

        outcome = np.select(
            [reached, collided, timeout, immobile],
            [OUTCOME_ID["goal"], OUTCOME_ID["collision"], OUTCOME_ID["timeout"], OUTCOME_ID["immobile"]],
            0,
        )
        truncated = timeout | immobile
        self.done[idx] = terminated | truncated
        self.outcome[idx] = outcome
        return StepResult(
            observation=self.observation(idx),
            reward=reward,
            terminated=terminated,
            truncated=truncated,
            outcome=outcome,
        )
