"""What a run says about itself: the pipeline's tags, the code version, run names, descriptions,
and the final network as an MLflow logged model (real SQLite stores, real smoke runs)."""

from __future__ import annotations

import re
import subprocess

import mlflow
import mlflow.pytorch
import numpy as np
import pytest
import torch
from mlflow import MlflowClient
from mlflow.models import Model

from fbcl.agents.dqn import load_greedy_policy
from fbcl.config.loader import load_config
from fbcl.tracking import (
    TAG_CODE_VERSION,
    TAG_DESCRIPTION,
    TAG_GIT_COMMIT,
    TAG_JOB,
    TAG_STAGE,
    Tracker,
    code_version,
    config_hash,
    default_run_name,
    find_finished_run,
    git_commit,
    provenance,
    resolved_container,
    run_description,
)
from fbcl.tracking import tracker as tracker_module
from fbcl.training import train

pytestmark = pytest.mark.usefixtures("no_mlflow_env")

VERSION = re.compile(r"^sha256:[0-9a-f]{16}$")  # code_version(): a digest of fbcl/*.py and conf/*.yaml


def cfg_in(tmp_path, *overrides: str):
    return load_config([f"logger.tracking_uri=sqlite:///{tmp_path}/m.db", *overrides])


def run_of(tmp_path, run_id):
    return MlflowClient(f"sqlite:///{tmp_path}/m.db").get_run(run_id)


# -- tags ---------------------------------------------------------------------------------------


def test_stage_job_and_code_version_tags(tmp_path):
    cfg = cfg_in(tmp_path, "logger.stage=train_t1", "logger.job='obstacles=t1 seed=0'")
    with Tracker(cfg, "train") as staged:
        pass
    with Tracker(cfg_in(tmp_path), "train") as plain:
        pass
    tags = run_of(tmp_path, staged.run_id).data.tags
    assert tags[TAG_STAGE] == "train_t1" and tags[TAG_JOB] == "obstacles=t1 seed=0"
    assert tags[TAG_CODE_VERSION] == code_version() and VERSION.match(code_version())
    assert tags[TAG_GIT_COMMIT] == git_commit()
    plain_tags = run_of(tmp_path, plain.run_id).data.tags
    assert TAG_STAGE not in plain_tags and TAG_JOB not in plain_tags  # set only when given
    assert plain_tags[TAG_CODE_VERSION] == code_version()
    assert config_hash(cfg) == config_hash(cfg_in(tmp_path))  # logger.* stays out of the hash


def test_find_finished_run_filters_by_code_version(tmp_path, monkeypatch):
    cfg = cfg_in(tmp_path)
    ids = {}
    for version in ("aaa", "bbb"):
        monkeypatch.setattr(tracker_module, "code_version", lambda v=version: v)
        with Tracker(cfg, "train") as tracker:
            pass
        ids[version] = tracker.run_id
    monkeypatch.setattr(tracker_module, "code_version", lambda: "aaa")
    with pytest.raises(RuntimeError):  # a newer run of the same code that failed does not count
        with Tracker(cfg, "train"):
            raise RuntimeError("diverged")
    digest = config_hash(cfg)
    assert find_finished_run(digest, "train", cfg, code_version="aaa") == ids["aaa"]
    assert find_finished_run(digest, "train", cfg, code_version="bbb") == ids["bbb"]
    assert find_finished_run(digest, "train", cfg) == ids["bbb"]  # any code: the newest
    assert find_finished_run(digest, "train", cfg, code_version="ccc") is None
    assert find_finished_run(digest, "validate", cfg, code_version="aaa") is None


def _git(repo, *args):
    subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True)


@pytest.fixture
def scratch_repo(tmp_path, monkeypatch):
    """code_version() over a throwaway checkout; the real one's cached value is restored after."""
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    (repo / ".gitignore").write_text("*.db\n")
    (repo / "a.py").write_text("x = 1\n")
    _git(repo, "add", ".")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    monkeypatch.setattr(provenance, "_REPO", repo.resolve())

    def fresh() -> str:
        provenance.git_commit.cache_clear()
        provenance.code_version.cache_clear()
        return provenance.code_version()

    yield repo, fresh
    provenance.git_commit.cache_clear()
    provenance.code_version.cache_clear()


def test_git_commit_is_the_checkouts_head(scratch_repo):
    repo, _ = scratch_repo
    provenance.git_commit.cache_clear()
    head = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    assert provenance.git_commit() == head


def test_git_commit_outside_a_checkout(tmp_path, scratch_repo, monkeypatch):
    monkeypatch.setattr(provenance, "_REPO", tmp_path / "nowhere")
    provenance.git_commit.cache_clear()
    assert provenance.git_commit() == "unknown"


# -- names --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("command", "overrides", "name"),
    [
        ("train", [], "train feedback seed=0 p=0.99"),
        ("train", ["curriculum=single", "obstacles=t2", "seed=1"], "train single T2 seed=1 p=0.99"),
        ("train", ["curriculum=fixed", "validation.p_success=0.95"], "train fixed seed=0 p=0.95"),
        (
            "train",
            ["experiment=smoke", "curriculum.p_success=0.9", "resume=true", "logger.stage=s", "hydra.job.num=3"],
            "train feedback seed=0 p=0.9 experiment=smoke",
        ),
        ("validate", [], "validate apf paper"),
        ("validate", ["policy=checkpoint", "policy.path=f.pt"], "validate checkpoint paper policy.path=f.pt"),
        ("rollout", ["obstacles=v3"], "rollout apf V3"),
        ("rollout", ["obstacles=v3", "rollout.actions=[FF]"], "rollout scripted V3 rollout.actions=[FF]"),
        ("bench", ["bench.steps=10"], "bench bench.steps=10"),
    ],
)
def test_default_run_names_say_what_ran(command, overrides, name):
    assert default_run_name(command, resolved_container(load_config(overrides)), overrides) == name


