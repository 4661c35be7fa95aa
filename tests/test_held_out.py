"""The held-out test suite (conf/test/, fbcl.evaluation.held_out): loaded and checked before any
work, held out from training and validation, played after the final pass, logged as test/..."""

from __future__ import annotations

import hashlib
import json

import mlflow
import pytest
from conftest import smoke_cfg
from omegaconf import OmegaConf

from fbcl.agents.policy import ConstantPolicy
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.evaluation.held_out import evaluate_test_suite, load_test_suite
from fbcl.training import train
from fbcl.training.checks import check_train_config

HELDOUT_ENTRIES = (
    ["H1", "H2", "H3", "H4", "H5", "H6", "H7", "H8"]
    + [f"V{i}_FRESH" for i in range(1, 10)]
    + ["V3_NOISY", "V6_NOISY", "V8_NOISY", "V9_NOISY"]
)
# sha256 of the held-out suite as played: every entry's obstacles, starts protocol and noise. The
# suite is frozen (conf/test/heldout.yaml): a change to it is a new suite, not an edit.
HELDOUT_DIGEST = "f2ad542295fc7e96096ff9a1d2c35e3f869c13d47c124711886bd467cd7b6f19"


def _digest(parts) -> str:
    played = [
        {
            "part": part.name,
            "seed": int(part.cfg.validation.seed),
            "starts": OmegaConf.to_container(part.cfg.validation.starts),
            "noise": OmegaConf.to_container(part.cfg.world.noise),
            "layouts": {part.entry(lay): [vars(o) for o in lay.obstacles] for lay in part.layouts},
        }
        for part in parts
    ]
    return hashlib.sha256(json.dumps(played, sort_keys=True, default=str).encode()).hexdigest()


def test_the_heldout_suite_loads_every_entry_once_in_order():
    parts = load_test_suite(load_config([]))
    assert [p.name for p in parts] == ["unseen", "fresh_starts", "noisy"]
    assert [p.entry(lay) for p in parts for lay in p.layouts] == HELDOUT_ENTRIES


def test_the_heldout_suite_is_frozen():
    assert _digest(load_test_suite(load_config([]))) == HELDOUT_DIGEST


def test_each_part_plays_its_own_starts_and_noise_and_validation_keeps_its_own():
    cfg = load_config([])
    unseen, fresh, noisy = load_test_suite(cfg)
    assert fresh.cfg.validation.starts.inset == 0.15 and fresh.cfg.validation.seed == 1
    assert (noisy.cfg.world.noise.sensor_std, noisy.cfg.world.noise.wheel_std) == (0.003, 0.008)
    assert unseen.cfg.world.noise.sensor_std == 0.0
    # the run's own config is untouched
    assert (cfg.validation.seed, cfg.validation.starts.inset, cfg.world.noise.sensor_std) == (0, 0.1, 0.0)


def test_test_none_plays_nothing():
    assert load_test_suite(load_config(["test=none"])) == []


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        # a training layout that is a test layout: the score would be on a layout it trained in
        (["curriculum.extra_layouts=[h5]"], "curriculum.extra_layouts[0]: H5 is test layout H5"),
        (["curriculum.initial=h7"], "curriculum.initial: H7 is test layout H7"),
        (["curriculum=single", "obstacles=h1"], "obstacles: H1 is test layout H1"),
        # a part that plays a validation layout from validation's own starts and noise
        (["test.parts.1.seed=0", "test.parts.1.starts.inset=0.1"], "V1 is validation layout V1"),
        (["test.parts.0.envs=[]"], "test.parts[0].envs: part 'unseen' has no layouts"),
        (["test.parts.2.suffix=_FRESH"], "test.parts[2].suffix: entry V3_FRESH"),
        (["test.parts.0.envs=[nowhere]"], "test.parts[0] (unseen)"),
    ],
)
def test_train_refuses_a_test_suite_that_is_not_held_out_before_any_work(overrides, message, tmp_path):
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("(", r"\(").replace(")", r"\)")):
        check_train_config(load_config(overrides))
    assert not (tmp_path / "outputs").exists()


def test_a_part_names_its_entries_with_its_suffix_and_plays_its_starts():
    parts = load_test_suite(smoke_cfg_like())
    result = evaluate_test_suite(parts, ConstantPolicy(2))  # turning in place: every episode immobile
    assert [r.name for r in result.layouts] == ["H5", "V1_FRESH_NOISY"]
    assert all(r.episodes == 4 for r in result.layouts)
    assert result.success_rates() == {"H5": 0.0, "V1_FRESH_NOISY": 0.0}
    fresh = result.layouts[1]
    assert min(min(x, y, 2 - x, 2 - y) for x, y, _ in fresh.starts) == pytest.approx(0.15)


def smoke_cfg_like():
    return load_config(["experiment=smoke"])


def test_a_smoke_train_plays_the_test_suite_after_the_final_pass_and_logs_it(tmp_path):
    result = train(smoke_cfg(tmp_path, "seed=0"))
    assert set(result.test) == {"H5", "V1_FRESH_NOISY"}
    run = mlflow.MlflowClient(f"sqlite:///{tmp_path}/mlflow.db").get_run(result.run_id)
    metrics = run.data.metrics
    for entry in result.test:
        for rate in ("success", "collision", "timeout", "immobile"):
            assert f"test/{entry}/{rate}_rate" in metrics
    assert metrics["test/mean_success_rate"] == pytest.approx(result.test_mean_success_rate)
    assert "test mean" in run.data.tags["mlflow.note.content"]
    # the validation suite's final pass is still the final/... score
    assert {k for k in metrics if k.startswith("final/") and k.endswith("success_rate")} == {
        "final/V1/success_rate",
        "final/V4/success_rate",
        "final/mean_success_rate",
    }


def test_the_test_suite_is_outside_the_config_hash():
    from fbcl.tracking.params import config_hash

    assert config_hash(load_config([])) == config_hash(load_config(["test=none"]))


def test_fbcl_validate_plays_any_policy_on_the_test_suite_and_logs_it_as_test(tmp_path):
    from fbcl.commands import validate

    validate.run(smoke_cfg(tmp_path, "policy=apf", "suite=test"))
    client = mlflow.MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    (run,) = client.search_runs(client.search_experiments()[0].experiment_id)
    assert {"test/H5/success_rate", "test/V1_FRESH_NOISY/success_rate", "test/mean_success_rate"} <= set(
        run.data.metrics
    )
    assert not any(k.startswith("val/") for k in run.data.metrics)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["suite=tests"], "suite: 'tests' is not a suite fbcl validate plays; allowed: ['validation', 'test']"),
        (["suite=test", "test=none"], "test: test=none has no parts to play"),
    ],
)
def test_fbcl_validate_refuses_a_suite_it_cannot_play_before_any_work(overrides, message, tmp_path):
    from fbcl.commands import validate

    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("]", r"\]")):
        validate.run(smoke_cfg(tmp_path, "policy=apf", *overrides))
    assert not (tmp_path / "mlflow.db").exists()
