"""One writer per run: a RUNNING run whose process is alive is refused to a second pipeline process,
naming the run and the process (pid@host); one whose process died is resumed. Real processes, real
SQLite stores."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from fbcl.pipeline.writers import (
    STALE_S,
    WriterBusy,
    live_writer,
    lock_path,
    writers_dir,
    writing,
)

REPO = Path(__file__).resolve().parents[1]
FBCL = str(Path(sys.executable).with_name("fbcl"))
HOST = socket.gethostname()

HOLD = """
import sys, time
from pathlib import Path
from fbcl.pipeline.writers import writing
with writing(Path(sys.argv[1]), "train", "abc", "t seed=0"):
    print("holding", flush=True)
    time.sleep(600)
"""


def _holder(directory: Path) -> subprocess.Popen:
    """A second process holding the lock of config ``abc``, as a pipeline job does while it runs."""
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(directory)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "holding"
    return proc


def test_a_lock_held_by_a_live_process_names_it_and_is_refused(tmp_path: Path) -> None:
    proc = _holder(tmp_path)
    try:
        writer = live_writer(tmp_path, "train", "abc")
        assert writer is not None and str(writer) == f"{proc.pid}@{HOST}" and writer.job == "t seed=0"
        with pytest.raises(WriterBusy, match=rf"being written by process {proc.pid}@{HOST} \(lock file .*train-abc"):
            with writing(tmp_path, "train", "abc", "t seed=0"):
                pass
    finally:
        proc.kill()
        proc.wait()
    # kill -9: the file stays, with the dead process's pid; the kernel dropped its lock
    assert lock_path(tmp_path, "train", "abc").is_file()
    assert live_writer(tmp_path, "train", "abc") is None
    with writing(tmp_path, "train", "abc", "t seed=0") as me:  # taken over: its writer died
        assert str(me) == f"{os.getpid()}@{HOST}"
        assert str(live_writer(tmp_path, "train", "abc")) == f"{os.getpid()}@{HOST}"
    assert not lock_path(tmp_path, "train", "abc").exists()  # removed when the job ends


def test_a_writer_on_another_host_is_alive_while_its_heartbeat_is_fresh(tmp_path: Path) -> None:
    path = lock_path(tmp_path, "train", "abc")
    path.write_text(json.dumps({"pid": 1, "host": "elsewhere", "heartbeat": time.time()}))
    assert str(live_writer(tmp_path, "train", "abc")) == "1@elsewhere"
    path.write_text(json.dumps({"pid": 1, "host": "elsewhere", "heartbeat": time.time() - STALE_S - 1}))
    assert live_writer(tmp_path, "train", "abc") is None


def test_lock_files_live_beside_a_sqlite_store(tmp_path: Path) -> None:
    assert writers_dir(f"sqlite:///{tmp_path}/m.db", Path("/w")) == tmp_path / "fbcl-writers"
    assert writers_dir("http://127.0.0.1:5000", tmp_path) == tmp_path / "outputs" / "pipelines" / ".writers"


# -- the pipeline ---------------------------------------------------------------------------------

PIPELINE = """
name: writers
overrides: ["validation.envs=[v1]", validation.max_starts=1, world.max_steps=50]
stages:
  v: {command: validate, overrides: [policy=apf]}
  t: {command: train, overrides: [experiment=smoke, curriculum.max_rounds=1]}
"""


@pytest.fixture
def store(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The store a pipeline run from ``tmp_path`` uses, in this process and in ``fbcl`` subprocesses."""
    monkeypatch.chdir(tmp_path)
    db = tmp_path / "outputs" / "mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{db}")
    return db


def _running_run(db: Path, command: str, config_hash: str) -> str:
    """A RUNNING run of that config, as a job leaves it while it runs (or after kill -9)."""
    from fbcl.tracking.store import artifact_location, client_for, ensure_experiment

    uri = f"sqlite:///{db}"
    client = client_for(uri)
    exp = ensure_experiment(client, "fbcl", artifact_location(uri))
    tags = {"fbcl.config_hash": config_hash, "fbcl.command": command, "fbcl.stage": "x"}
    return client.create_run(exp, tags=tags, run_name="held").info.run_id


def _plan(path: Path) -> dict:
    from fbcl.commands.pipeline import run

    return {s: jobs[0] for s, jobs in run(str(path), dry_run=True)["stages"].items()}


