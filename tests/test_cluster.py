"""On a cluster: which store a launcher whose jobs run on other machines may use (refused before any
job: fbcl.tracking.server.check_store_for_launcher), and real runs of the recipes of
docs/pipelines.md ("On a cluster"): a sweep on a Ray cluster of two nodes, a sweep through
submitit's executor, and four writers through one MLflow server over a real PostgreSQL.

Everything listens on 127.0.0.1 only. The slow tests need Ray and hydra-submitit-launcher (the test
extra) and PostgreSQL's server binaries (the OS package `postgresql`; without it the PostgreSQL test
is skipped, except where CI=true, where that is a failure)."""

from __future__ import annotations

import glob
import json
import logging
import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import FBCL, check_four_writers, run_four_writers
from hydra import compose, initialize_config_dir
from mlflow import MlflowClient

from fbcl.commands.parallel_sweep import check_ray_init, parallel_tracking
from fbcl.config.loader import conf_dir
from fbcl.config.schema import register_configs
from fbcl.errors import ConfigError
from fbcl.tracking import TAG_PARENT, TAG_ROLE
from fbcl.tracking.server import check_store_for_launcher, healthy, local_server, ray_address, runs_elsewhere

pytestmark = pytest.mark.usefixtures("no_mlflow_env")

SQLITE = "sqlite:////data/mlflow.db"
SERVER = "http://mlflow.example:5000"
POSTGRES = "postgresql+psycopg://mlflow:pw@db.example:5432/mlflow"


def _launcher(overrides: list[str]):
    """The ``hydra.launcher`` node a sweep with these overrides composes."""
    register_configs()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        return compose("config", overrides=overrides, return_hydra_config=True).hydra.launcher


@pytest.fixture
def no_ray_address(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)


# -- which launchers run jobs elsewhere ---------------------------------------------------------


@pytest.mark.usefixtures("no_ray_address")
@pytest.mark.parametrize(
    "overrides, elsewhere",
    [
        (["hydra/launcher=basic"], False),
        (["hydra/launcher=joblib"], False),
        (["hydra/launcher=submitit_local"], False),
        (["hydra/launcher=ray"], False),  # a Ray instance of its own
        (["hydra/launcher=ray", "hydra.launcher.ray.init.address=null"], False),
        (["hydra/launcher=submitit"], True),  # Slurm
        (["hydra/launcher=ray_cluster"], True),  # auto: the cluster `ray start` began
        (["hydra/launcher=ray", "hydra.launcher.ray.init.address=127.0.0.1:6379"], True),
        (["hydra/launcher=ray", "hydra.launcher.ray.init.address=ray://head:10001"], True),
    ],
)
def test_which_presets_run_jobs_elsewhere(overrides, elsewhere):
    assert runs_elsewhere(_launcher(overrides)) is elsewhere


@pytest.mark.parametrize(
    "name, env, elsewhere",
    [
        ("basic", None, False),
        (None, None, False),
        ("joblib", "head:6379", False),
        ("submitit_local", None, False),
        ("ray", None, False),
        ("ray", "head:6379", True),  # fbcl's ray preset reads $RAY_ADDRESS
        ("ray", "local", False),
        ("hydra/launcher=ray_cluster", None, True),
        ("submitit", None, True),
        ("submitit_slurm", None, True),
        ("hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher", None, True),
        ("hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher", None, False),
        ("ray_aws", None, True),
    ],
)
def test_which_launcher_names_run_jobs_elsewhere(monkeypatch, name, env, elsewhere):
    """By name, as the pipeline runner knows its stages' launchers."""
    if env is None:
        monkeypatch.delenv("RAY_ADDRESS", raising=False)
    else:
        monkeypatch.setenv("RAY_ADDRESS", env)
    assert runs_elsewhere(name) is elsewhere


