"""The IR sensors, each a cone of rays (robot.sensor_rays, robot.sensor_aperture), in real PyBullet,
and the training worlds' own sensor (robot.train_sensor_*).

The reading is the nearest hit over the cone; one ray per sensor is the single-ray model bit for bit.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs

from fbcl.commands.common import make_world
from fbcl.config.loader import load_config
from fbcl.envs import STACK_KEY, stacked_env
from fbcl.errors import ConfigError
from fbcl.world import RobotSpec, World, arena
from fbcl.world.arena import cast_rays, sensor_rays, sensor_readings

R_ROBOT = 0.035
REACH = 0.04
SENSOR_ANGLES = np.array([-0.30, -0.80, -1.57, -2.64, 2.64, 1.57, 0.80, 0.30])


def cone(robot: RobotSpec, rays: int, aperture: float) -> RobotSpec:
    return dataclasses.replace(robot, sensor_rays=rays, sensor_aperture=aperture)


def single_ray_reference(robot: RobotSpec, x, y, heading):
    """The single-ray sensor_rays as it was before cones (commit b5adca7), kept verbatim."""
    r, reach = robot.radius, robot.sensor_range
    angles = heading[:, None] + robot.sensor_angles[None, :]
    cos, sin = np.cos(angles).ravel(), np.sin(angles).ravel()
    cx = np.repeat(x, robot.n_sensors)
    cy = np.repeat(y, robot.n_sensors)
    z = np.full(cx.shape, robot.sensor_height)
    return (
        np.column_stack([cx + r * cos, cy + r * sin, z]),
        np.column_stack([cx + (r + reach) * cos, cy + (r + reach) * sin, z]),
    )


# ---------------------------------------------------------------- the rays
@pytest.mark.parametrize(
    "rays, aperture, offsets",
    [
        (1, 0.0, [0.0]),
        (2, 0.5, [-0.25, 0.25]),
        (3, 0.77, [-0.385, 0.0, 0.385]),
        (5, 1.0, [-0.5, -0.25, 0.0, 0.25, 0.5]),
    ],
)
def test_rays_fan_evenly_over_the_cone_from_the_sensor_point(robot, rays, aperture, offsets):
    spec = cone(robot, rays, aperture)
    assert spec.ray_offsets == pytest.approx(offsets, abs=1e-15)
    assert spec.ray_offsets[0] == -aperture / 2 and spec.ray_offsets[-1] == aperture / 2  # both ends, exactly
    assert spec.rays_per_robot == 8 * rays
    poses = np.array([[0.4, 1.3, 0.0], [1.2, 0.7, 2.5], [1.0, 1.0, -3.0]])
    starts, ends = sensor_rays(spec, poses[:, 0], poses[:, 1], poses[:, 2])
    assert starts.shape == ends.shape == (3 * 8 * rays, 3)
    starts = starts.reshape(3, 8, rays, 3)
    ends = ends.reshape(3, 8, rays, 3)
    for i, (x, y, h) in enumerate(poses):
        for s, alpha in enumerate(SENSOR_ANGLES):
            point = [x + R_ROBOT * math.cos(h + alpha), y + R_ROBOT * math.sin(h + alpha), 0.02]
            for j, delta in enumerate(offsets):
                assert starts[i, s, j] == pytest.approx(point, abs=1e-15)  # every ray leaves the sensor's point
                d = ends[i, s, j, :2] - starts[i, s, j, :2]
                assert math.hypot(*d) == pytest.approx(REACH, abs=1e-15)  # each runs sensor_range
                direction = math.atan2(d[1], d[0])
                assert math.remainder(direction - (h + alpha + delta), 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
                assert ends[i, s, j, 2] == 0.02


@pytest.mark.parametrize("rays, aperture", [(3, 0.77), (5, 1.0)])
def test_the_middle_ray_of_an_odd_cone_is_the_single_ray_bit_for_bit(robot, rays, aperture):
    rng = np.random.default_rng(1)
    x, y, h = rng.uniform(0.1, 1.9, 50), rng.uniform(0.1, 1.9, 50), rng.uniform(-math.pi, math.pi, 50)
    starts, ends = sensor_rays(cone(robot, rays, aperture), x, y, h)
    ref_starts, ref_ends = single_ray_reference(robot, x, y, h)
    middle = slice(rays // 2, None, rays)
    assert np.array_equal(starts[middle], ref_starts) and np.array_equal(ends[middle], ref_ends)


# ---------------------------------------------------------------- an analytic corner
# Sensor ps7 (+0.30 rad) of a robot heading −0.30 rad points along +x: its point is S = centre +
# (0.035, 0). An axis-aligned box has its near corner at S + (dx, ±dy) and extends away from the
# sensor's axis (up for +, down for −), so the axis ray passes it by dy. A ray at φ from the axis
# meets the near face x = dx at t = dx / cos φ (if there |t sin φ| >= dy) or the face |y| = dy at
# t = dy / |sin φ| (if there t cos φ >= dx); the reading is the smallest over the cone's rays.
POSE = (0.5, 0.5, -0.30)
BOX_W, BOX_H = 0.03, 0.01  # thin, so that it lies outside the neighbours' (ps6, ps0) cones


def _box(dx: float, dy: float, side: int) -> dict:
    sx, sy = POSE[0] + R_ROBOT, POSE[1]
    return {
        "type": "rectangle",
        "x": sx + dx + BOX_W / 2,
        "y": sy + side * (dy + BOX_H / 2),
        "width": BOX_W,
        "height": BOX_H,
        "yaw": 0.0,
    }


@pytest.mark.parametrize("side", [+1, -1])
@pytest.mark.parametrize(
    "rays, aperture, dx, dy, expected",
    [
        # 3 rays at 0, ±0.385: the outer ray passes below the corner's height before x = dx, so it
        # meets the near face: t = 0.02 / cos 0.385.
        (3, 0.77, 0.02, 0.006, 0.02 / math.cos(0.385)),
        # the corner nearer (dx = 0.01): the outer ray reaches |y| = dy at x = 0.0148 > dx, so it
        # meets the face along the axis: t = 0.006 / sin 0.385.
        (3, 0.77, 0.01, 0.006, 0.006 / math.sin(0.385)),
        # 5 rays at 0, ±0.25, ±0.5: the 0.25 ray meets the side face at 0.006 / sin 0.25 = 0.0242,
        # the 0.5 ray the near face at 0.02 / cos 0.5 = 0.0228: the nearest wins.
        (5, 1.0, 0.02, 0.006, 0.02 / math.cos(0.5)),
    ],
)
def test_the_cone_reads_a_corner_the_single_ray_misses(
    robot, world_spec, world_factory, rays, aperture, dx, dy, expected, side
):
    box = _box(dx, dy, side)
    single = world_factory(box)
    single.reset(poses=[POSE])
    assert np.all(single.sensors[0] == REACH)  # ps7's axis ray passes the corner by dy
    layout = single.layout
    with World(cone(robot, rays, aperture), world_spec, layout, 1) as world:
        world.reset(poses=[POSE])
        assert world.sensors[0, 7] == pytest.approx(expected, abs=1e-9)
        # The box lies beside ps7's cone only: every other sensor reads the full range.
        assert np.all(np.delete(world.sensors[0], 7) == REACH)


def test_the_cone_reads_the_nearest_of_its_rays(robot, world_factory):
    """Per sensor, the reading is the minimum over its rays' hit distances (range on a miss)."""
    world = world_factory(
        {"type": "circle", "x": 0.62, "y": 0.55, "radius": 0.05},
        {"type": "rectangle", "x": 0.45, "y": 0.38, "width": 0.08, "height": 0.03, "yaw": 0.6},
    )
    spec = cone(robot, 5, 1.2)
    poses = np.array([[0.5, 0.5, 0.2], [0.52, 0.47, -1.0], [0.48, 0.5, 2.0]])
    with World(spec, world.spec, world.layout, 3) as coned:
        coned.reset(poses=poses)
        starts, ends = sensor_rays(spec, poses[:, 0], poses[:, 1], poses[:, 2])
        per_ray = np.array(
            [cast_rays(coned.client, starts[i : i + 1], ends[i : i + 1])[0] for i in range(len(starts))]
        ).reshape(3, 8, 5)
        assert np.array_equal(coned.sensors, per_ray.min(axis=2) * REACH)
        assert np.array_equal(sensor_readings(spec, per_ray.ravel()), coned.sensors)
        assert (coned.sensors < REACH).sum() > (per_ray[:, :, 2] < 1.0).sum()  # the cone sees more


