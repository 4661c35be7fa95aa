"""Multirun sweeps: the jobs of one sweep share a parent run, found by its tag or created once."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import mlflow
import pytest
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from mlflow import MlflowClient
from omegaconf import open_dict

from fbcl.config.loader import conf_dir
from fbcl.config.schema import register_configs
from fbcl.tracking import TAG_PARENT, TAG_ROLE, TAG_SWEEP_DIR, Tracker

pytestmark = pytest.mark.usefixtures("no_mlflow_env")


@pytest.fixture(autouse=True)
def _no_hydra_job_left():
    yield
    HydraConfig.instance().cfg = None


@pytest.fixture(scope="module")
def uri(tmp_path_factory) -> str:
    uri = f"sqlite:///{tmp_path_factory.mktemp('store') / 'mlflow.db'}"
    MlflowClient(uri).search_experiments()  # one schema creation for the module
    return uri


def _logger(uri: str, request) -> list[str]:
    return [f"logger.tracking_uri={uri}", f"logger.experiment={request.node.name}"]


def _as_hydra_job(overrides: list[str], sweep_dir: Path, num: int, mode: RunMode = RunMode.MULTIRUN):
    """Set HydraConfig as Hydra's basic launcher does for job ``num`` of a multirun; return the
    job's config (without its hydra node, as a task function sees it)."""
    register_configs()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        cfg = compose("config", overrides=overrides, return_hydra_config=True)
    cfg.hydra.mode = mode
    cfg.hydra.sweep.dir = str(sweep_dir)
    cfg.hydra.job.num = num
    cfg.hydra.runtime.output_dir = str(sweep_dir / str(num))
    cfg.hydra.runtime.cwd = str(Path.cwd())
    HydraConfig.instance().set_config(cfg)
    job = cfg.copy()
    with open_dict(job):
        del job["hydra"]
    return job


def test_sweep_jobs_share_one_parent(tmp_path, uri, request, caplog):
    sweep = tmp_path / "multirun" / "2026-01-01" / "12-00-00"
    children = []
    for num, seed in enumerate((0, 1)):
        cfg = _as_hydra_job([*_logger(uri, request), f"seed={seed}"], sweep, num)
        with caplog.at_level(logging.INFO, logger="fbcl.tracking.tracker"):
            with Tracker(cfg, "train") as tracker:
                active = mlflow.active_run()
                assert active.info.run_id == tracker.run_id  # the parent is never the active run
        children.append(tracker)
    client = MlflowClient(uri)
    parents = {client.get_run(c.run_id).data.tags[TAG_PARENT] for c in children}
    assert len(parents) == 1
    parent = client.get_run(parents.pop())
    assert parent.data.tags[TAG_ROLE] == "sweep" and parent.data.tags[TAG_SWEEP_DIR] == str(sweep)
    assert parent.info.status == "FINISHED"
    child = client.get_run(children[0].run_id)
    assert child.data.tags[TAG_SWEEP_DIR] == str(sweep)
    assert child.data.tags["mlflow.runName"] == "train feedback seed=0 p=0.99"  # seed said once, logger.* left out
    # as a run ends with how to open it, the sweep's last job ends with how to open the sweep's runs
    runs_table = f"http://127.0.0.1:5000/#/experiments/{child.info.experiment_id}/runs)"
    last = caplog.messages[-1]
    assert last.startswith(f"MLflow sweep run {parent.info.run_id} FINISHED (experiment {request.node.name!r}), ")
    assert last.endswith(f"its runs: mlflow ui --backend-store-uri {uri}  (then open {runs_table}")

    # another sweep gets another parent; a failing job marks its parent FAILED
    other = tmp_path / "multirun" / "2026-01-01" / "13-00-00"
    cfg = _as_hydra_job([*_logger(uri, request), "seed=5"], other, 0)
    with pytest.raises(RuntimeError):
        with Tracker(cfg, "train") as failed:
            raise RuntimeError("diverged")
    other_parent = client.get_run(failed.run_id).data.tags[TAG_PARENT]
    assert other_parent != parent.info.run_id
    assert client.get_run(other_parent).info.status == "FAILED"


def test_run_mode_single_has_no_parent(tmp_path, uri, request):
    cfg = _as_hydra_job(_logger(uri, request), tmp_path / "sweep", 0, RunMode.RUN)
    with Tracker(cfg, "train") as tracker:
        pass
    tags = MlflowClient(uri).get_run(tracker.run_id).data.tags
    assert TAG_PARENT not in tags and TAG_SWEEP_DIR not in tags
    assert tags["fbcl.hydra_output_dir"] == str(tmp_path / "sweep" / "0")


APP = """
import hydra
from fbcl.config.loader import conf_dir
from fbcl.config.schema import register_configs
from fbcl.tracking import Tracker

register_configs()

@hydra.main(config_path=str(conf_dir()), config_name="config", version_base="1.3")
def app(cfg):
    with Tracker(cfg, "train") as tracker:
        tracker.log_metrics({"train/seed": cfg.seed}, step=0)

app()
"""


