"""Locating conf/ and composing configs outside a Hydra app (tests, pipelines, notebooks)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, open_dict

from fbcl.config.schema import register_configs
from fbcl.errors import ConfigError


def conf_dir() -> Path:
    """fbcl's own configs: $FBCL_CONF_DIR, else the package's conf/ (a wheel ships it as fbcl/conf),
    else the checkout's conf/ (an editable install)."""
    env = os.environ.get("FBCL_CONF_DIR")
    candidates = [Path(env)] if env else []
    package = Path(__file__).resolve().parents[1]
    candidates += [package / "conf", package.parent / "conf"]
    for path in candidates:
        if (path / "config.yaml").is_file():
            return path
    raise ConfigError(
        f"cannot find fbcl's conf/ directory (looked in {[str(c) for c in candidates]}); "
        f"reinstall fbcl (its wheel ships conf/) or set FBCL_CONF_DIR"
    )


# Config directories a user put on Hydra's search path beside fbcl's own (`--config-dir DIR`,
# `hydra.searchpath=[file://DIR]`), in search order, as the last composed job saw them. Layout
# names resolve in their obstacles/ folders too (fbcl.layouts.resolve.available_layouts).
_user_conf_dirs: list[Path] = []


def user_conf_dirs() -> list[Path]:
    """The user's config directories of the job being run (see :func:`note_search_path`)."""
    return list(_user_conf_dirs)


def note_search_path(sources: Sequence[Any]) -> None:
    """Record the file config sources of a composed job (``hydra.runtime.config_sources``) other
    than fbcl's own conf/: called by every entry point as a job starts."""
    own = conf_dir().resolve()
    dirs = []
    for source in sources:
        if source.get("schema") == "file" and source.get("provider") != "main":
            path = Path(str(source.get("path"))).resolve()
            if path != own and path not in dirs:
                dirs.append(path)
    _user_conf_dirs[:] = dirs


def note_hydra_job() -> None:
    """:func:`note_search_path` of the running Hydra job (the console script's, a launcher's); outside
    one (a job function called directly) the last composition's stands."""
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        note_search_path(HydraConfig.get().runtime.config_sources)


def load_config(overrides: Sequence[str] = ()) -> DictConfig:
    """Compose conf/config.yaml with Hydra overrides, exactly as a command would see it; a user's
    config directories come in as a command's do (`hydra.searchpath=[file://DIR]`)."""
    register_configs()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides), return_hydra_config=True)
    note_search_path(cfg.hydra.runtime.config_sources)
    with open_dict(cfg):
        del cfg["hydra"]
    return cfg