# ---------------------------------------------------------------- one ray is today's model
LAYOUT = [
    {"type": "circle", "x": 0.5, "y": 0.5, "radius": 0.12},
    {"type": "circle", "x": 1.45, "y": 0.6, "radius": 0.05},
    {"type": "circle", "x": 1.5, "y": 1.5, "radius": 0.2},
    {"type": "rectangle", "x": 0.6, "y": 1.4, "width": 0.4, "height": 0.08, "yaw": 0.7},
    {"type": "rectangle", "x": 1.0, "y": 0.95, "width": 0.1, "height": 0.3, "yaw": -1.1},
    {"type": "rectangle", "x": 1.1, "y": 0.3, "width": 0.25, "height": 0.25, "yaw": 0.3},
]


def test_one_ray_per_sensor_is_the_single_ray_model_bit_for_bit(robot, world_spec, world_factory):
    assert (robot.sensor_rays, robot.sensor_aperture) == (1, 0.0)  # robot.sensor_rays=1 on the defaults
    explicit = RobotSpec.from_config(load_config(["experiment=blind_arc/one_ray"]).robot)
    assert all(np.array_equal(getattr(robot, f.name), getattr(explicit, f.name)) for f in dataclasses.fields(robot))
    spec = dataclasses.replace(world_spec, start_clearance=0.001)  # many poses within sensing range
    world = world_factory(*LAYOUT, num_robots=600, spec=spec, seed=4)
    poses = world.sample_free_poses(600)
    starts, ends = sensor_rays(robot, poses[:, 0], poses[:, 1], poses[:, 2])
    ref_starts, ref_ends = single_ray_reference(robot, poses[:, 0], poses[:, 1], poses[:, 2])
    assert np.array_equal(starts, ref_starts) and np.array_equal(ends, ref_ends)
    world.reset(poses=poses)
    rng = np.random.default_rng(0)
    seen = 0
    for _ in range(20):
        reference = cast_rays(world.client, *single_ray_reference(robot, world.x, world.y, world.heading))
        assert np.array_equal(world.sensors, reference.reshape(600, 8) * REACH)
        seen += int((world.sensors < REACH).sum())
        running = np.flatnonzero(~world.done)
        world.step(rng.integers(0, 6, running.size), running)
        if world.done.any():
            world.reset(np.flatnonzero(world.done))
    assert seen > 1000, "the poses must see obstacles, or the comparison is empty"