def test_a_live_writer_is_refused_before_any_job_and_a_dead_one_resumes(
    tmp_path: Path, store: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fbcl.commands.pipeline import main, run, status

    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(PIPELINE))
    plan = _plan(path)
    v_hash, t_hash = plan["v"]["config_hash"], plan["t"]["config_hash"]
    v_run, t_run = _running_run(store, "validate", v_hash), _running_run(store, "train", t_hash)
    writers = store.parent / "fbcl-writers"
    with writing(writers, "train", t_hash, "t"):  # this process is the live writer of t's run
        me = f"{os.getpid()}@{HOST}"
        with pytest.raises(WriterBusy, match=rf"stage 't': job t: run {t_run} is RUNNING, written by process {me}"):
            run(str(path))
        capsys.readouterr()
        with pytest.raises(SystemExit) as exited:  # on the command line: exit status 2
            main(["run", str(path)])
        out, err = capsys.readouterr()
        assert exited.value.code == 2
        assert f"run {t_run} is RUNNING, written by process {me}, which is alive" in err
        assert "started" not in out  # before any job
        counts = status(str(path))["stages"]["t"]
        assert (counts["running"], counts["running_by"]) == (1, {"t": f"run {t_run} by {me}"})
    # its writer gone (a lock file left by a dead process counts the same): resumed, not refused
    assert _plan(path)["t"]["status"] == "resume" and _plan(path)["t"]["run_id"] == t_run
    stages = status(str(path))["stages"]
    assert stages["t"]["failed"] == 1 and stages["t"]["failed_runs"] == {"t": f"run {t_run} RUNNING"}
    assert stages["v"]["failed"] == 1 and v_run in stages["v"]["failed_runs"]["v"]


def _wait_for_running_run(db: Path, timeout: float = 300) -> None:
    """Until the job's run exists, RUNNING (read with plain sqlite3, read-only: an MLflow client
    would race the pipeline creating the store's tables)."""
    import sqlite3

    query = "SELECT r.run_uuid FROM runs r JOIN tags s ON s.run_uuid = r.run_uuid AND s.key = 'fbcl.stage'"
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30) as con:
                if con.execute(query + " WHERE r.status = 'RUNNING'").fetchall():
                    return
        except sqlite3.OperationalError:  # the tables are not made yet
            pass
        time.sleep(0.5)
    raise AssertionError("the first pipeline's job never started its run")


@pytest.mark.slow
def test_a_second_pipeline_process_never_takes_over_a_running_job(tmp_path: Path, store: Path, fbcl_cli) -> None:
    """A real pipeline process trains; a second one is refused naming its run and pid@host; the
    first killed with -9, the same command resumes that run to its end."""
    from mlflow import MlflowClient

    path = tmp_path / "p.yaml"
    path.write_text(
        "name: long\n"
        "stages:\n"
        "  t: {command: train, overrides: [experiment=smoke, 'validation.envs=[v1]', validation.max_starts=2,\n"
        "      curriculum.max_rounds=3]}\n"
    )
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{store}"}
    command = [FBCL, "pipeline", "run", str(path)]
    first = subprocess.Popen(command, cwd=tmp_path, env=env, stdout=subprocess.PIPE, text=True)
    assert first.stdout is not None
    try:
        for line in first.stdout:
            if line.startswith("[pipeline] t: started"):
                break
        _wait_for_running_run(store)
        second = subprocess.run(
            [FBCL, "pipeline", "run", str(path)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
        )
        refused = second.returncode
    finally:
        first.send_signal(signal.SIGKILL)
        first.communicate(timeout=60)
    assert refused == 2, second.stdout[-2000:] + second.stderr[-2000:]
    assert f"written by process {first.pid}@{HOST}, which is alive" in second.stderr
    client = MlflowClient(f"sqlite:///{store}")
    exp = client.get_experiment_by_name("fbcl").experiment_id
    (held,) = client.search_runs([exp], "tags.`fbcl.stage` = 't'")
    assert held.info.status == "RUNNING" and f"run {held.info.run_id} is RUNNING" in second.stderr

    again = subprocess.run([FBCL, "pipeline", "run", str(path)], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-3000:]
    (resumed,) = client.search_runs([exp], "tags.`fbcl.stage` = 't'")
    assert resumed.info.run_id == held.info.run_id and resumed.info.status == "FINISHED"
    assert resumed.data.tags["fbcl.resumes"] == "1"
