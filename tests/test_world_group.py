"""WorldGroup: several layouts as one batch of robots (curriculum.revisit_fraction), and revisit_plan."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs

from fbcl.curriculum import revisit_plan
from fbcl.envs import stacked_env
from fbcl.errors import ConfigError
from fbcl.world import World
from fbcl.world.group import WorldGroup

from conftest import make_layout

CIRCLE = {"type": "circle", "x": 0.7, "y": 0.7, "radius": 0.1}
BOX = {"type": "rectangle", "x": 1.4, "y": 0.6, "width": 0.3, "height": 0.1, "yaw": 0.4}


def _worlds(robot, spec, counts=(3, 2, 4)):
    layouts = [make_layout(name="A"), make_layout(CIRCLE, name="B"), make_layout(CIRCLE, BOX, name="C")]
    return [World(robot, spec, layout, n, seed=0) for layout, n in zip(layouts, counts)]


def test_a_group_steps_each_robot_as_its_own_world_would(robot, world_spec):
    """Same poses and actions: the group's arrays are the worlds' own, concatenated in robot order."""
    spec = dataclasses.replace(world_spec, wheel_noise_std=0.003, sensor_noise_std=0.002)
    alone, grouped = _worlds(robot, spec), WorldGroup(_worlds(robot, spec))
    try:
        assert grouped.num_robots == 9 and grouped.layout_names == ["A", "B", "C"]
        rng = np.random.default_rng(1)
        poses = np.array([[0.3 + 0.1 * i, 0.2 + 0.05 * i, rng.uniform(-3, 3)] for i in range(9)])
        seeds = np.random.SeedSequence(5).spawn(3)
        for w, s in zip(alone, seeds):
            w.seed(int(s.generate_state(1)[0]))
        grouped.seed(5)
        expected = np.concatenate([w.reset(poses=poses[o:o + w.num_robots])
                                   for w, o in zip(alone, (0, 3, 5))])
        assert np.array_equal(grouped.reset(poses=poses), expected)
        for _ in range(40):
            active = np.flatnonzero(~np.concatenate([w.done for w in alone]))
            if active.size == 0:
                break
            actions = rng.integers(0, 6, active.size)
            got = grouped.step(actions, active)
            parts = [w.step(actions[(active >= o) & (active < o + w.num_robots)],
                            active[(active >= o) & (active < o + w.num_robots)] - o)
                     for w, o in zip(alone, (0, 3, 5)) if ((active >= o) & (active < o + w.num_robots)).any()]
            for name in ("observation", "reward", "terminated", "truncated", "outcome"):
                assert np.array_equal(getattr(got, name), np.concatenate([getattr(p, name) for p in parts])), name
        assert np.array_equal(grouped.observation(), np.concatenate([w.observation() for w in alone]))
    finally:
        for w in alone:
            w.close()
        grouped.close()


def test_a_group_keeps_each_layouts_obstacles_apart(robot, world_spec):
    """A robot facing CIRCLE's edge sees it in world B and nothing in the empty world A."""
    with WorldGroup(_worlds(robot, world_spec, counts=(1, 1, 1))) as group:
        pose = [0.7 - 0.1 - 0.035 - 0.01, 0.7, 0.0]  # 1 cm in front of the circle, facing it
        obs = group.reset(poses=[pose, pose, pose])
        assert obs[0, 2:].min() == pytest.approx(robot.sensor_range)
        assert obs[1, 2:].min() < 0.02 and obs[2, 2:].min() < 0.02


def test_an_env_over_a_group_passes_check_env_specs(robot, world_spec):
    env = stacked_env(WorldGroup(_worlds(robot, world_spec)))
    try:
        check_env_specs(env, seed=0)
        assert env.batch_size == torch.Size([9])
    finally:
        env.close()


def test_a_group_refuses_worlds_of_other_robots(robot, world_spec):
    other = dataclasses.replace(robot, sensor_range=0.05)
    worlds = [World(robot, world_spec, make_layout(name="A"), 1), World(other, world_spec, make_layout(name="B"), 1)]
    try:
        with pytest.raises(ConfigError, match="RobotSpec"):
            WorldGroup(worlds)
    finally:
        for w in worlds:
            w.close()


@pytest.mark.parametrize("num_robots, fraction, earlier, max_layouts, expected_counts", [
    (128, 0.0, ["T1", "T2"], 4, []),             # off
    (128, 0.25, [], 4, []),                      # nothing earlier (round 1, or kind=single)
    (128, 0.25, ["T1"], 4, [32]),                # one earlier layout takes the whole share
    (128, 0.25, ["T1", "T2", "T3"], 4, [11, 11, 10]),
    (128, 0.25, [f"T{i}" for i in range(1, 12)], 4, [8, 8, 8, 8]),
    (8, 0.25, ["T1", "T2", "T3"], 4, [1, 1]),    # 2 robots: 2 layouts at most
    (4, 0.9, ["T1", "T2"], 4, [2, 1]),           # the current layout keeps a robot
    (1, 0.5, ["T1"], 4, []),                     # a single robot stays in the current layout
])
def test_revisit_plan(num_robots, fraction, earlier, max_layouts, expected_counts):
    plan = revisit_plan(num_robots, fraction, earlier, max_layouts, seed=7)
    assert [count for _, count in plan] == expected_counts
    names = [name for name, _ in plan]
    assert len(set(names)) == len(names) and set(names) <= set(earlier)
    assert names == [n for n in earlier if n in names]  # in the order of the run


def test_revisit_plan_is_seeded_and_draws_every_layout_over_rounds():
    earlier = [f"T{i}" for i in range(1, 12)]
    assert revisit_plan(128, 0.25, earlier, 4, seed=3) == revisit_plan(128, 0.25, earlier, 4, seed=3)
    drawn = {name for seed in range(40) for name, _ in revisit_plan(128, 0.25, earlier, 4, seed=seed)}
    assert drawn == set(earlier)