# ---------------------------------------------------------------- one batch, split at the cap
def test_cones_of_a_big_batch_go_in_one_batch_split_below_the_cap(robot, world_spec, world_factory, monkeypatch):
    """2048 robots x 8 sensors x 3 rays = 49,152 rays: split in calls below Bullet's 16,384 cap,
    and every robot reads what it reads alone."""
    calls: list[int] = []
    real = arena.pybullet.rayTestBatch

    def counting(starts, ends, **kwargs):
        calls.append(len(starts))
        return real(starts, ends, **kwargs)

    monkeypatch.setattr(arena.pybullet, "rayTestBatch", counting)
    spec3 = cone(robot, 3, 0.77)
    n = 2048
    rng = np.random.default_rng(0)
    poses = np.column_stack(
        [rng.uniform(0.85, 1.15, n), np.full(n, 0.95 - R_ROBOT - 0.01), rng.uniform(-math.pi, math.pi, n)]
    )
    shelf = world_factory({"type": "rectangle", "x": 1.0, "y": 1.0, "width": 0.4, "height": 0.1, "yaw": 0.0})
    wspec = dataclasses.replace(world_spec, sync_robot_bodies=False)
    with World(spec3, wspec, shelf.layout, n) as big, World(spec3, wspec, shelf.layout, 1) as alone:
        calls.clear()
        big.reset(poses=poses)
        assert calls == [16383, 16383, 16383, 3] and sum(calls) == n * 8 * 3
        for i in [0, 1, n // 2, n - 2, n - 1]:
            alone.reset(poses=poses[i : i + 1])
            np.testing.assert_allclose(big.sensors[i], alone.sensors[0], atol=1e-9)
        assert (big.sensors < REACH).any()


# ---------------------------------------------------------------- noise per reading
def test_noise_is_drawn_once_per_reading_not_per_ray(robot, world_spec, world_factory):
    spec = cone(robot, 3, 0.77)
    layout = world_factory(*LAYOUT).layout
    poses = np.array([[0.5, 0.5 + 0.12 + R_ROBOT + 0.01, 0.3], [1.0, 1.2, -2.0], [1.5, 1.25, 1.0]])
    noisy = dataclasses.replace(world_spec, sensor_noise_std=0.01)
    with World(spec, world_spec, layout, 3) as clean, World(spec, noisy, layout, 3, seed=7) as world:
        clean.reset(poses=poses)
        world.reset(poses=poses)
        draws = np.random.default_rng(7).normal(0.0, 0.01, (3, 8))  # the world's stream: one per reading
        assert np.array_equal(world.sensors, np.clip(clean.sensors + draws, 0.0, REACH))
        assert (clean.sensors < REACH).any()


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "overrides, message",
    [
        (["robot.sensor_rays=0"], r"^robot\.sensor_rays: 0 must be an integer >= 1"),
        (["robot.sensor_rays=-3"], r"^robot\.sensor_rays: -3 must be an integer >= 1"),
        (["robot.sensor_rays=3", "robot.sensor_aperture=-0.1"], r"^robot\.sensor_aperture: -0\.1 must lie in \[0, π\)"),
        (["robot.sensor_rays=3", "robot.sensor_aperture=3.15"], r"^robot\.sensor_aperture: 3\.15 must lie in \[0, π\)"),
        (["robot.sensor_rays=3", f"robot.sensor_aperture={math.pi}"], r"^robot\.sensor_aperture: 3\.14159"),
        (["robot.sensor_rays=3", "robot.sensor_aperture=nan"], r"^robot\.sensor_aperture: nan must lie"),
    ],
)
def test_a_robot_spec_refuses_a_bad_cone_naming_key_value_and_range(overrides, message):
    """RobotSpec.from_config, as every command builds the robot (fbcl train's checks refuse the same
    before any work: tests/test_config_refusals.py)."""
    with pytest.raises(ConfigError, match=message):
        RobotSpec.from_config(load_config(overrides).robot)


