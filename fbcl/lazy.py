"""Names a package re-exports, loaded from their modules on first use (PEP 562).

A package ``__init__`` that re-exported everything eagerly would make importing one light
submodule load the heavy ones (PyBullet with the world, the runner with evaluation):

    _HOME = {"World": "fbcl.world.arena", "RobotSpec": "fbcl.world.robot"}
    __getattr__ = lazy_exports(__name__, _HOME, globals())
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(package: str, home: Mapping[str, str], namespace: dict[str, Any]) -> Callable[[str], object]:
    """A module ``__getattr__`` that imports ``home[name]`` and returns its ``name``, once."""

    def __getattr__(name: str) -> object:
        if name not in home:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(home[name]), name)
        namespace[name] = value  # once: later lookups find it without this hook
        return value

    return __getattr__
