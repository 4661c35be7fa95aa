"""Batched validation: outcome counting on hand-built cases, the shrinking batch, suites, JSON, figures."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import make_layout

from fbcl.agents.policy import ConstantPolicy, FrameStack, RandomPolicy
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.evaluation import RESULT_OUTCOMES, SuiteResult, evaluate_layout, evaluate_suite, write_figures
from fbcl.layouts.model import Layout

FF, SF, TR, TL = 0, 1, 2, 3
T1 = Layout("T1")


class Spy:
    """Records the batch size of every act() call, then delegates."""

    def __init__(self, inner):
        self.inner, self.name, self.sizes, self.frames = inner, "spy", [], 3

    def act(self, stack):
        assert stack.dtype == np.float32 and stack.shape[1] == 30
        self.sizes.append(len(stack))
        return self.inner.act(stack)


def test_frame_stack_pads_with_the_first_state_and_keeps_the_oldest_first():
    fs = FrameStack(3, obs_dim=2)
    fs.reset(np.arange(3), np.array([[1, 1], [2, 2], [3, 3]]))
    assert fs.get().tolist()[1] == [2, 2, 2, 2, 2, 2]
    fs.push(np.array([0, 2]), np.array([[10, 11], [30, 31]]))
    fs.push(np.array([0]), np.array([[20, 21]]))
    assert fs.get(np.array([0])).tolist() == [[1, 1, 10, 11, 20, 21]]
    assert fs.get(np.array([2])).tolist() == [[3, 3, 3, 3, 30, 31]]
    fs.reset(np.array([0]), np.array([[5, 6]]))
    assert fs.get(np.array([0])).tolist() == [[5, 6] * 3]


@pytest.mark.parametrize("frames", [3, 8])  # the paper's stack, and a longer agent.frame_stack
def test_frame_stack_matches_the_training_envs_catframes(world_factory, frames):
    """Validation feeds a policy exactly what training does: FrameStack equals the env's CatFrames."""
    import torch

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


def test_each_outcome_is_counted(base_cfg):
    # Facing the left wall 1.5 cm away: the first FF step (1.57 cm) touches it.
    collision = evaluate_layout(base_cfg, T1, [[0.05, 1.0, math.pi]], ConstantPolicy(FF))
    # 12 cm from the goal, facing it: two FF steps bring the centre within 0.1 m.
    goal = evaluate_layout(base_cfg, T1, [[1.12, 1.0, math.pi]], ConstantPolicy(FF))
    # Spinning in place never gains 1 cm on the goal: immobile after world.immobile.window steps.
    immobile = evaluate_layout(base_cfg, T1, [[0.5, 0.5, 0.0]], ConstantPolicy(TL))
    # Slow forward makes progress every step, so only the step limit can end it.
    timeout = evaluate_layout(base_cfg, T1, [[0.2, 1.0, 0.0]], ConstantPolicy(SF), max_steps=5)
    assert collision.counts() == {"success": 0, "collision": 1, "timeout": 0, "immobile": 0}
    assert collision.steps.tolist() == [1]
    assert goal.counts()["success"] == 1 and goal.steps.tolist() == [2]
    assert immobile.counts()["immobile"] == 1
    assert immobile.steps.tolist() == [base_cfg.world.immobile.window]
    assert timeout.counts()["timeout"] == 1 and timeout.steps.tolist() == [5]
    assert timeout.max_steps == 5


def test_finished_robots_leave_the_batch(base_cfg):
    starts = [
        [0.05, 1.0, math.pi],
        [0.05, 0.6, math.pi],  # collide at step 1
        [1.12, 1.0, math.pi],
        [1.0, 0.88, math.pi / 2],  # goal at step 2
        [0.3, 1.0, 0.0],
        [1.0, 1.7, -math.pi / 2],
    ]  # drive to the goal (~ 40 steps)
    spy = Spy(ConstantPolicy(FF))
    result = evaluate_layout(base_cfg, T1, starts, spy)
    assert spy.sizes[:3] == [6, 4, 2]
    assert spy.sizes == sorted(spy.sizes, reverse=True)
    assert len(spy.sizes) == result.steps.max()
    assert result.counts() == {"success": 4, "collision": 2, "timeout": 0, "immobile": 0}
    # Trajectories: step 0 is the start, one row per step taken.
    for i, path in enumerate(result.trajectories):
        assert path.shape == (result.steps[i] + 1, 2)
        assert np.allclose(path[0], starts[i][:2])
    assert result.robot_steps == sum(spy.sizes)


