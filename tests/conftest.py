"""Shared fixtures: configs composed exactly as the commands compose them, and small worlds."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from fbcl.config.loader import load_config
from fbcl.layouts.model import Layout, layout_from_dict
from fbcl.world import RobotSpec, World, WorldSpec

REPO = Path(__file__).resolve().parents[1]
FBCL = str(Path(sys.executable).with_name("fbcl"))


def pytest_collection_modifyitems(items):
    """Every test that runs the ``fbcl`` console script in a subprocess (the ``fbcl_cli`` fixture)
    is slow: each pays the interpreter's and the imports' start-up. ``pytest -m slow`` runs them."""
    for item in items:
        if "fbcl_cli" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session", autouse=True)
def _isolated_tracking(tmp_path_factory):
    """Runs that tests start without naming a store go to a throwaway SQLite store, never outputs/."""
    store = tmp_path_factory.mktemp("mlflow")
    patch = pytest.MonkeyPatch()
    patch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{store}/mlflow.db")
    yield
    patch.undo()


@pytest.fixture(autouse=True)
def _work_in_tmp(tmp_path, monkeypatch):
    """Each test works in its own directory: outputs/ (state, stores) never lands in the checkout."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture
def no_mlflow_env(monkeypatch):
    """No MLflow store or run inherited from the environment; no run left active afterwards."""
    import mlflow

    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    monkeypatch.delenv("MLFLOW_RUN_ID", raising=False)
    yield
    while mlflow.active_run() is not None:
        mlflow.end_run()


@pytest.fixture(scope="session")
def base_cfg():
    return load_config([])


@pytest.fixture(scope="session")
def robot() -> RobotSpec:
    """The e-puck with the paper's single ray per sensor, one override from the defaults' cone: the
    world's analytic tests are written for single rays; cones have their own (test_ir_sensors.py)."""
    return RobotSpec.from_config(load_config(["robot.sensor_rays=1"]).robot)


@pytest.fixture(scope="session")
def world_spec(base_cfg) -> WorldSpec:
    return WorldSpec.from_config(base_cfg.world)


def make_layout(*obstacles: dict, name: str = "TEST", **extra) -> Layout:
    return layout_from_dict({"name": name, "obstacles": list(obstacles), **extra})


@pytest.fixture
def world_factory(robot, world_spec):
    """Build worlds and close them after the test."""
    made: list[World] = []

    def factory(
        *obstacles: dict,
        num_robots: int = 1,
        spec: WorldSpec | None = None,
        seed: int = 0,
        layout: Layout | None = None,
        **layout_extra,
    ) -> World:
        layout = layout if layout is not None else make_layout(*obstacles, **layout_extra)
        world = World(robot, spec or world_spec, layout, num_robots, seed=seed)
        made.append(world)
        return world

    yield factory
    for world in made:
        world.close()


@pytest.fixture
def fbcl_cli():
    """Run the installed ``fbcl`` console script; MLflow's env var is cleared so nothing leaks."""
    import subprocess

    env = dict(os.environ)
    env.pop("MLFLOW_TRACKING_URI", None)

    def run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
        return subprocess.run([FBCL, *args], capture_output=True, text=True, env=env, cwd=cwd, timeout=600)

    return run


def smoke_cfg(tmp_path: Path, *extra: str):
    """``experiment=smoke`` on one thread, recording to a SQLite store in ``tmp_path``."""
    return load_config(
        ["experiment=smoke", "torch_threads=1", f"logger.tracking_uri=sqlite:///{tmp_path}/mlflow.db", *extra]
    )


def write_pipeline(tmp_path: Path, text: str, name: str = "p.yaml") -> Path:
    """A pipeline file in ``tmp_path`` from an indented YAML string."""
    import textwrap

    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.fixture
def store(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh working directory and SQLite store for a pipeline run."""
    monkeypatch.chdir(tmp_path)
    db = tmp_path / "mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{db}")
    return db
