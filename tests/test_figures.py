"""Figures: every figure function draws small data on a pyplot-free Figure, save_figure writes PNGs,
and no fbcl module touches pyplot's global state."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imread

from fbcl.errors import ConfigError
from fbcl.evaluation.figures import failure_map, rollout_figure, trajectory_figure, write_figures
from fbcl.evaluation.results import LayoutResult, SuiteResult
from fbcl.figures import legend_below, new_figure, save_figure
from fbcl.layouts.model import Circle, Layout, Rectangle
from fbcl.layouts.render import render_gallery, render_layout_png
from fbcl.training.figures import curriculum_graph, reward_curves, success_per_round
from fbcl.world.robot import OUTCOMES

PNG = b"\x89PNG\r\n\x1a\n"
FBCL = Path(__file__).resolve().parents[1] / "fbcl"
ENVS = ["V1", "V2", "V3"]
LAYOUT = Layout("V1", (Circle(0.5, 0.5, 0.1), Rectangle(1.4, 1.4, 0.2, 0.1, yaw=0.3)))


def _history() -> list[SimpleNamespace]:
    """Three rounds shaped like the trainer's RoundRecord (only the fields the figures read)."""
    actions = ["retrain", "new_env", "done"]
    return [
        SimpleNamespace(
            round=r,
            training_env=f"T{r}",
            episode_rewards=list(np.linspace(-1, r, 30)),
            validated=[{"env": e, "success_rate": 0.3 * r} for e in ENVS[:r]],
            decision={"p_success": 0.8, "action": actions[r - 1], "next_training_env": f"T{r + 1}" if r < 3 else None},
        )
        for r in (1, 2, 3)
    ]


def _result(name: str = "V1", n: int = 8) -> LayoutResult:
    rng = np.random.default_rng(0)
    starts = np.c_[rng.uniform(0.1, 1.9, (n, 2)), rng.uniform(-3, 3, n)]
    ids = [OUTCOMES.index(o) for o in ("goal", "collision", "timeout", "immobile")]
    outcome = np.array([ids[i % 4] for i in range(n)])
    trajectories = [np.linspace(s[:2], (1.0, 1.0), 5).astype(np.float32) for s in starts]
    return LayoutResult(
        name=name,
        layout=LAYOUT,
        starts=starts,
        outcome=outcome,
        steps=np.full(n, 4),
        wall_s=0.1,
        goal=(1.0, 1.0),
        goal_radius=0.1,
        size=(2.0, 2.0),
        max_steps=10,
        trajectories=trajectories,
    )


def draw_everything(out: Path) -> dict[str, Figure | Path]:
    """Every fbcl figure on small data (also run in a fresh interpreter by the pyplot test)."""
    history, result = _history(), _result()
    suite = SuiteResult(policy="test", layouts=[result, _result("V2")], wall_s=0.2)
    drawn: dict[str, Figure | Path] = {
        "success_per_round": success_per_round(history, ENVS),
        "reward_curves": reward_curves(history),
        "curriculum_graph": curriculum_graph(history, ENVS),
        "empty_success_per_round": success_per_round([], ENVS),
        "empty_reward_curves": reward_curves([]),
        "empty_curriculum_graph": curriculum_graph([], ENVS),
        "failure_map": failure_map(result),
        "trajectory_figure": trajectory_figure([result], successful_only=False),
        "rollout_figure": rollout_figure(
            LAYOUT, result.starts[:3], result.trajectories[:3], ["goal", "collision", None], title="rollout"
        ),
        "layout_png": render_layout_png(LAYOUT, out / "layout.png", starts=result.starts, moved=[0]),
        "gallery_png": render_gallery([LAYOUT, Layout("T1")], out / "gallery.png", suptitle="gallery"),
    }
    for path in write_figures(suite, out / "written"):
        drawn[path.name] = path
    for name, fig in list(drawn.items()):
        if isinstance(fig, Figure):
            drawn[name + "_png"] = save_figure(fig, out / f"{name}.png")
    return drawn


@pytest.mark.filterwarnings("ignore:No artists with labels:UserWarning")  # the empty history's legend
def test_every_figure_draws_on_a_pyplot_free_figure(tmp_path):
    drawn = draw_everything(tmp_path)
    figures = {k: v for k, v in drawn.items() if isinstance(v, Figure)}
    assert len(figures) == 9
    for name, fig in figures.items():
        assert isinstance(fig.canvas, FigureCanvasAgg), name
        assert fig.axes, name
    assert {"failure_V1.png", "failure_V2.png", "trajectories.png"} <= set(drawn)
    for name, path in drawn.items():
        if isinstance(path, Path):
            assert path.read_bytes()[:8] == PNG, name
    assert len(figures["trajectory_figure"].axes[0].collections) == 1  # all 8 paths in one LineCollection
    assert figures["curriculum_graph"].axes[0].get_yticklabels()[0].get_text() == "round 3"  # latest on top


