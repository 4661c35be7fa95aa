"""Turning a resolved config into MLflow params and a stable hash (pure functions, no MLflow import)."""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, cast

from omegaconf import DictConfig, ListConfig, OmegaConf

from fbcl.errors import ConfigError

log = logging.getLogger(__name__)

# Keys that do not change what an experiment computes: where its result file goes (`out`), whether
# it continues an earlier run (`resume`), where it is recorded (`logger.*`) and Hydra's own
# bookkeeping (`hydra.*`, e.g. timestamped output dirs). Leaving them out lets `resume=true` find
# the interrupted run, whose config differs from the new launch in exactly these keys.
# Left out of the config hash: how a run is recorded, and the held-out test suite (``test``), which
# plays the trained network after the final pass and changes nothing the run trains or validates,
# so a run stored before a test suite existed keeps its hash and its resume.
HASH_EXCLUDE: tuple[str, ...] = ("resume", "out", "logger", "hydra", "test")

# MLflow's limits (mlflow.utils.validation): longer values are refused or silently truncated.
MAX_PARAM_KEY = 250
MAX_PARAM_VALUE = 6000

_SCALARS = (str, int, float, bool, type(None))


def resolved_container(cfg: Any) -> dict[str, Any]:
    """``cfg`` (DictConfig, mapping or None) as plain resolved dicts and lists, without ``hydra``."""
    if cfg is None:
        return {}
    if isinstance(cfg, (DictConfig, ListConfig)):
        node = cfg
        if isinstance(cfg, DictConfig) and "hydra" in cfg:
            # hydra's own interpolations only resolve inside a Hydra app; it is bookkeeping anyway.
            # An unresolved copy keeps the other interpolations working once it is gone.
            unresolved = OmegaConf.create(OmegaConf.to_container(cfg, resolve=False))
            assert isinstance(unresolved, DictConfig)  # made from a DictConfig's dict
            unresolved.pop("hydra")
            node = unresolved
        try:
            out = OmegaConf.to_container(node, resolve=True, enum_to_str=True, throw_on_missing=False)
        except Exception as exc:  # an interpolation that cannot resolve: say which
            raise ConfigError(f"cannot resolve the config for tracking: {exc}") from exc
    elif isinstance(cfg, Mapping):
        # a plain dict (e.g. OmegaConf.to_container without resolve) resolves like a DictConfig
        plain = {k: v for k, v in _plain(cfg).items() if k != "hydra"}
        try:
            out = OmegaConf.to_container(OmegaConf.create(plain), resolve=True, throw_on_missing=False)
        except Exception as exc:
            raise ConfigError(f"cannot resolve the config for tracking: {exc}") from exc
    else:
        raise ConfigError(f"tracking needs a config mapping, got {type(cfg).__name__}")
    if not isinstance(out, dict):
        raise ConfigError(f"tracking needs a config mapping, got {type(out).__name__}")
    return cast(dict[str, Any], out)  # omegaconf types keys as DictKeyType; a config's keys are str


def _plain(value: Any) -> Any:
    """JSON/YAML-safe copy: numpy and torch scalars/arrays to lists, Paths and others to strings."""
    if isinstance(value, (DictConfig, ListConfig)):
        return OmegaConf.to_container(value, resolve=True, enum_to_str=True, throw_on_missing=False)
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [_plain(v) for v in value]
    if isinstance(value, _SCALARS):
        return value
    if hasattr(value, "tolist"):  # numpy / torch
        return _plain(value.tolist())
    if isinstance(value, Path):
        return str(value)
    return str(value)


def flatten(container: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested dicts to dot keys (``curriculum.p_success``); lists stay whole, as leaves."""
    flat: dict[str, Any] = {}
    for key, value in container.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, dotted + "."))
        else:
            flat[dotted] = value
    return flat


def _render(value: Any) -> str:
    # The spelling of a Hydra override: true/false/null, lists in brackets
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_render(v) for v in value) + "]"
    return str(value)


def config_params(cfg: Any, max_list: int = 32) -> dict[str, str]:
    """The scalars of the flattened resolved config as MLflow params (dot keys, string values).

    Lists of scalars up to ``max_list`` items are logged as their string (``[1, 16, 64, 400]``);
    longer lists, lists of mappings (robot actions, obstacle lists) and empty mappings are left to
    the ``config/resolved.yaml`` artifact, as are values beyond MLflow's length limits.
    """
    return params_of(resolved_container(cfg), max_list)


def params_of(container: Mapping[str, Any], max_list: int = 32) -> dict[str, str]:
    """``config_params`` of an already resolved container (resolving twice could change it)."""
    params: dict[str, str] = {}
    for key, value in flatten(container).items():
        if isinstance(value, list):
            if len(value) > max_list or not all(isinstance(v, _SCALARS) for v in value):
                continue
        elif not isinstance(value, _SCALARS):
            continue
        text = _render(value)
        if len(key) > MAX_PARAM_KEY or len(text) > MAX_PARAM_VALUE:
            log.debug("param %s not logged: beyond MLflow's length limits", key)
            continue
        params[key] = text
    return params


def _drop(container: dict[str, Any], dotted: str) -> None:
    head, _, rest = dotted.partition(".")
    if head not in container:
        return
    if not rest:
        del container[head]
    elif isinstance(container[head], dict):
        _drop(container[head], rest)


def config_hash(cfg: Any, exclude: Iterable[str] = HASH_EXCLUDE) -> str:
    """A stable 16-hex-digit hash of what the resolved config changes from the schema's defaults.

    Stable across processes and key order; any change to a value that shapes the experiment
    (seed, a budget, a layout) changes it. See :func:`hash_of`.
    """
    return hash_of(resolved_container(cfg), exclude)


def hash_of(
    container: Mapping[str, Any], exclude: Iterable[str] = HASH_EXCLUDE, defaults: Mapping[str, Any] | None = None
) -> str:
    """``config_hash`` of an already resolved container.

    It hashes the schema version and the dot keys whose values differ from the typed schema's
    defaults (``fbcl.config.schema``; keys the schema lacks count as differing, keys the config
    lacks are marked absent). So a release that adds a config key with a default (same value in
    the schema and the YAML) leaves the hash, and an interrupted run's ``resume=true``, as they
    were; a change of a default's meaning bumps SCHEMA_VERSION instead.
    """
    from fbcl.config.schema import SCHEMA_VERSION, schema_defaults

    flat = flatten(json.loads(json.dumps(container, default=str)))
    base = flatten(json.loads(json.dumps(schema_defaults() if defaults is None else defaults, default=str)))
    changed: dict[str, Any] = {k: v for k, v in flat.items() if k not in base or base[k] != v}
    changed.update({k: "<absent>" for k in base if k not in flat})
    prefixes = tuple(exclude)
    kept = {k: v for k, v in changed.items() if not any(k == p or k.startswith(p + ".") for p in prefixes)}
    text = json.dumps(
        {"schema": SCHEMA_VERSION, "changed": kept}, sort_keys=True, separators=(",", ":"), allow_nan=True, default=str
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