def test_policy_returning_the_wrong_shape_is_named(base_cfg):
    class Bad:
        name = "bad"

        def act(self, stack):
            return np.zeros(len(stack) + 1, dtype=np.int64)

    with pytest.raises(ValueError, match="policy 'bad'"):
        evaluate_layout(base_cfg, T1, [[0.5, 0.5, 0.0]], Bad())


def _tiny_cfg(*overrides: str):
    return load_config(["validation.max_starts=8", "validation.envs=[t1]", *overrides])


def test_suite_result_matches_the_json_contract(base_cfg):
    cfg = _tiny_cfg("world.max_steps=60")
    wall = make_layout({"type": "rectangle", "x": 0.6, "y": 1.0, "width": 0.05, "height": 0.6}, name="WALL")
    result = evaluate_suite(cfg, RandomPolicy(6, seed=1), [T1, wall])
    payload = json.loads(json.dumps(result.to_dict(), allow_nan=False))
    assert payload["policy"] == "random" and isinstance(payload["wall_s"], float)
    assert [env["name"] for env in payload["envs"]] == ["T1", "WALL"]
    for env in payload["envs"]:
        assert env["episodes"] == 8
        assert sum(env[k] for k in RESULT_OUTCOMES) == env["episodes"]
        assert all(isinstance(env[k], int) for k in ("episodes", *RESULT_OUTCOMES))
        assert isinstance(env["success_rate"], float)
        assert env["success_rate"] == pytest.approx(env["success"] / env["episodes"])
    assert payload["episodes"] == 16


def test_stop_at_first_failure_plays_in_order_and_stops(base_cfg):
    cfg = _tiny_cfg()
    spin = ConstantPolicy(TL, name="spin")  # never reaches the goal
    stopped = evaluate_suite(cfg, spin, [T1, Layout("T1B")], stop_at_first_failure=True)
    assert stopped.names == ["T1"] and stopped.stopped_early
    assert stopped.first_failure() == "T1" and stopped.planned == ["T1", "T1B"]
    full = evaluate_suite(cfg, spin, [T1, Layout("T1B")], stop_at_first_failure=0.0)
    assert full.names == ["T1", "T1B"] and not full.stopped_early


def test_suite_from_the_config_uses_the_start_protocol(base_cfg):
    result = evaluate_suite(_tiny_cfg("validation.max_steps=20"), ConstantPolicy(TL), keep_trajectories=False)
    (t1,) = result.layouts
    assert t1.name == "T1" and t1.episodes == 8 and t1.trajectories is None
    assert np.allclose(t1.starts[0, :2], [0.1, 0.1])  # the protocol starts at the lower-left corner
    assert t1.counts()["timeout"] == 8  # 20 steps < the immobile window


def test_empty_suite_and_bad_threshold_are_config_errors(base_cfg):
    with pytest.raises(ConfigError, match="validation.envs"):
        evaluate_suite(base_cfg, ConstantPolicy(FF), [])
    with pytest.raises(ConfigError, match="p_success"):
        evaluate_suite(base_cfg, ConstantPolicy(FF), [T1], stop_at_first_failure=1.5)