def test_ray_address_follows_ray_init(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    target = "hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher"
    assert ray_address({"_target_": target, "ray": {"init": {"address": "local"}}}) is None
    assert ray_address({"_target_": target, "ray": {"init": {"address": None}}}) is None
    assert ray_address({"_target_": target, "ray": {"init": {"address": "auto"}}}) == "auto"
    assert ray_address({"_target_": target, "ray": {"init": {"address": "10.0.0.5:6379"}}}) == "10.0.0.5:6379"
    monkeypatch.setenv("RAY_ADDRESS", "10.0.0.9:6379")
    assert ray_address({"_target_": target, "ray": {"init": {"address": None}}}) == "10.0.0.9:6379"
    assert ray_address({"_target_": target, "ray": {"init": {"address": "local"}}}) is None
    monkeypatch.setenv("RAY_ADDRESS", "local")  # ray.init: a new instance
    assert ray_address({"_target_": target, "ray": {"init": {"address": "auto"}}}) is None
    assert ray_address({"_target_": "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"}) is None


# -- the store of a cluster ---------------------------------------------------------------------


@pytest.mark.usefixtures("no_ray_address")
@pytest.mark.parametrize(
    "overrides, shown",
    [
        (["hydra/launcher=submitit"], "submitit"),
        (["hydra/launcher=ray_cluster"], "ray_cluster"),
        (["hydra/launcher=ray", "hydra.launcher.ray.init.address=10.0.0.5:6379"], "ray"),
    ],
)
@pytest.mark.parametrize("store", [SQLITE, "sqlite:////home/me/work/outputs/mlflow.db"])
def test_a_sqlite_store_is_refused_for_jobs_on_other_machines(overrides, shown, store):
    with pytest.raises(ConfigError) as refused:
        check_store_for_launcher(store, _launcher(overrides), name=shown)
    text = str(refused.value)
    assert f"hydra/launcher={shown}" in text and store in text  # the launcher and the store
    assert "mlflow server --backend-store-uri postgresql" in text  # what to do
    assert "logger.tracking_uri=http://" in text


@pytest.mark.usefixtures("no_ray_address")
@pytest.mark.parametrize(
    "overrides",
    [
        ["hydra/launcher=basic"],
        ["hydra/launcher=joblib"],
        ["hydra/launcher=submitit_local"],
        ["hydra/launcher=ray"],
    ],
)
def test_local_launchers_may_use_sqlite(overrides):
    check_store_for_launcher(SQLITE, _launcher(overrides))
    check_store_for_launcher("sqlite:////tmp/outputs/mlflow.db", overrides[0])


@pytest.mark.usefixtures("no_ray_address")
@pytest.mark.parametrize("launcher", ["submitit", "ray_cluster", "submitit_slurm"])
@pytest.mark.parametrize("store", [SERVER, POSTGRES])
def test_a_shared_store_is_accepted_for_jobs_on_other_machines(launcher, store):
    check_store_for_launcher(store, launcher)


@pytest.mark.usefixtures("no_ray_address")
def test_a_loopback_server_for_a_cluster_is_only_a_warning(caplog):
    with caplog.at_level(logging.WARNING, logger="fbcl.tracking.server"):
        check_store_for_launcher("http://127.0.0.1:5000", "ray_cluster")
    assert "only where they run on this machine" in caplog.text


def test_the_refusal_comes_before_any_job(tmp_path, no_ray_address):
    """parallel_tracking (around every -m sweep of the CLI) refuses before the store is touched."""
    db = tmp_path / "m.db"
    argv = ["-m", "seed=0,1", "hydra/launcher=submitit", f"logger.tracking_uri=sqlite:///{db}"]
    with pytest.raises(ConfigError, match=r"hydra/launcher=submitit runs jobs on other machines"):
        with parallel_tracking(argv):
            pytest.fail("the sweep went on")
    assert not db.exists()


def test_the_default_store_is_refused_for_a_cluster(tmp_path, monkeypatch):
    """No logger.tracking_uri and no $MLFLOW_TRACKING_URI: the default outputs/mlflow.db is SQLite too."""
    monkeypatch.setenv("RAY_ADDRESS", "ray://head.invalid:10001")  # only read, never connected to
    with pytest.raises(ConfigError) as refused:
        with parallel_tracking(["-m", "seed=0,1", "hydra/launcher=ray_cluster"]):
            pytest.fail("the sweep went on")
    assert f"sqlite:///{tmp_path}/outputs/mlflow.db" in str(refused.value)
    assert "the Ray cluster at ray://head.invalid:10001" in str(refused.value)
    assert not (tmp_path / "outputs").exists()


def test_a_swept_store_is_checked_value_by_value(tmp_path, no_ray_address):
    argv = ["-m", f"logger.tracking_uri={SERVER},sqlite:///{tmp_path}/b.db", "hydra/launcher=submitit"]
    with pytest.raises(ConfigError, match="b.db"):
        with parallel_tracking(argv):
            pytest.fail("the sweep went on")


def test_the_environments_server_goes_to_jobs_on_other_machines(monkeypatch, no_ray_address):
    """A job on another node reads its own environment: the store of this one goes on its command line."""
    monkeypatch.setenv("MLFLOW_TRACKING_URI", SERVER)
    argv = ["-m", "seed=0,1", "hydra/launcher=submitit"]
    with parallel_tracking(argv) as got:
        assert got == [*argv, f"logger.tracking_uri={SERVER}"]
    given = ["-m", "seed=0,1", "hydra/launcher=submitit", f"logger.tracking_uri={POSTGRES}"]
    with parallel_tracking(given) as got:
        assert got == given  # a store the command line names is the jobs' already


def test_local_launchers_still_run_over_sqlite(tmp_path, no_ray_address):
    """basic over the default store: nothing refused, nothing started."""
    argv = ["-m", "seed=0,1", "hydra/launcher=basic", f"logger.tracking_uri=sqlite:///{tmp_path}/m.db"]
    with parallel_tracking(argv) as got:
        assert got == argv


# -- Ray settings for a cluster ------------------------------------------------------------------


def test_the_ray_preset_is_refused_for_a_cluster(monkeypatch):
    """ray.init refuses num_cpus and object_store_memory when it connects: said before the sweep."""
    monkeypatch.setenv("RAY_ADDRESS", "10.0.0.5:6379")
    with pytest.raises(ConfigError) as refused:
        check_ray_init(_launcher(["hydra/launcher=ray"]), name="ray")
    text = str(refused.value)
    assert "the Ray cluster at 10.0.0.5:6379" in text and "num_cpus=2" in text and "object_store_memory" in text
    assert "hydra/launcher=ray_cluster" in text and "hydra.launcher.ray.init.address=local" in text
    check_ray_init(_launcher(["hydra/launcher=ray", "hydra.launcher.ray.init.address=local"]))
    check_ray_init(_launcher(["hydra/launcher=ray_cluster"]))
    with pytest.raises(ConfigError, match="num_cpus=4"):
        check_ray_init(_launcher(["hydra/launcher=ray_cluster", "hydra.launcher.ray.init.num_cpus=4"]))


def test_the_ray_cluster_preset(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    launcher = _launcher(["hydra/launcher=ray_cluster"])
    assert launcher._target_ == "hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher"
    assert launcher.ray.init.address == "auto" and launcher.ray.init.num_cpus is None
    assert "object_store_memory" in launcher.ray.init and launcher.ray.init.object_store_memory is None
    monkeypatch.setenv("RAY_ADDRESS", "head:6379")
    assert _launcher(["hydra/launcher=ray_cluster"]).ray.init.address == "head:6379"


def test_the_submitit_local_preset_is_ours():
    """conf/ comes before the plugin's own hydra/launcher/submitit_local: ours wins, on its schema."""
    launcher = _launcher(["hydra/launcher=submitit_local"])
    assert launcher._target_ == "hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher"
    assert launcher.timeout_min == 240  # the plugin's own default is 60
    assert launcher.submitit_folder.endswith("/.submitit/%j")


# -- the console script refuses it --------------------------------------------------------------


def test_the_cli_refuses_sqlite_for_slurm_before_any_job(fbcl_cli, tmp_path):
    proc = fbcl_cli("train", "-m", "seed=0,1", "hydra/launcher=submitit", "experiment=smoke", cwd=tmp_path)
    assert proc.returncode != 0
    assert "hydra/launcher=submitit runs jobs on other machines" in proc.stderr
    assert f"sqlite:///{tmp_path}/outputs/mlflow.db" in proc.stderr
    assert not (tmp_path / "outputs").exists() and not (tmp_path / "multirun").exists()


# -- real runs -----------------------------------------------------------------------------------


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _run_fbcl(*args: str, env: dict[str, str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([FBCL, *args], capture_output=True, text=True, env=env, cwd=cwd, timeout=timeout)


def _check_sweep(client: MlflowClient, seeds: list[str]) -> list:
    """One sweep parent and a job per seed under it, all FINISHED, the jobs with their final metrics."""
    runs = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id])
    parents = [r for r in runs if r.data.tags.get(TAG_ROLE) == "sweep"]
    jobs = [r for r in runs if r.data.tags.get(TAG_ROLE) != "sweep"]
    assert len(parents) == 1 and len(jobs) == len(seeds), [(r.info.run_name, r.info.status) for r in runs]
    assert parents[0].info.status == "FINISHED"
    assert {r.data.tags[TAG_PARENT] for r in jobs} == {parents[0].info.run_id}
    assert sorted(r.data.params["seed"] for r in jobs) == seeds
    for job in jobs:
        assert job.info.status == "FINISHED"
        assert "final/mean_success_rate" in job.data.metrics and job.data.metrics["final/round"] >= 1
    return jobs


# A Hydra callback that records, in each job's output folder, the Ray node the job runs on.
_WHERE = """
import json
import os
from pathlib import Path

from hydra.experimental.callback import Callback


class WhereJobsRun(Callback):
    def on_job_start(self, config, **kwargs):
        import ray

        node = ray.get_runtime_context().get_node_id()
        out = Path(config.hydra.runtime.output_dir) / "ray_node.json"
        out.write_text(json.dumps({"node": node, "pid": os.getpid()}))
"""


@pytest.mark.slow
def test_a_sweep_on_a_ray_cluster_of_two_nodes(tmp_path, monkeypatch):
    """`fbcl train -m` with hydra/launcher=ray_cluster against a Ray cluster of a head node (no CPUs)
    and a worker node (2 CPUs, resource worker=2), each its own raylet process, every record in one
    MLflow server: both jobs run on the worker node, at the same time, and their runs and the sweep's
    parent are FINISHED in that server. The nodes' environment names another store (a decoy): the
    jobs write to the launching shell's $MLFLOW_TRACKING_URI, which the CLI puts on their command line."""
    import ray._private.ray_constants as ray_constants
    from ray.cluster_utils import Cluster

    (tmp_path / "where_jobs_run.py").write_text(_WHERE)
    decoy = tmp_path / "decoy.db"
    # what the nodes (and so the jobs' processes) inherit
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))  # the callback, for the jobs' processes
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{decoy}")
    # Ray turns 127.0.0.1 into this machine's outward address unless told not to: everything stays on loopback
    monkeypatch.setenv(ray_constants.ENABLE_RAY_CLUSTERS_ENV_VAR, "0")
    monkeypatch.setattr(ray_constants, "ENABLE_RAY_CLUSTER", False)
    started = time.monotonic()
    cluster = Cluster(
        initialize_head=True,
        head_node_args={"num_cpus": 0, "include_dashboard": False, "node_ip_address": "127.0.0.1"},
        enable_token_auth=False,  # nothing written to ~/.ray; loopback only
    )
    try:
        worker = cluster.add_node(num_cpus=2, resources={"worker": 2}, node_ip_address="127.0.0.1")
        cluster.wait_for_nodes()
        address, head_id, worker_id = cluster.address, cluster.head_node.node_id, worker.node_id
        with local_server(f"sqlite:///{tmp_path}/m.db", tmp_path / "mlartifacts", experiments=["fbcl"]) as url:
            env = {**os.environ, "RAY_ADDRESS": address, "MLFLOW_TRACKING_URI": url}
            proc = _run_fbcl(
                "train",
                "-m",
                "seed=0,1",
                "experiment=smoke",
                "torch_threads=1",
                "hydra/launcher=ray_cluster",
                "+hydra.launcher.ray.remote.resources={worker:1}",
                "+hydra.callbacks.where._target_=where_jobs_run.WhereJobsRun",
                f"hydra.sweep.dir={tmp_path}/multirun",
                env=env,
                cwd=tmp_path,
            )
            out = proc.stdout + proc.stderr
            assert proc.returncode == 0, out[-4000:]
            jobs = _check_sweep(MlflowClient(url), ["0", "1"])
    finally:
        cluster.shutdown()
    assert f"Connecting to existing Ray cluster at address: {address}" in out
    assert "Started a local Ray instance" not in out
    placed = [json.loads(p.read_text()) for p in sorted((tmp_path / "multirun").glob("*/ray_node.json"))]
    assert len(placed) == 2
    assert {p["node"] for p in placed} == {worker_id} != {head_id}
    assert len({p["pid"] for p in placed}) == 2  # two worker processes
    assert max(r.info.start_time for r in jobs) < min(r.info.end_time for r in jobs)  # at the same time
    assert not decoy.exists()
    print(f"ray cluster sweep: {time.monotonic() - started:.1f} s")


