"""Curriculum control (paper V-B, Algorithm 1): pure decision logic, no torch or PyBullet.

See docs/curriculum.md for the decision rules and the curriculum/decisions.jsonl record.
"""

from fbcl.config.curriculum import KINDS, CurriculumConfig, canonical_layout_name, validate_curriculum_config
from fbcl.curriculum.controller import (
    ACTIONS,
    CurriculumController,
    Decision,
    LayoutRef,
    TrainingLayout,
    derive_layout_seed,
    furthest_round,
    passes,
    play_in_order,
    validation_progress,
)

__all__ = [
    "ACTIONS",
    "KINDS",
    "CurriculumConfig",
    "CurriculumController",
    "Decision",
    "LayoutRef",
    "TrainingLayout",
    "canonical_layout_name",
    "derive_layout_seed",
    "furthest_round",
    "passes",
    "play_in_order",
    "validate_curriculum_config",
    "validation_progress",
]
