"""Parallel sweeps: fbcl's launcher presets, and one local ``mlflow server`` in front of a SQLite
store for jobs that run at once (fbcl.tracking.server; around a ``-m`` sweep,
fbcl.commands.parallel_sweep). Real servers, processes and sweeps."""

from __future__ import annotations

import importlib.util
import logging
import os
import re
import socket
import urllib.request
from pathlib import Path

import pytest
from conftest import check_four_writers, run_four_writers
from hydra import compose, initialize_config_dir
from mlflow import MlflowClient

from fbcl.commands.hydra_internals import parse_args
from fbcl.commands.parallel_sweep import _with_tracking_uri, parallel_tracking
from fbcl.config.loader import conf_dir
from fbcl.config.schema import register_configs
from fbcl.tracking import TAG_PARENT, TAG_ROLE
from fbcl.tracking.server import ENV_SERVED, launcher_name, local_server, needs_single_writer, served_store

pytestmark = pytest.mark.usefixtures("no_mlflow_env")

HAS_SUBMITIT = importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is not None


def _listening(port: int) -> bool:
    with socket.socket() as sock:
        sock.settimeout(1)
        return sock.connect_ex(("127.0.0.1", port)) == 0


def _server_pids(store: Path) -> list[int]:
    """Processes of an ``mlflow server`` over ``store`` still alive (Linux: read from /proc)."""
    pids = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if "mlflow" in cmdline and str(store) in cmdline:
            pids.append(int(entry.name))
    return pids


def _port(url: str) -> int:
    return int(url.rsplit(":", 1)[1])


def _hydra(overrides: list[str]):
    register_configs()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        return compose("config", overrides=overrides, return_hydra_config=True)


# -- which launcher, which store ----------------------------------------------------------------


@pytest.mark.parametrize(
    "launcher, uri, expected",
    [
        ("basic", "sqlite:////tmp/m.db", False),
        ("", "sqlite:////tmp/m.db", False),
        ("joblib", "sqlite:////tmp/m.db", True),
        ("hydra/launcher=ray", "sqlite:////tmp/m.db", True),
        ("submitit", "outputs/mlflow.db", True),
        ("hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher", "sqlite:////tmp/m.db", True),
        ("hydra._internal.core_plugins.basic_launcher.BasicLauncher", "sqlite:////tmp/m.db", False),
        ("joblib", "http://127.0.0.1:5000", False),
        ("ray", "postgresql://db/mlflow", False),
    ],
)
def test_needs_single_writer(launcher, uri, expected):
    assert needs_single_writer(launcher, uri) is expected


def test_launcher_names():
    assert launcher_name(None) == "basic"
    assert launcher_name("hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher") == "submitit_slurm"
    assert launcher_name("hydra/launcher=joblib") == "joblib"


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["-m", "seed=0,1", "hydra/launcher=joblib"], ["-m", "seed=0,1", "hydra/launcher=joblib", "URI"]),
        (["seed=0,1", "hydra/launcher=joblib", "-m"], ["seed=0,1", "hydra/launcher=joblib", "URI", "-m"]),
        (["-m", "logger.tracking_uri=sqlite:///a.db", "seed=0,1"], ["-m", "URI", "seed=0,1"]),
        (["-m", "++logger.tracking_uri=sqlite:///a.db"], ["-m", "++URI"]),
        (["-m"], ["-m", "URI"]),
        (["hydra/launcher=joblib", "seed=0,1"], ["hydra/launcher=joblib", "seed=0,1", "URI"]),
    ],
)
def test_the_server_uri_goes_among_the_overrides(argv, expected):
    uri = "http://127.0.0.1:5123"
    overrides = parse_args(argv).overrides
    new = _with_tracking_uri(argv, overrides, uri)
    assert new == [w.replace("URI", f"logger.tracking_uri={uri}") for w in expected]
    parsed = parse_args(new)  # Hydra's parser still takes it, the URI as an override
    assert [o for o in parsed.overrides if "logger.tracking_uri=" in o] == [
        w.replace("URI", f"logger.tracking_uri={uri}") for w in expected if "URI" in w
    ]


# -- the presets --------------------------------------------------------------------------------


def test_joblib_preset_is_ours(monkeypatch):
    """conf/ comes before the plugin's own hydra/launcher/joblib: ours wins, checked against its schema."""
    launcher = _hydra(["hydra/launcher=joblib"]).hydra.launcher
    assert launcher._target_ == "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"
    assert launcher.n_jobs == 2  # the plugin's own default is -1
    assert importlib.util.find_spec("hydra_plugins.hydra_joblib_launcher") is not None  # in the test extra


