"""Generators: every kind meets its declared constraints over many seeds; determinism; bad requests."""

from __future__ import annotations

import copy
import dataclasses
import math
import time

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from fbcl.layouts.checks import layout_violations
from fbcl.layouts.generators import KINDS, describe_kinds, normalize
from fbcl.layouts.generators.schema import fields_of
from fbcl.layouts.geometry import extent, min_pair_gap, point_distances, wall_gap
from fbcl.layouts.model import Circle, LayoutError, Rectangle
from fbcl.layouts.resolve import generate

GOAL = (1.0, 1.0)
PROPS = settings(max_examples=50, deadline=None)

# One valid config per kind (seeded: a lattice records its seed only).
EXAMPLES = {
    "scattered": {"kind": "scattered", "seed": 5, "count": 12, "radius": [0.02, 0.05], "min_gap": 0.1, "wall_gap": 0.1},
    "grid": {
        "kind": "grid",
        "seed": 3,
        "radius": 0.025,
        "gap": 0.12,
        "region": [0.25, 0.25, 1.75, 1.75],
        "stagger": True,
    },
    "mixed": {
        "kind": "mixed",
        "seed": 8,
        "circles": 5,
        "radius": [0.025, 0.08],
        "rectangles": 5,
        "side": [0.04, 0.1],
        "min_gap": 0.09,
        "wall_gap": 0.15,
    },
    "warehouse": {"kind": "warehouse", "seed": 1, "shelf": [0.4, 0.1], "rows": 5, "cols": 3, "aisle": 0.12},
    "dead_ends": {"kind": "dead_ends", "seed": 2, "pockets": 4, "bars": 3, "min_gap": 0.1, "wall_gap": 0.1},
}
RANDOM_KINDS = ("scattered", "mixed", "dead_ends")
FIELDS = [(kind, key) for kind in KINDS for key, *_ in fields_of(KINDS[kind])]


def _example(name: str, **changes) -> dict:
    """The example config of kind ``name`` with ``changes``."""
    return {**copy.deepcopy(EXAMPLES[name]), **changes}


def _common_asserts(layout, cfg):
    assert layout_violations(layout) == []  # arena, declared min_gap, goal region, starts
    assert layout.source["generator"]["seed"] == cfg.get("seed", 0)
    assert layout.source["generator"]["kind"] == cfg["kind"]
    if layout.obstacles:
        d = point_distances([GOAL], layout.obstacles)[0]
        assert d.min() >= cfg.get("goal_clearance", 0.15) - 1e-9
    for o in layout.obstacles:  # rounded to 0.1 mm, as stored
        for v in (o.x, o.y):
            assert round(v, 4) == v


def test_every_kind_has_an_example():
    assert sorted(EXAMPLES) == sorted(KINDS)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_kind_generates_a_valid_layout_from_a_seed(kind):
    cfg = _example(kind)
    layout = generate(cfg, "K")
    _common_asserts(layout, cfg)
    assert layout.obstacles
    assert layout.source["generator"] == {k: v for k, v in normalize(cfg).items() if v is not None}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_same_seed_same_layout(kind):
    cfg = _example(kind)
    layout = generate(cfg, "K")
    assert generate(copy.deepcopy(cfg), "K") == layout
    assert generate(layout.source["generator"], "K") == layout  # the recorded, normalized config
    other = generate(_example(kind, seed=cfg["seed"] + 1), "K")
    if kind in RANDOM_KINDS:
        assert other.obstacles != layout.obstacles
    else:  # a lattice has no randomness
        assert other.obstacles == layout.obstacles


@pytest.mark.parametrize("kind, key", FIELDS)
def test_a_value_of_the_wrong_type_is_refused_before_any_work(kind, key, monkeypatch):
    shape = {k: s for k, s, *_ in fields_of(KINDS[kind])}[key]
    bad = 7 if shape in ("str", "ref") else "wide"

    def no_work(*args, **kwargs):
        raise AssertionError("built a layout from a config with a bad value")

    monkeypatch.setattr(KINDS[kind], "build", no_work)
    with pytest.raises(LayoutError) as info:
        generate(_example(kind, **{key: bad}), "bad")
    text = str(info.value)
    assert f"obstacles.generator (BAD): generator.{key}: {bad!r} " in text
    assert any(word in text for word in ("must be", "is not a")), text


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_an_unknown_key_is_refused_naming_it_and_the_allowed_ones(kind):
    with pytest.raises(LayoutError) as info:
        normalize(_example(kind, colour="red"), "bad")
    text = str(info.value)
    assert f"unknown field(s) ['colour'] for a {kind!r} generator; allowed: " in text
    assert all(repr(key) in text for key, *_ in fields_of(KINDS[kind]))


