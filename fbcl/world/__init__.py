"""The PyBullet world: arena, e-puck bodies, exact kinematics, IR sensors, batched robots."""

from fbcl.world.arena import StepResult, World
from fbcl.world.robot import RobotSpec, WorldSpec

__all__ = ["RobotSpec", "StepResult", "World", "WorldSpec"]