@pytest.mark.slow
def test_real_hydra_multirun(tmp_path, uri, request):
    """Hydra's basic launcher runs the jobs one after another in one process."""
    script = tmp_path / "app.py"
    script.write_text(textwrap.dedent(APP))
    sweep = tmp_path / "sweep"
    proc = subprocess.run(
        [sys.executable, str(script), "-m", "seed=0,1", *_logger(uri, request), f"hydra.sweep.dir={sweep}"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
        env={k: v for k, v in os.environ.items() if not k.startswith("MLFLOW_")},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "mlflow ui --backend-store-uri" in proc.stdout + proc.stderr
    client = MlflowClient(uri)
    exp = client.get_experiment_by_name(request.node.name)
    assert exp.tags["mlflow.experimentKind"] == "custom_model_development"
    last = (proc.stdout + proc.stderr).strip().splitlines()[-1]
    assert "MLflow sweep run" in last and f"#/experiments/{exp.experiment_id}/runs)" in last
    runs = client.search_runs([exp.experiment_id])
    parents = [r for r in runs if r.data.tags.get(TAG_ROLE) == "sweep"]
    jobs = [r for r in runs if r.data.tags.get(TAG_ROLE) != "sweep"]
    assert len(parents) == 1 and len(jobs) == 2
    assert {r.data.tags[TAG_PARENT] for r in jobs} == {parents[0].info.run_id}
    assert sorted(r.data.params["seed"] for r in jobs) == ["0", "1"]
    assert {r.data.tags["fbcl.hydra_output_dir"] for r in jobs} == {str(sweep / "0"), str(sweep / "1")}
    assert parents[0].info.status == "FINISHED"
    assert all(r.info.status == "FINISHED" for r in jobs)
    logged = {f.path for f in client.list_artifacts(jobs[0].info.run_id, "hydra")}
    assert "hydra/overrides.yaml" in logged  # the job's .hydra/ folder


def test_parallel_jobs_keep_the_oldest_parent(tmp_path, uri, request, monkeypatch):
    """Two processes that both found no parent both create one: every job settles on the oldest."""
    import fbcl.tracking.parents as parents_module

    sweep = tmp_path / "sweep"
    first = _as_hydra_job([*_logger(uri, request), "seed=0"], sweep, 0)
    with Tracker(first, "train") as job0:
        pass
    client = MlflowClient(uri)
    oldest = client.get_run(job0.run_id).data.tags[TAG_PARENT]

    real_search, calls = parents_module.search, []

    def search_missing_first(*args, **kwargs):  # job 1 looks before job 0's parent is visible
        calls.append(1)
        return [] if len(calls) == 1 else real_search(*args, **kwargs)

    monkeypatch.setattr(parents_module, "search", search_missing_first)
    second = _as_hydra_job([*_logger(uri, request), "seed=1"], sweep, 1)
    with Tracker(second, "train") as job1:
        pass
    assert client.get_run(job1.run_id).data.tags[TAG_PARENT] == oldest
    exp = client.get_experiment_by_name(request.node.name)
    live = client.search_runs([exp.experiment_id], filter_string=f"tags.`{TAG_ROLE}` = 'sweep'")
    assert [r.info.run_id for r in live] == [oldest]  # the duplicate was deleted


def test_a_job_waits_for_the_sweep_lock_and_finds_the_parent(tmp_path, uri, request):
    """Look-up and creation run under the sweep's file lock: a job that comes while another job
    holds it (between its look-up and its creation) waits, then takes that job's parent."""
    import threading

    from fbcl.tracking.parents import sweep_lock

    sweep = tmp_path / "sweep"
    job = _as_hydra_job([*_logger(uri, request), "seed=1"], sweep, 1)
    client = MlflowClient(uri)
    exp_id = client.create_experiment(request.node.name)
    result: dict[str, str] = {}

    def second_job():
        with Tracker(job, "train") as tracker:
            result["run"] = tracker.run_id

    with sweep_lock(sweep):
        waiting = threading.Thread(target=second_job)
        waiting.start()
        waiting.join(timeout=2.0)
        assert waiting.is_alive()  # blocked on the lock, has created nothing
        assert not client.search_runs([exp_id])
        first = client.create_run(
            exp_id, tags={TAG_ROLE: "sweep", TAG_SWEEP_DIR: str(sweep), "fbcl.command": "train"}
        ).info.run_id
    waiting.join(timeout=60)
    assert client.get_run(result["run"]).data.tags[TAG_PARENT] == first
    parents = client.search_runs([exp_id], filter_string=f"tags.`{TAG_ROLE}` = 'sweep'")
    assert [r.info.run_id for r in parents] == [first]