@pytest.mark.parametrize(
    "kind, key, value, fragment",
    [
        ("scattered", "min_gap", -0.1, "must be >= 0 (m)"),
        ("scattered", "count", -1, "must be >= 0"),
        ("scattered", "radius", [0.0, 0.03], "must be > 0 (m)"),
        ("scattered", "max_attempts", 0, "must be >= 1"),
        ("grid", "gap", -0.1, "must be >= 0 (m)"),
        ("grid", "radius", 0.0, "must be > 0 (m)"),
        ("grid", "decimals", 12, "must lie in [0, 9]"),
        ("mixed", "rectangles", -2, "must be >= 0"),
        ("mixed", "side", -0.05, "must be > 0 (m)"),
        ("mixed", "wall_gap", -0.1, "must be >= 0 (m)"),
        ("warehouse", "rows", 0, "must be >= 1"),
        ("warehouse", "aisle", -0.1, "must be >= 0 (m)"),
        ("warehouse", "shelf", [0.4, 0.0], "must be > 0 (m)"),
        ("warehouse", "orientation", "diagonal", "allowed: ['horizontal', 'vertical']"),
        ("dead_ends", "pockets", -1, "must be >= 0"),
        ("dead_ends", "bars", -2, "must be >= 0"),
        ("dead_ends", "wall", 0.0, "generator.wall: 0.0 must be > 0 (m)"),
        ("dead_ends", "bar_width", -0.01, "generator.bar_width: -0.01 must be > 0 (m)"),
        ("dead_ends", "width", [0.0, 0.2], "generator.width: [0.0, 0.2] must be > 0 (m)"),
        ("dead_ends", "depth", 0.0005, "must exceed 0.001 m"),
        ("dead_ends", "facing", "towards", "allowed: ['away', 'random']"),
    ],
)
def test_an_out_of_range_value_is_refused_naming_the_key(kind, key, value, fragment):
    with pytest.raises(LayoutError) as info:
        normalize(_example(kind, **{key: value}), "bad")
    text = str(info.value)
    assert text.startswith(f"obstacles.generator (bad): generator.{key}: ") and fragment in text, text


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_required_field_is_refused_when_missing(kind):
    required = [key for key, _, default, _ in fields_of(KINDS[kind]) if default is dataclasses.MISSING]
    for key in required[1:]:  # without a kind, no kind is known
        cfg = _example(kind)
        cfg.pop(key, None)
        with pytest.raises(LayoutError, match=rf"generator\.{key} is missing for a '{kind}' generator"):
            normalize(cfg, "bad")


@PROPS
@given(
    seed=st.integers(0, 10**6),
    count=st.integers(0, 30),
    radius=st.floats(0.01, 0.05),
    spread=st.floats(0.0, 0.04),
    min_gap=st.floats(0.0, 0.15),
    wall=st.floats(0.0, 0.15),
)
def test_scattered_meets_constraints(seed, count, radius, spread, min_gap, wall):
    cfg = {
        "kind": "scattered",
        "seed": seed,
        "count": count,
        "radius": [radius, radius + spread],
        "min_gap": min_gap,
        "wall_gap": wall,
    }
    layout = generate(cfg, "S")
    _common_asserts(layout, cfg)
    assert len(layout.obstacles) == count  # never a silent shortfall
    assert all(isinstance(o, Circle) and radius - 5e-5 <= o.radius <= radius + spread + 5e-5 for o in layout.obstacles)
    assert all(wall_gap(o, (2, 2)) >= wall - 1e-9 for o in layout.obstacles)
    if count >= 2:
        assert min_pair_gap(layout.obstacles) >= min_gap - 1e-9
    assert generate(cfg, "S") == layout  # deterministic


