"""``fbcl pipeline run`` flags: ``--force STAGE`` (new runs of that stage; ``--downstream`` also of
what depends on it), ``--only STAGE`` (that stage alone, refused unless what it needs is done),
``--keep-going`` (a failed job stops only what depends on it); and independent stages of a parallel
launcher running at the same time. Real commands into a real SQLite store."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import write_pipeline as write

from fbcl.pipeline import PipelineError, StageFailed

FBCL = str(Path(sys.executable).with_name("fbcl"))


def runs_of(db: Path, stage: str) -> list:
    from mlflow import MlflowClient

    client = MlflowClient(f"sqlite:///{db}")
    exp = client.get_experiment_by_name("fbcl")
    return list(client.search_runs([exp.experiment_id], f"tags.`fbcl.stage` = '{stage}'")) if exp else []


CHAIN = """
name: chain
overrides: ["validation.envs=[v1]", validation.max_starts=1, world.max_steps=50]
stages:
  a: {command: validate, overrides: [policy=apf], sweep: {seed: [0, 1]}}
  b: {command: validate, needs: [a], overrides: [policy=apf, seed=5]}
  each: {command: validate, foreach: a, overrides: [policy=apf, "seed=${job.seed}", world.max_steps=40]}
  c: {command: validate, overrides: [policy=apf, seed=7]}
"""


def statuses(result: dict) -> dict[str, list[str]]:
    return {stage: [j["status"] for j in jobs] for stage, jobs in result["stages"].items()}


def test_force_reruns_a_stage_and_downstream_what_depends_on_it(tmp_path: Path, store: Path) -> None:
    from fbcl.commands.pipeline import run

    path = write(tmp_path, CHAIN)
    first = run(str(path))
    assert set(sum(statuses(first).values(), [])) == {"ran"}
    forced = run(str(path), force=["a"])
    assert statuses(forced) == {"a": ["ran", "ran"], "b": ["cached"], "each": ["cached"] * 2, "c": ["cached"]}
    assert len(runs_of(store, "a")) == 4  # new runs, the old ones kept
    assert {j["run_id"] for j in forced["stages"]["a"]}.isdisjoint({j["run_id"] for j in first["stages"]["a"]})
    down = run(str(path), force=["a"], downstream=True)
    assert statuses(down) == {"a": ["ran", "ran"], "b": ["ran"], "each": ["ran", "ran"], "c": ["cached"]}
    assert (len(runs_of(store, "a")), len(runs_of(store, "b")), len(runs_of(store, "c"))) == (6, 2, 1)
    again = run(str(path))  # the newest finished runs are the ones found
    assert set(sum(statuses(again).values(), [])) == {"cached"}
    assert [j["run_id"] for j in again["stages"]["a"]] == [j["run_id"] for j in down["stages"]["a"]]


def test_only_runs_a_stage_alone_and_is_refused_when_what_it_needs_is_not_done(
    tmp_path: Path, store: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fbcl.commands.pipeline import main, run

    path = write(tmp_path, CHAIN)
    with pytest.raises(PipelineError, match=r"--only b: stage 'b' needs stage 'a', which is not done: 2 of 2 job"):
        run(str(path), only=["b"])
    with pytest.raises(SystemExit) as exited:
        main(["run", str(path), "--only", "each"])
    assert exited.value.code == 2 and "--only each: stage 'each' needs stage 'a'" in capsys.readouterr().err
    assert not store.exists()  # refused before any job
    alone = run(str(path), only=["a"])
    assert statuses(alone) == {
        "a": ["ran", "ran"],
        "b": ["not selected"],
        "each": ["not selected"] * 2,
        "c": ["not selected"],
    }
    then = run(str(path), only=["b", "each"])
    assert statuses(then) == {"a": ["cached", "cached"], "b": ["ran"], "each": ["ran", "ran"], "c": ["not selected"]}
    assert not runs_of(store, "c")


@pytest.mark.parametrize(
    "flags, match",
    [
        ({"force": ["nope"]}, "--force nope: not a stage of this pipeline; its stages: a, b, each, c"),
        ({"only": ["x"]}, "--only x: not a stage"),
        ({"downstream": True}, "--downstream reruns what depends on a --force STAGE"),
        ({"force": ["a"], "only": ["b"]}, "--force a: that stage does not run with --only b"),
    ],
)
def test_bad_flags_are_refused_naming_the_stage(tmp_path: Path, store: Path, flags: dict, match: str) -> None:
    from fbcl.commands.pipeline import run

    with pytest.raises(PipelineError, match=match):
        run(str(write(tmp_path, CHAIN)), **flags)
    assert not store.exists()


FAILING = """
name: failing
overrides: ["validation.envs=[v1]", validation.max_starts=1, world.max_steps=50]
stages:
  ok: {command: validate, overrides: [policy=apf], sweep: {seed: [0, 1]}}
  bad: {command: validate, overrides: [policy=checkpoint, policy.path=/no/such.pt], sweep: {seed: [0, 1]}}
  after_bad: {command: validate, needs: [bad], overrides: [policy=apf, seed=3]}
  each_bad: {command: validate, foreach: bad, overrides: [policy=apf, "seed=${job.seed}"]}
  each_ok: {command: validate, foreach: ok, overrides: [policy=apf, "seed=${job.seed}", world.max_steps=40]}
  table: {command: report, needs: [ok, bad], overrides: [report=robustness, "report.by=[seed]"]}
