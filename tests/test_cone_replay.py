"""benchmarks/cone_replay.py: replays fbcl validate's rollouts and counts, per sensor cone, the
collisions whose obstacle the cone read in the steps before (the IR sensors: tests/test_ir_sensors.py)."""

from __future__ import annotations

import dataclasses
import importlib.util
import json

import numpy as np
import pytest
import torch
from conftest import REPO

from fbcl.config.loader import load_config
from fbcl.world import RobotSpec, World


def cone(robot: RobotSpec, rays: int, aperture: float) -> RobotSpec:
    return dataclasses.replace(robot, sensor_rays=rays, sensor_aperture=aperture)


REPLAY = REPO / "benchmarks" / "cone_replay.py"
REACH = 0.04  # m, the IR range


@pytest.fixture(scope="module")
def cone_replay():
    spec = importlib.util.spec_from_file_location("cone_replay", REPLAY)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class Forward:
    """Always FF: drives into whatever lies ahead, so a small suite has collisions to count."""

    name = "forward"

    def act(self, stack: np.ndarray) -> np.ndarray:
        return np.zeros(len(stack), dtype=np.int64)


def test_cone_replay_plays_validate_and_counts_what_each_cone_read(cone_replay):
    from fbcl.evaluation.runner import evaluate_layout, validation_max_steps
    from fbcl.layouts.resolve import arena_params
    from fbcl.layouts.suite import load_suite, validation_starts

    cfg = load_config(["validation.envs=[v2]", "validation.max_starts=60"])
    (layout,) = load_suite(cfg.validation, **arena_params(cfg))
    cones = [(1, 0.0), (3, 0.77), (5, 1.0)]
    out = cone_replay.replay_layout(cfg, layout, Forward(), cones)
    # The rollout is fbcl validate's: the same outcomes from the same starts.
    robot, spec = cone_replay.specs_from_config(cfg, layout)
    starts = validation_starts(cfg.validation, layout, robot.radius, size=spec.size)
    reference = evaluate_layout(cfg, layout, starts, Forward(), max_steps=validation_max_steps(cfg), seed=0)
    assert out["collisions"] == int((reference.outcome == 2).sum()) > 10
    assert out["episodes"] == 60 and sum(out["outcomes"].values()) == 60
    assert sum(out["hit"].values()) == out["collisions"]
    # seen_any against the world's own readings at the same poses (World._sense, the env's path).
    world, poses, outcome, last = cone_replay.play_poses(cfg, layout, Forward(), robot, spec)
    world.close()
    collided = np.flatnonzero(outcome == 2)
    for rays, aperture in cones:
        row = out["cones"][f"{rays}:{aperture:g}"]
        assert row["rays_per_step"] == 60 * 8 * rays
        view = cone(robot, rays, aperture)
        seen = 0
        with World(view, spec, layout, 3) as probe:
            for j in collided:
                steps_before = range(max(0, last[j] - 3), last[j])
                idx = np.arange(len(steps_before))
                probe.x[idx], probe.y[idx], probe.heading[idx] = poses[list(steps_before), j].T
                probe._sense(idx)
                seen += bool((probe.sensors[idx] < REACH).any())
        assert row["seen_any"] == seen
        assert 0 < row["seen_hit"] <= row["seen_any"] <= out["collisions"]
    # A cone with an odd number of rays holds the single ray, so it sees at least what that saw.
    assert out["cones"]["3:0.77"]["seen_any"] >= out["cones"]["1:0"]["seen_any"]
    # seen_spot: readings within `spot` of the touched point; any reading at all when spot is huge
    # (the arena is 2 m across), none when it is 0 (no reading lies exactly on the contact point).
    wide = cone_replay.replay_layout(cfg, layout, Forward(), cones, spot=10.0)
    none = cone_replay.replay_layout(cfg, layout, Forward(), cones, spot=0.0)
    for label, row in out["cones"].items():
        assert wide["cones"][label]["seen_spot"] == row["seen_any"]
        assert none["cones"][label]["seen_spot"] == 0
        assert row["seen_spot"] <= row["seen_any"]
    assert out["cones"]["3:0.77"]["seen_spot"] >= out["cones"]["1:0"]["seen_spot"]


def test_cone_replay_main_prints_json_and_a_table(cone_replay, tmp_path, capsys):
    from omegaconf import OmegaConf

    from fbcl.agents.dqn import DQNAgent, observation_scale

    cfg = load_config(["experiment=smoke"])
    torch.manual_seed(0)
    path = tmp_path / "agent.pt"
    DQNAgent(OmegaConf.to_object(cfg.agent), 30, 6, observation_scale(2.83, 0.04, 8)).save(str(path))
    args = [str(path), "--layouts", "v8", "--cones", "3:0.4", "validation.max_starts=8", "robot.sensor_rays=1"]
    payload = cone_replay.main(args)  # rolled out with the single rays, as docs/results.md's table
    printed = capsys.readouterr().out
    assert json.loads(printed[: printed.rindex("}") + 1]) == payload
    assert list(payload["layouts"]) == ["V8"] and payload["rollout_sensor"] == {"rays": 1, "aperture": 0.0}
    assert list(payload["layouts"]["V8"]["cones"]) == ["1:0", "3:0.4"]  # the single rays always, first
    header, _, *rows = printed.splitlines()[-4:]
    assert "seen_hit" in header and [r.split()[:2] for r in rows] == [["V8", "1:0"], ["V8", "3:0.4"]]


@pytest.mark.parametrize("text", ["3", "0:0", "3:-1", "3:3.2", "x:y"])
def test_cone_replay_refuses_bad_cones(cone_replay, text):
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match="cone"):
        cone_replay.parse_cone(text)


def test_cone_replay_reads_one_ray_as_the_single_rays_whatever_the_aperture(cone_replay):
    assert cone_replay.parse_cone("1:0.5") == cone_replay.BASELINE == (1, 0.0)
