"""Curriculum control (paper V-B, Algorithm 1): pure decision logic, no torch or PyBullet.

``controller`` holds the decision rules and the run's resumable state, ``records`` the decision
and training-layout records. See docs/curriculum.md for the decision rules and the
curriculum/decisions.jsonl record.
"""

from fbcl.config.curriculum import KINDS, CurriculumConfig, canonical_layout_name, validate_curriculum_config
from fbcl.curriculum.controller import (
    CurriculumController,
    derive_layout_seed,
    furthest_round,
    passes,
    play_in_order,
    validation_progress,
)
from fbcl.curriculum.records import ACTIONS, Decision, LayoutRef, TrainingLayout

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
