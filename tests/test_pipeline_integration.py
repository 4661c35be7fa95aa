"""A pipeline as a user writes and runs it from outside, through the ``fbcl`` console script: seeds
trained, each trained network validated under two noise levels (``foreach``), a sweep report; its
``dag``, its ``status --json`` before and after, the run, a ``--force`` of one stage, a typo'd key
refused; then ``--keep-going`` past a job that fails, the report naming its run. Real commands on
``experiment=smoke`` budgets, a real SQLite store (slow)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

FBCL = str(Path(sys.executable).with_name("fbcl"))

PIPELINE = """
name: outside
seeds: [0, 1]
overrides: [experiment=smoke, "validation.envs=[v1]", validation.max_starts=2, curriculum.max_rounds=1]
stages:
  train:
    command: train
    sweep: {seed: "${seeds}"}
  test:
    command: validate
    foreach: train
    overrides: [policy=checkpoint, "policy.path=${job.outputs.model}", "seed=${job.seed}"]
    sweep: {world.noise.sensor_std: [0.0, 0.01]}
  table:
    command: report
    needs: [train]
    overrides: [report=sweep, "report.by=[seed]"]
"""


def fbcl(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}  # the store: outputs/mlflow.db
    return subprocess.run([FBCL, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=900)


def counts(path: Path) -> dict[str, dict[str, int]]:
    status = json.loads(path.read_text())
    keys = ("jobs", "done", "running", "failed", "new")
    return {stage: {k: s[k] for k in keys} for stage, s in status["stages"].items()}


def test_a_pipeline_from_outside(tmp_path: Path) -> None:
    from mlflow import MlflowClient

    path = tmp_path / "outside.yaml"
    path.write_text(textwrap.dedent(PIPELINE))

    dag = fbcl("pipeline", "dag", str(path), cwd=tmp_path)
    assert dag.returncode == 0, dag.stderr
    assert dag.stdout.splitlines() == ["train -> test", "train -> table"]

    before = fbcl("pipeline", "status", str(path), "--json", "before.json", cwd=tmp_path)
    assert before.returncode == 0, before.stderr[-3000:]
    assert counts(tmp_path / "before.json") == {
        "train": {"jobs": 2, "done": 0, "running": 0, "failed": 0, "new": 2},
        "test": {"jobs": 4, "done": 0, "running": 0, "failed": 0, "new": 4},
        "table": {"jobs": 1, "done": 0, "running": 0, "failed": 0, "new": 1},
    }
    why = json.loads((tmp_path / "before.json").read_text())["stages"]
    assert why["train"]["why"] == {"train seed=0": "no stored run", "train seed=1": "no stored run"}
    assert not (tmp_path / "outputs" / "mlflow.db").exists()  # status records nothing

    done = fbcl("pipeline", "run", str(path), cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "[pipeline] test train[seed=1] world.noise.sensor_std=0.01: finished" in done.stdout
    out = tmp_path / "outputs" / "pipelines" / "outside"
    assert {"sweep.md", "sweep.csv", "sweep_failures.csv"} <= {p.name for p in out.iterdir()}
    client = MlflowClient(f"sqlite:///{tmp_path / 'outputs' / 'mlflow.db'}")
    exp = client.get_experiment_by_name("fbcl").experiment_id

    def stage_runs(stage: str) -> list:
        return list(client.search_runs([exp], f"tags.`fbcl.stage` = '{stage}'"))

    trained = {r.data.params["seed"]: r.info.run_id for r in stage_runs("train")}
    tests = stage_runs("test")
    assert len(tests) == 4
    for r in tests:  # each validates the network its own train job made, with its seed
        assert r.data.params["policy.path"] == f"runs:/{trained[r.data.params['seed']]}/model/final.pt"
        assert r.data.tags["mlflow.runName"].startswith(f"test train[seed={r.data.params['seed']}] ")

    after = fbcl("pipeline", "status", str(path), "--json", "after.json", cwd=tmp_path)
    assert after.returncode == 0, after.stderr[-3000:]
    assert {s: c["done"] for s, c in counts(tmp_path / "after.json").items()} == {"train": 2, "test": 4, "table": 1}

    forced = fbcl("pipeline", "run", str(path), "--force", "test", cwd=tmp_path)
    assert forced.returncode == 0, forced.stderr[-3000:]
    assert forced.stdout.count("skipped, finished run") == 3  # the two train jobs and the report
    assert len(stage_runs("test")) == 8 and len(stage_runs("train")) == 2

    typo = tmp_path / "typo.yaml"
    typo.write_text(path.read_text().replace("name: outside", "name: outside\nlaunchr: joblib"))
    refused = fbcl("pipeline", "run", str(typo), cwd=tmp_path)
    assert refused.returncode == 2
    assert f"{typo}: launchr: unknown top-level key; did you mean 'launcher'?" in refused.stderr


def test_keep_going_reports_what_finished_and_names_the_failed_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A train job that fails inside its run (its state directory cannot be made: a file is in the
    way) under --keep-going: the other seed trains, its test runs, the failed one's test does not,
    and the sweep report is built from the finished run and lists the failed one."""
    from fbcl.commands.pipeline import main, run

    monkeypatch.chdir(tmp_path)
    db = tmp_path / "outputs" / "mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{db}")
    path = tmp_path / "outside.yaml"
    path.write_text(textwrap.dedent(PIPELINE))
    plan = run(str(path), dry_run=True)["stages"]["train"]
    blocker = tmp_path / "outputs" / "state" / plan[1]["config_hash"]
    blocker.parent.mkdir(parents=True)
    blocker.write_text("in the way")
    capsys.readouterr()
    with pytest.raises(SystemExit) as exited:
        main(["run", str(path), "--keep-going"])
    out, err = capsys.readouterr()
    assert exited.value.code == 1
    assert "1 job(s) failed: train seed=1 (run " in err
    assert "2 job(s) not run, as they depend on them: test train[seed=1] world.noise.sensor_std=0.0" in err
    from mlflow import MlflowClient

    client = MlflowClient(f"sqlite:///{db}")
    exp = client.get_experiment_by_name("fbcl").experiment_id
    (failed,) = client.search_runs([exp], "tags.`fbcl.stage` = 'train' and attributes.status = 'FAILED'")
    assert failed.data.params["seed"] == "1"
    tests = client.search_runs([exp], "tags.`fbcl.stage` = 'test'")
    assert sorted(r.data.params["seed"] for r in tests) == ["0", "0"]
    (table,) = client.search_runs([exp], "tags.`fbcl.stage` = 'table'")
    assert table.info.status == "FINISHED"
    assert failed.info.run_id in table.data.params["report.failed.train"]  # given to the report as report.failed
    sweep = (tmp_path / "outputs" / "pipelines" / "outside" / "sweep.md").read_text()
    assert failed.info.run_id in sweep and "missing" in sweep
