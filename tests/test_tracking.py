"""fbcl.tracking against a real MLflow SQLite store (one per module: creating one takes seconds)."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import mlflow
import pytest
from mlflow import MlflowClient
from omegaconf import OmegaConf, open_dict

from fbcl.config.loader import load_config
from fbcl.config.tracking import LoggerConfig
from fbcl.errors import ConfigError
from fbcl.tracking import (
    CONFIG_ARTIFACT,
    EXPERIMENT_KIND,
    TAG_COMMAND,
    TAG_CONFIG_HASH,
    TAG_CURRICULUM,
    TAG_ERROR,
    TAG_EXPERIMENT_KIND,
    TAG_GIT_COMMIT,
    TAG_OUTPUT_DIR,
    TAG_PARENT,
    TAG_RESUMES,
    Tracker,
    config_hash,
    config_params,
    find_finished_run,
    find_resumable_run,
    logger_config,
    resolve_artifact_uri,
    resolve_tracking_uri,
    ui_command,
)

DECISIONS = "curriculum/decisions.jsonl"


# no test may touch a real store or inherit a run from the environment
pytestmark = pytest.mark.usefixtures("no_mlflow_env")


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> str:
    db = tmp_path_factory.mktemp("store") / "mlflow.db"
    uri = f"sqlite:///{db}"
    MlflowClient(uri).search_experiments()  # creates the schema once for the module
    return uri


@pytest.fixture(scope="module")
def base(store):
    return load_config([f"logger.tracking_uri={store}"])


@pytest.fixture
def make_cfg(base, request):
    """A config in an experiment of this test's own, so searches never see other tests' runs."""
    experiment = request.node.name.replace("[", "_").replace("]", "")

    def make(**changes):
        cfg = OmegaConf.merge(base, {"logger": {"experiment": experiment}})
        for key, value in changes.items():
            OmegaConf.update(cfg, key.replace("__", "."), value, merge=True)
        return cfg

    return make


def run_of(cfg, run_id):
    return MlflowClient(resolve_tracking_uri(cfg)).get_run(run_id)


# -- where runs go ------------------------------------------------------------------------------


def test_uri_precedence(monkeypatch, tmp_path):
    assert resolve_tracking_uri(None) == f"sqlite:///{tmp_path}/outputs/mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "http://tracking.example:5000")
    assert resolve_tracking_uri(None) == "http://tracking.example:5000"
    override = LoggerConfig(tracking_uri="sqlite:///elsewhere/m.db")
    assert resolve_tracking_uri(override) == f"sqlite:///{tmp_path}/elsewhere/m.db"  # made absolute
    cfg = load_config(["logger.tracking_uri=sqlite:////abs/m.db"])
    assert resolve_tracking_uri(cfg) == "sqlite:////abs/m.db"
    assert resolve_tracking_uri(LoggerConfig(tracking_uri="runs.db")) == f"sqlite:///{tmp_path}/runs.db"


def test_default_store_and_artifacts_under_outputs(tmp_path):
    from fbcl.tracking import artifact_location

    uri = resolve_tracking_uri(LoggerConfig())
    assert uri == f"sqlite:///{tmp_path}/outputs/mlflow.db"
    assert artifact_location(uri) == str(tmp_path / "outputs" / "mlartifacts")
    assert not (tmp_path / "mlruns").exists()


@pytest.mark.parametrize("uri", ["./mlruns", "file:///tmp/mlruns", "mlruns"])
def test_file_store_refused(uri):
    with pytest.raises(ConfigError, match="file store"):
        resolve_tracking_uri(LoggerConfig(tracking_uri=uri))


def test_logger_defaults_without_logger_node():
    assert logger_config(load_config([])) == LoggerConfig()  # conf/logger/mlflow.yaml = the defaults
    assert logger_config({"seed": 0}) == logger_config(None) == LoggerConfig()
    assert logger_config({"logger": {"experiment": "x"}}).experiment == "x"
    with pytest.raises(ConfigError, match="logger"):
        logger_config({"logger": {"tracking_urii": "x"}})


def test_experiments_open_on_their_runs(make_cfg, store, request):
    """MLflow 3's UI opens an experiment without a kind on GenAI onboarding: fbcl's are training runs."""
    client = MlflowClient(store)
    with Tracker(make_cfg(), "train") as tracker:  # the experiment is new: created with its kind
        pass
    assert client.get_experiment(tracker.experiment_id).tags[TAG_EXPERIMENT_KIND] == EXPERIMENT_KIND
    assert EXPERIMENT_KIND == "custom_model_development"
    bare = client.create_experiment(f"{request.node.name}-bare")  # made before fbcl tagged its experiments
    with Tracker(make_cfg(logger__experiment=f"{request.node.name}-bare"), "train"):
        pass
    assert client.get_experiment(bare).tags[TAG_EXPERIMENT_KIND] == EXPERIMENT_KIND
    genai = client.create_experiment(f"{request.node.name}-genai", tags={TAG_EXPERIMENT_KIND: "genai_development"})
    with Tracker(make_cfg(logger__experiment=f"{request.node.name}-genai"), "train"):
        pass
    assert client.get_experiment(genai).tags[TAG_EXPERIMENT_KIND] == "genai_development"  # someone's own kind stays


def test_ui_lines_name_a_run_or_the_runs_table():
    sqlite = "sqlite:////data/m.db"
    assert ui_command(sqlite, "3", "abc") == (
        "mlflow ui --backend-store-uri sqlite:////data/m.db  (then open http://127.0.0.1:5000/#/experiments/3/runs/abc)"
    )
    assert ui_command(sqlite, "3").endswith("(then open http://127.0.0.1:5000/#/experiments/3/runs)")
    assert ui_command("http://tracking.example:5000/", "3") == "open http://tracking.example:5000/#/experiments/3/runs"


# -- params and hash (no store) -----------------------------------------------------------------


def test_params_are_flattened_scalars():
    cfg = load_config(["seed=7", "bench.robots=[1,2,3]", "curriculum.p_success=0.95"])
    params = config_params(cfg)
    assert params["seed"] == "7"
    assert params["curriculum.p_success"] == "0.95"
    assert params["curriculum.kind"] == "feedback"
    assert params["world.reward.goal"] == "100.0"
    assert params["bench.robots"] == "[1, 2, 3]"
    assert params["validation.envs"].startswith("[v1, v2")
    assert params["resume"] == "false" and params["out"] == "null"
    assert not any(k.startswith("robot.actions") for k in params)  # a list of mappings: an artifact
    assert "bench.robots" not in config_params(cfg, max_list=2)  # a long list: an artifact
    assert all(isinstance(v, str) and len(v) <= 6000 for v in params.values())


def test_config_hash_stable_and_selective():
    a = load_config(["seed=1"])

    def changed(**changes):
        cfg = a.copy()
        for key, value in changes.items():
            OmegaConf.update(cfg, key.replace("__", "."), value, merge=True)
        return cfg

    b = a.copy()
    with open_dict(b):
        b.pop("logger")  # no logger node at all
    assert config_hash(a) == config_hash(b) == config_hash(OmegaConf.to_container(a))
    assert config_hash(a) == config_hash(
        changed(resume=True, out="r.json", logger__experiment="other", logger__tracking_uri="sqlite:////x.db")
    )
    assert config_hash(a) != config_hash(changed(seed=2))
    assert config_hash(a) != config_hash(changed(curriculum__p_success=0.9))
    assert config_hash(a) != config_hash(changed(world__reward__goal=50.0))
    assert len(config_hash(a)) == 16


# -- runs ---------------------------------------------------------------------------------------


def test_run_params_tags_and_finished(make_cfg, tmp_path):
    cfg = make_cfg(seed=5)
    with Tracker(cfg, command="train") as tracker:
        tracker.log_metrics({"train/loss": 0.5, "train/epsilon": 0.9, "skipped": None}, step=32)
        run_id = tracker.run_id
        assert tracker.artifact_uri and run_id in tracker.artifact_uri
    run = run_of(cfg, run_id)
    assert run.info.status == "FINISHED"
    assert run.data.params["seed"] == "5"
    assert run.data.params["curriculum.p_success"] == "0.99"
    tags = run.data.tags
    assert tags[TAG_COMMAND] == "train"
    assert tags[TAG_CURRICULUM] == "feedback"
    assert tags[TAG_CONFIG_HASH] == config_hash(cfg)
    assert tags[TAG_GIT_COMMIT]
    assert tags[TAG_OUTPUT_DIR] == str(tmp_path)
    assert tags["mlflow.runName"] == "train feedback seed=5 p=0.99"  # what ran, from the config
    assert run.data.metrics == {"train/loss": 0.5, "train/epsilon": 0.9}
    assert "mlflow ui --backend-store-uri" in tracker.ui_command and run_id in tracker.ui_command
    resolved = OmegaConf.load(tracker.download_artifact(CONFIG_ARTIFACT))
    assert resolved.seed == 5 and resolved.curriculum.kind == "feedback"


def test_exception_fails_run_and_keeps_what_was_logged(make_cfg):
    cfg = make_cfg()
    with pytest.raises(ValueError, match="boom"):
        with Tracker(cfg, "train") as tracker:
            tracker.log_metrics({"train/loss": 1.0}, step=1)
            tracker.append_jsonl({"round": 0}, DECISIONS)
            raise ValueError("boom")
    run = run_of(cfg, tracker.run_id)
    assert run.info.status == "FAILED"
    assert run.data.metrics["train/loss"] == 1.0
    assert "ValueError: boom" in run.data.tags[TAG_ERROR]
    assert tracker.status == "FAILED" and "FAILED" in tracker.ui_command


def test_keyboard_interrupt_kills_run(make_cfg):
    cfg = make_cfg()
    with pytest.raises(KeyboardInterrupt):
        with Tracker(cfg, "train") as tracker:
            raise KeyboardInterrupt
    assert run_of(cfg, tracker.run_id).info.status == "KILLED"


@pytest.mark.skipif(signal.getsignal(signal.SIGTERM) != signal.SIG_DFL, reason="SIGTERM already handled")
def test_sigterm_kills_run(make_cfg):
    cfg = make_cfg()
    with pytest.raises(SystemExit):
        with Tracker(cfg, "train") as tracker:
            os.kill(os.getpid(), signal.SIGTERM)
    assert run_of(cfg, tracker.run_id).info.status == "KILLED"
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL  # handler restored


@pytest.mark.parametrize(
    "exc, status",
    [
        (None, "FINISHED"),
        (SystemExit(0), "FINISHED"),
        (SystemExit(2), "FAILED"),
        (SystemExit(143), "KILLED"),
        (KeyboardInterrupt(), "KILLED"),
        (ValueError("x"), "FAILED"),
    ],
)
def test_exit_status(exc, status):
    from fbcl.tracking.exits import exit_status

    assert exit_status(exc)[0] == status


def test_resume_reopens_unfinished_run(make_cfg):
    cfg = make_cfg(seed=11)
    with pytest.raises(KeyboardInterrupt):
        with Tracker(cfg, "train") as first:
            for step in (1, 2, 3):
                first.log_metrics({"val/V1/success_rate": step / 10}, step=step)
            first.append_jsonl({"round": 1}, DECISIONS)
            first.append_jsonl({"round": 2}, DECISIONS)
            raise KeyboardInterrupt
    h = config_hash(cfg)
    assert find_resumable_run(h, "train", cfg) == first.run_id
    assert find_resumable_run(h, "validate", cfg) is None

    again = make_cfg(seed=11, resume=True, out="result.json")  # a new launch: different out, resume
    with Tracker(again, "train") as second:
        assert second.resumed and second.run_id == first.run_id
        assert second.last_step("val/V1/success_rate") == 3
        assert second.last_step("never/logged") is None
        assert [r["round"] for r in second.read_jsonl(DECISIONS)] == [1, 2]
        second.log_metrics({"val/V1/success_rate": 0.4}, step=4)
        second.append_jsonl({"round": 3}, DECISIONS)
    run = run_of(cfg, first.run_id)
    assert run.info.status == "FINISHED"
    assert run.data.params["resume"] == "false"  # params are never relogged
    assert run.data.tags[TAG_RESUMES] == "1"
    history = MlflowClient(resolve_tracking_uri(cfg)).get_metric_history(first.run_id, "val/V1/success_rate")
    assert sorted(m.step for m in history) == [1, 2, 3, 4]
    lines = Path(second.download_artifact(DECISIONS)).read_text().splitlines()
    assert [json.loads(x)["round"] for x in lines] == [1, 2, 3]
    assert find_resumable_run(h, "train", cfg) is None
    assert find_finished_run(h, "train", cfg) == first.run_id

    with Tracker(make_cfg(seed=11, resume=True), "train") as third:  # nothing left to resume
        assert not third.resumed and third.run_id != first.run_id


def test_resume_with_other_config_starts_new_run(make_cfg):
    with pytest.raises(RuntimeError):
        with Tracker(make_cfg(seed=1), "train") as first:
            raise RuntimeError("stop")
    with Tracker(make_cfg(seed=2, resume=True), "train") as second:
        assert not second.resumed and second.run_id != first.run_id


def test_find_without_store_creates_nothing(tmp_path):
    assert find_resumable_run("0" * 16, "train") is None
    assert find_finished_run("0" * 16, "train") is None
    assert not (tmp_path / "outputs").exists()


def test_parent_run_id_nests(make_cfg):
    cfg = make_cfg()
    with Tracker(cfg, "pipeline") as pipeline:
        with Tracker(cfg, "train", parent_run_id=pipeline.run_id) as inside:  # while the parent is active
            pass
        assert mlflow.active_run().info.run_id == pipeline.run_id
    with Tracker(make_cfg(logger__parent_run_id=pipeline.run_id), "validate") as after:  # parent ended
        pass
    client = MlflowClient(resolve_tracking_uri(cfg))
    for child in (inside, after):
        assert client.get_run(child.run_id).data.tags[TAG_PARENT] == pipeline.run_id
        assert client.get_run(child.run_id).info.status == "FINISHED"
    assert TAG_PARENT not in client.get_run(pipeline.run_id).data.tags


def test_append_jsonl_uploads_every_line(make_cfg):
    cfg = make_cfg()
    client = MlflowClient(resolve_tracking_uri(cfg))
    with pytest.raises(RuntimeError):
        with Tracker(cfg, "train") as tracker:
            for k in range(3):
                local = tracker.append_jsonl({"round": k, "validated": [{"env": "V1", "success_rate": 0.5}]}, DECISIONS)
                # the store has every line so far, before the run ends
                uploaded = mlflow.artifacts.download_artifacts(
                    run_id=tracker.run_id, artifact_path=DECISIONS, tracking_uri=resolve_tracking_uri(cfg)
                )
                assert len(Path(uploaded).read_text().splitlines()) == k + 1
            assert local == tracker.local_dir / DECISIONS and len(local.read_text().splitlines()) == 3
            raise RuntimeError("interrupted")
    assert client.get_run(tracker.run_id).info.status == "FAILED"
    records = [
        json.loads(x)
        for x in Path(
            mlflow.artifacts.download_artifacts(
                run_id=tracker.run_id, artifact_path=DECISIONS, tracking_uri=resolve_tracking_uri(cfg)
            )
        )
        .read_text()
        .splitlines()
    ]
    assert [r["round"] for r in records] == [0, 1, 2]


def test_append_jsonl_never_appends_to_a_stale_local_file(make_cfg, tmp_path):
    cfg = make_cfg()
    for _ in range(2):  # same output dir, two runs
        with Tracker(cfg, "train", output_dir=tmp_path / "job") as tracker:
            tracker.append_jsonl({"round": 0}, DECISIONS)
        assert len(Path(tracker.download_artifact(DECISIONS)).read_text().splitlines()) == 1


def test_dict_text_figure_artifacts(make_cfg):
    import numpy as np

    from fbcl.figures import new_figure

    cfg = make_cfg()
    with Tracker(cfg, "validate") as tracker:
        tracker.log_dict({"envs": [{"name": "V1", "success_rate": np.float64(0.5)}]}, "validation/round_1.json")
        tracker.log_dict({"name": "T2", "obstacles": np.zeros((2, 3))}, "layouts/T2.yaml")
        tracker.log_text("hello", "notes/readme.txt")
        fig = new_figure((4, 3))
        fig.subplots().plot([0, 1], [0, 1])
        tracker.log_figure(fig, "plots/success.png")
        assert (
            json.loads(tracker.download_artifact("validation/round_1.json").read_text())["envs"][0]["success_rate"]
            == 0.5
        )
        assert OmegaConf.load(tracker.download_artifact("layouts/T2.yaml")).obstacles[1] == [0.0, 0.0, 0.0]
        assert tracker.download_artifact("plots/success.png").stat().st_size > 0


def test_resolve_artifact_uri(make_cfg, tmp_path):
    cfg = make_cfg()
    checkpoint = tmp_path / "final.pt"
    checkpoint.write_bytes(b"weights")
    with Tracker(cfg, "train") as tracker:
        tracker.log_artifact(checkpoint, "checkpoints")
    local = resolve_artifact_uri(f"runs:/{tracker.run_id}/checkpoints/final.pt", cfg=cfg)
    assert local.read_bytes() == b"weights"
    assert resolve_artifact_uri(str(checkpoint)) == checkpoint
    assert resolve_artifact_uri(checkpoint.as_uri()) == checkpoint
    with pytest.raises(ConfigError, match="policy.path: no such file"):
        resolve_artifact_uri(tmp_path / "missing.pt", key="policy.path")
    with pytest.raises(ConfigError, match="cannot fetch"):
        resolve_artifact_uri(f"runs:/{tracker.run_id}/checkpoints/missing.pt", cfg=cfg)


def test_disabled_is_a_noop(tmp_path):
    cfg = load_config(["logger.enabled=false"])
    with Tracker(cfg, "train", output_dir=tmp_path / "job") as tracker:
        tracker.log_metrics({"train/loss": 1.0}, step=1)
        tracker.log_dict({"a": 1}, "x.json")
        tracker.log_text("t", "t.txt")
        tracker.log_config(cfg)
        tracker.log_artifact(tmp_path / "not-even-checked")
        assert tracker.last_step("train/loss") is None
        local = tracker.append_jsonl({"round": 0}, DECISIONS)
        assert tracker.read_jsonl(DECISIONS) == [{"round": 0}]
        assert tracker.run_id is None and tracker.artifact_uri is None
        with pytest.raises(ConfigError, match="tracking is off"):
            tracker.download_artifact("x.json")
    assert local.read_text().strip() == '{"round": 0}'
    assert "off" in tracker.ui_command
    assert not (tmp_path / "outputs" / "mlflow.db").exists()


def test_methods_need_a_started_run(make_cfg):
    tracker = Tracker(make_cfg(), "train")
    with pytest.raises(RuntimeError, match="no active run"):
        tracker.log_metrics({"a": 1}, step=0)
    with pytest.raises(ConfigError, match="command"):
        Tracker(make_cfg(), "")


def test_inner_fluent_run_left_open_ends_with_ours(make_cfg):
    cfg = make_cfg()
    with Tracker(cfg, "train") as tracker:
        inner = mlflow.start_run(nested=True)  # e.g. a third-party logger's run
    assert mlflow.active_run() is None
    client = MlflowClient(resolve_tracking_uri(cfg))
    assert client.get_run(inner.info.run_id).info.status == "FINISHED"
    assert client.get_run(inner.info.run_id).data.tags[TAG_PARENT] == tracker.run_id
    assert client.get_run(tracker.run_id).info.status == "FINISHED"
