"""The paper's layouts (conf/obstacles/t1..t4, v1..v9): facts from the text, frozen lists, starts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from fbcl.config.loader import conf_dir
from fbcl.layouts.checks import layout_violations, reachable_mask, straight_line_blocked
from fbcl.layouts.geometry import min_pair_gap
from fbcl.layouts.model import Circle, Rectangle
from fbcl.layouts.resolve import generate, resolve_layout_ref
from fbcl.layouts.suite import moved_starts, validation_starts

PAPER = [f"t{i}" for i in range(1, 5)] + [f"v{i}" for i in range(1, 10)]
STORED = PAPER[1:]  # T1 is empty and made by hand


@pytest.fixture(scope="module")
def layouts():
    return {name: resolve_layout_ref(name) for name in PAPER}


def _raw(name: str) -> dict:
    return yaml.safe_load((conf_dir() / "obstacles" / f"{name}.yaml").read_text())


@pytest.mark.parametrize("name", PAPER)
def test_every_paper_layout_is_valid_and_named(layouts, name):
    layout = layouts[name]
    assert layout.name == name.upper()
    assert _raw(name)["name"] == name.upper()
    assert layout_violations(layout) == []
    text = (conf_dir() / "obstacles" / f"{name}.yaml").read_text()
    assert text.startswith("#")  # the reconstruction choices are written down


@pytest.mark.parametrize("name", STORED)
def test_stored_list_regenerates_from_its_source(layouts, name):
    """Validation (and training) layouts are frozen explicit lists; their recorded generator config
    and seed reproduce them exactly."""
    raw = _raw(name)
    assert "obstacles" in raw and "generator" not in raw  # explicit, not generated on load
    source = raw["source"]
    again = generate(source["generator"], name)
    assert [o.to_dict() for o in again.obstacles] == raw["obstacles"]
    assert again.min_gap == raw["min_gap"]
    assert again.source == source


def _radii(layout):
    return sorted(o.radius for o in layout.circles)


def test_training_layouts_match_the_text(layouts):
    assert layouts["t1"].obstacles == ()
    t2, t3, t4 = layouts["t2"], layouts["t3"], layouts["t4"]
    assert _radii(t2) == [0.045, 0.05, 0.074, 0.1]
    assert min_pair_gap(t2.obstacles) >= 0.35 and t2.min_gap == 0.35
    assert t3.obstacles[:4] == t2.obstacles  # T3 = T2 + four circles
    assert _radii(t3) == sorted([0.045, 0.05, 0.074, 0.1] + [0.045] * 4)
    assert min_pair_gap(t3.obstacles) >= 0.13 and t3.min_gap == 0.13
    assert len(t4.obstacles) == 20 and {o.radius for o in t4.obstacles} == {0.025}
    assert min_pair_gap(t4.obstacles) == pytest.approx(0.09)


def test_validation_layouts_match_the_text(layouts):
    for name, count in (("v1", 17), ("v2", 29), ("v3", 40)):
        lay = layouts[name]
        assert len(lay.circles) == count == len(lay.obstacles) and set(_radii(lay)) == {0.025}
        assert min_pair_gap(lay.obstacles) >= 0.12 and lay.min_gap == 0.12
    for name, gap in (("v4", 0.15), ("v5", 0.12), ("v6", 0.09)):
        lay = layouts[name]
        assert set(_radii(lay)) == {0.025}
        assert min_pair_gap(lay.obstacles) == pytest.approx(gap) and lay.min_gap == pytest.approx(gap)
        xs = np.unique([o.x for o in lay.obstacles])  # equally spaced in both directions
        ys = np.unique([o.y for o in lay.obstacles])
        assert np.allclose(np.diff(xs), gap + 0.05) and np.allclose(np.diff(ys), gap + 0.05)
    v7 = layouts["v7"]
    assert all(0.05 <= r <= 0.2 for r in _radii(v7)) and min_pair_gap(v7.obstacles) >= 0.09
    assert max(_radii(v7)) - min(_radii(v7)) > 0.08  # really of different sizes
    v8 = layouts["v8"]
    assert v8.circles and v8.rectangles and min_pair_gap(v8.obstacles) >= 0.09
    assert len(set(_radii(v8))) == len(v8.circles)
    assert all(0.04 <= s <= 0.10 for r in v8.rectangles for s in (r.width, r.height))
    v9 = layouts["v9"]
    assert v9.rectangles and not v9.circles
    assert min_pair_gap(v9.obstacles) == pytest.approx(0.10) and v9.min_gap == 0.1


@pytest.mark.parametrize("name, at_least", [("v4", 0.9), ("v5", 0.95), ("v6", 0.95), ("v9", 0.95)])
def test_grids_and_warehouse_stand_between_starts_and_goal(layouts, base_cfg, name, at_least):
    """Driving straight from a validation start to the goal, the robot disc would hit an obstacle
    from most starts (measured: V4 0.95, V5 1.0, V6 1.0, V9 1.0)."""
    layout = layouts[name]
    starts = validation_starts(base_cfg.validation, layout, 0.035)
    assert straight_line_blocked(layout, starts).mean() >= at_least


@pytest.mark.parametrize("name", [f"v{i}" for i in range(1, 10)])
def test_every_validation_layout_has_400_free_reachable_starts(layouts, base_cfg, name):
    layout = layouts[name]
    starts = validation_starts(base_cfg.validation, layout, 0.035)
    assert starts.shape == (400, 3)
    assert len(moved_starts(base_cfg.validation, layout, 0.035)) == 0  # obstacles keep off the square
    assert reachable_mask(layout, starts[:, :2]).all()


def test_types_are_what_the_files_say(layouts):
    assert all(isinstance(o, Circle) for n in PAPER[:-2] for o in layouts[n].obstacles)
    assert all(isinstance(o, Rectangle) for o in layouts["v9"].obstacles)
    assert Path(conf_dir() / "obstacles" / "scattered_example.yaml").is_file()
