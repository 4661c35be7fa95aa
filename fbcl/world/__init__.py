"""The PyBullet world: arena, e-puck bodies, exact kinematics, IR sensors, batched robots.

The names below load on first use: importing a light submodule (``fbcl.world.robot``,
``fbcl.world.kinematics``) must not load PyBullet and the arena with it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fbcl.lazy import lazy_exports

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


__getattr__ = lazy_exports(__name__, _HOME, globals())