@pytest.mark.slow
def test_a_sweep_through_submitit(fbcl_cli, tmp_path):
    """hydra/launcher=submitit_local: the job is pickled, run and watched by submitit in a process of
    its own, as on a Slurm node; it writes through the local MLflow server the CLI starts."""
    started = time.monotonic()
    db = tmp_path / "m.db"
    proc = fbcl_cli(
        "train",
        "-m",
        "seed=0",
        "experiment=smoke",
        "torch_threads=1",
        "hydra/launcher=submitit_local",
        f"logger.tracking_uri=sqlite:///{db}",
        f"hydra.sweep.dir={tmp_path}/multirun",
        cwd=tmp_path,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert re.search(r"MLflow server http://127\.0\.0\.1:\d+ stopped", out), out[-4000:]
    (job,) = _check_sweep(MlflowClient(f"sqlite:///{db}"), ["0"])
    results = list((tmp_path / "multirun" / ".submitit").glob("*/*_result.pkl"))
    assert len(results) == 1  # submitit's executor ran it and kept its result
    job_id = results[0].parent.name  # the process submitit started for it
    assert (results[0].parent / f"{job_id}_0_log.out").is_file()
    assert (tmp_path / "mlartifacts" / job.info.run_id / "artifacts" / "config" / "resolved.yaml").is_file()
    print(f"submitit sweep: {time.monotonic() - started:.1f} s")


# -- PostgreSQL ----------------------------------------------------------------------------------


def _unavailable(reason: str) -> None:
    """Skip, except in CI (CI=true), where what the test needs must be there."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"{reason} (CI=true: .ci/run installs it)")
    pytest.skip(reason)


def _postgres_bin() -> Path | None:
    """The newest PostgreSQL server's bin folder (Debian: /usr/lib/postgresql/N/bin), else one on PATH."""
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"), key=lambda p: int(Path(p).parts[-3]))
    if found:
        return Path(found[-1]).parent
    on_path = shutil.which("initdb")
    return Path(on_path).parent if on_path else None


@pytest.fixture
def postgres() -> Iterator[str]:
    """A PostgreSQL server of its own on 127.0.0.1 and a free port, with a database ``mlflow`` whose
    owner ``mlflow`` logs in with a password; yields its SQLAlchemy URI. Its data folder is a
    temporary folder of the user it runs as (``postgres`` when the tests run as root: initdb and
    postgres refuse root)."""
    bindir = _postgres_bin()
    if bindir is None:
        _unavailable("PostgreSQL's server binaries (initdb, pg_ctl) are not installed: apt-get install postgresql")
    assert bindir is not None
    try:
        import psycopg  # noqa: F401  the driver of postgresql+psycopg:// (the test extra)
    except ImportError:
        _unavailable("psycopg is not installed: pip install -e '.[test]'")
    as_user: list[str] = []
    owner = None
    if os.geteuid() == 0:
        try:
            owner = pwd.getpwnam("postgres")
        except KeyError:
            _unavailable("running as root, and there is no 'postgres' user to run PostgreSQL as")
        assert owner is not None
        as_user = ["runuser", "-u", "postgres", "--"]
    home = Path(tempfile.mkdtemp(prefix="fbcl-pg-"))  # short: the socket's path has a length limit
    password = "fbcl-test"
    (home / "pw").write_text(password + "\n")
    if owner is not None:
        for path in (home, home / "pw"):
            os.chown(path, owner.pw_uid, owner.pw_gid)
    data, port = home / "data", _free_port()

    def run(*cmd: str) -> None:  # from a folder the user may enter
        done = subprocess.run([*as_user, *cmd], capture_output=True, text=True, timeout=120, cwd=home)
        assert done.returncode == 0, f"{' '.join(cmd)}:\n{done.stdout}\n{done.stderr}"

    try:
        run(str(bindir / "initdb"), "-D", str(data), "-U", "mlflow", f"--pwfile={home / 'pw'}", "-A", "scram-sha-256")
        options = f"-p {port} -k {home} -c listen_addresses=127.0.0.1 -c fsync=off"
        run(str(bindir / "pg_ctl"), "-D", str(data), "-l", str(home / "postgres.log"), "-w", "-o", options, "start")
        env = {**os.environ, "PGPASSWORD": password}
        subprocess.run(
            [str(bindir / "createdb"), "-h", "127.0.0.1", "-p", str(port), "-U", "mlflow", "mlflow"],
            check=True,
            env=env,
            timeout=60,
        )
        yield f"postgresql+psycopg://mlflow:{password}@127.0.0.1:{port}/mlflow"
    finally:
        if (data / "postmaster.pid").exists():
            stop = [*as_user, str(bindir / "pg_ctl"), "-D", str(data), "-m", "fast", "-w", "stop"]
            subprocess.run(stop, timeout=60, cwd=home, capture_output=True)
        shutil.rmtree(home, ignore_errors=True)


@pytest.fixture
def shared_server(postgres, tmp_path) -> Iterator[str]:
    """docs/pipelines.md's shared server, on 127.0.0.1: `mlflow server` over PostgreSQL with 2
    workers, serving the artifacts it keeps in one folder; yields its URL."""
    port = _free_port()
    url = f"http://127.0.0.1:{port}"
    cmd = [
        *(sys.executable, "-m", "mlflow", "server"),
        *("--backend-store-uri", postgres),
        *("--artifacts-destination", str(tmp_path / "mlartifacts")),
        *("--host", "127.0.0.1", "--port", str(port), "--workers", "2"),
    ]
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    env["MLFLOW_SERVER_ENABLE_JOB_EXECUTION"] = "false"  # GenAI jobs' runner: not needed, slow to start
    with open(tmp_path / "mlflow-server.log", "wb") as log_file:
        proc = subprocess.Popen(cmd, stdout=log_file, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not healthy(url):
            log_text = (tmp_path / "mlflow-server.log").read_text(errors="replace")
            assert proc.poll() is None and time.monotonic() < deadline, log_text[-3000:]
            time.sleep(0.3)
        yield url
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=20)


@pytest.mark.slow
def test_four_writers_through_one_server_over_postgresql(postgres, shared_server, tmp_path):
    started = time.monotonic()
    got = run_four_writers(shared_server, "pg", timeout=300)
    runs = check_four_writers(postgres, "pg", got)  # the database itself
    for run_id, run in runs.items():
        # the artifacts went through the server into its one folder
        assert run.info.artifact_uri.startswith("mlflow-artifacts:")
        assert list((tmp_path / "mlartifacts").glob(f"*/{run_id}/artifacts/config/resolved.yaml"))
    print(f"postgresql writers: {time.monotonic() - started:.1f} s after the server answered")