def test_ray_preset_is_ours(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    init = _hydra(["hydra/launcher=ray"]).hydra.launcher.ray.init
    assert init.address == "local" and init.num_cpus == 2 and init.include_dashboard is False
    monkeypatch.setenv("RAY_ADDRESS", "auto")
    assert _hydra(["hydra/launcher=ray"]).hydra.launcher.ray.init.address == "auto"
    assert importlib.util.find_spec("hydra_plugins.hydra_ray_launcher") is not None  # in the test extra


@pytest.mark.skipif(not HAS_SUBMITIT, reason="hydra-submitit-launcher is not installed (pip install -e '.[submitit]')")
def test_submitit_preset_extends_the_plugins_slurm_config():
    launcher = _hydra(["hydra/launcher=submitit", "hydra.launcher.partition=cpu"]).hydra.launcher
    assert launcher._target_.endswith("submitit_launcher.SlurmLauncher")
    assert launcher.timeout_min == 240 and launcher.cpus_per_task == 4 and launcher.partition == "cpu"
    assert launcher.signal_delay_s == 120  # a key of the plugin's schema this preset leaves alone


# -- parallel_tracking: when it starts a server -------------------------------------------------


def test_basic_launcher_starts_nothing(tmp_path):
    argv = ["-m", "seed=0,1", f"logger.tracking_uri=sqlite:///{tmp_path}/m.db"]
    with parallel_tracking(argv) as got:
        assert got == argv
        assert not _server_pids(tmp_path / "m.db")
    assert not (tmp_path / "m.db").exists()  # not even the store is touched


def test_a_server_uri_starts_nothing(tmp_path):
    argv = ["-m", "seed=0,1", "hydra/launcher=joblib", "logger.tracking_uri=http://127.0.0.1:5999"]
    with parallel_tracking(argv) as got:
        assert got == argv
    assert not (tmp_path / "outputs").exists()


def test_tracking_off_starts_nothing(tmp_path):
    argv = ["-m", "seed=0,1", "hydra/launcher=joblib", "logger.enabled=false"]
    with parallel_tracking(argv) as got:
        assert got == argv
    assert not (tmp_path / "outputs").exists()


@pytest.mark.skipif(not HAS_SUBMITIT, reason="hydra-submitit-launcher is not installed (pip install -e '.[submitit]')")
def test_slurm_jobs_get_no_local_server(tmp_path):
    """Slurm runs jobs on other nodes, which cannot reach 127.0.0.1: they write to the server they are
    given, and nothing is started here (a SQLite store is refused: tests/test_cluster.py)."""
    argv = ["-m", "seed=0,1", "hydra/launcher=submitit", "logger.tracking_uri=http://mlflow.invalid:5000"]
    with parallel_tracking(argv) as got:
        assert got == argv
    assert not (tmp_path / "outputs").exists()


def test_ray_on_a_cluster_gets_no_local_server(tmp_path, monkeypatch):
    monkeypatch.setenv("RAY_ADDRESS", "ray://head.invalid:10001")  # only read, never connected to
    argv = ["-m", "seed=0,1", "hydra/launcher=ray_cluster", "logger.tracking_uri=http://mlflow.invalid:5000"]
    with parallel_tracking(argv) as got:
        assert got == argv
    assert not (tmp_path / "outputs").exists()


def test_a_server_that_does_not_answer_in_time_is_stopped(tmp_path):
    db = tmp_path / "m.db"
    with pytest.raises(RuntimeError, match="did not answer within"):
        with local_server(f"sqlite:///{db}", tmp_path / "mlartifacts", start_timeout_s=0.5):
            pass  # never reached
    assert not _server_pids(db)


@pytest.mark.slow
def test_joblib_over_sqlite_runs_a_server_for_the_sweep(tmp_path, caplog):
    """The whole path a sweep takes, without the sweep: the server starts over the jobs' store,
    runs made through it keep their artifacts in mlartifacts/ beside the file, and it stops."""
    from fbcl.config.loader import load_config
    from fbcl.tracking import Tracker

    db = tmp_path / "m.db"
    argv = ["-m", "seed=0,1", "hydra/launcher=joblib", f"logger.tracking_uri=sqlite:///{db}"]
    with caplog.at_level(logging.INFO, logger="fbcl.tracking.server"):
        with parallel_tracking(argv) as got:
            url = got[-1].removeprefix("logger.tracking_uri=")
            assert got[:-1] == ["-m", "seed=0,1", "hydra/launcher=joblib"] and url.startswith("http://127.0.0.1:")
            with urllib.request.urlopen(url + "/health", timeout=5) as response:
                assert response.status == 200
            assert os.environ[ENV_SERVED] == f"{url} sqlite:///{db}" and served_store(url) == f"sqlite:///{db}"
            with Tracker(load_config([f"logger.tracking_uri={url}"]), "train") as tracker:
                tracker.log_metrics({"m": 1.0}, step=0)
            assert len(_server_pids(db)) >= 1
    assert not _listening(_port(url)) and not _server_pids(db)
    assert ENV_SERVED not in os.environ
    started = re.search(r"took ([\d.]+) s to start", caplog.text)
    assert started, caplog.text
    # what `mlflow ui` on the file shows later: the run, and its artifacts where they always go
    client = MlflowClient(f"sqlite:///{db}")
    run = client.get_run(tracker.run_id)
    assert run.info.status == "FINISHED" and run.data.metrics["m"] == 1.0
    assert run.info.artifact_uri == str(tmp_path / "mlartifacts" / run.info.run_id / "artifacts")
    assert (tmp_path / "mlartifacts" / run.info.run_id / "artifacts" / "config" / "resolved.yaml").is_file()
    assert "config/resolved.yaml" in {f.path for f in client.list_artifacts(run.info.run_id, "config")}


@pytest.mark.slow  # a real server's start-up: 6-12 s on 2 cores
def test_the_server_stops_when_the_body_is_interrupted(tmp_path):
    """A real server (about 6 s to start on 2 busy cores): Ctrl-C in the block still stops it."""
    db = tmp_path / "m.db"
    with pytest.raises(KeyboardInterrupt):
        with local_server(f"sqlite:///{db}", tmp_path / "mlartifacts") as url:
            assert _listening(_port(url))
            raise KeyboardInterrupt
    assert not _listening(_port(url)) and not _server_pids(db)


# -- four writers through one server ------------------------------------------------------------


@pytest.mark.slow
def test_four_parallel_writers_lose_nothing(tmp_path):
    db = tmp_path / "m.db"
    with local_server(f"sqlite:///{db}", tmp_path / "mlartifacts", experiments=["four"]) as url:
        got = run_four_writers(url, "four", timeout=400)
    check_four_writers(f"sqlite:///{db}", "four", got)  # the file itself, with the server gone


# -- real sweeps --------------------------------------------------------------------------------


def _check_sweep(proc, tmp_path: Path) -> None:
    """Two jobs under one parent, both FINISHED with their final metrics, run at the same time;
    the sweep's server stopped afterwards."""
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    db = tmp_path / "m.db"
    client = MlflowClient(f"sqlite:///{db}")
    runs = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id])
    parents = [r for r in runs if r.data.tags.get(TAG_ROLE) == "sweep"]
    jobs = [r for r in runs if r.data.tags.get(TAG_ROLE) != "sweep"]
    assert len(parents) == 1 and len(jobs) == 2, [(r.info.run_name, r.info.status) for r in runs]
    assert {r.data.tags[TAG_PARENT] for r in jobs} == {parents[0].info.run_id}
    assert parents[0].info.status == "FINISHED"
    assert sorted(r.data.params["seed"] for r in jobs) == ["0", "1"]
    for job in jobs:
        assert job.info.status == "FINISHED"
        assert "final/mean_success_rate" in job.data.metrics and "final/round" in job.data.metrics
        assert (tmp_path / "mlartifacts" / job.info.run_id / "artifacts" / "config" / "resolved.yaml").is_file()
    # in parallel: each job started before the other ended
    assert max(r.info.start_time for r in jobs) < min(r.info.end_time for r in jobs)
    served = re.search(r"MLflow server http://127\.0\.0\.1:(\d+) stopped", out)
    assert served, out[-4000:]
    assert not _listening(int(served.group(1))) and not _server_pids(db)
    assert "View run" not in proc.stdout  # MLflow's URL on the server, which is gone now


def test_joblib_sweep(fbcl_cli, tmp_path):
    proc = fbcl_cli(
        "train",
        "-m",
        "seed=0,1",
        "hydra/launcher=joblib",
        "experiment=smoke",
        f"logger.tracking_uri=sqlite:///{tmp_path}/m.db",
        f"hydra.sweep.dir={tmp_path}/multirun",
        cwd=tmp_path,
    )
    _check_sweep(proc, tmp_path)


def test_ray_sweep(fbcl_cli, tmp_path):
    """A local Ray instance of 2 CPUs without dashboard (the preset), even where RAY_ADDRESS is set."""
    proc = fbcl_cli(
        "train",
        "-m",
        "seed=0,1",
        "hydra/launcher=ray",
        "hydra.launcher.ray.init.address=local",
        "experiment=smoke",
        f"logger.tracking_uri=sqlite:///{tmp_path}/m.db",
        f"hydra.sweep.dir={tmp_path}/multirun",
        cwd=tmp_path,
    )
    _check_sweep(proc, tmp_path)
    assert "Started a local Ray instance" in proc.stdout + proc.stderr