def test_new_figure_is_plain_and_sized():
    fig = new_figure((3, 2), layout="constrained", dpi=50)
    assert type(fig) is Figure and isinstance(fig.canvas, FigureCanvasAgg)
    assert tuple(fig.get_size_inches()) == (3, 2) and fig.dpi == 50
    assert fig.get_layout_engine() is not None and new_figure((3, 2)).get_layout_engine() is None
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="a")
    legend_below(ax, ncol=1)
    assert ax.get_legend().get_texts()[0].get_text() == "a"


def test_save_figure_writes_a_png_atomically(tmp_path):
    fig = new_figure((2, 2))
    fig.subplots().plot([0, 1], [1, 0])
    path = save_figure(fig, tmp_path / "deep" / "er" / "plot.png", dpi=40)
    assert path == tmp_path / "deep" / "er" / "plot.png"
    assert path.read_bytes()[:8] == PNG
    assert imread(path).shape[:2] == (80, 80)  # 2 in at 40 dpi
    assert [p.name for p in path.parent.iterdir()] == ["plot.png"]  # no temporary file left

    before = path.read_bytes()

    class Broken(Exception):
        pass

    def fail(*args, **kwargs):
        raise Broken

    fig.savefig = fail
    with pytest.raises(Broken):
        save_figure(fig, path)
    assert path.read_bytes() == before and [p.name for p in path.parent.iterdir()] == ["plot.png"]


def test_save_figure_wants_png(tmp_path):
    with pytest.raises(ConfigError, match="must end in .png"):
        save_figure(new_figure((2, 2)), tmp_path / "plot.jpg")
    assert not list(tmp_path.iterdir())


def _module_names() -> list[str]:
    names = []
    for path in sorted(FBCL.rglob("*.py")):
        parts = path.relative_to(FBCL.parent).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def _pyplot_uses(source: str) -> list[tuple[int, str]]:
    """(line, what) of each pyplot import and ``matplotlib.use`` call in ``source``."""
    hits = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            hits += [(node.lineno, a.name) for a in node.names if a.name.startswith("matplotlib.pyplot")]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if module.startswith("matplotlib.pyplot") or (
                module == "matplotlib" and any(a.name == "pyplot" for a in node.names)
            ):
                hits.append((node.lineno, f"from {module} import ..."))
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "use"
            and isinstance(node.func.value, ast.Name)
            and node.func.value.id in {"matplotlib", "mpl"}
        ):
            hits.append((node.lineno, "matplotlib.use"))
    return hits


def test_no_fbcl_source_touches_pyplot():
    """Also catches imports inside functions, which importing the modules does not run."""
    sample = "def f():\n    import matplotlib.pyplot as plt\n    from matplotlib import pyplot\n    matplotlib.use(1)\n"
    assert [what for _, what in _pyplot_uses(sample)] == [
        "matplotlib.pyplot",
        "from matplotlib import ...",
        "matplotlib.use",
    ]
    offenders = [
        f"{path.relative_to(FBCL.parent)}:{line}: {what}"
        for path in sorted(FBCL.rglob("*.py"))
        for line, what in _pyplot_uses(path.read_text())
    ]
    assert not offenders


@pytest.mark.slow
def test_importing_every_module_and_drawing_every_figure_leaves_pyplot_unloaded(tmp_path):
    script = f"""
import importlib, sys
failed = {{}}
for name in {_module_names()!r}:
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed[name] = repr(exc)
assert not failed, failed
sys.path.insert(0, {str(Path(__file__).parent)!r})
import test_figures
from pathlib import Path
test_figures.draw_everything(Path({str(tmp_path)!r}))
assert "matplotlib.figure" in sys.modules
assert "matplotlib.pyplot" not in sys.modules, "matplotlib.pyplot was imported"
print("ok")
"""
    done = subprocess.run(
        [sys.executable, "-c", script], check=False, capture_output=True, text=True, timeout=300, cwd=FBCL.parent
    )
    assert done.returncode == 0 and done.stdout.strip().endswith("ok"), done.stderr[-3000:]
