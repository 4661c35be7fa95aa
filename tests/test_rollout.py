"""``fbcl rollout``: the scripted contract (unchanged) and policy-driven rollouts with JSON or PNG out."""

from __future__ import annotations

import json
import math

import pytest

from fbcl.commands import rollout
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError

STEP_KEYS = {"x", "y", "heading", "sensors", "reward", "done", "reason"}


def test_scripted_contract(tmp_path):
    out = tmp_path / "steps.json"
    payload = rollout.run(load_config(["rollout.start=[0.5,1.0,0.0]", "rollout.actions=[FF,FF,TL]", f"out={out}"]))
    assert json.loads(out.read_text()) == payload
    steps = payload["steps"]
    assert payload["actions"] == ["FF", "FF", "TL"] and len(steps) == 4
    assert all(set(s) == STEP_KEYS for s in steps)
    assert steps[0] == {
        "x": 0.5,
        "y": 1.0,
        "heading": 0.0,
        "sensors": [0.04] * 8,
        "reward": 0.0,
        "done": False,
        "reason": None,
    }
    assert steps[1]["x"] == pytest.approx(0.5157) and steps[3]["heading"] == pytest.approx(0.066)
    assert "robots" not in payload


def test_scripted_episode_ends_at_a_collision():
    payload = rollout.run(load_config(["rollout.start=[[0.05,1.0,3.14159],[0.5,1.0,0.0]]", "rollout.actions=[FF,FF]"]))
    first, second = (r["steps"] for r in payload["robots"])
    assert len(first) == 2 and first[-1]["done"] and first[-1]["reason"] == "collision"
    assert len(second) == 3 and second[-1]["reason"] is None


def test_policy_drives_robots_to_the_goal(tmp_path):
    out = tmp_path / "apf.json"
    payload = rollout.run(load_config(["policy=apf", "rollout.start=[[0.3,1.0,0.0],[1.7,1.6,3.0]]", f"out={out}"]))
    assert payload["policy"] == "apf" and payload["layout"] == "T1"
    for robot in payload["robots"]:
        steps = robot["steps"]
        assert set(steps[0]) == STEP_KEYS | {"action"} and steps[0]["action"] is None
        assert steps[-1]["reason"] == "goal" and steps[-1]["done"]
        assert not any(s["done"] for s in steps[:-1])
        assert math.hypot(steps[-1]["x"] - 1.0, steps[-1]["y"] - 1.0) <= 0.1
    assert payload["steps"] == payload["robots"][0]["steps"]


def test_policy_rollout_stops_at_rollout_max_steps():
    payload = rollout.run(load_config(["policy=apf", "rollout.start=[0.2,0.2,0.0]", "rollout.max_steps=3"]))
    assert len(payload["steps"]) == 4 and payload["steps"][-1]["reason"] == "timeout"


def test_png_of_the_trajectories(tmp_path):
    out = tmp_path / "paths.png"
    rollout.run(load_config(["policy=apf", "rollout.start=[[0.3,0.3,0.0],[1.7,1.7,0.0]]", f"out={out}"]))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["policy=apf"], r"rollout\.start: give a start pose"),
        (["rollout.start=[0.5,1.0]"], r"rollout\.start: .* must be \[x, y, heading\]"),
        (["rollout.start=[0.5,1.0,0.0]", "out=x.csv"], r"out: 'x\.csv' must end in one of"),
        (["rollout.start=[0.5,1.0,0.0]", "rollout.actions=[FF,XX]"], r"rollout\.actions\[1\]: unknown action 'XX'"),
        (["rollout.start=[0.5,1.0,0.0]", "policy=checkpoint"], r"policy\.path"),
        (["rollout.start=[0.01,1.0,0.0]"], r"rollout\.start: pose .* inside or touching"),
    ],
)
def test_bad_input(overrides, message):
    with pytest.raises(ConfigError, match=message):
        rollout.run(load_config(overrides))
