"""Locating conf/ and composing configs outside a Hydra app (tests, pipelines, notebooks)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from fbcl.config.schema import register_configs
from fbcl.errors import ConfigError


def conf_dir() -> Path:
    """conf/ of this checkout (editable install), or $FBCL_CONF_DIR."""
    env = os.environ.get("FBCL_CONF_DIR")
    candidates = [Path(env)] if env else []
    candidates.append(Path(__file__).resolve().parents[2] / "conf")
    for path in candidates:
        if (path / "config.yaml").is_file():
            return path
    raise ConfigError(
        f"cannot find fbcl's conf/ directory (looked in {[str(c) for c in candidates]}); "
        f"install fbcl editable from its checkout (pip install -e .) or set FBCL_CONF_DIR"
    )


def load_config(overrides: Sequence[str] = ()) -> DictConfig:
    """Compose conf/config.yaml with Hydra overrides, exactly as a command would see it."""
    register_configs()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))
