"""The world against analytic answers: kinematics, IR sensors, collisions, goal, immobile, rewards."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fbcl.errors import ConfigError
from fbcl.layouts.model import LayoutError, layout_from_dict
from fbcl.world import World
from fbcl.world.robot import OUTCOME_ID, WorldSpec

FF, SF, TR, TL, OR, OL = range(6)
R_ROBOT = 0.035


def steps(world: World, action: int, count: int, idx=None):
    result = None
    for _ in range(count):
        n = world.num_robots if idx is None else len(idx)
        result = world.step(np.full(n, action), idx)
    return result


# ---------------------------------------------------------------- kinematics
def test_ff_ten_steps_moves_0157_m(world_factory):
    world = world_factory()
    world.reset(poses=[[0.5, 1.0, 0.3]])
    steps(world, FF, 10)
    assert math.hypot(world.x[0] - 0.5, world.y[0] - 1.0) == pytest.approx(0.157, abs=1e-12)
    assert math.atan2(world.y[0] - 1.0, world.x[0] - 0.5) == pytest.approx(0.3, abs=1e-12)
    assert world.heading[0] == pytest.approx(0.3, abs=1e-12)


def test_sf_ten_steps_moves_0035_m(world_factory):
    world = world_factory()
    world.reset(poses=[[0.5, 1.0, 0.0]])
    steps(world, SF, 10)
    assert world.x[0] - 0.5 == pytest.approx(0.035, abs=1e-12)


@pytest.mark.parametrize("action, sign", [(TL, +1), (TR, -1)])
def test_turn_in_place_ten_steps_turns_066_rad(world_factory, action, sign):
    world = world_factory()
    world.reset(poses=[[0.5, 1.0, 0.0]])
    steps(world, action, 10)
    assert world.heading[0] == pytest.approx(sign * 0.66, abs=1e-12)
    assert (world.x[0], world.y[0]) == pytest.approx((0.5, 1.0), abs=1e-12)


@pytest.mark.parametrize("action, pivot_side", [(OR, +1), (OL, -1)])
def test_one_wheel_actions_follow_the_exact_arc(world_factory, action, pivot_side):
    """With one wheel still, the body pivots about that wheel: its contact point never moves."""
    world = world_factory()
    heading0 = 0.4
    world.reset(poses=[[0.8, 0.9, heading0]])
    half_axle = 0.052 / 2
    # Left wheel sits at +90° from the heading, right wheel at −90°.
    pivot = np.array([0.8, 0.9]) + pivot_side * half_axle * np.array([-math.sin(heading0), math.cos(heading0)])
    w = pivot_side * 0.035 / 0.052  # rad/s: OR turns left (CCW), OL turns right
    for k in range(1, 16):
        world.step([action])
        h = heading0 + w * 0.1 * k
        wheel = np.array([world.x[0], world.y[0]]) + pivot_side * half_axle * np.array([-math.sin(h), math.cos(h)])
        assert wheel == pytest.approx(pivot, abs=1e-12)
        assert world.heading[0] == pytest.approx(math.remainder(h, 2 * math.pi), abs=1e-12)


def test_headings_wrap_to_minus_pi_pi(world_factory):
    world = world_factory()
    world.reset(poses=[[0.5, 1.0, math.pi - 0.01]])
    steps(world, TL, 1)
    assert -math.pi < world.heading[0] <= math.pi
    assert world.heading[0] == pytest.approx(math.pi - 0.01 + 0.066 - 2 * math.pi, abs=1e-12)


# ---------------------------------------------------------------- sensors
SENSOR_ANGLES = [-0.30, -0.80, -1.57, -2.64, 2.64, 1.57, 0.80, 0.30]


def _ray(pose, k):
    x, y, h = pose
    a = h + SENSOR_ANGLES[k]
    u = np.array([math.cos(a), math.sin(a)])
    return np.array([x, y]) + R_ROBOT * u, u, a


@pytest.mark.parametrize("sensor", range(8))
@pytest.mark.parametrize("distance", [0.0, 0.005, 0.013, 0.0317])
def test_each_sensor_reads_distance_to_a_circle(world_factory, sensor, distance):
    pose = (1.0, 0.6, 0.7)
    origin, u, _ = _ray(pose, sensor)
    radius = 0.03
    # A circle centred on the ray line: the ray meets it exactly `distance` from the body surface.
    centre = origin + (distance + radius) * u
    world = world_factory({"type": "circle", "x": float(centre[0]), "y": float(centre[1]), "radius": radius})
    if distance == 0.0:  # touching at the sensor: a collision pose, so read it without reset checks
        world.x[:], world.y[:], world.heading[:] = pose
        world._sense(np.array([0]))
    else:
        world.reset(poses=[pose])
    readings = world.sensors[0]
    assert readings[sensor] == pytest.approx(distance, abs=1e-3)
    assert readings[sensor] == pytest.approx(distance, abs=1e-4)  # polygon tolerance is 1e-5 m
    others = np.delete(readings, sensor)
    assert np.all(others <= 0.04 + 1e-12)


@pytest.mark.parametrize("sensor", range(8))
def test_each_sensor_reads_distance_to_a_rectangle(world_factory, sensor):
    pose = (0.7, 1.3, -2.0)
    origin, u, a = _ray(pose, sensor)
    distance, width, height = 0.021, 0.06, 0.30
    centre = origin + (distance + width / 2) * u  # the near face is perpendicular to the ray
    world = world_factory(
        {"type": "rectangle", "x": float(centre[0]), "y": float(centre[1]), "width": width, "height": height, "yaw": a}
    )
    world.reset(poses=[pose])
    assert world.sensors[0, sensor] == pytest.approx(distance, abs=1e-6)


def test_sensor_reads_oblique_hit_on_rotated_rectangle(world_factory):
    """Ray hitting a rectangle face at 30°: distance = perpendicular gap / cos(30°)."""
    pose = (0.5, 0.5, 0.0)
    origin, u, a = _ray(pose, 7)  # ps7 at +0.30 rad
    gap = 0.012
    incidence = math.radians(30)
    face_normal = a + incidence  # face normal rotated away from the ray direction
    n = np.array([math.cos(face_normal), math.sin(face_normal)])
    hit = origin + gap / math.cos(incidence) * u
    width = 0.08
    centre = hit + (width / 2) * n  # face passes through `hit`, normal n points into the box
    world = world_factory(
        {
            "type": "rectangle",
            "x": float(centre[0]),
            "y": float(centre[1]),
            "width": width,
            "height": 0.2,
            "yaw": face_normal,
        }
    )
    world.reset(poses=[pose])
    assert world.sensors[0, 7] == pytest.approx(gap / math.cos(incidence), abs=1e-6)


def test_sensors_read_range_when_nothing_is_seen(world_factory):
    world = world_factory()
    world.reset(poses=[[1.0, 1.4, 0.0]])
    assert np.all(world.sensors[0] == pytest.approx(0.04))


def test_sensors_see_walls(world_factory):
    world = world_factory()
    world.reset(poses=[[0.055, 1.0, math.pi]])  # facing the left wall, 2 cm from the body surface
    # ps3 and ps4 point at ±2.64 rad from the heading: the rear, away from the wall; ps0/ps7 at
    # ±0.30 rad point at the wall: the ray leaves the surface at x = 0.055 - 0.035 cos(0.3).
    expected = (0.055 - R_ROBOT * math.cos(0.30)) / math.cos(0.30)
    assert world.sensors[0, 0] == pytest.approx(expected, abs=1e-6)
    assert world.sensors[0, 7] == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("num_robots", [2048, 2049, 4100])
def test_big_batches_read_what_one_robot_reads(world_factory, world_spec, num_robots):
    """2048 robots cast exactly 16,384 rays, which pybullet answers with an empty list; more are
    split over calls. Every robot must read what it reads alone."""
    obstacle = {"type": "rectangle", "x": 1.0, "y": 1.0, "width": 0.4, "height": 0.1, "yaw": 0.0}
    rng = np.random.default_rng(0)
    # Below the shelf (its lower face at y = 0.95), 1 cm from it, facing anywhere.
    poses = np.column_stack(
        [
            rng.uniform(0.85, 1.15, num_robots),
            np.full(num_robots, 0.95 - R_ROBOT - 0.01),
            rng.uniform(-math.pi, math.pi, num_robots),
        ]
    )
    spec = dataclasses.replace(world_spec, sync_robot_bodies=False)
    big = world_factory(obstacle, num_robots=num_robots, spec=spec)
    big.reset(poses=poses)
    alone = world_factory(obstacle, num_robots=1, spec=spec)
    picks = [0, 1, num_robots // 2, num_robots - 2, num_robots - 1]
    for i in picks:
        alone.reset(poses=poses[i : i + 1])
        np.testing.assert_allclose(big.sensors[i], alone.sensors[0], atol=1e-9)
    assert (big.sensors < 0.0399).any(), "the poses must see the shelf, or the comparison is empty"


def test_rays_ignore_own_body_and_other_robots(world_factory, world_spec):
    world = world_factory(num_robots=3, spec=dataclasses.replace(world_spec, sync_robot_bodies=True))
    # Robot 1 sits 1 cm in front of robot 0's ps0/ps7 sensors, robot 2 right behind robot 0.
    world.reset(poses=[[1.0, 0.5, 0.0], [1.0 + 2 * R_ROBOT + 0.01, 0.5, 0.0], [1.0 - 2 * R_ROBOT - 0.005, 0.5, 0.0]])
    assert world.robot_bodies and world.spec.sync_robot_bodies
    assert np.all(world.sensors == pytest.approx(0.04))
    steps(world, SF, 3)
    assert np.all(world.sensors == pytest.approx(0.04))


def test_ray_batch_without_mask_would_see_other_robots(world_factory, world_spec):
    """Control for the test above: the robot bodies really are in Bullet where the rays pass."""
    import pybullet

    world = world_factory(num_robots=2, spec=dataclasses.replace(world_spec, sync_robot_bodies=True))
    world.reset(poses=[[1.0, 0.5, 0.0], [1.0 + 2 * R_ROBOT + 0.01, 0.5, 0.0]])
    origin, u, _ = _ray((1.0, 0.5, 0.0), 0)
    end = origin + 0.04 * u
    hit = pybullet.rayTestBatch([[*origin, 0.02]], [[*end, 0.02]], physicsClientId=world.client)[0]
    assert hit[0] == world.robot_bodies[1]


def test_sensor_noise_is_seeded_and_clipped(robot, world_spec, world_factory):
    noisy = dataclasses.replace(world_spec, sensor_noise_std=0.01)
    a = world_factory(spec=noisy, seed=3)
    b = world_factory(spec=noisy, seed=3)
    for w in (a, b):
        w.reset(poses=[[1.0, 1.5, 0.0]])
    assert np.array_equal(a.sensors, b.sensors)
    assert np.all((a.sensors >= 0) & (a.sensors <= 0.04))
    assert np.any(a.sensors < 0.04)


# ---------------------------------------------------------------- collisions and goal
def _circle_ahead(clearance_after_one_ff: float):
    """A circle straight ahead so that one FF step leaves exactly this clearance."""
    x0, radius = 0.5, 0.05
    cx = x0 + 0.0157 + R_ROBOT + radius + clearance_after_one_ff
    return {"type": "circle", "x": cx, "y": 1.5, "radius": radius}, (x0, 1.5, 0.0)


@pytest.mark.parametrize("gap, collides", [(1e-3, False), (5e-5, False), (0.0, True), (-5e-5, True)])
def test_collision_at_contact_and_not_before(world_factory, gap, collides):
    obstacle, pose = _circle_ahead(gap)
    world = world_factory(obstacle)
    world.reset(poses=[pose])
    result = world.step([FF])
    assert bool(result.terminated[0]) is collides
    assert result.outcome[0] == (OUTCOME_ID["collision"] if collides else 0)


def test_collision_with_rotated_rectangle_corner(world_factory):
    # A square rotated 45°: its corner points at the robot, 1.2 mm beyond one FF step.
    half = 0.03
    corner_reach = half * math.sqrt(2)
    cx = 0.5 + 0.0157 + R_ROBOT + corner_reach + 0.0012
    world = world_factory(
        {"type": "rectangle", "x": cx, "y": 1.5, "width": 2 * half, "height": 2 * half, "yaw": math.pi / 4}
    )
    world.reset(poses=[[0.5, 1.5, 0.0]])
    assert not world.step([FF]).terminated[0]
    world.reset(poses=[[0.5 + 0.0013, 1.5, 0.0]])
    assert world.step([FF]).outcome[0] == OUTCOME_ID["collision"]


@pytest.mark.parametrize(
    "pose", [(0.0357, 1.0, math.pi), (1.0, 1.9643, math.pi / 2), (1.9643, 0.7, 0.0), (0.6, 0.0357, -math.pi / 2)]
)
def test_walls_collide(world_factory, pose):
    """0.7 mm from each wall, one slow step (3.5 mm) into it is a collision."""
    world = world_factory()
    world.reset(poses=[pose])
    result = world.step([SF])
    assert result.outcome[0] == OUTCOME_ID["collision"]
    assert result.reward[0] < -95  # the -100 collision term dominates


def test_goal_triggers_at_01_m(world_factory):
    world = world_factory(num_robots=2)
    # Robot 0 ends its step 0.0999 m from the goal, robot 1 at 0.1010 m.
    world.reset(poses=[[1.0 - 0.0999 - 0.0157, 1.0, 0.0], [1.0 - 0.1010 - 0.0157, 1.0, 0.0]])
    result = world.step([FF, FF])
    assert result.outcome.tolist() == [OUTCOME_ID["goal"], 0]
    assert result.terminated.tolist() == [True, False]
    assert result.reward[0] == pytest.approx(100 + 500 * 0.0157 - 1)


def test_collision_beats_goal_in_the_same_step(world_factory):
    # Ending at x = 0.935 (0.065 m from the goal) touches a circle at x = 1.0 + 0.03 - ... exactly.
    x_end = 1.0 - 0.065
    obstacle = {"type": "circle", "x": x_end + R_ROBOT + 0.02, "y": 1.0, "radius": 0.02}
    world = world_factory(obstacle)
    world.reset(poses=[[x_end - 0.0157, 1.0, 0.0]])
    result = world.step([FF])
    assert result.outcome[0] == OUTCOME_ID["collision"]
    assert result.reward[0] == pytest.approx(-100 + 500 * 0.0157 - 1)


def test_finished_robot_must_be_reset_before_stepping(world_factory):
    world = world_factory()
    world.reset(poses=[[0.0357, 1.0, math.pi]])
    world.step([SF])
    with pytest.raises(RuntimeError, match="reset them first"):
        world.step([SF])


# ---------------------------------------------------------------- truncation
def test_immobile_robot_ends_its_episode(world_factory, world_spec):
    spec = dataclasses.replace(world_spec, immobile_window=20, immobile_min_progress=0.01)
    world = world_factory(spec=spec)
    world.reset(poses=[[0.5, 0.5, 0.0]])
    for k in range(1, 21):
        result = world.step([TL])
        if k < 20:
            assert not result.truncated[0]
    assert result.truncated[0] and not result.terminated[0]
    assert result.outcome[0] == OUTCOME_ID["immobile"]


def test_progress_resets_the_immobile_window(world_factory, world_spec):
    spec = dataclasses.replace(world_spec, immobile_window=20, immobile_min_progress=0.01)
    world = world_factory(spec=spec)
    world.reset(poses=[[0.3, 1.0, 0.0]])
    for _ in range(19):
        world.step([TL])
    world.reset(poses=[[0.3, 1.0, 0.0]])
    for _ in range(30):  # driving at the goal gains 1.57 cm a step: never immobile
        assert world.step([FF]).outcome[0] == 0


def test_timeout_after_max_steps(world_factory, world_spec):
    spec = dataclasses.replace(world_spec, max_steps=5)
    world = world_factory(spec=spec)
    world.reset(poses=[[0.3, 1.0, math.pi / 2]])
    for _ in range(4):
        assert world.step([SF]).outcome[0] == 0
    result = world.step([SF])
    assert result.outcome[0] == OUTCOME_ID["timeout"] and result.truncated[0]


# ---------------------------------------------------------------- rewards
def test_progress_and_step_reward(world_factory):
    world = world_factory()
    world.reset(poses=[[0.5, 1.0, 0.0]])
    assert world.step([FF]).reward[0] == pytest.approx(500 * 0.0157 - 1)
    world.reset(poses=[[0.5, 1.0, math.pi]])  # driving away from the goal
    assert world.step([FF]).reward[0] == pytest.approx(-500 * 0.0157 - 1)
    assert world.step([TL]).reward[0] == pytest.approx(-1)


def test_safe_state_bonus_only_when_nothing_is_seen(world_factory, world_spec):
    spec = dataclasses.replace(world_spec, safe_state_bonus=5.0)
    world = world_factory(
        {"type": "circle", "x": 0.5 + R_ROBOT + 0.02 + 0.05, "y": 0.5, "radius": 0.05}, spec=spec, num_robots=2
    )
    world.reset(poses=[[0.5, 0.5, 0.0], [1.0, 1.6, 0.0]])
    result = world.step([TL, TL])
    assert result.reward.tolist() == pytest.approx([-1.0, 4.0])


def test_clearance_penalty_reaches_what_lies_between_the_rays(world_factory, world_spec):
    """A post 5 mm from the body in the arc between the rays at 0.80 and 1.57 rad: every sensor
    reads nothing, yet the penalty applies, by how far inside the margin the body is."""
    spec = dataclasses.replace(world_spec, clearance_penalty=4.0, clearance_margin=0.02)
    centre = R_ROBOT + 0.005 + 0.01  # m from the robot's centre to the post's (radius 0.01)
    post = {"type": "circle", "x": 0.5 + centre * math.cos(1.185), "y": 0.5 + centre * math.sin(1.185), "radius": 0.01}
    world = world_factory(post, spec=spec, num_robots=2)
    world.reset(poses=[[0.5, 0.5, 0.0], [1.0, 1.6, 0.0]])
    assert np.all(world.sensors[0] == world.robot.sensor_range)  # the single rays miss it
    result = world.step([TR, TR])  # in place: no progress reward, the post stays 5 mm away
    assert result.reward.tolist() == pytest.approx([-1.0 - 4.0 * (1 - 0.005 / 0.02), -1.0])


def test_clearance_penalty_is_off_by_default_and_not_added_to_a_collision(world_factory, world_spec):
    assert world_spec.clearance_penalty == 0.0
    post = {"type": "circle", "x": 0.5 + R_ROBOT + 0.01 + 0.05, "y": 0.5, "radius": 0.05}
    rewards = []
    for spec in (world_spec, dataclasses.replace(world_spec, clearance_penalty=4.0)):
        world = world_factory(post, spec=spec)
        world.reset(poses=[[0.5, 0.5, 0.0]])
        result = steps(world, FF, 1)  # 15.7 mm forward into a post 10 mm ahead
        assert result.outcome[0] == OUTCOME_ID["collision"]
        rewards.append(result.reward[0])
    assert rewards[1] == rewards[0]


@pytest.mark.parametrize(
    "key, value", [("clearance_penalty", -1.0), ("clearance_margin", 0.0), ("clearance_margin", -0.01)]
)
def test_bad_clearance_terms_are_refused(base_cfg, key, value):
    cfg = base_cfg.world.copy()
    cfg.reward[key] = value
    with pytest.raises(ConfigError, match=rf"world\.reward\.{key}: {value}"):
        WorldSpec.from_config(cfg)


# ---------------------------------------------------------------- determinism and batches
def test_same_seed_same_trajectories(robot, world_spec):
    spec = dataclasses.replace(world_spec, wheel_noise_std=0.005, sensor_noise_std=0.002)
    layout = layout_from_dict({"name": "X", "obstacles": [{"type": "circle", "x": 0.7, "y": 0.7, "radius": 0.1}]})
    runs = []
    for seed in (11, 11, 12):
        with World(robot, spec, layout, 8, seed=seed) as world:
            world.reset()
            rng = np.random.default_rng(0)
            track = []
            for _ in range(30):
                active = np.flatnonzero(~world.done)
                if active.size == 0:
                    break
                world.step(rng.integers(0, 6, active.size), active)
                track.append(np.stack([world.x.copy(), world.y.copy(), world.heading.copy()]))
            runs.append(np.stack(track))
    assert np.array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_random_resets_are_free_and_away_from_the_goal(world_factory):
    world = world_factory({"type": "circle", "x": 0.5, "y": 0.5, "radius": 0.3}, num_robots=400)
    world.reset()
    xy = np.column_stack([world.x, world.y])
    assert np.all(world.clearance(xy) >= world.spec.start_clearance)
    assert np.all(np.hypot(*(xy - 1.0).T) >= world.spec.start_min_goal_distance)


def test_many_robots_step_independently(world_factory):
    world = world_factory(num_robots=400)
    world.reset()
    before = np.column_stack([world.x, world.y]).copy()
    world.step(np.full(400, SF))
    moved = np.hypot(*(np.column_stack([world.x, world.y]) - before).T)
    assert moved == pytest.approx(np.full(400, 0.0035), abs=1e-12)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("num", [0, -3, 1.5])
def test_num_robots_must_be_positive_int(world_factory, num):
    with pytest.raises(ConfigError, match="num_robots"):
        world_factory(num_robots=num)


def test_start_outside_arena_is_refused(world_factory):
    world = world_factory()
    with pytest.raises(ConfigError, match=r"outside the arena"):
        world.reset(poses=[[2.5, 1.0, 0.0]])


def test_start_inside_obstacle_is_refused(world_factory):
    world = world_factory({"type": "circle", "x": 0.5, "y": 0.5, "radius": 0.1})
    with pytest.raises(ConfigError, match=r"inside or touching an obstacle"):
        world.reset(poses=[[0.55, 0.5, 0.0]])


def test_obstacle_outside_arena_is_refused(world_factory):
    with pytest.raises(ConfigError, match=r"obstacles\[0\].*leaves the arena"):
        world_factory({"type": "circle", "x": 1.99, "y": 1.0, "radius": 0.05})


@pytest.mark.parametrize(
    "obstacle, message",
    [
        ({"type": "circle", "x": 1.0, "y": 0.5}, r"obstacles\[0\]: missing field 'radius'"),
        ({"type": "circle", "x": 1.0, "y": 0.5, "radius": -0.1}, r"obstacles\[0\]\.radius: -0\.1 must be > 0"),
        ({"type": "hexagon", "x": 1.0, "y": 0.5}, r"obstacles\[0\]\.type: 'hexagon'"),
        (
            {"type": "rectangle", "x": 1.0, "y": 0.5, "width": 0.1, "height": 0.1, "colour": "red"},
            r"unknown field\(s\) \['colour'\]",
        ),
        ({"type": "circle", "x": "left", "y": 0.5, "radius": 0.1}, r"obstacles\[0\]\.x: 'left' is not a finite number"),
    ],
)
def test_malformed_layouts_get_clear_errors(obstacle, message):
    with pytest.raises(LayoutError, match=message):
        layout_from_dict({"name": "BAD", "obstacles": [obstacle]})


def test_immobile_reward_only_on_the_immobile_step(world_factory, world_spec):
    spec = dataclasses.replace(world_spec, immobile_window=3, reward_immobile=-50.0)
    world = world_factory(spec=spec)
    world.reset(poses=[[0.5, 0.5, 0.0]])
    rewards = [world.step([TL]).reward[0] for _ in range(3)]
    assert rewards == pytest.approx([-1.0, -1.0, -51.0])
