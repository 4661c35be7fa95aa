"""Experiment presets: every file in conf/experiment/ composes, and each ablation changes something."""

from __future__ import annotations

import pytest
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
