"""``foreach: STAGE``: one job per job of another stage (times its own sweep), reading that job's
outputs (``${job.outputs.model}``) and sweep values (``${job.seed}``); checked before any job runs."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import write_pipeline as write

from fbcl.pipeline import PipelineError, load_pipeline
from fbcl.pipeline.spec import job_count, job_keys

TRAIN_TEST = """
name: demo
seeds: [0, 1, 2]
stages:
  train:
    command: train
    sweep: {seed: "${seeds}", curriculum.p_success: [0.9, 0.99]}
  test:
    command: validate
    foreach: train
    overrides: [policy=checkpoint, "policy.path=${job.outputs.model}", "seed=${job.seed}"]
    sweep: {world.noise.sensor_std: [0.0, 0.01]}
  again:
    command: validate
    foreach: test
    overrides:
      - policy=apf
      - "validation.p_success=${job.curriculum.p_success}"
      - "world.noise.wheel_std=${job.world.noise.sensor_std}"
"""


def test_a_foreach_stage_runs_after_its_stage_once_per_job_times_its_sweep(tmp_path: Path) -> None:
    spec = load_pipeline(write(tmp_path, TRAIN_TEST))
    assert spec.stages["test"].needs == ("train",) and spec.stages["test"].foreach == "train"
    assert list(spec.stages) == ["train", "test", "again"]
    assert job_count(spec.stages, "test") == 6 * 2 and job_count(spec.stages, "again") == 12
    assert job_keys(spec.stages, "again") == ["seed", "curriculum.p_success", "world.noise.sensor_std"]
    assert spec.edges() == [("train", "test"), ("test", "again")]


@pytest.mark.parametrize(
    "stage, match",
    [
        (
            "{command: validate, foreach: nope, overrides: ['seed=${job.seed}']}",
            "stage 'v': foreach: 'nope' is not a stage",
        ),
        (
            "{command: validate, foreach: t, overrides: [policy=apf, 'seed=${job.sed}']}",
            r"stage 'v': \$\{job.sed\}: the jobs of 't' have no value 'sed'; they have \$\{job.seed\}, and "
            r"\$\{job.outputs.run_id\}",
        ),
        (
            "{command: validate, foreach: t, overrides: ['policy.path=${job.outputs.weights}']}",
            r"stage 'v': \$\{job.outputs.weights\}: the jobs of 't' \(fbcl train\) expose run_id, model, results; "
            r"no output 'weights'",
        ),
        (
            "{command: validate, overrides: ['seed=${job.seed}']}",
            r"stage 'v': \$\{job.seed\}: .*give this stage foreach: STAGE",
        ),
        ("{command: validate, foreach: t, overrides: [policy=apf]}", "stage 'v': foreach: no override or sweep value"),
        ("{command: report, foreach: t, overrides: ['report.out_dir=${job.seed}']}", "a report reads whole stages"),
        ("{command: validate, foreach: v, overrides: ['seed=${job.seed}']}", "stage 'v': foreach: a stage cannot need"),
        (
            "{command: validate, needs: [t], overrides: ['policy.path=${stages.t.outputs.model}']}",
            r"fans out into 2 jobs; .*give this stage foreach: t and use \$\{job.outputs.model\}",
        ),
    ],
)
def test_foreach_mistakes_are_refused_before_any_job(tmp_path: Path, stage: str, match: str) -> None:
    path = write(tmp_path, f"name: demo\nstages:\n  t: {{command: train, sweep: {{seed: [0, 1]}}}}\n  v: {stage}\n")
    with pytest.raises(PipelineError, match=match) as err:
        load_pipeline(path)
    assert str(path) in str(err.value)


def test_the_files_variables_resolve_around_the_job_interpolations(tmp_path: Path) -> None:
    spec = load_pipeline(
        write(
            tmp_path,
            """
            name: demo
            root: /models
            stages:
              t: {command: train, sweep: {seed: [0, 1]}}
              v:
                command: validate
                foreach: t
                overrides: [policy=checkpoint, "policy.path=${root}/${job.outputs.run_id}/s${job.seed}.pt"]
            """,
        )
    )
    assert "policy.path=/models/${job.outputs.run_id}/s${job.seed}.pt" in spec.stages["v"].overrides


def test_the_plan_names_each_foreach_job_after_its_upstream_job(tmp_path: Path, store: Path) -> None:
    from fbcl.commands.pipeline import run

    path = write(
        tmp_path,
        """
        name: demo
        overrides: [experiment=smoke]
        stages:
          train: {command: train, sweep: {seed: [0, 1]}}
          test:
            command: validate
            foreach: train
            overrides: [policy=checkpoint, "policy.path=${job.outputs.model}", "seed=${job.seed}"]
            sweep: {world.noise.sensor_std: [0.0, 0.01]}
        """,
    )
    plan = run(str(path), dry_run=True)["stages"]["test"]
    assert [j["job"] for j in plan] == [
        "train[seed=0] world.noise.sensor_std=0.0",
        "train[seed=0] world.noise.sensor_std=0.01",
        "train[seed=1] world.noise.sensor_std=0.0",
        "train[seed=1] world.noise.sensor_std=0.01",
    ]
    assert [j["upstream"] for j in plan] == ["train seed=0", "train seed=0", "train seed=1", "train seed=1"]
    assert {j["status"] for j in plan} == {"after train"}  # the model does not exist yet
    first = plan[0]["overrides"]
    assert "seed=0" in first and "policy.path=${job.outputs.model}" in first  # known values filled in
    assert not store.exists()


TINY = """
name: each
overrides: ["validation.envs=[v1]", validation.max_starts=1, world.max_steps=50]
stages:
  apf: {command: validate, overrides: [policy=apf], sweep: {seed: [0, 1]}}
  again:
    command: validate
    foreach: apf
    overrides: [policy=apf, "seed=${job.seed}"]
    sweep: {world.max_steps: [40, 60]}
