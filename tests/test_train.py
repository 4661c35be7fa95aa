"""`fbcl train` end to end on smoke budgets: the loop, its records, resume, restarts, extra layouts and
their files, the training sensor (the config's refusals: tests/test_config_refusals.py)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import pytest
import torch
from conftest import smoke_cfg

from fbcl.agents.dqn import load_greedy_policy
from fbcl.config.agent import AgentConfig
from fbcl.config.schema import FbclConfig
from fbcl.errors import ConfigError
from fbcl.training import train

DECISION_KEYS = [
    "round",
    "id_train",
    "id_val",
    "training_env",
    "validated",
    "p_success",
    "action",
    "failed_env",
    "next_training_env",
    "layout",
    "reason",
    "attempt",
]


def _client(tmp_path):
    from mlflow.tracking import MlflowClient

    return MlflowClient(tracking_uri=f"sqlite:///{tmp_path}/mlflow.db")


def test_smoke_run_records_decisions_metrics_and_layouts(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = train(smoke_cfg(tmp_path))
    assert result.rounds == 3 and result.frames == 3 * 512
    assert result.decisions[0]["action"] == "new_env"  # an untrained net fails V1: a new layout
    assert result.training_layouts[:2] == ["T1", "T2"]
    client = _client(tmp_path)
    run = client.get_run(result.run_id)
    assert run.info.status == "FINISHED"
    assert run.data.params["curriculum.p_success"] == "0.99"
    assert run.data.tags["fbcl.command"] == "train"
    for key in (
        "val/V1/success_rate",
        "curriculum/round",
        "curriculum/id_train",
        "curriculum/id_val",
        "final/V1/success_rate",
        "final/V4/success_rate",
        "final/mean_success_rate",
        "train/epsilon",
    ):
        assert key in run.data.metrics, key
    assert [m.step for m in client.get_metric_history(result.run_id, "curriculum/round")] == [1, 2, 3]
    artifacts = {a.path for a in client.list_artifacts(result.run_id)}
    assert {"curriculum", "layouts", "checkpoints", "model", "plots", "validation"} <= artifacts
    local = client.download_artifacts(result.run_id, "curriculum/decisions.jsonl", str(tmp_path))
    records = [json.loads(line) for line in open(local)]
    assert len(records) == 3
    for record in records:
        assert list(record) == DECISION_KEYS
        assert record["validated"][0]["env"] == "V1"
    assert records[0]["layout"]["parent"] == "V1" and records[0]["layout"]["path"].endswith("T2.yaml")
    layouts = {a.path for a in client.list_artifacts(result.run_id, "layouts")}
    assert {"layouts/T2.yaml", "layouts/T2.png"} <= layouts
    plots = {a.path for a in client.list_artifacts(result.run_id, "plots")}
    assert {
        "plots/success_per_round.png",
        "plots/reward_curves.png",
        "plots/curriculum_graph.png",
        "plots/trajectories.png",
    } <= plots


def _interrupt_after_round(n: int):
    """An on_round callback that stops the run after round ``n`` as Ctrl-C would."""

    def on_round(record):
        if record.round == n:
            raise KeyboardInterrupt(f"stopped after round {n}")

    return on_round


@pytest.mark.parametrize(
    "extra",
    [
        pytest.param((), id="default"),
        pytest.param(("curriculum.restart_after=1",), id="restarts"),  # interrupted right after a restart
        pytest.param(
            ("curriculum.extra_fraction=0.25", "curriculum.extra_layouts=[mixed_example,warehouse_vertical]"),
            id="extra_layouts",
            marks=pytest.mark.slow,
        ),
    ],
)
def test_interrupted_and_resumed_run_matches_an_uninterrupted_one(tmp_path, monkeypatch, extra):
    whole_dir, split_dir = tmp_path / "whole", tmp_path / "split"
    whole_dir.mkdir()
    split_dir.mkdir()
    monkeypatch.chdir(whole_dir)
    whole = train(smoke_cfg(whole_dir, *extra))
    whole_net = torch.load(whole.checkpoint, weights_only=True)["q_network"]

    monkeypatch.chdir(split_dir)
    with pytest.raises(KeyboardInterrupt):
        train(smoke_cfg(split_dir, *extra), on_round=_interrupt_after_round(1))
    client = _client(split_dir)
    (killed,) = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id])
    assert killed.info.status == "KILLED"
    resumed = train(smoke_cfg(split_dir, "resume=true", *extra))
    assert resumed.run_id == killed.info.run_id  # the same MLflow run, found by the config hash

    def strip(records):
        return [{**r, "layout": r["layout"] and {**r["layout"], "path": None}} for r in records]

    assert strip(resumed.decisions) == strip(whole.decisions)
    resumed_net = torch.load(resumed.checkpoint, weights_only=True)["q_network"]
    assert all(torch.equal(whole_net[k], resumed_net[k]) for k in whole_net)
    for key in ("curriculum/round", "train/epsilon", "val/V1/success_rate"):
        steps = [m.step for m in client.get_metric_history(resumed.run_id, key)]
        assert len(steps) == len(set(steps)), f"{key} logged a step twice: {steps}"
    local = client.download_artifacts(resumed.run_id, "curriculum/decisions.jsonl", str(split_dir))
    assert [json.loads(line)["round"] for line in open(local)] == [1, 2, 3]


@dataclass
class _NextAgentConfig(AgentConfig):
    new_knob: float = 0.5  # a key the next release adds, with its default


@dataclass
class _NextSchema(FbclConfig):
    agent: _NextAgentConfig = field(default_factory=_NextAgentConfig)


@pytest.mark.slow
def test_a_release_that_adds_a_config_key_still_resumes_an_interrupted_run(tmp_path, monkeypatch):
    """The resume hash covers what differs from the schema's defaults: a new key with a default
    (in the schema and so in every composed config) leaves it, and the run resumes."""
    import fbcl.config.schema as schema
    from fbcl.tracking import config_hash

    monkeypatch.chdir(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        train(smoke_cfg(tmp_path), on_round=_interrupt_after_round(1))
    before = config_hash(smoke_cfg(tmp_path))

    monkeypatch.setattr(schema, "FbclConfig", _NextSchema)
    cfg = smoke_cfg(tmp_path, "resume=true")
    assert cfg.agent.new_knob == 0.5 and config_hash(cfg) == before
    assert config_hash(smoke_cfg(tmp_path, "agent.new_knob=0.7")) != before  # a new value is a new experiment
    resumed = train(cfg)
    client = _client(tmp_path)
    (run,) = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id])
    assert resumed.run_id == run.info.run_id and run.info.status == "FINISHED"
    assert [m.step for m in client.get_metric_history(run.info.run_id, "curriculum/round")] == [1, 2, 3]


def _spy_on_training_worlds(monkeypatch) -> list[list[tuple[str, int]]]:
    """[(layout, robots) per world] of every training round, in order, filled as the run goes."""
    from fbcl.training.worlds import TrainingWorlds

    worlds: list[list[tuple[str, int]]] = []
    original = TrainingWorlds.build

    def spy(self, layout, seed):
        world = original(self, layout, seed)
        worlds.append([(w.layout.name, w.num_robots) for w in getattr(world, "worlds", [world])])
        return world

    monkeypatch.setattr(TrainingWorlds, "build", spy)
    return worlds


def _scripted_validation(monkeypatch, rates_by_round):
    """Validation outcomes scripted per round (V1's success rate), so the furthest round is known;
    training, checkpoints and the final pass stay real."""
    from fbcl.training import CurriculumTrainer

    def validate(self):
        rate = rates_by_round[self.controller.round]  # rounds done so far = this round - 1
        return [
            {
                "env": "V1",
                "success_rate": rate,
                "episodes": 8,
                "collision_rate": 0.0,
                "timeout_rate": 0.0,
                "immobile_rate": 1.0 - rate,
                "wall_s": 0.0,
            }
        ]

    monkeypatch.setattr(CurriculumTrainer, "_validate_in_order", validate)


def _greedy_weights(client, run_id, path, tmp_path):
    return torch.load(client.download_artifacts(run_id, path, str(tmp_path)), weights_only=True)["greedy_network"]


@pytest.mark.parametrize("final_network, expected_round", [("best", 2), ("last", 3)])
def test_final_pass_scores_the_furthest_validated_round_or_the_last(
    tmp_path, monkeypatch, final_network, expected_round
):
    monkeypatch.chdir(tmp_path)
    _scripted_validation(monkeypatch, [0.25, 0.875, 0.5])
    result = train(smoke_cfg(tmp_path, f"curriculum.final_network={final_network}"))
    assert result.rounds == 3 and result.final_round == expected_round
    client = _client(tmp_path)
    run = client.get_run(result.run_id)
    assert run.data.metrics["final/round"] == expected_round
    final = _greedy_weights(client, result.run_id, "model/final.pt", tmp_path / "f")
    chosen = _greedy_weights(client, result.run_id, f"checkpoints/round_{expected_round:03d}.pt", tmp_path / "c")
    assert all(torch.equal(final[k], chosen[k]) for k in final)
    if final_network == "best":
        # the last network is scored beside it and kept as model/last.pt
        assert {"last/mean_success_rate", "last/V1/success_rate"} <= set(run.data.metrics)
        assert result.last is not None and set(result.last) == {"V1", "V4"}
        last = _greedy_weights(client, result.run_id, "model/last.pt", tmp_path / "l")
        round3 = _greedy_weights(client, result.run_id, "checkpoints/round_003.pt", tmp_path / "r")
        assert all(torch.equal(last[k], round3[k]) for k in last)
        assert not all(torch.equal(final[k], last[k]) for k in final)
    else:
        assert result.last is None and "last/mean_success_rate" not in run.data.metrics


@pytest.mark.parametrize("fraction", ["0.25", "0.0"])  # listed layouts are checked even while off
def test_an_extra_layout_file_holding_a_validation_layout_is_refused(tmp_path, monkeypatch, fraction):
    import dataclasses

    from fbcl.layouts.suite import resolve_layout_ref

    monkeypatch.chdir(tmp_path)
    v1 = resolve_layout_ref("v1")
    copy = v1.save(tmp_path / "my_layout.yaml")  # the file's stem hides its name, V1
    renamed = dataclasses.replace(v1, name="MINE").save(tmp_path / "mine.yaml")  # V1's obstacles, renamed
    for path, why in ((copy, "its name"), (renamed, "its obstacles")):
        with pytest.raises(ConfigError, match=f"holds validation layout V1 \\({why}\\)"):
            train(smoke_cfg(tmp_path, f"curriculum.extra_fraction={fraction}", f"curriculum.extra_layouts=[{path}]"))
    with pytest.raises(ConfigError, match="list each layout once"):
        train(
            smoke_cfg(
                tmp_path,
                f"curriculum.extra_fraction={fraction}",
                "curriculum.extra_layouts=[mixed_example,mixed_example]",
            )
        )
    assert not (tmp_path / "mlflow.db").exists()


def test_extra_layouts_train_a_share_of_the_robots_every_round(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    worlds = _spy_on_training_worlds(monkeypatch)
    result = train(
        smoke_cfg(
            tmp_path, "curriculum.extra_fraction=0.25", "curriculum.extra_layouts=[mixed_example,warehouse_vertical]"
        )
    )
    assert [d["action"] for d in result.decisions[:2]] == ["new_env", "new_env"]  # T1 -> T2 -> T3
    extra = [("MIXED_EXAMPLE", 1), ("WAREHOUSE_VERTICAL", 1)]  # 0.25 of 8 robots, split evenly
    assert worlds == [[("T1", 6), *extra], [("T2", 6), *extra], [("T3", 6), *extra]]
    client = _client(tmp_path)
    stored = [a.path for a in client.list_artifacts(result.run_id, "layouts/extra")]
    assert stored == ["layouts/extra/MIXED_EXAMPLE.yaml", "layouts/extra/WAREHOUSE_VERTICAL.yaml"]


def test_a_run_restarts_with_fresh_networks_and_scores_its_furthest(tmp_path):
    """curriculum.restart_after: a feedback run that has not passed every validation layout after
    so many rounds starts over in T1 with a fresh network, keeping its furthest network for the
    final pass."""
    result = train(smoke_cfg(tmp_path, "curriculum.restart_after=1", "curriculum.max_rounds=3"))
    actions = [(d["action"], d["training_env"], d["attempt"]) for d in result.decisions]
    # the smoke net passes nothing in one round: every round ends its attempt, the last its budget
    assert actions == [("restart", "T1", 1), ("restart", "T1", 2), ("budget", "T1", 3)]
    assert result.attempts == 3 and result.training_layouts == ["T1"]

    client = _client(tmp_path)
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


def test_a_run_trains_validates_and_scores_with_a_longer_observation_stack(tmp_path):
    """agent.frame_stack: the states the network sees, in training, validation and the checkpoint."""
    result = train(smoke_cfg(tmp_path, "agent.frame_stack=4", "curriculum.max_rounds=1"))
    policy = load_greedy_policy(result.checkpoint, None, 6, state_dim=10)
    assert policy.frames == 4 and policy.q_network[1][0].in_features == 40
    assert set(result.final) == {"V1", "V4"}


def test_unknown_curriculum_kind_fails_at_compose(tmp_path, fbcl_cli):
    result = fbcl_cli("train", "curriculum=nosuch", f"hydra.run.dir={tmp_path}/h", cwd=tmp_path)
    assert result.returncode != 0
    assert "nosuch" in result.stderr


def test_train_cli_single_layout_smoke(tmp_path, fbcl_cli):
    out = tmp_path / "train.json"
    result = fbcl_cli(
        "train",
        "experiment=smoke",
        "curriculum=single",
        "obstacles=t2",
        "curriculum.max_rounds=1",
        f"out={out}",
        f"hydra.run.dir={tmp_path}/h",
        f"logger.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    payload = json.loads(out.read_text())
    assert payload["training_layouts"] == ["T2"] and payload["rounds"] == 1
    assert "final_success_rate" in result.stdout and "mlflow ui --backend-store-uri" in result.stdout


def test_multirun_sweep_is_a_parent_run_with_children(tmp_path, fbcl_cli):
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    result = fbcl_cli(
        "train",
        "-m",
        "experiment=smoke",
        "seed=0,1",
        "curriculum.max_rounds=1",
        "validation.envs=[v1]",
        f"logger.tracking_uri={uri}",
        f"hydra.sweep.dir={tmp_path}/sweep",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    client = _client(tmp_path)
    runs = client.search_runs([client.get_experiment_by_name("fbcl").experiment_id])
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    parents = {r.info.run_id for r in runs} - {r.info.run_id for r in children}
    assert len(children) == 2 and len(parents) == 1
    assert {r.data.tags["mlflow.parentRunId"] for r in children} == parents
    assert sorted(r.data.params["seed"] for r in children) == ["0", "1"]


def test_a_training_sensor_trains_with_its_rays_and_validates_with_the_robots(tmp_path, monkeypatch):
    """robot.train_sensor_*: every training world casts the training cone, every validation,
    final-pass and test-pass world the robot's own (the defaults' middle ray against the cone's 3 rays)."""
    from fbcl.world import arena

    monkeypatch.chdir(tmp_path)
    rays_by_layout: dict[str, set[int]] = {}
    original = arena.World.__init__

    def spy(self, robot, spec, layout, num_robots, seed=0):
        rays_by_layout.setdefault(layout.name[0], set()).add(robot.sensor_rays)
        original(self, robot, spec, layout, num_robots, seed)

    monkeypatch.setattr(arena.World, "__init__", spy)
    result = train(smoke_cfg(tmp_path))
    assert result.rounds == 3
    # T: the curriculum's layouts, M and W: the extra layouts (mixed_example, warehouse_vertical);
    # V: validation and the final pass; H: the held-out test pass (conf/test/smoke.yaml)
    assert rays_by_layout == {"T": {1}, "M": {1}, "W": {1}, "V": {3}, "H": {3}}
