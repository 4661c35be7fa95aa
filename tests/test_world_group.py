"""WorldGroup: several layouts as one batch of robots (curriculum.extra_layouts), and the extra shares."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from conftest import make_layout
from torchrl.envs.utils import check_env_specs

from fbcl.envs import stacked_env
from fbcl.errors import ConfigError
from fbcl.training.worlds import extra_robots
from fbcl.world import World
from fbcl.world.group import WorldGroup

CIRCLE = {"type": "circle", "x": 0.7, "y": 0.7, "radius": 0.1}
BOX = {"type": "rectangle", "x": 1.4, "y": 0.6, "width": 0.3, "height": 0.1, "yaw": 0.4}


def _worlds(robot, spec, counts=(3, 2, 4), seed=0):
    layouts = [make_layout(name="A"), make_layout(CIRCLE, name="B"), make_layout(CIRCLE, BOX, name="C")]
    return [World(robot, spec, layout, n, seed=seed) for layout, n in zip(layouts, counts)]


def _poses(n, rng):
    return np.array([[0.3 + 0.1 * i, 0.2 + 0.05 * i, rng.uniform(-3, 3)] for i in range(n)])


def test_a_group_steps_each_robot_as_its_own_world_would(robot, world_spec):
    """Same poses and actions: the group's arrays are the worlds' own, in the order asked for."""
    alone, grouped = _worlds(robot, world_spec), WorldGroup(_worlds(robot, world_spec))
    offsets = (0, 3, 5)
    try:
        assert grouped.num_robots == 9 and grouped.layout_names == ["A", "B", "C"]
        rng = np.random.default_rng(1)
        poses = _poses(9, rng)
        expected = np.concatenate([w.reset(poses=poses[o : o + w.num_robots]) for w, o in zip(alone, offsets)])
        assert np.array_equal(grouped.reset(poses=poses), expected)
        for _ in range(40):
            active = np.flatnonzero(~np.concatenate([w.done for w in alone]))
            if active.size == 0:
                break
            active = rng.permutation(active)  # interleaved across worlds
            actions = rng.integers(0, 6, active.size)
            got = grouped.step(actions, active)
            want = {}
            for w, o in zip(alone, offsets):
                mine = np.flatnonzero((active >= o) & (active < o + w.num_robots))
                if mine.size:
                    part = w.step(actions[mine], active[mine] - o)
                    for j, pos in enumerate(mine):
                        want[pos] = [
                            getattr(part, f)[j] for f in ("observation", "reward", "terminated", "truncated", "outcome")
                        ]
            for pos in range(active.size):
                assert np.array_equal(got.observation[pos], want[pos][0])
                assert [got.reward[pos], got.terminated[pos], got.truncated[pos], got.outcome[pos]] == want[pos][1:]
        assert np.array_equal(grouped.observation(), np.concatenate([w.observation() for w in alone]))
        assert grouped.observation([]).shape == (0, 10)
    finally:
        for w in alone:
            w.close()
        grouped.close()


def test_a_group_seed_is_repeatable_and_gives_each_world_its_own_stream(robot, world_spec):
    """Worlds built with one seed still get distinct noise; the same group seed repeats exactly."""
    spec = dataclasses.replace(world_spec, wheel_noise_std=0.003, sensor_noise_std=0.002)

    def track(group_seed):
        layout = make_layout(name="A")
        with WorldGroup(
            [World(robot, spec, layout, 2, seed=0), World(robot, spec, layout, 2, seed=0)], seed=group_seed
        ) as group:
            group.reset(poses=np.tile([[0.5, 0.5, 0.3], [1.5, 0.5, 2.0]], (2, 1)))
            for _ in range(20):
                group.step(np.zeros(4, dtype=np.int64))
            return group.observation()

    first, again, other = track(5), track(5), track(6)
    assert np.array_equal(first, again)
    assert not np.array_equal(first[:2], first[2:])  # same start, same actions, other noise
    assert not np.array_equal(first, other)


def test_a_bad_step_moves_no_world_and_names_the_group_index(robot, world_spec):
    with WorldGroup(_worlds(robot, world_spec)) as group:
        group.reset(poses=_poses(9, np.random.default_rng(0)))
        before = group.observation()
        group.worlds[2].done[1] = True  # group robot 5 + 1 = 6
        with pytest.raises(RuntimeError, match=r"robots \[6\]"):
            group.step(np.zeros(9, dtype=np.int64))
        with pytest.raises(ValueError, match="action indices"):
            group.step(np.full(9, 6))
        with pytest.raises(IndexError):
            group.step([0], [9])
        assert np.array_equal(group.observation(), before)


def test_a_group_keeps_each_layouts_obstacles_apart(robot, world_spec):
    """A robot 1 cm in front of CIRCLE sees it in worlds B and C and nothing in the empty world A."""
    with WorldGroup(_worlds(robot, world_spec, counts=(1, 1, 1))) as group:
        pose = [0.7 - 0.1 - 0.035 - 0.01, 0.7, 0.0]
        obs = group.reset(poses=[pose, pose, pose])
        assert obs[0, 2:].min() == pytest.approx(robot.sensor_range)
        assert obs[1, 2:].min() < 0.02 and obs[2, 2:].min() < 0.02


def test_an_env_over_a_group_passes_check_env_specs(robot, world_spec):
    env = stacked_env(WorldGroup(_worlds(robot, world_spec), seed=0))
    try:
        check_env_specs(env, seed=0)
        assert env.batch_size == torch.Size([9])
    finally:
        env.close()


def test_a_group_needs_one_robot_and_arena(robot, world_spec):
    twin = dataclasses.replace(robot)  # equal values, another object: accepted
    other = dataclasses.replace(robot, sensor_range=0.05)
    bigger = dataclasses.replace(world_spec, size=(3.0, 2.0))
    worlds = [
        World(robot, world_spec, make_layout(name="A"), 1),
        World(twin, world_spec, make_layout(name="B"), 1),
        World(other, world_spec, make_layout(name="C"), 1),
        World(robot, bigger, make_layout(name="D"), 1),
    ]
    try:
        assert WorldGroup(worlds[:2]).num_robots == 2
        for odd in worlds[2:]:
            with pytest.raises(ConfigError, match="another robot or arena size"):
                WorldGroup([worlds[0], odd])
        with pytest.raises(ConfigError, match="at least one world"):
            WorldGroup([])
    finally:
        for w in worlds:
            w.close()


@pytest.mark.parametrize(
    "robots, fraction, layouts, expected",
    [
        (128, 0.25, 2, [16, 16]),
        (128, 0.25, 3, [11, 11, 10]),  # 32 robots, the first layouts get the remainder
        (8, 0.25, 2, [1, 1]),
        (128, 0.0, 2, []),  # off
        (128, 0.25, 0, []),  # nothing listed
    ],
)
def test_extra_robots_split_the_share_evenly(robots, fraction, layouts, expected):
    assert extra_robots(robots, fraction, layouts) == expected


@pytest.mark.parametrize("robots, fraction, layouts", [(8, 0.05, 2), (4, 0.9, 1), (2, 0.75, 1)])
def test_extra_robots_refuse_an_empty_share(robots, fraction, layouts):
    with pytest.raises(ConfigError, match="curriculum.extra_fraction"):
        extra_robots(robots, fraction, layouts)