def test_figures_are_written(base_cfg, tmp_path):
    cfg = _tiny_cfg()
    block = make_layout({"type": "circle", "x": 0.5, "y": 0.5, "radius": 0.1}, name="BLOCK")
    from fbcl.agents.apf import ApfPolicy
    from fbcl.world.robot import RobotSpec

    result = evaluate_suite(cfg, ApfPolicy(RobotSpec.from_config(cfg.robot)), [T1, block])
    assert isinstance(result, SuiteResult)
    written = write_figures(result, tmp_path / "figs")
    assert sorted(p.name for p in written) == ["failure_BLOCK.png", "failure_T1.png", "trajectories.png"]
    for path in written:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "point, kind, nearest",
    [
        ((1.30, 1.30), "rectangle_corner", (1.40, 1.40)),  # beyond both half sizes: the corner
        ((1.50, 1.30), "rectangle_edge", (1.50, 1.40)),  # below the bottom edge
        ((0.40, 1.50), "circle", (0.45, 1.50)),
        ((1.98, 0.30), "wall", (2.00, 0.30)),
    ],
)
def test_nearest_contact_names_the_feature(point, kind, nearest):
    from fbcl.layouts.geometry import CONTACT_KINDS, ObstacleArrays, nearest_contact

    obstacles = ObstacleArrays.from_layout(make_layout(*SHELF_AND_POST))
    kinds, xy = nearest_contact(np.array([point]), obstacles, (2.0, 2.0))
    assert CONTACT_KINDS[kinds[0]] == kind
    assert xy[0] == pytest.approx(nearest, abs=1e-12)


def test_nearest_contact_finds_a_rotated_corner():
    from fbcl.layouts.geometry import CONTACT_KINDS, ObstacleArrays, nearest_contact

    square = {"type": "rectangle", "x": 1.0, "y": 1.0, "width": 0.2, "height": 0.2, "yaw": math.pi / 4}
    obstacles = ObstacleArrays.from_layout(make_layout(square))
    tip = 1.0 + 0.1 * math.sqrt(2)  # the corner on the +x axis after the 45° turn
    kinds, xy = nearest_contact(
        np.array([[tip + 0.01, 1.0], [1.0 + 0.1 * math.sqrt(2) / 2 + 0.01, 1.06]]), obstacles, (2.0, 2.0)
    )
    assert [CONTACT_KINDS[k] for k in kinds] == ["rectangle_corner", "rectangle_edge"]
    assert xy[0] == pytest.approx((tip, 1.0), abs=1e-12)


# A 20 cm box (corners at 1.4 and 1.6) and a 5 cm post; the goal at (1, 1) stays clear of both.
SHELF_AND_POST = (
    {"type": "rectangle", "x": 1.5, "y": 1.5, "width": 0.2, "height": 0.2, "yaw": 0.0},
    {"type": "circle", "x": 0.5, "y": 1.5, "radius": 0.05},
)


def test_collisions_say_what_was_hit_where_and_after_which_action(base_cfg):
    layout = make_layout(*SHELF_AND_POST)
    starts = [
        [1.20, 1.37, 0.0],  # 3 cm below the box's lower-left corner: its side clips the corner
        [1.50, 1.10, math.pi / 2],  # straight up into the box's bottom edge
        [0.30, 1.50, 0.0],  # straight at the post
        [1.80, 0.30, 0.0],  # straight at the right wall
    ]
    result = evaluate_layout(base_cfg, layout, starts, ConstantPolicy(FF))
    assert result.counts()["collision"] == 4
    detail = result.collisions()
    assert detail == {
        "hit": {"circle": 1, "rectangle_edge": 1, "rectangle_corner": 1, "wall": 1},
        "body": {"front": 3, "side": 1, "rear": 0},
        "last_action": {"FF": 4},
    }
    assert result.to_dict()["collisions"] == detail

    from fbcl.commands.validate import collision_table

    suite = SuiteResult(policy="constant", layouts=[result], wall_s=result.wall_s)
    text = collision_table(suite)
    assert "rectangle_corner" in text and "FF 4" in text
    no_collision = evaluate_layout(base_cfg, T1, [[1.12, 1.0, math.pi]], ConstantPolicy(FF))
    assert no_collision.collisions()["hit"] == {"circle": 0, "rectangle_edge": 0, "rectangle_corner": 0, "wall": 0}
    assert collision_table(SuiteResult(policy="constant", layouts=[no_collision], wall_s=0.0)) is None
