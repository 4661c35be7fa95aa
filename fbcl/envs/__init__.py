"""TorchRL environments over the fbcl world."""

from fbcl.envs.epuck import FRAMES, OBSERVATION_KEY, OUTCOME_KEY, STACK_KEY, EpuckEnv, stacked_env

__all__ = ["FRAMES", "OBSERVATION_KEY", "OUTCOME_KEY", "STACK_KEY", "EpuckEnv", "stacked_env"]