@PROPS
@given(
    radius=st.floats(0.01, 0.05),
    gap=st.floats(0.05, 0.3),
    stagger=st.booleans(),
    x0=st.floats(0.0, 0.6),
    y0=st.floats(0.0, 0.6),
    w=st.floats(0.3, 1.4),
    h=st.floats(0.3, 1.4),
)
@example(radius=0.048828125, gap=0.25, stagger=True, x0=0.5, y0=0.5, w=0.5, h=1.0)  # found in a fresh clone
def test_grid_meets_constraints(radius, gap, stagger, x0, y0, w, h):
    region = [x0, y0, min(x0 + w, 2.0), min(y0 + h, 2.0)]
    cfg = {"kind": "grid", "radius": radius, "gap": gap, "region": region, "stagger": stagger}
    try:
        layout = generate(cfg, "G")
    except LayoutError as exc:  # the region may hold only circles that block the goal
        assert "empty" in str(exc) or "too small" in str(exc)
        return
    _common_asserts(layout, cfg)
    for o in layout.obstacles:
        assert region[0] - 1e-9 <= o.x - o.radius and o.x + o.radius <= region[2] + 1e-9
        assert region[1] - 1e-9 <= o.y - o.radius and o.y + o.radius <= region[3] + 1e-9
    if len(layout.obstacles) >= 2:
        g = min_pair_gap(layout.obstacles)
        assert g >= layout.min_gap - 1e-9  # declared gap = requested gap, rounded
        # neighbours sit exactly `gap` apart (to 0.1 mm rounding) unless the grid has one row/col,
        # or circles near the goal/starts were dropped (a 3x1 grid minus its middle: 2 pitches)
        src = layout.source
        if (
            (src["rows"] > 1 or src["cols"] > 1)
            and not src["removed_near_goal_or_starts"]
            and not src["removed_excluded"]
        ):
            assert g == pytest.approx(round(gap, 4), abs=2e-4)


@PROPS
@given(seed=st.integers(0, 10**6), circles=st.integers(0, 12), rects=st.integers(0, 12), min_gap=st.floats(0.0, 0.12))
def test_mixed_meets_constraints(seed, circles, rects, min_gap):
    cfg = {
        "kind": "mixed",
        "seed": seed,
        "circles": circles,
        "radius": [0.02, 0.1],
        "rectangles": rects,
        "side": [0.04, 0.2],
        "yaw": [0.0, math.pi],
        "min_gap": min_gap,
        "wall_gap": 0.05,
    }
    layout = generate(cfg, "M")
    _common_asserts(layout, cfg)
    assert len(layout.circles) == circles and len(layout.rectangles) == rects
    assert all(0.04 - 5e-5 <= s <= 0.2 + 5e-5 for r in layout.rectangles for s in (r.width, r.height))
    assert all(0 <= r.yaw <= math.pi for r in layout.rectangles)
    if circles + rects >= 2:
        assert min_pair_gap(layout.obstacles) >= min_gap - 1e-9


@PROPS
@given(seed=st.integers(0, 10**6), pockets=st.integers(0, 6), bars=st.integers(0, 4), min_gap=st.floats(0.0, 0.12))
def test_dead_ends_meet_constraints(seed, pockets, bars, min_gap):
    """Three walls per pocket, its back wall between its mouth and the goal; min_gap between the
    walls of different pockets and the bars; the walls of one pocket never overlap."""
    if pockets + bars == 0:
        pockets = 1
    cfg = {"kind": "dead_ends", "seed": seed, "pockets": pockets, "bars": bars, "min_gap": min_gap, "wall_gap": 0.05}
    layout = generate(cfg, "D")
    _common_asserts(layout, cfg)
    obstacles = layout.obstacles
    assert len(obstacles) == 3 * pockets + bars and layout.min_gap is None
    groups = [obstacles[3 * k : 3 * k + 3] for k in range(pockets)] + [[bar] for bar in obstacles[3 * pockets :]]
    for back, *sides in groups[:pockets]:
        to_goal = [math.dist((o.x, o.y), GOAL) for o in (back, *sides)]
        assert to_goal[0] < min(to_goal[1:])  # the mouth faces away from the goal
        assert 0 < min_pair_gap([back, *sides]) < 0.07  # the walls never overlap, and no robot passes between
        assert 0.14 - 5e-5 <= math.dist((sides[0].x, sides[0].y), (sides[1].x, sides[1].y)) - 0.04 <= 0.3 + 5e-5
    for bar in groups[pockets:]:
        assert 0.4 - 5e-5 <= bar[0].width <= 0.7 + 5e-5 and bar[0].height == 0.04
    for i, a in enumerate(groups):
        for b in groups[i + 1 :]:
            assert min(min_pair_gap([x, y]) for x in a for y in b) >= min_gap - 1e-9


def test_dead_ends_with_nothing_to_place_are_refused():
    with pytest.raises(LayoutError, match="pockets \\+ generator.bars must be >= 1"):
        normalize(_example("dead_ends", pockets=0, bars=0), "bad")


