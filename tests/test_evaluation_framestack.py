"""Validation feeds a policy exactly what training does: FrameStack equals the env's CatFrames."""

from __future__ import annotations

import numpy as np
import pytest

from fbcl.agents.policy import FrameStack

torch = pytest.importorskip("torch")


@pytest.mark.parametrize("frames", [3, 8])  # the paper's stack, and a longer agent.frame_stack
def test_frame_stack_matches_the_training_envs_catframes(world_factory, frames):
    from fbcl.envs.epuck import OBSERVATION_KEY, STACK_KEY, stacked_env

    world = world_factory(num_robots=3, seed=4)
    env = stacked_env(world, frames=frames)
    td = env.reset()
    fs = FrameStack(3, obs_dim=10, frames=frames)
    fs.reset(np.arange(3), td[OBSERVATION_KEY].numpy())
    assert np.array_equal(fs.get(), td[STACK_KEY].numpy())
    for action in ([3, 2, 1], [1, 1, 3], [2, 3, 1], [3, 3, 3]):  # slow moves: nobody finishes
        td["action"] = torch.tensor(action)
        td = env.step(td)["next"]
        fs.push(np.arange(3), td[OBSERVATION_KEY].numpy())
        assert np.array_equal(fs.get(), td[STACK_KEY].numpy())
        assert not td["done"].any()
