"""curriculum.restart_after: a feedback run that has not passed every validation layout after so
many rounds starts over in T1 with a fresh network, keeping its furthest network for the final pass."""

from __future__ import annotations

import json

import pytest
import torch
from conftest import smoke_cfg

from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.training import train
from fbcl.training.checks import check_train_config


def test_the_default_restarts_after_5_rounds_and_the_paper_never():
    assert load_config([]).curriculum.restart_after == 5
    assert load_config(["experiment=paper"]).curriculum.restart_after is None
    assert load_config(["curriculum=fixed"]).curriculum.restart_after is None  # the schema's value


@pytest.mark.parametrize("value", ["2.5", "five"])
def test_a_non_integer_is_refused_at_compose_time(value):
    with pytest.raises(Exception, match="restart_after"):
        load_config([f"curriculum.restart_after={value}"])


@pytest.mark.parametrize(
    ("overrides", "words"),
    [
        (["curriculum.restart_after=0"], ["curriculum.restart_after", ">= 1"]),
        (["curriculum=fixed", "curriculum.restart_after=2"], ["curriculum.restart_after", "kind=feedback"]),
    ],
)
def test_bad_values_are_refused_before_training(overrides, words):
    with pytest.raises(ConfigError) as err:
        check_train_config(load_config(overrides))
    for word in words:
        assert word in str(err.value)


def test_a_run_restarts_with_fresh_networks_and_scores_its_furthest(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = train(smoke_cfg(tmp_path, "curriculum.restart_after=1", "curriculum.max_rounds=3"))
    actions = [(d["action"], d["training_env"], d["attempt"]) for d in result.decisions]
    # the smoke net passes nothing in one round: every round ends its attempt, the last its budget
    assert actions == [("restart", "T1", 1), ("restart", "T1", 2), ("budget", "T1", 3)]
    assert result.attempts == 3 and result.training_layouts == ["T1"]

    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    run = client.get_run(result.run_id)
    assert run.data.metrics["final/attempts"] == 3
    assert [m.value for m in client.get_metric_history(result.run_id, "curriculum/attempt")] == [1, 2, 3]
    assert "3 attempts" in run.data.tags["mlflow.note.content"]
    nets = []
    for n in (1, 2, 3):
        path = client.download_artifacts(result.run_id, f"checkpoints/round_{n:03d}.pt", str(tmp_path / f"r{n}"))
        state = torch.load(path, weights_only=True)
        nets.append(state["q_network"])
        assert state["counters"]["frames"] == n * 512  # the run's totals go on across attempts
    # each attempt trained a network of its own (not one network trained on)
    first_layer = [k for k in nets[0] if k.endswith("weight")][0]
    assert not torch.equal(nets[0][first_layer], nets[1][first_layer])
    assert not torch.equal(nets[1][first_layer], nets[2][first_layer])
    # the final pass scored the furthest round's network, which may be an earlier attempt's
    final = torch.load(result.checkpoint, weights_only=True)["q_network"]
    assert torch.equal(final[first_layer], nets[result.final_round - 1][first_layer])
    local = client.download_artifacts(result.run_id, "curriculum/decisions.jsonl", str(tmp_path))
    assert [json.loads(line)["attempt"] for line in open(local)] == [1, 2, 3]
