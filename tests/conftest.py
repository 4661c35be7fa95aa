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


# -- parallel writers through one MLflow server (tests/test_parallel.py, tests/test_cluster.py) ---

WRITER_RUNS, WRITER_STEPS, WRITER_KEYS, WRITER_EXTRA_PARAMS = 3, 25, 5, 20


def _writer(url: str, experiment: str, worker: int, barrier, results) -> None:
    """One of the parallel processes: WRITER_RUNS runs through fbcl's Tracker, each with its config's
    params, WRITER_EXTRA_PARAMS more, and WRITER_KEYS metrics at WRITER_STEPS steps (one batch per step)."""
    try:
        from fbcl.config.loader import load_config
        from fbcl.tracking import Tracker

        cfg = load_config([f"logger.tracking_uri={url}", f"logger.experiment={experiment}", f"seed={worker}"])
        barrier.wait(timeout=120)  # all four write at once, not one after another as they finish importing
        made = []
        for r in range(WRITER_RUNS):
            with Tracker(cfg, "train", run_name=f"w{worker} r{r}") as tracker:
                tracker.log_params({f"extra.w{worker}.p{i}": i for i in range(WRITER_EXTRA_PARAMS)})
                for step in range(WRITER_STEPS):
                    tracker.log_metrics({f"m/{k}": worker * 1000 + step * k for k in range(WRITER_KEYS)}, step=step)
            made.append((tracker.run_id, len(tracker.params) + WRITER_EXTRA_PARAMS))
        results.put((worker, made, None))
    except BaseException as exc:  # the parent reports it
        results.put((worker, [], f"{type(exc).__name__}: {exc}"))


def run_four_writers(url: str, experiment: str, timeout: float) -> list:
    """Four spawned processes writing through ``url`` at once; what each made (or its error)."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    barrier, results = ctx.Barrier(4), ctx.Queue()
    procs = [ctx.Process(target=_writer, args=(url, experiment, w, barrier, results)) for w in range(4)]
    for p in procs:
        p.start()
    try:
        return [results.get(timeout=timeout) for _ in procs]
    finally:
        for p in procs:
            p.join(timeout=30)
            if p.is_alive():
                p.terminate()


def check_four_writers(store_uri: str, experiment: str, got: list) -> dict:
    """Nothing the writers made is lost in ``store_uri``: every run FINISHED with every param and
    every metric step. Returns the runs by id."""
    from mlflow import MlflowClient

    assert [err for _, _, err in got if err] == []
    client = MlflowClient(store_uri)
    exp = client.get_experiment_by_name(experiment)
    runs = {r.info.run_id: r for r in client.search_runs([exp.experiment_id], max_results=1000)}
    expected = {run_id: n_params for _, made, _ in got for run_id, n_params in made}
    assert len(expected) == 4 * WRITER_RUNS and set(runs) == set(expected)
    for run_id, n_params in expected.items():
        run = runs[run_id]
        assert run.info.status == "FINISHED"
        assert len(run.data.params) == n_params
        worker = int(run.data.params["seed"])
        for k in range(WRITER_KEYS):
            history = client.get_metric_history(run_id, f"m/{k}")
            assert sorted((m.step, m.value) for m in history) == [
                (s, worker * 1000 + s * k) for s in range(WRITER_STEPS)
            ]
    return runs