def test_dead_ends_too_many_pockets_fail_with_a_clear_error():
    with pytest.raises(LayoutError, match="could not place pocket .* of 60 .*generator.max_attempts"):
        generate(_example("dead_ends", pockets=60, max_attempts=200), "X")


@PROPS
@given(
    length=st.floats(0.1, 0.5),
    depth=st.floats(0.04, 0.15),
    rows=st.integers(1, 6),
    cols=st.integers(1, 4),
    aisle=st.floats(0.08, 0.2),
    vertical=st.booleans(),
)
def test_warehouse_meets_constraints(length, depth, rows, cols, aisle, vertical):
    cfg = {
        "kind": "warehouse",
        "shelf": [length, depth],
        "rows": rows,
        "cols": cols,
        "aisle": aisle,
        "orientation": "vertical" if vertical else "horizontal",
    }
    try:
        layout = generate(cfg, "W")
    except LayoutError as exc:
        assert "beyond the arena" in str(exc) or "every shelf" in str(exc)
        return
    _common_asserts(layout, cfg)
    assert len(layout.rectangles) == rows * cols - layout.source["removed_near_goal_or_starts"]
    assert layout.min_gap == pytest.approx(aisle, abs=5e-5)
    if len(layout.obstacles) >= 2:
        assert min_pair_gap(layout.obstacles) >= layout.min_gap - 1e-9
    along = [r.width if not vertical else r.height for r in layout.rectangles]
    assert all(abs(v - length) <= 1.5e-4 for v in along)


def test_grid_lattice_shape():
    layout = generate({"kind": "grid", "radius": 0.025, "gap": 0.09, "region": [0.695, 0.695, 1.305, 1.305]}, "T4")
    assert (layout.source["rows"], layout.source["cols"]) == (5, 5)
    assert len(layout.obstacles) == 20  # 25 minus the centre and its four neighbours
    xs = sorted({o.x for o in layout.obstacles})
    assert [round(b - a, 6) for a, b in zip(xs, xs[1:])] == [0.14] * 4


def test_exclude_and_declared_starts_are_kept_free():
    layout = generate(
        {"kind": "grid", "radius": 0.03, "gap": 0.1, "region": [0.2, 0.2, 1.8, 1.8], "exclude": [[0.0, 0.9, 0.9, 1.1]]},
        "G",
        starts=[[1.6, 1.6, 0.0]],
    )
    assert layout.source["removed_excluded"] > 0
    assert layout_violations(layout) == []  # the start is free
    assert all(not (o.x < 0.9 + o.radius and 0.9 - o.radius < o.y < 1.1 + o.radius) for o in layout.obstacles)
    scattered = generate(
        {"kind": "scattered", "seed": 1, "count": 30, "radius": 0.05, "min_gap": 0.05},
        "S",
        starts=[[0.5, 0.5, 0.0], [1.5, 1.5, 1.0]],
    )
    assert layout_violations(scattered) == []
    assert scattered.starts == ((0.5, 0.5, 0.0), (1.5, 1.5, 1.0))


def test_different_seeds_differ_and_source_regenerates():
    a = generate({"kind": "scattered", "seed": 1, "count": 10, "radius": 0.03}, "A")
    b = generate({"kind": "scattered", "seed": 2, "count": 10, "radius": 0.03}, "A")
    assert a.obstacles != b.obstacles
    again = generate(a.source["generator"], "A")  # the recorded, normalized config
    assert again == a


