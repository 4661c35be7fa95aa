"""Layout checks: exact gaps (rectangles included), arena, min_gap, goal region, starts, bad files."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fbcl.layouts.checks import check_layout, layout_violations, reachable_mask, straight_line_blocked
from fbcl.layouts.geometry import min_pair_gap, obstacle_gap
from fbcl.layouts.model import Circle, Layout, LayoutError, Rectangle, layout_from_dict
from fbcl.layouts.resolve import layout_from_config, load_layout_file


def lay(*obstacles, **extra) -> Layout:
    return Layout(name=extra.pop("name", "TEST"), obstacles=tuple(obstacles), **extra)


def _sampled_gap(a, b, n=400) -> float:
    """Brute force: distance between boundary samples (an upper bound that converges to the gap)."""

    def boundary(o):
        t = np.linspace(0, 2 * math.pi, n, endpoint=False)
        if isinstance(o, Circle):
            return np.column_stack([o.x + o.radius * np.cos(t), o.y + o.radius * np.sin(t)])
        c = np.asarray(o.corners())
        s = np.linspace(0, 1, n // 4, endpoint=False)[:, None]
        return np.vstack([c[i] + (c[(i + 1) % 4] - c[i]) * s for i in range(4)])

    pa, pb = boundary(a), boundary(b)
    return float(np.sqrt(((pa[:, None, :] - pb[None, :, :]) ** 2).sum(-1)).min())


# ------------------------------------------------------------------------------------- geometry
def test_gap_circles_and_axis_rectangles_exact():
    assert obstacle_gap(Circle(0, 0, 0.1), Circle(0.5, 0, 0.2)) == pytest.approx(0.2)
    assert obstacle_gap(Circle(0, 0, 0.1), Circle(0.15, 0, 0.1)) == pytest.approx(-0.05)
    assert obstacle_gap(Circle(0, 0, 0.1), Rectangle(0.5, 0, 0.2, 0.2)) == pytest.approx(0.3)
    # corner region: distance to the corner point
    assert obstacle_gap(Circle(0, 0, 0.1), Rectangle(0.5, 0.5, 0.2, 0.2)) == pytest.approx(math.hypot(0.4, 0.4) - 0.1)
    assert obstacle_gap(Rectangle(0, 0, 0.2, 0.2), Rectangle(0.5, 0, 0.2, 0.4)) == pytest.approx(0.3)
    assert obstacle_gap(Rectangle(0, 0, 0.2, 0.2), Rectangle(0.15, 0, 0.2, 0.2)) < 0


def test_gap_rotated_rectangles_corner_to_edge():
    diamond = Rectangle(0.0, 0.0, 0.2, 0.2, math.pi / 4)  # corner at x = 0.1*sqrt(2)
    box = Rectangle(0.5, 0.0, 0.2, 0.2)
    assert obstacle_gap(diamond, box) == pytest.approx(0.4 - 0.1 * math.sqrt(2))
    # a rotated pair whose bounding circles overlap but the rectangles do not
    a, b = Rectangle(0, 0, 0.4, 0.05, 0.3), Rectangle(0.0, 0.2, 0.4, 0.05, 0.3)
    assert obstacle_gap(a, b) == pytest.approx(0.2 * math.cos(0.3) - 0.05, abs=1e-12)


_ob = st.one_of(
    st.builds(Circle, st.floats(0.3, 1.7), st.floats(0.3, 1.7), st.floats(0.01, 0.2)),
    st.builds(
        Rectangle,
        st.floats(0.3, 1.7),
        st.floats(0.3, 1.7),
        st.floats(0.02, 0.4),
        st.floats(0.02, 0.4),
        st.floats(-math.pi, math.pi),
    ),
)


@settings(max_examples=60, deadline=None)
@given(_ob, _ob)
def test_gap_matches_brute_force_when_apart(a, b):
    gap = obstacle_gap(a, b)
    assert gap == pytest.approx(obstacle_gap(b, a), abs=1e-12)
    if gap > 0.002:
        sampled = _sampled_gap(a, b)
        assert gap <= sampled + 1e-9  # never over-estimates
        assert sampled - gap < 0.004  # and sampling converges on it (400 samples per boundary)
    else:
        assert _sampled_gap(a, b) < 0.01 or gap < 0  # overlap/touch reported where they meet


# --------------------------------------------------------------------------------------- checks
def test_clean_layout_has_no_violations():
    layout = lay(Circle(0.5, 0.5, 0.05), Rectangle(1.5, 1.5, 0.2, 0.1, 0.4), min_gap=0.2, starts=((0.2, 0.2, 0.0),))
    assert layout_violations(layout) == []
    assert check_layout(layout) is layout


def test_overlap_names_indices_and_gap():
    layout = lay(Circle(0.5, 0.5, 0.05), Circle(1.5, 0.5, 0.05), Circle(0.55, 0.5, 0.05))
    problems = layout_violations(layout)
    assert len(problems) == 1
    assert "obstacles[0] and obstacles[2] overlap" in problems[0] and "-0.0500" in problems[0]


def test_min_gap_violation_names_measured_gap_and_limit():
    layout = lay(Circle(0.5, 0.5, 0.025), Circle(0.65, 0.5, 0.025), min_gap=0.12)
    (problem,) = layout_violations(layout)
    assert "obstacles[0] and obstacles[1]" in problem
    assert "0.1000 m < min_gap 0.12 m" in problem


def test_rectangle_min_gap_is_exact_not_bounding_circle():
    # rectangles 10 cm apart edge to edge although their bounding circles overlap
    layout = lay(Rectangle(0.5, 1.5, 0.6, 0.1), Rectangle(0.5, 1.3, 0.6, 0.1), min_gap=0.1)
    assert layout_violations(layout) == []
    assert min_pair_gap(layout.obstacles) == pytest.approx(0.1)
    tight = lay(Rectangle(0.5, 1.5, 0.6, 0.1), Rectangle(0.5, 1.31, 0.6, 0.1, 0.02), min_gap=0.1)
    assert any("< min_gap 0.1 m" in p for p in layout_violations(tight))


def test_out_of_arena():
    problems = layout_violations(lay(Circle(0.02, 1.0, 0.05), Rectangle(1.0, 1.98, 0.1, 0.1, 0.5)))
    assert len(problems) == 2
    assert "obstacles[0] (circle" in problems[0] and "leaves the arena [0, 2] x [0, 2] by 0.0300 m" in problems[0]
    assert "obstacles[1] (rectangle" in problems[1] and "leaves the arena" in problems[1]
    assert layout_violations(lay(Circle(0.05, 1.0, 0.05))) == []  # touching a wall is allowed


def test_goal_region_clear_definition():
    # robot radius 0.035 + goal radius 0.1: an obstacle edge must keep 0.135 m from the goal
    assert layout_violations(lay(Circle(1.0 + 0.135 + 0.05, 1.0, 0.05))) == []
    (problem,) = layout_violations(lay(Circle(1.0 + 0.13 + 0.05, 1.0, 0.05)))
    assert "goal region blocked" in problem and "obstacles[0]" in problem
    assert "0.1300 m from the goal" in problem and "needs 0.135 m clear" in problem
    # the layout's own goal overrides the world's
    moved = lay(Circle(1.0, 1.0, 0.05), goal=(0.4, 0.4))
    assert layout_violations(moved) == []
    assert "goal region blocked" in layout_violations(lay(Circle(0.45, 0.4, 0.02), goal=(0.4, 0.4)))[0]


def test_starts_must_be_free():
    layout = lay(Circle(0.5, 0.5, 0.05), starts=((0.5, 0.58, 0.0), (0.02, 1.0, 0.0), (3.0, 1.0, 0.0), (1.5, 1.5, 1.0)))
    problems = layout_violations(layout)
    assert any("starts[0]" in p and "inside or touching obstacles[0]" in p for p in problems)
    assert any("starts[1]" in p and "touches a wall" in p for p in problems)
    assert any("starts[2]" in p and "outside the arena" in p for p in problems)
    assert not any("starts[3]" in p for p in problems)


def test_check_layout_lists_every_violation():
    bad = lay(Circle(1.0, 1.0, 0.05), Circle(1.02, 1.0, 0.05), Circle(1.99, 0.5, 0.05), name="BAD")
    with pytest.raises(LayoutError) as info:
        check_layout(bad)
    text = str(info.value)
    assert text.startswith("layout BAD: ") and "violation(s)" in text
    assert "overlap" in text and "leaves the arena" in text and "goal region blocked" in text


def test_reachability_and_straight_lines():
    # a closed ring of touching bars around the goal: nothing outside reaches it
    top, bottom = Rectangle(1.0, 1.3, 0.65, 0.05), Rectangle(1.0, 0.7, 0.65, 0.05)
    left, right = Rectangle(0.7, 1.0, 0.05, 0.55), Rectangle(1.3, 1.0, 0.05, 0.55)
    ring = lay(top, bottom, left, right)
    assert layout_violations(ring) == []
    pts = np.array([[0.2, 0.2], [1.0, 1.0], [1.9, 1.0]])
    assert reachable_mask(ring, pts).tolist() == [False, True, False]
    assert straight_line_blocked(ring, pts[[0, 2]]).tolist() == [True, True]
    # a 9 cm opening in the right bar lets the 7 cm robot through
    gate = lay(top, bottom, left, Rectangle(1.3, 0.84, 0.05, 0.23), Rectangle(1.3, 1.16, 0.05, 0.23))
    assert layout_violations(gate) == []
    assert min_pair_gap(gate.obstacles) == pytest.approx(0.0)
    assert reachable_mask(gate, pts).tolist() == [True, True, True]
    assert straight_line_blocked(gate, np.array([[1.9, 1.0], [1.9, 1.5]])).tolist() == [False, True]


# ---------------------------------------------------------------------------------- bad files
def _write(tmp_path, text: str):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text, expected",
    [
        ("obstacles:\n  - {type: circle, x: 0.5, y: 0.5}\n", ["obstacles[0]", "missing field 'radius'"]),
        ("obstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: -0.1}\n", ["obstacles[0].radius", "must be > 0"]),
        (
            "obstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: 0.1, colour: red}\n",
            ["unknown field(s) ['colour']", "allowed"],
        ),
        ("obstacles:\n  - {type: hexagon, x: 0.5, y: 0.5}\n", ["'hexagon' is not an obstacle type", "circle"]),
        ("obstacle: []\n", ["unknown key(s) ['obstacle']"]),
        ("generator: {kind: spiral, seed: 1}\n", ["generator.kind: 'spiral'", "grid", "scattered", "warehouse"]),
        (
            "generator: {kind: grid, radius: 0.02, gap: 0.1, region: [0.2, 0.2, 1.8, 1.8], spacing: 2}\n",
            ["unknown field(s) ['spacing']", "'grid' generator", "allowed"],
        ),
        (
            "generator: {kind: scattered, seed: 1, count: 40, radius: 0.025, min_gap: 0.5}\n",
            ["impossible request", "40 circles", "min_gap 0.5 m"],
        ),
        ("generator: {kind: scattered, count: 4, radius: 0.025}\n", ["generator.seed is missing"]),
        (
            "obstacles:\n  - {type: circle, x: 1.05, y: 1.0, radius: 0.05}\n",
            ["goal region blocked", "obstacles[0]", "needs 0.135 m clear"],
        ),
        (
            "obstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: 0.05}\nstarts: [[0.5, 0.55, 0.0]]\n",
            ["starts[0]", "inside or touching obstacles[0]", "clearance"],
        ),
        (
            "obstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: 0.05}\n"
            "  - {type: rectangle, x: 0.58, y: 0.5, width: 0.1, height: 0.1}\n",
            ["obstacles[0] and obstacles[1] overlap"],
        ),
        (
            "min_gap: 0.2\nobstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: 0.05}\n"
            "  - {type: circle, x: 0.5, y: 0.75, radius: 0.05}\n",
            ["edge-to-edge gap 0.1500 m < min_gap 0.2 m"],
        ),
    ],
)
def test_bad_files_get_clear_errors(tmp_path, text, expected):
    path = _write(tmp_path, text)
    with pytest.raises(LayoutError) as info:
        layout_from_config({"file": str(path)})
    for fragment in expected:
        assert fragment in str(info.value), str(info.value)


def test_file_name_defaults_to_stem_and_generator_files_load(tmp_path):
    path = tmp_path / "my_corridor.yaml"
    path.write_text(
        "generator: {kind: warehouse, shelf: [0.4, 0.1], rows: 2, cols: 2, aisle: 0.2, center: [1.0, 0.5]}\n"
    )
    layout = load_layout_file(path)
    assert layout.name == "MY_CORRIDOR" and len(layout.rectangles) == 4
    assert layout_from_config({"file": str(path)}).obstacles == layout.obstacles


def test_layout_from_config_checks_what_it_returns():
    node = {"name": "x", "obstacles": [{"type": "circle", "x": 1.0, "y": 1.0, "radius": 0.05}]}
    with pytest.raises(LayoutError, match="goal region blocked"):
        layout_from_config(node)
    assert layout_from_config(node, check=False).name == "X"
    # checked against the given arena: a 3 m world holds an obstacle at x = 2.5
    far = {"name": "far", "obstacles": [{"type": "circle", "x": 2.5, "y": 1.0, "radius": 0.05}]}
    with pytest.raises(LayoutError, match="leaves the arena"):
        layout_from_config(far)
    assert layout_from_config(far, size=(3.0, 3.0), goal=(1.5, 1.5)).obstacles[0].x == 2.5


def test_model_round_trip(tmp_path):
    layout = layout_from_dict(
        {
            "name": "rt",
            "obstacles": [
                {"type": "circle", "x": 0.5, "y": 0.5, "radius": 0.05},
                {"type": "rectangle", "x": 1.5, "y": 0.5, "width": 0.1, "height": 0.2, "yaw": 0.3},
            ],
            "min_gap": 0.1,
            "starts": [[0.2, 0.2, 0.0]],
            "source": {"note": "hand-made"},
        }
    )
    path = layout.save(tmp_path / "rt.yaml")
    assert load_layout_file(path) == layout
