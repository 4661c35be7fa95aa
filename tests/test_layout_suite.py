"""Validation suites: layout references, suite loading and the 400-start protocol."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fbcl.config.validation import StartProtocolConfig, ValidationConfig
from fbcl.errors import ConfigError
from fbcl.layouts.geometry import ObstacleArrays, clearance
from fbcl.layouts.model import Circle, Layout, LayoutError, Rectangle
from fbcl.layouts.resolve import available_layouts, resolve_layout_ref
from fbcl.layouts.suite import load_suite, moved_starts, protocol_starts, validation_starts

R = 0.035


def vcfg(**kw) -> ValidationConfig:
    starts = kw.pop("starts", {})
    return ValidationConfig(envs=kw.pop("envs", ["v1", "v2"]), starts=StartProtocolConfig(**starts), **kw)


# ----------------------------------------------------------------------------------- references
def test_resolve_by_name_is_case_insensitive():
    assert resolve_layout_ref("v1") == resolve_layout_ref("V1")
    assert resolve_layout_ref("v1").name == "V1"
    assert {"T1", "T2", "T3", "T4", *(f"V{i}" for i in range(1, 10))} <= set(available_layouts())


def test_resolve_by_path(tmp_path):
    path = tmp_path / "corridor.yaml"
    path.write_text("obstacles:\n  - {type: rectangle, x: 1.0, y: 0.5, width: 1.0, height: 0.05}\n")
    layout = resolve_layout_ref(str(path))
    assert layout.name == "CORRIDOR" and len(layout.rectangles) == 1
    rel = tmp_path / "sub"
    rel.mkdir()
    (rel / "x.yml").write_text("name: mine\nobstacles: []\n")
    assert resolve_layout_ref(str(rel / "x.yml")).name == "MINE"


def test_unknown_name_lists_available():
    with pytest.raises(LayoutError) as info:
        resolve_layout_ref("v10")
    assert "'v10' is not in" in str(info.value) and "'v9'" in str(info.value) and "'t1'" in str(info.value)
    with pytest.raises(LayoutError, match="does not exist"):
        resolve_layout_ref("/no/such/file.yaml")


def test_bad_layout_file_in_a_suite_is_checked(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("obstacles:\n  - {type: circle, x: 1.0, y: 1.0, radius: 0.05}\n")
    with pytest.raises(LayoutError) as info:
        load_suite(vcfg(envs=["v1", str(path)]))
    assert "validation.envs[1]" in str(info.value) and "goal region blocked" in str(info.value)


def test_load_suite_order_and_errors():
    suite = load_suite(vcfg(envs=["v3", "V1", "t4"]))
    assert [s.name for s in suite] == ["V3", "V1", "T4"]
    with pytest.raises(ConfigError, match="the validation suite is empty"):
        load_suite(vcfg(envs=[]))
    with pytest.raises(LayoutError, match=r"validation.envs\[1\] \('nope'\)"):
        load_suite(vcfg(envs=["v1", "nope"]))
    with pytest.raises(LayoutError, match="more than once"):
        load_suite(vcfg(envs=["v1", "V1"]))


def test_paper_suite_is_v1_to_v9(base_cfg):
    assert [s.name for s in load_suite(base_cfg.validation)] == [f"V{i}" for i in range(1, 10)]


# ------------------------------------------------------------------------------- start protocol
def test_protocol_order_and_positions():
    poses, _ = protocol_starts(vcfg())
    assert poses.shape == (400, 3)
    assert poses[0, :2].tolist() == pytest.approx([0.1, 0.1])  # lower-left corner first
    assert poses[1, :2].tolist() == pytest.approx([0.1, 0.1 + 1.8 / 100])  # up the left side
    assert poses[100, :2].tolist() == pytest.approx([0.1, 1.9])  # top-left corner, going right
    assert poses[150, :2].tolist() == pytest.approx([1.0, 1.9])
    assert poses[200, :2].tolist() == pytest.approx([1.9, 1.9])  # top-right, going down
    assert poses[300, :2].tolist() == pytest.approx([1.9, 0.1])  # bottom-right, going left
    assert poses[399, :2].tolist() == pytest.approx([0.1 + 1.8 / 100, 0.1])
    steps = np.hypot(*np.diff(np.vstack([poses[:, :2], poses[:1, :2]]), axis=0).T)
    assert steps == pytest.approx(np.full(400, 0.018))  # equal spacing all the way round
    # clockwise seen from above: the signed area of the start polygon is negative
    x, y = poses[:, 0], poses[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) < 0


def test_headings_seeded_and_max_starts():
    a = validation_starts(vcfg(seed=3), Layout(name="E"), R)
    b = validation_starts(vcfg(seed=3), Layout(name="E"), R)
    c = validation_starts(vcfg(seed=4), Layout(name="E"), R)
    assert np.array_equal(a, b) and not np.array_equal(a[:, 2], c[:, 2])
    assert a[:, 2].min() >= -math.pi and a[:, 2].max() < math.pi
    assert np.array_equal(validation_starts(vcfg(seed=3, max_starts=7), Layout(name="E"), R), a[:7])
    small = validation_starts(vcfg(starts={"per_side": 5, "inset": 0.2}), Layout(name="E"), R)
    assert small.shape == (20, 3) and small[0, :2].tolist() == pytest.approx([0.2, 0.2])


def test_blocked_starts_slide_to_the_nearest_free_point():
    # a circle on the left side of the start square, centred on start 50 (x = 0.1, y = 1.0)
    layout = Layout(name="B", obstacles=(Circle(0.1, 1.0, 0.06),))
    poses = validation_starts(vcfg(), layout, R)
    base, _ = protocol_starts(vcfg())
    moved = moved_starts(vcfg(), layout, R)
    free = clearance(poses[:, :2], R, ObstacleArrays.from_layout(layout), (2.0, 2.0))
    assert (free >= 0.005 - 1e-9).all()
    # blocked: |y - 1| < 0.06 + 0.035 + 0.005 = 0.1 -> starts with y in (0.9, 1.1)
    expect = np.nonzero(np.abs(base[:100, 1] - 1.0) < 0.1)[0]
    assert moved.tolist() == expect.tolist()
    assert np.array_equal(poses[:, 2], base[:, 2])  # headings kept
    assert poses[moved, 0] == pytest.approx(0.1)  # still on the left side of the square
    below = moved[base[moved, 1] < 1.0 - 1e-9]
    above = moved[base[moved, 1] > 1.0 + 1e-9]
    assert poses[50, 1] == pytest.approx(1.1, abs=0.0011)  # start 50 sits mid-obstacle: ties go clockwise
    assert poses[below, 1] == pytest.approx(0.9, abs=0.0011)  # nearest free point below
    assert poses[above, 1] == pytest.approx(1.1, abs=0.0011)  # and above
    untouched = np.setdiff1d(np.arange(400), moved)
    assert np.array_equal(poses[untouched], base[untouched])


def test_blocked_corner_slides_round_the_corner():
    layout = Layout(name="C", obstacles=(Rectangle(0.1, 0.1, 0.12, 0.12, 0.3),))
    poses = validation_starts(vcfg(), layout, R)
    free = clearance(poses[:, :2], R, ObstacleArrays.from_layout(layout), (2.0, 2.0))
    assert (free >= 0.005 - 1e-9).all()
    assert len(moved_starts(vcfg(), layout, R)) > 0


def test_blocked_rule_error_and_bad_protocols():
    layout = Layout(name="B", obstacles=(Circle(0.1, 1.0, 0.06),))
    with pytest.raises(LayoutError, match="blocked_rule=error"):
        validation_starts(vcfg(starts={"blocked_rule": "error"}), layout, R)
    with pytest.raises(LayoutError, match=r"blocked_rule: 'skip'; allowed: \['nearest_free', 'error'\]"):
        validation_starts(vcfg(starts={"blocked_rule": "skip"}), Layout(name="E"), R)
    with pytest.raises(LayoutError, match="per_side"):
        validation_starts(vcfg(starts={"per_side": 0}), Layout(name="E"), R)
    with pytest.raises(LayoutError, match="inset"):
        validation_starts(vcfg(starts={"inset": 0.01}), Layout(name="E"), R)
    with pytest.raises(LayoutError, match="max_starts"):
        validation_starts(vcfg(max_starts=0), Layout(name="E"), R)
    wall = Layout(name="W", obstacles=(Rectangle(1.0, 1.0, 2.0, 2.0),))
    with pytest.raises(LayoutError, match="every validation start is blocked"):
        validation_starts(vcfg(), wall, R)


def test_layout_declared_starts_win():
    layout = Layout(name="S", starts=((0.5, 0.5, 0.0), (1.5, 1.5, 1.0)))
    assert validation_starts(vcfg(), layout, R).tolist() == [[0.5, 0.5, 0.0], [1.5, 1.5, 1.0]]
    assert validation_starts(vcfg(), layout, R, use_layout_starts=False).shape == (400, 3)
