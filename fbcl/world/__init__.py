"""The PyBullet world: arena, e-puck bodies, exact kinematics, IR sensors, batched robots.

The names below load on first use: importing a light submodule (``fbcl.world.robot``,
``fbcl.world.kinematics``) must not load PyBullet and the arena with it.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fbcl.world.arena import StepResult, World
    from fbcl.world.robot import RobotSpec, WorldSpec

__all__ = ["RobotSpec", "StepResult", "World", "WorldSpec"]

_HOME = {  # name -> the module that defines it
    "StepResult": "fbcl.world.arena",
    "World": "fbcl.world.arena",
    "RobotSpec": "fbcl.world.robot",
    "WorldSpec": "fbcl.world.robot",
}


def __getattr__(name: str) -> object:
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOME[name]), name)
    globals()[name] = value  # once: later lookups find it without this hook
    return value
