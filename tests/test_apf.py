"""The APF baseline: its action mapping on hand-made states, and its qualitative pattern in real worlds."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import make_layout

from fbcl.agents.apf import ActionRoles, ApfPolicy
from fbcl.agents.policy import policy_from_config
from fbcl.config.loader import load_config
from fbcl.config.policy import ApfConfig
from fbcl.errors import ConfigError
from fbcl.evaluation import evaluate_layout
from fbcl.layouts.model import Layout
from fbcl.layouts.suite import validation_starts

FF, SF, TR, TL, OR, OL = range(6)
RANGE = 0.04


def state(d: float = 1.0, theta: float = 0.0, **readings: float) -> np.ndarray:
    """One observation [d, θ, ps0..ps7]; readings given as ps0=..., default nothing seen."""
    ps = [readings.get(f"ps{i}", RANGE) for i in range(8)]
    return np.array([d, theta, *ps], dtype=np.float32)


def stack(*states: np.ndarray) -> np.ndarray:
    """A (1, 30) stack, oldest first; fewer states are padded with the first (CatFrames 'same')."""
    frames = [states[0]] * (3 - len(states)) + list(states)
    return np.concatenate(frames)[None, :]


@pytest.fixture(scope="module")
def apf(robot) -> ApfPolicy:
    return ApfPolicy(robot)


def test_roles_come_from_wheel_speeds(robot):
    roles = ActionRoles.from_robot(robot)
    # OR drives only the right wheel, so it arcs left; OL arcs right.
    assert (roles.fast, roles.slow, roles.spin_right, roles.spin_left, roles.arc_left, roles.arc_right) == (
        FF,
        SF,
        TR,
        TL,
        OR,
        OL,
    )


@pytest.mark.parametrize("theta, action", [(0.0, FF), (0.5, OR), (-0.5, OL), (2.5, TL), (-2.5, TR)])
def test_free_space_heads_for_the_goal(apf, theta, action):
    assert apf.act(stack(state(theta=theta))).tolist() == [action]


def test_anything_seen_ahead_or_beside_slows_down(apf):
    assert apf.act(stack(state(ps2=0.035))).tolist() == [SF]  # right side: a weak push, go slow
    assert apf.act(stack(state(ps3=0.01, ps4=0.01))).tolist() == [FF]  # behind: pushes straight on


def test_close_obstacle_front_right_turns_left(apf):
    action = apf.act(stack(state(ps0=0.006, ps1=0.01)))[0]
    assert action in (TL, OR)


def test_keeps_spinning_the_way_it_spun(apf, robot):
    # Obstacle dead ahead, goal straight behind it: φ ≈ ±π, the side picked by the rays' asymmetry.
    now = state(theta=0.1, ps0=0.0075, ps7=0.008)
    # The previous step spun right: same goal distance, bearing larger by the spin (0.066 rad).
    before = state(theta=0.1 - 0.066, ps0=0.0075, ps7=0.008)
    memoryless = ApfPolicy(robot, dataclasses.replace(ApfConfig(), keep_turning=False))
    assert memoryless.act(stack(now)).tolist() == [TL]
    assert apf.act(stack(before, now)).tolist() == [TR]


def test_batches_are_vectorized(apf):
    batch = np.concatenate([stack(state(theta=t)) for t in (0.0, 2.5, -2.5, 0.5)])
    assert apf.act(batch).tolist() == [FF, TL, TR, OR]
    assert apf.act(batch).dtype == np.int64


def test_bad_parameters_name_the_key(robot):
    with pytest.raises(ConfigError, match=r"policy\.apf\.repulsive_gain"):
        ApfPolicy(robot, dataclasses.replace(ApfConfig(), repulsive_gain=-1.0))
    with pytest.raises(ConfigError, match=r"policy\.apf\.turn_arc"):
        ApfPolicy(robot, dataclasses.replace(ApfConfig(), turn_arc=2.0, turn_in_place=1.0))


def test_config_builds_the_apf(base_cfg):
    cfg = load_config(["policy=apf", "policy.apf.turn_arc=0.2"])
    policy = policy_from_config(cfg)
    assert isinstance(policy, ApfPolicy) and policy.name == "apf" and policy.cfg.turn_arc == 0.2


def _ring_starts(n: int, radius: float = 0.8, seed: int = 3) -> np.ndarray:
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    headings = np.random.default_rng(seed).uniform(-math.pi, math.pi, n)
    return np.column_stack([1 + radius * np.cos(a), 1 + radius * np.sin(a), headings])


def test_reaches_the_goal_from_everywhere_in_an_empty_arena(base_cfg, apf):
    result = evaluate_layout(base_cfg, Layout("T1"), _ring_starts(16), apf)
    assert result.counts()["success"] == 16


def _grid(gap: float, r: float = 0.025, lo: float = 0.4, hi: float = 1.6, name: str = "GRID") -> Layout:
    pitch = 2 * r + gap
    centres = np.arange(lo, hi + 1e-9, pitch)
    obstacles = [
        {"type": "circle", "x": float(x), "y": float(y), "radius": r}
        for x in centres
        for y in centres
        if math.hypot(x - 1, y - 1) > 0.1 + r + 0.05
    ]
    return make_layout(*obstacles, name=name)


def test_stuck_more_in_a_dense_layout_than_a_sparse_one(base_cfg, apf):
    """The paper's pattern: APF does well among scattered obstacles and falls into local minima
    (immobile or timeout, not collisions) in a tight grid."""
    sparse = make_layout(
        *(
            {"type": "circle", "x": x, "y": y, "radius": 0.025}
            for x, y in ((0.5, 0.7), (1.4, 0.5), (0.6, 1.5), (1.5, 1.3), (1.0, 0.45))
        ),
        name="SPARSE",
    )
    dense = _grid(0.09, name="DENSE")
    protocol = load_config(["validation.starts.per_side=6"]).validation  # 24 starts on the square
    results = {}
    for layout in (sparse, dense):
        starts = validation_starts(protocol, layout, robot_radius=0.035)
        results[layout.name] = evaluate_layout(base_cfg, layout, starts, apf, keep_trajectories=False)
    stuck = {name: r.counts()["immobile"] + r.counts()["timeout"] for name, r in results.items()}
    assert results["SPARSE"].success_rate >= 0.9
    assert results["DENSE"].success_rate <= 0.3
    assert stuck["DENSE"] > stuck["SPARSE"]
    assert stuck["DENSE"] > results["DENSE"].counts()["collision"]
