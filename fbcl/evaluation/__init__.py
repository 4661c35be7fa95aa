"""Batched validation from fixed start positions: outcomes, rates, trajectories and their figures."""

from fbcl.evaluation.figures import failure_map, trajectory_figure, write_figures
from fbcl.evaluation.results import RESULT_OUTCOMES, LayoutResult, SuiteResult
from fbcl.evaluation.runner import evaluate_layout, evaluate_suite, validation_max_steps

__all__ = [
    "RESULT_OUTCOMES",
    "LayoutResult",
    "SuiteResult",
    "evaluate_layout",
    "evaluate_suite",
    "failure_map",
    "trajectory_figure",
    "validation_max_steps",
    "write_figures",
]
