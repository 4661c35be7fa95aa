"""Typed configs: dataclass schemas registered in Hydra's ConfigStore, so a typo in a YAML file or
an override fails when the config is composed, plus value checks run before any work starts.

``register_configs`` loads on first use: a submodule (``fbcl.config.robot``, ...) imports without
Hydra, which only the schema needs.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fbcl.config.schema import register_configs

__all__ = ["register_configs"]


def __getattr__(name: str) -> object:
    if name != "register_configs":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module("fbcl.config.schema"), name)
    globals()[name] = value  # once: later lookups find it without this hook
    return value