"""


def test_a_foreach_stage_runs_one_job_per_upstream_job_and_then_is_found_done(tmp_path: Path, store: Path) -> None:
    from mlflow import MlflowClient

    from fbcl.commands.pipeline import run

    path = write(tmp_path, TINY)
    first = run(str(path))
    assert [j["status"] for j in first["stages"]["again"]] == ["ran"] * 4
    client = MlflowClient(f"sqlite:///{store}")
    exp = client.get_experiment_by_name("fbcl").experiment_id
    runs = client.search_runs([exp], "tags.`fbcl.stage` = 'again'")
    by_name = {r.data.tags["mlflow.runName"]: r for r in runs}
    assert sorted(by_name) == [
        "again apf[seed=0] world.max_steps=40",
        "again apf[seed=0] world.max_steps=60",
        "again apf[seed=1] world.max_steps=40",
        "again apf[seed=1] world.max_steps=60",
    ]
    run_ = by_name["again apf[seed=1] world.max_steps=60"]
    assert (run_.data.params["seed"], run_.data.params["world.max_steps"]) == ("1", "60")
    assert run_.data.tags["fbcl.job"] == "apf[seed=1] world.max_steps=60"
    again = run(str(path))
    assert {j["status"] for jobs in again["stages"].values() for j in jobs} == {"cached"}
    assert len(client.search_runs([exp], "tags.`fbcl.stage` = 'again'")) == 4


def test_a_foreach_refusal_exits_2_on_the_command_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fbcl.commands.pipeline import main

    stage = "{command: validate, foreach: train, overrides: ['seed=${job.seed}']}"
    path = write(tmp_path, f"name: demo\nstages:\n  v: {stage}\n")
    with pytest.raises(SystemExit) as exited:
        main(["run", str(path)])
    assert exited.value.code == 2
    assert f"{path}: stage 'v': foreach: 'train' is not a stage of this pipeline (v)" in capsys.readouterr().err
