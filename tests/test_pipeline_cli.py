"""``fbcl pipeline`` as a user runs it: bad input exits 2 naming the file, and a pipeline killed
mid-way and started again redoes no finished job (subprocesses: slow)."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
FBCL = str(Path(sys.executable).with_name("fbcl"))
SMOKE = str(REPO / "pipelines" / "smoke.yaml")


def test_bad_pipeline_files_exit_2_before_anything_runs(tmp_path: Path, fbcl_cli) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: demo\nstages:\n  a: {command: train, needs: [b]}\n  b: {command: train, needs: [a]}\n")
    done = fbcl_cli("pipeline", "run", str(bad), cwd=tmp_path)
    assert done.returncode == 2
    assert f"{bad}: stage 'a': needs: the stages' needs form a cycle: a -> b -> a" in done.stderr
    done = fbcl_cli("pipeline", "run", SMOKE, "stages.single.overrides=[agent.nope=1]", cwd=tmp_path)
    assert done.returncode == 2 and "stage 'single'" in done.stderr and "nope" in done.stderr
    assert not (tmp_path / "outputs" / "mlflow.db").exists()


def _finished(db: Path) -> dict[str, tuple[str, str | None]]:
    """config hash -> (run id, resumes tag) of every FINISHED job run, read with plain sqlite3 in
    read-only mode: an MLflow client would race the pipeline creating the store's tables."""
    if not db.exists():
        return {}
    query = """
        SELECT h.value, r.run_uuid, (SELECT value FROM tags WHERE run_uuid = r.run_uuid AND key = 'fbcl.resumes')
        FROM runs r JOIN tags h ON h.run_uuid = r.run_uuid AND h.key = 'fbcl.config_hash'
        JOIN tags s ON s.run_uuid = r.run_uuid AND s.key = 'fbcl.stage'
        WHERE r.status = 'FINISHED' AND r.lifecycle_stage = 'active'
    """
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30) as con:
            rows = con.execute(query).fetchall()
    except sqlite3.OperationalError:  # the tables are not made yet
        return {}
    return {config_hash: (run_id, resumes) for config_hash, run_id, resumes in rows}


@pytest.mark.slow
def test_killed_mid_way_and_run_again_redoes_no_finished_job(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    db = tmp_path / "outputs" / "mlflow.db"
    proc = subprocess.Popen([FBCL, "pipeline", "run", SMOKE], cwd=tmp_path, env=env, stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    try:  # kill it as the second single job starts: apf and the first single job have finished by then
        for line in proc.stdout:  # its own progress lines, so the kill lands inside a job however loaded the machine
            if line.startswith("[pipeline] single obstacles=t2: started"):
                break
    finally:
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=120)
    assert proc.returncode != 0, out  # it was stopped, not finished
    before = _finished(db)
    assert len(before) >= 2

    again = subprocess.run([FBCL, "pipeline", "run", SMOKE], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-3000:]
    after = _finished(db)
    for config_hash, (run_id, resumes) in before.items():
        assert after[config_hash] == (run_id, resumes)  # finished before the kill: untouched
    assert again.stdout.count("skipped, finished run") >= len(before)
    assert len(after) == 8  # every job of smoke.yaml, each run exactly once


@pytest.mark.slow
def test_a_joblib_stage_runs_its_jobs_in_parallel_through_one_local_server(tmp_path: Path) -> None:
    from mlflow import MlflowClient

    path = tmp_path / "par.yaml"
    path.write_text(
        "name: par\nlauncher: joblib\n"
        "overrides: ['validation.envs=[v1]', validation.max_starts=1, torch_threads=1]\n"
        "stages:\n"
        "  t: {command: train, overrides: [experiment=smoke, curriculum.max_rounds=1], sweep: {seed: [0, 1]}}\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    done = subprocess.run([FBCL, "pipeline", "run", str(path)], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    db = tmp_path / "outputs" / "mlflow.db"
    assert (db.parent / "mlflow-server.log").is_file()  # the single writer ran
    client = MlflowClient(tracking_uri=f"sqlite:///{db}")
    runs = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id])
    jobs = [r for r in runs if r.data.tags.get("fbcl.stage") == "t"]
    assert len(jobs) == 2 and all(r.info.status == "FINISHED" for r in jobs)
    assert all("final/mean_success_rate" in r.data.metrics for r in jobs)
    first, second = sorted(jobs, key=lambda r: r.info.start_time)
    assert second.info.start_time < first.info.end_time  # they ran at the same time
