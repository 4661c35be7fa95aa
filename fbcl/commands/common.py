"""Helpers shared by the commands: building the world from config, the ``out=`` path, result files.

The terminal's lines and tables are fbcl.console's (``format_table`` and ``show`` stay importable here).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from omegaconf import DictConfig

from fbcl.console import format_table as format_table
from fbcl.console import show as show
from fbcl.errors import ConfigError

if TYPE_CHECKING:
    from fbcl.layouts.model import Layout
    from fbcl.world.arena import World

log = logging.getLogger(__name__)


def make_world(cfg: DictConfig, layout: Layout | None = None, num_robots: int = 1, seed: int | None = None) -> World:
    """A World over ``layout`` (default: the config's ``obstacles``) with the config's physics."""
    # imported here: every command imports this module, most never build a world (PyBullet)
    from fbcl.layouts.resolve import arena_params, layout_from_config
    from fbcl.world.arena import World
    from fbcl.world.robot import specs_from_config

    layout = layout if layout is not None else layout_from_config(cfg.obstacles, **arena_params(cfg))
    robot, world = specs_from_config(cfg, layout)
    return World(robot, world, layout, num_robots, seed=cfg.seed if seed is None else seed)


def output_path(
    cfg: DictConfig, suffixes: Sequence[str] = (), *, what: str = "", directory: str = "", required: str = ""
) -> Path | None:
    """``out=PATH``, the one place it is read, checked before any work is done; None when unset.

    A file ending in one of ``suffixes`` (any case; ``what`` says what it holds). With
    ``directory`` (what a directory gets), also a directory: a trailing slash or an existing
    directory, or, when no file suffix is allowed, any path without a suffix that is not a file;
    tell the two apart with :func:`is_directory`. ``required``: an example ``out`` value, and
    leaving ``out`` unset is an error.
    """
    if cfg.out in (None, ""):
        if required:
            raise ConfigError(f"out: give the {what or 'directory'} to write, e.g. out={required}")
        return None
    text = str(cfg.out)
    path = Path(text)
    suffix = path.suffix.lower()
    slash = text.endswith(("/", "\\"))
    if directory and (slash or path.is_dir() or (not suffixes and not suffix and not path.is_file())):
        if suffix in suffixes:
            raise ConfigError(f"out: {text!r} is a directory named like a {suffix} file; rename it")
        return path
    if suffix in suffixes and not slash:
        return path
    what_text = f" ({what})" if what else ""
    if directory and suffixes:
        raise ConfigError(
            f"out: {text!r} must end in {' or '.join(suffixes)}{what_text} or / (a directory for {directory})"
        )
    if directory:
        raise ConfigError(f"out: {text!r} must be a directory ({directory}), not a file")
    raise ConfigError(f"out: {text!r} must end in one of {list(suffixes)}{what_text}")


def is_directory(path: Path, suffixes: Sequence[str]) -> bool:
    """Whether an :func:`output_path` result names a directory rather than a file."""
    return path.suffix.lower() not in suffixes


def write_json(path: Path, payload: Any) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(payload, indent=2, allow_nan=False, default=_json_default) + "\n")
    tmp.replace(path)  # never leave a half-written result behind
    log.info("wrote %s", path)
    return path


def _json_default(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"not JSON serializable: {type(value).__name__}")