"""


def test_keep_going_stops_only_what_depends_on_a_failed_job(
    tmp_path: Path, store: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fbcl.commands.pipeline import main, run

    path = write(tmp_path, FAILING)
    with pytest.raises(StageFailed, match=r"stage 'bad': 2 of 2 job\(s\) failed; first: bad seed=0: .*no/such.pt"):
        run(str(path))  # without it: the pipeline stops after the failed stage
    assert not runs_of(store, "each_ok") and not runs_of(store, "table")
    capsys.readouterr()
    with pytest.raises(SystemExit) as exited:
        main(["run", str(path), "--keep-going"])
    out, err = capsys.readouterr()
    assert exited.value.code == 1
    assert "2 job(s) failed: bad seed=0 (run None): " in err and "bad seed=1 (run None)" in err
    assert "3 job(s) not run, as they depend on them: after_bad, each_bad bad[seed=0], each_bad bad[seed=1]" in err
    assert "[pipeline] after_bad: not run: stage 'bad' did not finish (bad seed=0: failed)" in out
    assert "[pipeline] each_bad bad[seed=0]: not run: its job of 'bad', bad seed=0, failed" in out
    assert [r.info.status for r in runs_of(store, "each_ok")] == ["FINISHED"] * 2  # the rest went on
    (table,) = runs_of(store, "table")  # the report of what finished
    assert table.info.status == "FINISHED"
    assert (tmp_path / "outputs" / "pipelines" / "failing" / "robustness.md").is_file()
    from mlflow import MlflowClient

    client = MlflowClient(f"sqlite:///{store}")
    exp = client.get_experiment_by_name("fbcl").experiment_id
    (pipeline,) = client.search_runs([exp], "tags.`fbcl.role` = 'pipeline'")
    assert pipeline.info.status == "FAILED" and "2 job(s) failed" in pipeline.data.tags["fbcl.error"]


@pytest.mark.slow
def test_independent_stages_of_a_parallel_launcher_run_at_the_same_time(tmp_path: Path) -> None:
    """Two stages that do not depend on each other, each one joblib job: both run at once (the
    joblib workers are shared); the stage that needs one of them runs after it."""
    from mlflow import MlflowClient

    path = write(
        tmp_path,
        """
        name: par
        launcher: joblib
        overrides: ["validation.envs=[v1]", validation.max_starts=8, world.max_steps=300, torch_threads=1]
        stages:
          a: {command: validate, overrides: [policy=apf, seed=0]}
          b: {command: validate, overrides: [policy=apf, seed=1]}
          c: {command: validate, needs: [a], overrides: [policy=apf, seed=2]}
        """,
    )
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    done = subprocess.run([FBCL, "pipeline", "run", str(path)], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "[pipeline] stage b: starts beside a" in done.stdout
    client = MlflowClient(f"sqlite:///{tmp_path / 'outputs' / 'mlflow.db'}")
    runs = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id], "tags.`fbcl.stage` != ''")
    span = {r.data.tags["fbcl.stage"]: (r.info.start_time, r.info.end_time) for r in runs}
    assert span["a"][0] < span["b"][1] and span["b"][0] < span["a"][1]  # a and b overlap
    assert span["c"][0] >= span["a"][1]  # c after what it needs
