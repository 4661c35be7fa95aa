"""``fbcl pipeline dag`` (one ``A -> B`` line per dependency), ``fbcl pipeline status`` (jobs done,
running, failed and new per stage, and why each new job would run), and typo'd top-level keys
refused before any job."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from conftest import write_pipeline as write

from fbcl.pipeline import PipelineError, load_pipeline

REPO = Path(__file__).resolve().parents[1]


# -- dag ------------------------------------------------------------------------------------------


def test_dag_prints_one_line_per_edge_and_nothing_else(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fbcl.commands.pipeline import main

    path = write(
        tmp_path,
        """
        name: demo
        stages:
          table: {command: report, needs: [apf, train, test], overrides: [report=table4]}
          apf: {command: validate, overrides: [policy=apf]}
          train: {command: train, sweep: {seed: [0, 1]}}
          test: {command: validate, foreach: train, overrides: [policy=checkpoint, "policy.path=${job.outputs.model}"]}
          lonely: {command: validate, overrides: [policy=apf, seed=3]}
        """,
    )
    main(["dag", str(path)])
    out, err = capsys.readouterr()
    assert out.splitlines() == ["train -> test", "apf -> table", "train -> table", "test -> table"]
    assert "demo" in err  # a header, on stderr only


def test_dag_of_the_smoke_pipeline(capsys: pytest.CaptureFixture[str]) -> None:
    from fbcl.commands.pipeline import dag

    assert dag(str(REPO / "pipelines" / "smoke.yaml")) == [
        "single -> each",
        "proposed -> replay",
        "apf -> table",
        "single -> table",
        "proposed -> table",
    ]


# -- typos ----------------------------------------------------------------------------------------


def test_a_typo_of_a_top_level_key_is_refused_with_the_key_it_resembles(tmp_path: Path) -> None:
    path = write(tmp_path, "name: demo\nlaunchr: joblib\nstages:\n  a: {command: validate}\n")
    with pytest.raises(PipelineError, match=r"p.yaml: launchr: unknown top-level key; did you mean 'launcher'\?") as e:
        load_pipeline(path)
    assert "name, description, stages, launcher, reuse, overrides" in str(e.value)


def test_an_unused_variable_is_refused_and_a_used_one_is_not(tmp_path: Path) -> None:
    used = write(
        tmp_path,
        "name: demo\nseeds: [0, 1]\nwall: 60\nstages:\n"
        "  a: {command: train, overrides: ['curriculum.max_wall_s=${wall}'], sweep: {seed: '${seeds}'}}\n",
    )
    assert len(load_pipeline(used).stages["a"].jobs()) == 2
    with pytest.raises(PipelineError, match=r"p.yaml: budget: unknown top-level key\. .*no interpolation uses"):
        load_pipeline(used, ["budget=3"])  # on the command line too
    with pytest.raises(PipelineError, match=r"p.yaml: sedds: unknown top-level key; did you mean 'seeds'\?"):
        load_pipeline(used, ["sedds=[3]"])  # a variable's name misspelt
    with pytest.raises(PipelineError, match=r"reserved: \$\{job.<key>\}"):
        load_pipeline(used, ["job=1"])
    unused = write(tmp_path, "name: demo\nseeds: [0, 1]\nstages:\n  a: {command: train}\n", "u.yaml")
    with pytest.raises(PipelineError, match="u.yaml: seeds: unknown top-level key"):
        load_pipeline(unused)


def test_a_typo_exits_2_before_anything_runs(tmp_path: Path, store: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fbcl.commands.pipeline import main

    path = write(tmp_path, "name: demo\nlaunchr: joblib\nstages:\n  a: {command: validate, overrides: [policy=apf]}\n")
    for verb in ("run", "status", "dag"):
        with pytest.raises(SystemExit) as exited:
            main([verb, str(path)])
        assert exited.value.code == 2
        assert "launchr: unknown top-level key; did you mean 'launcher'?" in capsys.readouterr().err
    assert not store.exists()


# -- status ---------------------------------------------------------------------------------------

TINY = """
name: tiny
overrides: ["validation.envs=[v1]", validation.max_starts=1, world.max_steps=50]
stages:
  apf: {command: validate, overrides: [policy=apf], sweep: {seed: [0, 1]}}
  table: {command: report, needs: [apf], overrides: [report=robustness, "report.by=[seed]"]}
