"""Typed configs: dataclass schemas registered in Hydra's ConfigStore, so a typo in a YAML file or
an override fails when the config is composed, plus value checks run before any work starts."""

from fbcl.config.schema import register_configs

__all__ = ["register_configs"]