def test_a_bad_cone_is_refused_when_a_spec_is_built_directly(robot):
    with pytest.raises(ConfigError, match="sensor_rays: 0"):
        cone(robot, 0, 0.0)
    with pytest.raises(ConfigError, match=r"sensor_aperture: 3\.5 must lie in \[0, π\)"):
        cone(robot, 3, 3.5)


def test_one_ray_is_the_sensors_own_direction_whatever_the_aperture(robot):
    """robot.sensor_rays=1 alone on the defaults' 0.77 rad: the aperture spreads no single ray."""
    from fbcl.training.checks import check_train_config

    setup = check_train_config(load_config(["robot.sensor_rays=1"]))
    for spec in (setup.robot, setup.train_robot):
        assert (spec.sensor_rays, spec.sensor_aperture) == (1, 0.0)
        assert np.array_equal(spec.ray_offsets, [0.0])
    assert np.array_equal(cone(robot, 1, 0.5).ray_offsets, [0.0])


# ---------------------------------------------------------------- a training sensor apart from the robot's
def test_by_default_training_simulates_the_middle_ray_of_the_robots_cone():
    from fbcl.training.checks import check_train_config

    setup = check_train_config(load_config([]))
    assert (setup.robot.sensor_rays, setup.robot.sensor_aperture) == (3, 0.77)  # validation's
    assert (setup.train_robot.sensor_rays, setup.train_robot.sensor_aperture) == (1, 0.0)  # training's
    assert np.array_equal(setup.train_robot.sensor_angles, setup.robot.sensor_angles)
    assert (setup.train_robot.radius, setup.train_robot.sensor_range) == (setup.robot.radius, setup.robot.sensor_range)


def test_without_a_training_sensor_training_reads_the_robots_own():
    from fbcl.training.checks import check_train_config

    unset = ["robot.train_sensor_rays=null", "robot.train_sensor_aperture=null"]
    setup = check_train_config(load_config(unset))
    assert setup.train_robot is setup.robot
    assert check_train_config(load_config(["experiment=blind_arc/cone3"])).train_robot.sensor_rays == 3
    half = check_train_config(load_config(["robot.train_sensor_rays=5", "robot.train_sensor_aperture=null"]))
    assert (half.train_robot.sensor_rays, half.train_robot.sensor_aperture) == (5, 0.77)  # the unset key is the robot's


# ---------------------------------------------------------------- the env
@pytest.mark.parametrize("rays, aperture", [(1, 0.0), (2, 0.3), (3, 0.77), (5, 1.0)])
def test_stacked_env_passes_check_env_specs_with_cones(rays, aperture):
    cfg = load_config([f"robot.sensor_rays={rays}", f"robot.sensor_aperture={aperture}", "obstacles=v2"])
    env = stacked_env(make_world(cfg, num_robots=16))
    try:
        assert env.base_env.world.robot.sensor_rays == rays
        check_env_specs(env, seed=0)
        assert env.observation_spec[STACK_KEY].shape == (16, 30)
        td = env.rollout(20, break_when_any_done=False)
        ps = td["next", "observation"][..., 2:]
        assert torch.all((ps >= 0) & (ps <= REACH))
    finally:
        env.close()
