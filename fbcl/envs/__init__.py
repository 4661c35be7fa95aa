"""TorchRL environments over the fbcl world."""

from fbcl.envs.epuck import (
    EPISODE_REWARD_KEY,
    OBSERVATION_KEY,
    OUTCOME_KEY,
    STACK_KEY,
    EpuckEnv,
    ProgressMemory,
    stacked_env,
)

__all__ = [
    "EPISODE_REWARD_KEY",
    "OBSERVATION_KEY",
    "OUTCOME_KEY",
    "STACK_KEY",
    "EpuckEnv",
    "ProgressMemory",
    "stacked_env",
]
