"""Declarative pipelines: the file format's checks, the plan, and whole runs of pipelines/smoke.yaml
into a real MLflow SQLite store (finished jobs skipped, outputs passed on, the parent run)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import write_pipeline as write

from fbcl.pipeline import PipelineError, load_pipeline
from fbcl.pipeline.spec import job_label, override_value

REPO = Path(__file__).resolve().parents[1]
PIPELINES = REPO / "pipelines"


MINIMAL = """
name: demo
stages:
  apf:
    command: validate
    overrides: [policy=apf]
"""


# -- the file format -------------------------------------------------------------------------------


@pytest.mark.parametrize("path", sorted(PIPELINES.glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_pipelines_load(path: Path) -> None:
    spec = load_pipeline(path)
    assert spec.name == path.stem
    assert spec.stages


def test_stages_run_after_what_they_need_and_sweeps_multiply(tmp_path: Path) -> None:
    spec = load_pipeline(
        write(
            tmp_path,
            """
            name: demo
            seeds: [0, 1, 2]
            stages:
              table: {command: report, needs: [train], overrides: [report=sweep]}
              train:
                command: train
                sweep: {curriculum.p_success: [0.9, 0.99], seed: "${seeds}"}
            """,
        )
    )
    assert list(spec.stages) == ["train", "table"]
    jobs = spec.stages["train"].jobs()
    assert len(jobs) == 6
    assert [job_label(j) for j in jobs[:3]] == [
        "curriculum.p_success=0.9 seed=0",
        "curriculum.p_success=0.9 seed=1",
        "curriculum.p_success=0.9 seed=2",
    ]


def test_overrides_change_the_files_keys(tmp_path: Path) -> None:
    spec = load_pipeline(PIPELINES / "paper_table4.yaml", ["stages.proposed.sweep.seed=[0]", "single_frames=1000"])
    assert len(spec.stages["proposed"].jobs()) == 1
    assert len(spec.stages["single"].jobs()) == 20
    assert "curriculum.max_frames=1000" in spec.stages["single"].overrides


def test_override_values_are_hydra_text() -> None:
    assert override_value("t1") == "t1"
    assert override_value(0.95) == "0.95"
    assert override_value(True) == "true"
    assert override_value(None) == "null"
    assert override_value("runs:/abc/model/final.pt") == "runs:/abc/model/final.pt"
    assert override_value("a b") == "'a b'"
    assert override_value(["v1", "v4"]) == "[v1,v4]"
    assert override_value({"apf": ["x1"]}) == "{apf:[x1]}"


@pytest.mark.parametrize(
    "text, match",
    [
        ("name: demo\nstages: [a, b]\n", "stages: a mapping"),
        ("- just\n- a list\n", "a mapping with 'name'"),
        ("name: demo\nstages:\n  a: {command: dance}\n", "stage 'a': command: 'dance': unknown command"),
        ("name: demo\nstages:\n  a: {command: train, needz: [b]}\n", "stage 'a': needz: unknown stage key"),
        ("name: demo\nstages:\n  a: {command: train, needs: [b]}\n", "stage 'a': needs: 'b' is not a stage"),
        (
            "name: demo\nstages:\n  a: {command: train, needs: [b]}\n  b: {command: train, needs: [a]}\n",
            "cycle: a -> b -> a",
        ),
        ("name: demo\nstages:\n  a: {command: train, sweep: {seed: 3}}\n", "sweep.seed: 3: a non-empty list"),
        ("name: demo\nstages:\n  a: {command: train, overrides: [seed]}\n", "'seed' is not a Hydra override"),
        ("name: demo\nreuse: always\nstages:\n  a: {command: train}\n", "reuse: 'always'"),
        ("name: 'no spaces'\nstages:\n  a: {command: train}\n", "name: 'no spaces'"),
        (
            "name: demo\nstages:\n  t: {command: train}\n"
            "  v: {command: validate, overrides: ['policy.path=${stages.t.outputs.model}']}\n",
            r"stage 'v': \$\{stages.t.outputs.model\}: stage 't' must be in needs",
        ),
        (
            "name: demo\nstages:\n  t: {command: train}\n"
            "  v: {command: validate, needs: [t], overrides: ['policy.path=${stages.t.outputs.weights}']}\n",
            "exposes run_id, model, results; no output 'weights'",
        ),
        (
            "name: demo\nstages:\n  t: {command: train, sweep: {seed: [0, 1]}}\n"
            "  v: {command: validate, needs: [t], overrides: ['policy.path=${stages.t.outputs.model}']}\n",
            "fans out into 2 jobs",
        ),
        (
            "name: demo\nstages:\n  v: {command: validate, overrides: ['policy.path=${stages.x.outputs.model}']}\n",
            "there is no stage 'x'",
        ),
    ],
)
def test_bad_files_are_refused_naming_file_stage_and_key(tmp_path: Path, text: str, match: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(PipelineError, match=match) as err:
        load_pipeline(path)
    assert str(path) in str(err.value)


def test_an_unparsable_file_names_the_file(tmp_path: Path) -> None:
    path = write(tmp_path, "name: demo\nstages: {a: [unclosed\n")
    with pytest.raises(PipelineError, match="not a readable pipeline file"):
        load_pipeline(path)


def test_a_missing_file_and_a_bad_override(tmp_path: Path) -> None:
    with pytest.raises(PipelineError, match="no such pipeline file"):
        load_pipeline(tmp_path / "nope.yaml")
    with pytest.raises(PipelineError, match="write key=value"):
        load_pipeline(write(tmp_path, MINIMAL), ["stages"])


# -- the plan: every job composed and checked before any runs ------------------------------------


@pytest.mark.parametrize(
    "stage, match",
    [
        ("{command: train, overrides: [agent.no_such_key=1]}", r"stage 'a': fbcl train: .*no_such_key"),
        ("{command: train, sweep: {agent.lrr: [0.1, 0.2]}}", r"stage 'a': job agent.lrr=0.1: fbcl train: .*lrr"),
        ("{command: train, overrides: [policy=random]}", r"stage 'a': .*policy: fbcl train .*never reads policy"),
        ("{command: validate, overrides: [obstacles=t2]}", r"stage 'a': .*never reads obstacles"),
    ],
)
def test_bad_keys_are_refused_before_any_job_runs(tmp_path: Path, store: Path, stage: str, match: str) -> None:
    from fbcl.commands.pipeline import run

    path = write(tmp_path, f"name: demo\nstages:\n  ok: {{command: validate, overrides: [policy=apf]}}\n  a: {stage}\n")
    with pytest.raises(PipelineError, match=match):
        run(str(path))
    assert not store.exists()  # nothing ran, nothing was recorded


def test_a_dry_run_prints_the_plan_and_records_nothing(
    tmp_path: Path, store: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fbcl.commands.pipeline import run

    result = run(str(PIPELINES / "smoke.yaml"), dry_run=True)
    out = capsys.readouterr().out
    assert "pipeline smoke" in out and "stage single: fbcl train, 2 job(s), basic launcher" in out
    assert "obstacles=t1" in out and "after proposed" in out
    assert result["dry_run"] and result["run_id"] is None
    assert [j["status"] for j in result["stages"]["single"]] == ["new", "new"]
    assert not store.exists()


# -- whole runs into a real store -----------------------------------------------------------------


def _runs(db: Path) -> list:
    from mlflow import MlflowClient

    client = MlflowClient(tracking_uri=f"sqlite:///{db}")
    exp = client.get_experiment_by_name("fbcl")
    return list(client.search_runs([exp.experiment_id], max_results=1000)) if exp else []


def test_a_stage_fans_out_and_a_rerun_skips_every_finished_job(
    tmp_path: Path, store: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fbcl.commands.pipeline import run

    path = write(
        tmp_path,
        """
        name: tiny
        overrides: ["validation.envs=[v1]", validation.max_starts=1, world.max_steps=50]
        stages:
          apf: {command: validate, overrides: [policy=apf], sweep: {seed: [0, 1]}}
        """,
    )
    first = run(str(path))
    assert [j["status"] for j in first["stages"]["apf"]] == ["ran", "ran"]
    from mlflow import MlflowClient

    experiment = MlflowClient(f"sqlite:///{store}").get_experiment_by_name("fbcl")
    assert experiment.tags["mlflow.experimentKind"] == "custom_model_development"  # the UI opens on the runs
    out = capsys.readouterr().out  # how to open the runs table, as a run says how to open the run
    runs_table = f"(then open http://127.0.0.1:5000/#/experiments/{experiment.experiment_id}/runs)"
    assert f"[pipeline] tiny: MLflow run {first['run_id']} FINISHED (experiment 'fbcl'), its runs: " in out
    assert f"mlflow ui --backend-store-uri sqlite:///{store}  {runs_table}" in out
    assert not [p.name for p in (tmp_path / "outputs" / "pipelines" / "tiny").iterdir() if p.name.startswith(".")]
    runs = _runs(store)
    assert len(runs) == 3  # the parent and its two jobs
    parent = next(r for r in runs if r.data.tags.get("fbcl.role") == "pipeline")
    jobs = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert sorted(r.data.tags["fbcl.job"] for r in jobs) == ["seed=0", "seed=1"]
    assert {r.data.tags["fbcl.stage"] for r in jobs} == {"apf"}
    assert {r.data.params["seed"] for r in jobs} == {"0", "1"}
    capsys.readouterr()
    again = run(str(path), ["reuse=config"])  # matched by config alone: still the same parent run
    assert again["run_id"] == first["run_id"]
    assert [j["status"] for j in again["stages"]["apf"]] == ["cached", "cached"]
    assert {j["run_id"] for j in again["stages"]["apf"]} == {r.info.run_id for r in jobs}
    assert len(_runs(store)) == 3


@pytest.mark.slow
def test_smoke_pipeline_runs_once_then_every_job_is_found_done(
    tmp_path: Path, store: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fbcl.commands.pipeline import run

    first = run(str(PIPELINES / "smoke.yaml"))
    runs = _runs(store)
    parent = next(r for r in runs if r.data.tags.get("fbcl.role") == "pipeline")
    assert parent.info.run_id == first["run_id"] and parent.info.status == "FINISHED"
    children = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    by_stage: dict[str, list] = {}
    for r in children:
        by_stage.setdefault(r.data.tags["fbcl.stage"], []).append(r)
    assert {s: len(v) for s, v in by_stage.items()} == {
        "apf": 1,
        "single": 2,
        "each": 2,
        "proposed": 1,
        "replay": 1,
        "table": 1,
    }
    for r in children:
        assert r.info.status == "FINISHED"
        assert r.data.tags["fbcl.config_hash"] and r.data.tags["fbcl.code_version"]
    names = sorted(r.data.tags["mlflow.runName"] for r in by_stage["single"])
    assert names == ["single obstacles=t1", "single obstacles=t2"]
    # each job of the foreach stage played the model of its own single job
    singles = {r.data.tags["fbcl.job"]: r.info.run_id for r in by_stage["single"]}
    played = {r.data.tags["fbcl.job"]: r.data.params["policy.path"] for r in by_stage["each"]}
    assert played == {f"single[{job}]": f"runs:/{run_id}/model/final.pt" for job, run_id in singles.items()}
    # the replay stage played the proposed stage's model, by its MLflow URI
    proposed = by_stage["proposed"][0].info.run_id
    assert by_stage["replay"][0].data.params["policy.path"] == f"runs:/{proposed}/model/final.pt"
    # the report read every needed run and wrote its files, also on the parent run
    table = tmp_path / "outputs" / "pipelines" / "smoke" / "table4.md"
    assert table.is_file()
    from mlflow import MlflowClient

    listed = MlflowClient(tracking_uri=f"sqlite:///{store}").list_artifacts(parent.info.run_id, "report")
    assert "report/table4.md" in {f.path for f in listed}

    capsys.readouterr()
    again = run(str(PIPELINES / "smoke.yaml"))
    out = capsys.readouterr().out
    assert again["run_id"] == first["run_id"]  # the same parent run
    assert all(j["status"] == "cached" for jobs in again["stages"].values() for j in jobs)
    assert out.count("skipped, finished run") == 8 and "started" not in out
    assert len(_runs(store)) == len(runs)  # no job ran again


def test_a_job_whose_config_changed_since_the_plan_is_refused_before_it_records(store: Path) -> None:
    """Hydra composes each job again from conf/ when it launches; a file edited in between gives a
    config the plan did not hash (nor looked up in the cache), and the job is refused."""
    from fbcl.config.loader import load_config
    from fbcl.pipeline.runner import run_job
    from fbcl.tracking.params import hash_of, resolved_container

    cfg = load_config(["policy=apf", "logger.stage=apf", "logger.job=j0"])
    planned = hash_of(resolved_container(load_config(["policy=apf", "seed=1"])))  # what the plan composed
    with pytest.raises(PipelineError, match=rf"apf j0: its config changed since the pipeline was planned .*{planned}"):
        run_job("validate", None, {"apf j0": planned}, cfg)
    assert not store.exists()  # refused before the command opened its store


def test_a_report_needs_stages_that_record_runs(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "name: demo\nstages:\n  pics: {command: layouts gallery, overrides: [out=g/]}\n"
        "  table: {command: report, needs: [pics], overrides: [report=table4]}\n",
    )
    with pytest.raises(PipelineError, match="stage 'table': needs: 'pics' runs fbcl layouts gallery, which records no"):
        load_pipeline(path)


def test_a_failed_job_fails_the_pipeline_and_the_finished_ones_stay_done(tmp_path: Path, store: Path) -> None:
    from fbcl.commands.pipeline import run
    from fbcl.pipeline import StageFailed

    path = write(
        tmp_path,
        """
        name: failing
        overrides: ["validation.envs=[v1]", validation.max_starts=1, world.max_steps=50]
        stages:
          ok: {command: validate, overrides: [policy=apf]}
          bad: {command: validate, overrides: [policy=checkpoint, policy.path=/no/such.pt]}
        """,
    )
    with pytest.raises(StageFailed, match=r"stage 'bad': 1 of 1 job\(s\) failed; first: bad: .*no/such.pt"):
        run(str(path))
    runs = {r.data.tags.get("fbcl.stage", r.data.tags.get("fbcl.role")): r for r in _runs(store)}
    assert runs["pipeline"].info.status == "FAILED" and "bad" in runs["pipeline"].data.tags["fbcl.error"]
    assert runs["ok"].info.status == "FINISHED"
    assert "bad" not in runs  # its check failed before it recorded a run
    fixed = run(str(path), ["stages.bad.overrides=[policy=apf,seed=1]"])
    assert [j["status"] for j in fixed["stages"]["ok"]] == ["cached"]
    assert fixed["stages"]["ok"][0]["run_id"] == runs["ok"].info.run_id
    assert [j["status"] for j in fixed["stages"]["bad"]] == ["ran"]


def _tiny() -> str:
    """The pipeline file's common overrides that cut every job to a tiny budget: the smoke preset as
    plain keys (a stage's own ``experiment=`` would replace ``experiment=smoke``), one layout, two
    starts, one round."""
    from omegaconf import OmegaConf

    from fbcl.tracking import flatten

    preset = OmegaConf.to_container(OmegaConf.load(REPO / "conf" / "experiment" / "smoke.yaml"))
    assert isinstance(preset, dict)
    # the preset's own defaults (`- override /test: smoke`) as group choices (`test=smoke`)
    groups = [
        f"{g.removeprefix('override').strip().lstrip('/')}={v}"
        for d in preset.pop("defaults", [])
        for g, v in d.items()
    ]
    keys = groups + [f"{k}={override_value(v)}" for k, v in flatten(preset).items()]
    keys += ["validation.envs=[v1]", "validation.max_starts=2", "curriculum.max_rounds=1"]
    return "overrides=[" + ",".join(f'"{k}"' for k in keys) + "]"


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, files",
    [
        ("paper_table4", ["table4.md", "table4.csv", "table4.png", "table4_curves.png"]),
        (
            "p_success_sweep",
            ["sweep.md", "sweep.csv", "sweep.json", "sweep.png", "sweep_curves.png", "sweep_failures.csv"],
        ),
        ("robustness", ["robustness.md", "robustness.csv", "robustness.png"]),
        ("blind_arc", ["sweep.md", "sweep.csv", "sweep.json", "sweep.png", "sweep_failures.csv"]),
        ("defaults_study", ["sweep.md", "sweep.csv", "sweep.json", "sweep.png", "sweep_curves.png"]),
        ("robust_levers", ["sweep.md", "sweep.csv", "sweep.json", "sweep.png", "sweep_curves.png"]),
    ],
)
def test_every_shipped_pipeline_runs_end_to_end_on_tiny_budgets(tmp_path: Path, store: Path, name, files) -> None:
    """The shipped files as they are, only their budgets cut (one seed, one round, one layout)."""
    from fbcl.commands.pipeline import run

    spec = load_pipeline(PIPELINES / f"{name}.yaml")
    overrides = [_tiny()] + (["seeds=[0]"] if "seeds" in spec.config else [])
    result = run(str(PIPELINES / f"{name}.yaml"), overrides)
    assert all(j["status"] == "ran" for jobs in result["stages"].values() for j in jobs)
    out = tmp_path / "outputs" / "pipelines" / name
    assert set(files) <= {p.name for p in out.iterdir() if p.is_file()}  # the report kind's files, at least
