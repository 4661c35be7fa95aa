"""fbcl.layouts' structure: an import DAG below fbcl.world, one home for layout references and for
the distance helpers."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import fbcl.layouts
from fbcl.layouts.generators import generate as generate_only
from fbcl.layouts.geometry import (
    ObstacleArrays,
    circle_distances,
    clearance,
    obstacle_gap,
    point_distances,
    rect_point_distance,
    wall_distance,
)
from fbcl.layouts.model import Circle, Layout, LayoutError, Rectangle, is_layout_file
from fbcl.layouts.mutate import mutate_layout
from fbcl.layouts.resolve import generate, resolve_layout_ref

PACKAGE = Path(fbcl.layouts.__file__).parent
# Each module may import only those listed before it (the order of the model docstring).
ORDER = ["model", "geometry", "checks", "generators", "mutate", "resolve", "suite", "render"]


# Inside fbcl.layouts.generators: the shared schema, then placement, then one module per kind
# (which import neither each other nor the package), then the package's registry.
GENERATOR_ORDER = ["schema", "placement", "dead_ends", "grid", "mixed", "scattered", "warehouse", "__init__"]
GENERATOR_KINDS = {"dead_ends", "grid", "mixed", "scattered", "warehouse"}


def _imported_names(path: Path) -> set[str]:
    """Every dotted name a file imports anywhere (module level or inside functions)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.update([node.module] + [f"{node.module}.{a.name}" for a in node.names])
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def _layouts_imports(path: Path) -> set[str]:
    """fbcl.layouts modules (a package counts as one) and fbcl.world modules a file imports."""
    out = set()
    for name in _imported_names(path):
        if name.startswith("fbcl.world"):
            out.add(name)
        elif name.startswith("fbcl.layouts."):
            out.add(name.split(".")[2])
    return out


def _files(name: str) -> list[Path]:
    """The files of a module of fbcl.layouts, or of a package in it."""
    package = PACKAGE / name
    return sorted(package.glob("*.py")) if package.is_dir() else [PACKAGE / f"{name}.py"]


def test_layouts_modules_form_a_dag_below_the_world():
    modules = sorted(
        [p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__"]
        + [p.parent.name for p in PACKAGE.glob("*/__init__.py")]
    )
    assert sorted(ORDER) == modules  # a new module takes its place in ORDER
    for i, name in enumerate(ORDER):
        imported = set().union(*(_layouts_imports(f) for f in _files(name))) - {name}
        assert not {m for m in imported if m.startswith("fbcl.world")}, name
        back = imported - set(ORDER[:i])
        assert not back, f"fbcl.layouts.{name} imports {sorted(back)}, which come after it"


def test_generator_modules_form_a_dag():
    package = PACKAGE / "generators"
    assert sorted(GENERATOR_ORDER) == sorted(p.stem for p in package.glob("*.py"))
    for i, name in enumerate(GENERATOR_ORDER):
        inside = {
            n.removeprefix("fbcl.layouts.generators.").split(".")[0]
            for n in _imported_names(package / f"{name}.py")
            if n.startswith("fbcl.layouts.generators.")
        }
        inside &= set(GENERATOR_ORDER)  # a name imported from a module, not a module, drops out
        assert "fbcl.layouts.generators" not in _imported_names(package / f"{name}.py"), name
        back = inside - set(GENERATOR_ORDER[:i])
        assert not back, f"fbcl.layouts.generators.{name} imports {sorted(back)}, which come after it"
        if name in GENERATOR_KINDS:
            assert not inside & GENERATOR_KINDS, f"the {name} kind imports another kind"


@pytest.mark.parametrize(
    "ref, is_file",
    [
        ("v1", False),
        ("V1", False),
        ("t2", False),
        ("scattered_example", False),
        ("x.yaml", True),
        ("X.YML", True),
        ("out/t2", True),
        ("/data/my.yaml", True),
        ("dir/v1.yml", True),
    ],
)
def test_is_layout_file(ref, is_file):
    assert is_layout_file(ref) is is_file
    assert fbcl.layouts.is_layout_file is is_layout_file


def test_a_base_reference_needs_the_resolving_generate():
    cfg = {"kind": "scattered", "seed": 0, "base": "t2", "radii": [0.02] * 2}
    with pytest.raises(LayoutError, match=r"generator\.base: 't2' is a layout reference"):
        generate_only(cfg, "X")
    layout = generate(cfg, "X")
    assert layout.obstacles[:-2] == resolve_layout_ref("t2").obstacles  # the base comes first
    assert fbcl.layouts.generate is generate
    assert len(generate_only(cfg, "X", resolve_ref=lambda ref: Layout(name="B")).obstacles) == 2


def test_single_obstacle_distances_are_the_worlds():
    """The checks' per-obstacle distances and the world's clearance share their helpers, bit for bit."""
    rng = np.random.default_rng(7)
    obstacles = tuple(
        [Circle(*rng.uniform(0.2, 1.8, 2), rng.uniform(0.01, 0.2)) for _ in range(6)]
        + [Rectangle(*rng.uniform(0.2, 1.8, 2), *rng.uniform(0.01, 0.4, 2), rng.uniform(-4, 4)) for _ in range(6)]
    )
    layout = Layout(name="MIX", obstacles=obstacles)
    pts = rng.uniform(-0.1, 2.1, (500, 2))
    arrays = ObstacleArrays.from_layout(layout)
    each = point_distances(pts, obstacles)
    expected = np.minimum(each[:, :6].min(axis=1), each[:, 6:].min(axis=1))
    world = clearance(pts, 0.035, arrays, (2.0, 2.0))
    assert world.tobytes() == (np.minimum(expected, wall_distance(pts, (2.0, 2.0))) - 0.035).tobytes()
    for j, o in enumerate(obstacles[6:]):
        assert rect_point_distance(pts, o).tobytes() == each[:, 6 + j].tobytes()
    a, b = obstacles[0], obstacles[1]
    assert (
        obstacle_gap(a, b)
        == float(circle_distances(np.array([[b.x, b.y]]), np.array([[a.x, a.y]]), np.array([a.radius]))[2][0, 0])
        - b.radius
    )


def test_mutation_terms_come_from_the_config_schema():
    parent = Layout(name="P", obstacles=(Circle(0.5, 0.5, 0.05),))
    partial = {"sigma_n": 0.0, "sigma_x": 0.1, "sigma_y": 0.1, "sigma_r": 0.01, "max_attempts": 5, "min_gap": 0.0}
    with pytest.raises(LayoutError, match=r"mutation\.min_size is missing"):
        mutate_layout(parent, 0, partial, "T")
    child = mutate_layout(parent, 0, {**partial, "min_size": 0.0, "restarts": 10}, "T")
    assert len(child.obstacles) == 1