def test_run_name_with_a_verb_and_its_length():
    assert default_run_name("report", {}, [], verb="table4") == "report table4"
    assert len(default_run_name("train", {}, [f"k{i}=" + "x" * 50 for i in range(9)])) == 200


# -- descriptions -------------------------------------------------------------------------------


def test_descriptions_set_pending_and_on_failure(tmp_path):
    cfg = cfg_in(tmp_path)
    with Tracker(cfg, "report") as own:
        own.set_description("wrote table 4")
    with run_description("from the caller"):
        with Tracker(cfg, "report") as pending:
            pass
        with Tracker(cfg, "report") as overridden:
            overridden.set_description("its own")
    with Tracker(cfg, "report") as outside:
        pass
    with pytest.raises(ValueError):
        with Tracker(cfg, "report") as failed:
            failed.set_description("half done")
            raise ValueError("boom")

    def description(tracker):
        return run_of(tmp_path, tracker.run_id).data.tags.get(TAG_DESCRIPTION)

    assert description(own) == "wrote table 4"
    assert description(pending) == "from the caller"
    assert description(overridden) == "its own"
    assert description(outside) is None
    assert description(failed) == "FAILED: ValueError: boom; half done"
    with Tracker(cfg, "report", resume=True) as reopened:  # the failed run, continued
        assert reopened.run_id == failed.run_id
    assert description(reopened) is None  # how the last launch ended is no longer so


def test_validate_run_name_and_description(tmp_path):
    from fbcl.commands import validate

    cfg = cfg_in(tmp_path, "experiment=smoke", "policy=apf")
    payload = validate.run(cfg)
    client = MlflowClient(f"sqlite:///{tmp_path}/m.db")
    (run,) = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id])
    assert run.info.run_name == "validate apf paper"
    rates, mean = {r["name"]: r["success_rate"] for r in payload["envs"]}, payload["mean_success_rate"]
    described = run.data.tags[TAG_DESCRIPTION]
    assert described.startswith(f"apf on paper: V1 {rates['V1']:.3f} V4 {rates['V4']:.3f} mean {mean:.3f}; ")


# -- a train run: name, description, logged model -------------------------------------------------


def test_train_run_name_description_and_logged_model(tmp_path):
    cfg = cfg_in(tmp_path, "experiment=smoke", "torch_threads=1", "logger.stage=smoke")
    result = train(cfg)
    run = run_of(tmp_path, result.run_id)
    assert run.info.run_name == "train feedback seed=0 p=0.99"
    assert run.data.tags[TAG_STAGE] == "smoke"
    described = run.data.tags[TAG_DESCRIPTION]
    rates = " ".join(f"{name} {rate:.3f}" for name, rate in result.final.items())
    assert described.startswith(f"{rates} mean {result.mean_success_rate:.3f}; ")
    assert "; 3 rounds, 3 training layouts" in described  # after the held-out test's figures, when it ran
    assert "1536 frames" in described and described.endswith("budget: max_rounds=3 reached (round 3)")

    # the final network, listed under the run's logged models and loadable without fbcl's classes
    assert [m.model_id for m in run.outputs.model_outputs] == [result.model_uri.split("/")[-1]]
    client = MlflowClient(f"sqlite:///{tmp_path}/m.db")
    logged = client.get_logged_model(result.model_uri.split("/")[-1])
    assert logged.name == "model" and logged.source_run_id == result.run_id
    assert "final/mean_success_rate" in {m.key for m in logged.metrics}  # the final pass's, linked
    loaded = mlflow.pytorch.load_model(result.model_uri)
    meta = Model.load(result.model_uri)
    example = meta.load_input_example(mlflow.artifacts.download_artifacts(result.model_uri, dst_path=str(tmp_path)))
    assert example.dtype == np.float32 and example.ndim == 2 and 1 <= len(example) <= 8 and example.shape[1] == 30
    assert len(np.unique(example[:, :10], axis=0)) > 1  # real, distinct robots' stacks
    assert meta.signature.inputs.to_dict()[0]["tensor-spec"]["shape"] == (-1, 30)
    checkpoint = load_greedy_policy(result.checkpoint, 30, 6)
    with torch.no_grad():
        torch.testing.assert_close(loaded(torch.from_numpy(example)), checkpoint.q_network(torch.from_numpy(example)))
        batch = torch.from_numpy(np.repeat(example, 3, axis=0))  # any batch size
        torch.testing.assert_close(loaded(batch), checkpoint.q_network(batch))
    # the plain checkpoint stays beside it
    assert "model/final.pt" in {a.path for a in client.list_artifacts(result.run_id, "model")}


def test_log_model_off_keeps_only_the_checkpoint(tmp_path):
    result = train(cfg_in(tmp_path, "experiment=smoke", "torch_threads=1", "logger.log_model=false"))
    run = run_of(tmp_path, result.run_id)
    assert result.model_uri is None and not run.outputs.model_outputs
    assert "model/final.pt" in {
        a.path for a in MlflowClient(f"sqlite:///{tmp_path}/m.db").list_artifacts(run.info.run_id, "model")
    }
    assert run.data.tags[TAG_DESCRIPTION].startswith("V1 ")
