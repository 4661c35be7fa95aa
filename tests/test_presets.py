"""Experiment presets and the pipelines that run them: every file in conf/experiment/ composes, each
ablation changes something, and the stages of pipelines/blind_arc.yaml, which pick the blind_arc/
presets, keep the config hashes of their stored runs."""

from __future__ import annotations

import pytest
from conftest import REPO
from omegaconf import OmegaConf

from fbcl.config.loader import conf_dir, load_config
from fbcl.tracking import flatten

PRESETS = sorted(
    str(p.relative_to(conf_dir() / "experiment").with_suffix("")) for p in (conf_dir() / "experiment").rglob("*.yaml")
)
ABLATIONS = [p for p in PRESETS if p.startswith("ablation/")]


def _flat(overrides: list[str]) -> dict:
    return flatten(OmegaConf.to_container(load_config(overrides), resolve=True))


@pytest.mark.parametrize("preset", PRESETS)
def test_every_preset_composes(preset):
    load_config([f"experiment={preset}"])


def test_the_ablations_are_there():
    assert {"ablation/ema", "ablation/lr_anneal"} <= set(ABLATIONS)


@pytest.mark.parametrize("preset", ABLATIONS)
def test_an_ablation_turns_on_an_option_that_is_off_by_default(preset):
    """An ablation is an option measured and not adopted: off in the defaults, on in its preset."""
    text = (conf_dir() / "experiment" / f"{preset}.yaml").read_text()
    assert text.startswith("# @package _global_")
    assert "docs/results.md" in text  # where its numbers are
    default, ablated = _flat([]), _flat([f"experiment={preset}"])
    changed = {k for k in ablated if ablated[k] != default.get(k)}
    assert changed, f"{preset} changes nothing"


# config_hash of each stage's seed-0 run in the store the measurements of docs/results.md were made
# in (the run's id after it). The hash covers the resolved values that differ from the schema's,
# not the names of the presets that set them: the stages measured without the turn hysteresis pin
# agent.turn_hysteresis=0, those without rectangles in training or restarts turn both off.
STORED_SEED0_HASHES = {
    "one_ray": "802e2102ea85df21",  # 91269744, a `proposed` job of pipelines/paper_table4.yaml
    "cone3": "458462141b564b1b",  # dabcc3fd
    "train_ray": "f753401d2d94d387",  # d6c98ee3: the cone read at validation, its middle ray in training
    "cone_rectangles": "2d855a9d99a3159a",  # a560d448
    "cone_ema": "a7729e3fb6b03e73",  # d34d9d7b
    "cone_hysteresis": "49fc7c716999d786",  # 9ae82f41: blind_arc/before_rectangles_restarts alone
    "hysteresis_rectangles": "4c18f91e329fbba0",  # 458e2ff0
    "stack_rectangles": "c92cd5214e98bc29",  # 065f30a8
    "cone_clearance": "799f10a93848918d",  # 96c0f275
    "restarts": "0eb089320c8efffc",  # 7b52f8e1
    "rectangles_restarts": "0dda02fc8b535ef1",  # b71d6b22: the defaults
}


def test_blind_arc_stages_keep_the_config_hash_of_their_stored_runs(tmp_path, monkeypatch):
    from fbcl.pipeline import load_pipeline
    from fbcl.pipeline.runner import run_pipeline
    from fbcl.tracking.params import hash_of, resolved_container

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    plan = run_pipeline(load_pipeline(REPO / "pipelines" / "blind_arc.yaml"), dry_run=True)
    hashes = {stage: plan.jobs[stage][0].config_hash for stage in STORED_SEED0_HASHES}
    assert hashes == STORED_SEED0_HASHES
    assert [job.label for job in plan.jobs["train_ray"]] == ["seed=0", "seed=1", "seed=2"]
    assert hash_of(resolved_container(load_config(["seed=0"]))) == STORED_SEED0_HASHES["rectangles_restarts"]
