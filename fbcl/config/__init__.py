"""Typed configs: dataclass schemas registered in Hydra's ConfigStore, so a typo in a YAML file or
an override fails when the config is composed, plus value checks run before any work starts.

``register_configs`` loads on first use: a submodule (``fbcl.config.robot``, ...) imports without
Hydra, which only the schema needs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fbcl.lazy import lazy_exports

if TYPE_CHECKING:
    from fbcl.config.schema import register_configs

__all__ = ["register_configs"]


__getattr__ = lazy_exports(__name__, {"register_configs": "fbcl.config.schema"}, globals())