"""


def test_status_counts_jobs_and_says_why_each_new_one_would_run(
    tmp_path: Path, store: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from fbcl.commands.pipeline import main, run, status

    path = write(tmp_path, TINY)
    empty = status(str(path))
    assert empty["stages"]["apf"] == {
        "jobs": 2,
        "done": 0,
        "running": 0,
        "failed": 0,
        "new": 2,
        "why": {"apf seed=0": "no stored run", "apf seed=1": "no stored run"},
        "running_by": {},
        "failed_runs": {},
    }
    assert empty["stages"]["table"]["why"] == {"table": "waits for apf to run first (its inputs)"}
    assert not store.exists()  # status records nothing

    first = run(str(path))
    capsys.readouterr()
    main(["status", str(path), "stages.apf.sweep.seed=[0,1,2]", "--json", str(tmp_path / "s.json")])
    out = capsys.readouterr().out
    written = json.loads((tmp_path / "s.json").read_text())
    counts = {k: v for k, v in written["stages"]["apf"].items() if k in ("jobs", "done", "running", "failed", "new")}
    assert counts == {"jobs": 3, "done": 2, "running": 0, "failed": 0, "new": 1}
    why = written["stages"]["apf"]["why"]["apf seed=2"]
    apf_runs = {j["run_id"] for j in first["stages"]["apf"]}
    assert why.startswith("config: seed (") and "-> 2) vs run " in why and why.split()[-1] in apf_runs
    assert "apf seed=2: new: config: seed (" in out and "stage" in out.splitlines()[0]
    assert written["stages"]["table"]["new"] == 1  # its runs changed: a new report
    assert set(written) == {"stages"}

    import fbcl.tracking

    monkeypatch.setattr(fbcl.tracking, "code_version", lambda: "sha256:0000000000000000")  # other code
    later = status(str(path))["stages"]["apf"]
    assert later["new"] == 2 and later["done"] == 0
    assert later["why"]["apf seed=0"].startswith("code version: run ")
    assert later["why"]["apf seed=0"].endswith("this code is sha256:0000000000000000")
    # with reuse: config, any code version counts
    assert status(str(path), ["reuse=config"])["stages"]["apf"]["done"] == 2


def test_a_key_that_stored_runs_lack_at_its_schema_default_is_not_a_difference(
    tmp_path: Path, store: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A release adds a config key with its default: stored runs never logged it, their config hash
    is unchanged, and a new job's reason names what differs, not that key."""
    import fbcl.config.schema as schema
    import fbcl.tracking.params as params
    from fbcl.commands.pipeline import run, status

    path = write(tmp_path, TINY)
    run(str(path))
    real_resolved, real_defaults = params.resolved_container, schema.schema_defaults

    def with_knob(container: Any) -> Any:
        return {**container, "extra": {"knob": False}}

    monkeypatch.setattr(params, "resolved_container", lambda cfg: with_knob(real_resolved(cfg)))
    monkeypatch.setattr(schema, "schema_defaults", lambda: with_knob(real_defaults()))
    apf = status(str(path), ["stages.apf.sweep.seed=[0,1,2]"])["stages"]["apf"]
    assert (apf["done"], apf["new"]) == (2, 1)
    assert apf["why"]["apf seed=2"].startswith("config: seed (") and "knob" not in apf["why"]["apf seed=2"]

    monkeypatch.setattr(schema, "schema_defaults", real_defaults)  # a key the schema lacks: a difference
    apf = status(str(path), ["stages.apf.sweep.seed=[0,1,2]"])["stages"]["apf"]
    assert apf["new"] == 3 and "extra.knob (<absent> -> " in apf["why"]["apf seed=0"]