def test_base_layout_is_kept(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text("name: B\nmin_gap: 0.3\nobstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: 0.1}\n")
    layout = generate({"kind": "scattered", "seed": 0, "base": str(base), "radii": [0.02] * 5, "min_gap": 0.1}, "X")
    assert layout.obstacles[0] == Circle(0.5, 0.5, 0.1)
    assert len(layout.obstacles) == 6 and layout.min_gap == 0.1
    assert min_pair_gap(layout.obstacles) >= 0.1


# ------------------------------------------------------------------------------- bad requests
def test_impossible_requests_fail_fast_with_a_clear_message():
    t0 = time.perf_counter()
    with pytest.raises(LayoutError) as info:
        generate({"kind": "scattered", "seed": 0, "count": 40, "radius": 0.025, "min_gap": 0.5}, "X")
    assert time.perf_counter() - t0 < 0.5
    text = str(info.value)
    assert "impossible request" in text and "40 circles" in text and "at most" in text
    with pytest.raises(LayoutError, match="impossible request"):
        generate({"kind": "mixed", "seed": 0, "circles": 0, "rectangles": 200, "side": 0.2, "min_gap": 0.05}, "X")
    with pytest.raises(LayoutError, match="does not fit in the region"):
        generate({"kind": "scattered", "seed": 0, "count": 1, "radius": 0.3, "region": [0.0, 0.0, 0.5, 0.5]}, "X")
    with pytest.raises(LayoutError, match="beyond the arena"):
        generate({"kind": "warehouse", "shelf": [0.5, 0.1], "rows": 20, "cols": 4, "aisle": 0.1}, "X")


def test_too_dense_for_random_placement_stops_after_bounded_attempts():
    # passes the packing bound (hexagonal packing could hold it) but random placement jams
    # (480 discs of 4 cm fill 60 % of the arena: Oler allows ~710, random placement jams near 55 %)
    cfg = {"kind": "scattered", "seed": 0, "count": 480, "radius": 0.04, "min_gap": 0.0, "max_attempts": 2000}
    t0 = time.perf_counter()
    with pytest.raises(LayoutError) as info:
        generate(cfg, "X")
    assert time.perf_counter() - t0 < 10
    assert "after 2000 random positions" in str(info.value) and "max_attempts" in str(info.value)


@pytest.mark.parametrize(
    "cfg, fragments",
    [
        ({"kind": "spiral", "seed": 0}, ["generator.kind: 'spiral'", "allowed", "scattered"]),
        ({"seed": 0}, ["generator.kind: None"]),
        (
            {"kind": "scattered", "seed": 0, "count": 3, "radius": 0.1, "gapp": 0.1},
            ["unknown field(s) ['gapp']", "'scattered'", "min_gap"],
        ),
        ({"kind": "scattered", "seed": 0, "count": 3}, ["needs count + radius"]),
        ({"kind": "scattered", "seed": 0, "count": 3, "radius": -0.1}, ["generator.radius", "must be > 0"]),
        ({"kind": "scattered", "seed": 0, "count": 3, "radius": [0.2, 0.1]}, ["min > max"]),
        ({"kind": "scattered", "seed": "one", "count": 3, "radius": 0.1}, ["generator.seed", "integer"]),
        ({"kind": "scattered", "seed": 0, "count": 3, "radius": 0.1, "min_gap": -1}, ["generator.min_gap", ">= 0"]),
        ({"kind": "grid", "radius": 0.02, "gap": 0.1}, ["generator.region is missing"]),
        ({"kind": "grid", "radius": 0.02, "gap": 0.1, "region": [0, 0, 3, 1]}, ["leaves the arena"]),
        ({"kind": "grid", "radius": 0.02, "gap": 0.1, "region": [1, 1, 0, 0]}, ["x_min < x_max"]),
        (
            {"kind": "warehouse", "shelf": [0.4, 0.1], "rows": 2, "cols": 2, "aisle": 0.1, "orientation": "diagonal"},
            ["orientation", "horizontal", "vertical"],
        ),
        ({"kind": "mixed", "seed": 0, "circles": 2, "rectangles": 0}, ["generator.radius is needed"]),
    ],
)
def test_bad_generator_configs(cfg, fragments):
    with pytest.raises(LayoutError) as info:
        generate(cfg, "bad")
    assert "obstacles.generator (BAD)" in str(info.value)
    for fragment in fragments:
        assert fragment in str(info.value), str(info.value)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_documents_its_fields(kind):
    text = describe_kinds()
    assert f"{kind}:" in text
    for f in dataclasses.fields(KINDS[kind]):
        assert f.metadata["doc"] and f"  {f.name} (" in text
    assert list(normalize(_example(kind))) == [f.name for f in dataclasses.fields(KINDS[kind])]
    assert normalize({"kind": "grid", "radius": 0.02, "gap": 0.1, "region": [0, 0, 1, 1]})["seed"] == 0


def test_generation_is_fast():
    t0 = time.perf_counter()
    generate({"kind": "scattered", "seed": 3, "count": 40, "radius": 0.025, "min_gap": 0.12, "wall_gap": 0.15}, "V3")
    generate(
        {
            "kind": "mixed",
            "seed": 8,
            "circles": 10,
            "radius": [0.025, 0.1],
            "rectangles": 10,
            "side": [0.04, 0.1],
            "min_gap": 0.09,
            "wall_gap": 0.15,
        },
        "V8",
    )
    assert time.perf_counter() - t0 < 1.0
    assert extent(Rectangle(0, 0, 0.2, 0.1, math.pi / 2)) == pytest.approx((0.05, 0.1))
