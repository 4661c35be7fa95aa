"""Algorithm 2: count statistics over seeds, jitter scale, rejections, determinism, source record."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fbcl.config.mutation import MutationConfig
from fbcl.layouts.checks import layout_violations
from fbcl.layouts.model import Circle, Layout, LayoutError, Rectangle
from fbcl.layouts.mutate import derive_seed, mutate_layout
from fbcl.layouts.resolve import resolve_layout_ref

PAPER = MutationConfig()  # σ_n = 8, σ_x = σ_y = 0.1 m, σ_r = 0.01 m (conf/mutation/paper.yaml)
SEEDS = range(400)


@pytest.fixture(scope="module")
def v3():
    return resolve_layout_ref("v3")  # 40 circles: the n >= 1 clamp almost never binds (-4.9 σ_n)


@pytest.fixture(scope="module")
def v3_children(v3):
    return [mutate_layout(v3, s, PAPER, f"T{s}") for s in SEEDS]


def test_count_change_statistics(v3, v3_children):
    """round(N(0, σ_n²)) over 400 seeds: mean 0 and variance σ_n² + 1/12 (rounding) = 64.08.

    Tolerances are 4 standard errors: mean ± 4·8/√400 = ±1.6, variance ± 4·64·√(2/399) = ±18.
    Seeds 0..399 are fixed, so the test is deterministic (measured: mean 0.34, variance 56.6).
    """
    assert all(c.source["restarts_used"] == 0 for c in v3_children)  # V3 never needs a rerun
    delta = np.array([len(c.obstacles) - len(v3.obstacles) for c in v3_children])
    assert np.array_equal(delta, [c.source["count_change"] for c in v3_children])
    assert abs(delta.mean()) < 1.6
    assert abs(delta.var(ddof=1) - 64.08) < 18
    assert delta.min() < -10 and delta.max() > 10  # the tails are really there


def test_clamp_keeps_at_least_one_obstacle():
    parent = Layout(name="ONE", obstacles=(Circle(0.4, 0.4, 0.03), Circle(1.6, 1.6, 0.03)))
    counts = [len(mutate_layout(parent, s, PAPER, "C").obstacles) for s in range(200)]
    assert min(counts) == 1
    # about P(N(0, 64) < -1.5) = 43 % of draws clamp for a 2-obstacle parent: the count is biased up
    assert 0.3 < np.mean([c == 1 for c in counts]) < 0.6


def test_jitter_scale_matches_sigmas(v3):
    """With σ_n = 0 every child keeps the parent's obstacles in order: position and radius changes
    are N(0, σ²) except where a redraw replaced the first draw (rare for V3)."""
    cfg = MutationConfig(sigma_n=0.0)
    dx, dr = [], []
    for s in range(60):
        child = mutate_layout(v3, s, cfg, "J")
        assert len(child.obstacles) == len(v3.obstacles)
        for a, b, tries in zip(v3.obstacles, child.obstacles, child.source["attempts"]):
            if tries == 1:
                dx += [b.x - a.x, b.y - a.y]
                dr.append(b.radius - a.radius)
    assert np.std(dx) == pytest.approx(0.1, rel=0.08)
    assert np.std(dr) == pytest.approx(0.01, rel=0.1)
    assert abs(np.mean(dx)) < 0.01


def test_children_are_valid_and_recorded(v3, v3_children):
    for child in v3_children[:100]:
        assert layout_violations(child) == []  # no overlap, inside, goal clear, sizes > 0
    child = v3_children[7]
    src = child.source
    assert src["kind"] == "mutation" and src["parent"] == "V3" and src["seed"] == 7
    assert (src["sigma_n"], src["sigma_x"], src["sigma_y"], src["sigma_r"]) == (8.0, 0.1, 0.1, 0.01)
    assert src["n"] == len(child.obstacles) == src["n_parent"] + src["count_change"]
    assert len(src["attempts"]) == src["n"] and src["attempts_total"] == sum(src["attempts"])
    assert len(src["duplicated"]) == max(0, src["count_change"])
    assert len(src["dropped"]) == max(0, -src["count_change"])
    assert child.name == "T7"


def test_same_parent_and_seed_same_layout(v3):
    a = mutate_layout(v3, 12, PAPER, "A")
    b = mutate_layout(v3, 12, PAPER, "A")
    assert a == b
    assert mutate_layout(v3, 13, PAPER, "A").obstacles != a.obstacles


def test_rectangles_jitter_both_sides_and_keep_yaw():
    parent = Layout(name="R", obstacles=(Rectangle(0.5, 0.5, 0.2, 0.1, 0.7), Rectangle(1.5, 1.5, 0.1, 0.3, -0.2)))
    child = mutate_layout(parent, 3, MutationConfig(sigma_n=0.0), "RC")
    for a, b in zip(parent.obstacles, child.obstacles):
        assert isinstance(b, Rectangle) and b.yaw == a.yaw
        assert b.width != a.width and b.height != a.height


def test_offending_obstacles_are_redrawn():
    """Overlap, leaving the arena and blocking the goal are each redrawn (never kept)."""
    # two circles on top of each other next to the goal and a wall: most first draws offend
    parent = Layout(name="P", obstacles=(Circle(1.2, 1.0, 0.05), Circle(1.2, 1.0, 0.05), Circle(0.06, 1.0, 0.05)))
    redraws = 0
    for s in range(50):
        child = mutate_layout(parent, s, MutationConfig(sigma_n=0.0, sigma_x=0.05, sigma_y=0.05), "C")
        assert layout_violations(child) == []
        redraws += child.source["attempts_total"] - len(child.obstacles)
    assert redraws > 20


def test_bounded_attempts_then_clear_error():
    # σ = 0: the only obstacle stays on the goal whatever is drawn
    parent = Layout(name="STUCK", obstacles=(Circle(1.0, 1.0, 0.05),))
    cfg = MutationConfig(sigma_n=0.0, sigma_x=0.0, sigma_y=0.0, sigma_r=0.0, max_attempts=5, restarts=2)
    with pytest.raises(LayoutError) as info:
        mutate_layout(parent, 0, cfg, "T")
    text = str(info.value)
    for fragment in (
        "Algorithm 2 (STUCK -> T, seed 0)",
        "3 run(s)",
        "mutation.max_attempts=5",
        "obstacle 0 of 1",
        "STUCK obstacles[0]",
        "from the goal",
        "after 5 draws",
    ):
        assert fragment in text, text
    wide = Layout(name="WIDE", obstacles=(Circle(1.0, 0.5, 0.3),))
    with pytest.raises(LayoutError, match="leaves the arena"):
        mutate_layout(
            wide,
            0,
            MutationConfig(sigma_n=0, sigma_x=0, sigma_y=0, sigma_r=0, max_attempts=3),
            "T",
            size=(0.5, 0.5),
            goal=(0.25, 0.25),
        )


def test_restarts_rescue_crowded_parents():
    v7 = resolve_layout_ref("v7")  # 14 circles of 5-20 cm: about a third of the runs restart
    children = [mutate_layout(v7, s, PAPER, "T") for s in range(30)]
    assert any(c.source["restarts_used"] > 0 for c in children)
    assert all(layout_violations(c) == [] for c in children)


def test_non_positive_and_tiny_sizes_rejected():
    parent = Layout(name="SMALL", obstacles=(Circle(0.5, 0.5, 0.002), Circle(1.5, 1.5, 0.002)))
    child = mutate_layout(parent, 1, MutationConfig(sigma_n=0.0), "S")
    assert all(o.radius > 0 for o in child.obstacles) and child.source["attempts_total"] > 2
    floor = mutate_layout(parent, 1, MutationConfig(sigma_n=0.0, min_size=0.005), "S")
    assert all(o.radius >= 0.005 for o in floor.obstacles)


@pytest.mark.parametrize(
    "cfg, fragment",
    [
        (
            {"sigma_n": -1.0, "sigma_x": 0.1, "sigma_y": 0.1, "sigma_r": 0.01, "max_attempts": 5, "min_gap": 0.0},
            "mutation.sigma_n: -1.0 must be >= 0",
        ),
        (
            {"sigma_x": 0.1, "sigma_y": 0.1, "sigma_r": 0.01, "max_attempts": 5, "min_gap": 0.0},
            "mutation.sigma_n is missing",
        ),
        (
            {"sigma_n": 8, "sigma_x": 0.1, "sigma_y": 0.1, "sigma_r": 0.01, "max_attempts": 0, "min_gap": 0.0},
            "mutation.max_attempts: 0 must be an integer >= 1",
        ),
    ],
)
def test_bad_mutation_config(cfg, fragment):
    with pytest.raises(LayoutError, match=fragment.replace("(", r"\(").replace(".", r"\.")):
        mutate_layout(Layout(name="P", obstacles=(Circle(0.5, 0.5, 0.05),)), 0, cfg, "T")


def test_empty_parent_and_bad_seed():
    with pytest.raises(LayoutError, match="has none"):
        mutate_layout(Layout(name="T1"), 0, PAPER, "T")
    with pytest.raises(LayoutError, match="seed"):
        mutate_layout(Layout(name="P", obstacles=(Circle(0.5, 0.5, 0.05),)), 1.5, PAPER, "T")


def test_derive_seed_is_stable_and_distinct():
    assert derive_seed(0, 1) == derive_seed(0, 1)
    seeds = {derive_seed(r, k) for r in range(5) for k in range(20)}
    assert len(seeds) == 100 and all(0 <= s < 2**32 for s in seeds)
    assert math.isfinite(derive_seed(3, 4))


@pytest.mark.parametrize("name", [f"v{i}" for i in range(1, 10)])
def test_fine_preset_keeps_every_validation_layouts_structure(name):
    """conf/mutation/fine.yaml (the CPU default): each child obstacle stays within 5 σ = 5 cm of a
    parent obstacle of its shape, so a grid's child is a grid with gaps, and no V fails to mutate."""
    from fbcl.config.loader import load_config

    fine = load_config(["mutation=fine"]).mutation
    assert (fine.sigma_x, fine.sigma_y) == (0.01, 0.01)
    parent = resolve_layout_ref(name)
    centres = {
        kind: np.array([[o.x, o.y] for o in parent.obstacles if isinstance(o, kind)]).reshape(-1, 2)
        for kind in (Circle, Rectangle)
    }
    for seed in range(3):
        child = mutate_layout(parent, seed, fine, "T2")
        assert layout_violations(child) == []
        for o in child.obstacles:
            nearest = np.hypot(*(centres[type(o)] - [o.x, o.y]).T).min()
            assert nearest < 0.05, (name, seed, o)
        assert abs(len(child.obstacles) - len(parent.obstacles)) <= 5 * fine.sigma_n


@pytest.mark.parametrize("overrides, sigma_xy", [([], 0.01), (["experiment=paper"], 0.1), (["mutation=paper"], 0.1)])
def test_default_mutation_is_fine_and_the_paper_preset_restores_the_papers(overrides, sigma_xy):
    from fbcl.config.loader import load_config

    mutation = load_config(overrides).mutation
    assert (mutation.sigma_x, mutation.sigma_y, mutation.sigma_n, mutation.sigma_r) == (sigma_xy, sigma_xy, 8.0, 0.01)
